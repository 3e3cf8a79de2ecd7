//! OpenEXR files through the `exr` crate (the `image` crate reads only the largest level and
//! no attributes), and OpenEXR's own environment-map conventions.
//!
//! OpenEXR's conventions (`ImfEnvmap.h` / `ImfEnvmap.cpp`; `data/README.md` §3) are
//! right-handed with +y up, like ours, but lay pixels out differently:
//! - **latlong** (`envmap` = 0): `lon = atan2(x, z)`, `lat = asin(y/|d|)`,
//!   `px = (lon/(−2π) + 1/2)(W − 1)`, `py = (lat/(−π) + 1/2)(H − 1)`: the image centre faces
//!   +z (ours faces −z), and the pixel *centres* of the outer columns and rows lie on the
//!   ±π meridian and at the poles (ours sit half a texel inside).
//! - **cube** (`envmap` = 1): an N x 6N image, faces stacked +X −X +Y −Y +Z −Z, face-local
//!   column c and row r with `c' = c/(N − 1)`, `r' = r/(N − 1)` giving
//!   +X (1, 1−2r', 2c'−1), −X (−1, 1−2r', 1−2c'), +Y (2c'−1, 1, 1−2r'),
//!   −Y (2c'−1, −1, 2r'−1), +Z (1−2c', 1−2r', 1), −Z (2c'−1, 1−2r', −1).
//!   As the data README verified, that is a GL cube map of the z-mirrored world with the
//!   ±Z faces swapped; pixel centres again lie on the cube's edges.
//!
//! [`ExrLatLong`] and [`ExrCube`] look such images up exactly by those formulas (bilinear
//! between pixel centres); reading resamples them into our [`crate::Equirect`] /
//! [`crate::CubeMap`], and writing samples our maps at OpenEXR's pixel directions, so a
//! direction d sees the same radiance in every tool.

use std::f32::consts::{PI, TAU};
use std::io::{BufReader, Seek, Write};
use std::path::Path;

use exr::prelude::*;
use glam::Vec3;
use image::Rgb32FImage;

use crate::environment::Environment;
use crate::error::{EnvMapError, Result};
use crate::math::atan2;
use crate::texture::{Border, BorderedImage, to_vec3};

/// The OpenEXR `envmap` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExrEnvmap {
    /// `ENVMAP_LATLONG` (0).
    LatLong,
    /// `ENVMAP_CUBE` (1).
    Cube,
}

/// Our own string attribute naming the layout of maps OpenEXR has no `envmap` value for.
pub(crate) const LAYOUT_ATTRIBUTE: &str = "speculumLayout";
/// Our string attribute holding a sphere map's world-to-eye rotation (9 numbers, rows).
pub(crate) const VIEW_ATTRIBUTE: &str = "speculumView";

/// What an EXR file says about itself besides its pixels.
#[derive(Clone, Debug, Default)]
pub struct ExrMeta {
    /// The `envmap` attribute.
    pub envmap: Option<ExrEnvmap>,
    /// Our layout tag, if this crate wrote the file.
    pub layout: Option<String>,
    /// Our sphere-map view tag.
    pub view: Option<String>,
}

/// OpenEXR's name of a compression method.
fn codec_name(c: Compression) -> &'static str {
    match c {
        Compression::Uncompressed => "NONE",
        Compression::RLE => "RLE",
        Compression::ZIP1 => "ZIPS",
        Compression::ZIP16 => "ZIP",
        Compression::PIZ => "PIZ",
        Compression::PXR24 => "PXR24",
        Compression::B44 => "B44",
        Compression::B44A => "B44A",
        Compression::DWAA(_) => "DWAA",
        Compression::DWAB(_) => "DWAB",
        Compression::HTJ2K32 => "HTJ2K32",
        Compression::HTJ2K256 => "HTJ2K256",
    }
}

/// Whether the `exr` crate in use decodes this compression method (1.74 decodes all but
/// HTJ2K; DWAA/DWAB decoding arrived in 1.74, before it they were missing too).
fn decoder_has(c: Compression) -> bool {
    !matches!(c, Compression::HTJ2K32 | Compression::HTJ2K256)
}

/// Reads the largest level of the first RGB (or luminance `Y`) layer, linear f32, and the
/// attributes. Every error names the file; a compression the decoder lacks is an
/// [`EnvMapError::UnsupportedCompression`] naming the codec.
pub fn read_exr(path: &Path) -> Result<(Rgb32FImage, ExrMeta)> {
    let bytes =
        super::read_file(path, super::MAX_FILE_BYTES).map_err(|e| EnvMapError::io(path, e))?;
    read_exr_bytes(&bytes, path)
}

/// The most pixels an OpenEXR file may have (2^28: a 32768x8192 panorama, 3 GiB as RGB
/// floats).
const MAX_EXR_PIXELS: u64 = 1 << 28;

/// [`read_exr`] of a file's bytes already in memory; `path` names it in errors.
pub fn read_exr_bytes(bytes: &[u8], path: &Path) -> Result<(Rgb32FImage, ExrMeta)> {
    let open = || -> Result<BufReader<std::io::Cursor<&[u8]>>> {
        Ok(BufReader::new(std::io::Cursor::new(bytes)))
    };
    let meta = exr::meta::MetaData::read_from_buffered(open()?, false)
        .map_err(|e| exr_error(path, e, None))?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| EnvMapError::decode(path, "no image layer"))?;
    // The header states the size; a small (or hostile) file may claim a huge one, and the
    // decoder would allocate it before reading a single pixel.
    let size = header.layer_size;
    if size.area() as u64 > MAX_EXR_PIXELS {
        return Err(EnvMapError::decode(
            path,
            format!(
                "the header claims {}x{} pixels, more than the {MAX_EXR_PIXELS} this reader \
                 accepts",
                size.width(),
                size.height()
            ),
        ));
    }
    super::check_decode(path, size.width() as u32, size.height() as u32)?;
    let codec = header.compression;
    if !decoder_has(codec) {
        return Err(EnvMapError::UnsupportedCompression {
            path: path.to_path_buf(),
            codec: codec_name(codec).to_string(),
        });
    }
    let has = |name: &str| header.channels.list.iter().any(|c| c.name == *name);
    let rgb = has("R") && has("G") && has("B");
    if !rgb && !has("Y") {
        return Err(EnvMapError::decode(
            path,
            "an OpenEXR image needs R, G and B channels (or Y)",
        ));
    }

    type Pixels = (usize, Vec<f32>);
    let create = |size: Vec2<usize>| -> Pixels { (size.width(), vec![0.0; size.area() * 3]) };
    let (width, height, raw, attributes) = if rgb {
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .rgb_channels(
                move |size, _| create(size),
                |px: &mut Pixels, pos: Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                    let k = 3 * (pos.y() * px.0 + pos.x());
                    px.1[k..k + 3].copy_from_slice(&[r, g, b]);
                },
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(open()?)
            .map_err(|e| exr_error(path, e, Some(codec)))?;
        let layer = image.layer_data;
        (
            layer.size.width(),
            layer.size.height(),
            layer.channel_data.pixels.1,
            layer.attributes,
        )
    } else {
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .specific_channels()
            .required("Y")
            .collect_pixels(
                move |size, _| create(size),
                |px: &mut Pixels, pos: Vec2<usize>, (y,): (f32,)| {
                    let k = 3 * (pos.y() * px.0 + pos.x());
                    px.1[k..k + 3].copy_from_slice(&[y, y, y]);
                },
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(open()?)
            .map_err(|e| exr_error(path, e, Some(codec)))?;
        let layer = image.layer_data;
        (
            layer.size.width(),
            layer.size.height(),
            layer.channel_data.pixels.1,
            layer.attributes,
        )
    };
    let img = Rgb32FImage::from_raw(width as u32, height as u32, raw)
        .ok_or_else(|| EnvMapError::decode(path, "pixel buffer size mismatch"))?;
    let text = |name: &str| match attributes.other.get(&Text::from(name)) {
        Some(exr::meta::attribute::AttributeValue::Text(t)) => Some(t.to_string()),
        _ => None,
    };
    let meta = ExrMeta {
        envmap: attributes.environment_map.map(|e| match e {
            exr::meta::attribute::EnvironmentMap::LatitudeLongitude => ExrEnvmap::LatLong,
            exr::meta::attribute::EnvironmentMap::Cube => ExrEnvmap::Cube,
        }),
        layout: text(LAYOUT_ATTRIBUTE),
        view: text(VIEW_ATTRIBUTE),
    };
    Ok((img, meta))
}

fn exr_error(path: &Path, e: exr::error::Error, codec: Option<Compression>) -> EnvMapError {
    match e {
        exr::error::Error::Io(io) => {
            if io.kind() == std::io::ErrorKind::UnexpectedEof {
                EnvMapError::decode(path, "the file is truncated")
            } else {
                EnvMapError::io(path, io)
            }
        }
        exr::error::Error::NotSupported(msg) if codec.is_some() && msg.contains("compression") => {
            EnvMapError::UnsupportedCompression {
                path: path.to_path_buf(),
                codec: codec.map(codec_name).unwrap_or("?").to_string(),
            }
        }
        other => match codec {
            Some(c) => EnvMapError::decode(
                path,
                format!("{} compressed OpenEXR: {other}", codec_name(c)),
            ),
            None => EnvMapError::decode(path, format!("OpenEXR: {other}")),
        },
    }
}

/// Writes `img` as a ZIP-compressed f32 RGB OpenEXR file with the given attributes.
pub(crate) fn write_exr(
    out: impl Write + Seek,
    img: &Rgb32FImage,
    envmap: Option<ExrEnvmap>,
    tags: &[(&str, String)],
    path: &Path,
) -> Result<()> {
    let mut attrs = LayerAttributes::named("");
    attrs.layer_name = None;
    attrs.environment_map = envmap.map(|e| match e {
        ExrEnvmap::LatLong => exr::meta::attribute::EnvironmentMap::LatitudeLongitude,
        ExrEnvmap::Cube => exr::meta::attribute::EnvironmentMap::Cube,
    });
    attrs.software_name = Some(Text::from("speculum envmap"));
    for (k, v) in tags {
        attrs.other.insert(
            Text::from(*k),
            exr::meta::attribute::AttributeValue::Text(Text::from(v.as_str())),
        );
    }
    let (w, h) = (img.width() as usize, img.height() as usize);
    let raw = img.as_raw();
    let pixels = |pos: Vec2<usize>| {
        let k = 3 * (pos.y() * w + pos.x());
        (raw[k], raw[k + 1], raw[k + 2])
    };
    let layer = Layer::new(
        (w, h),
        attrs,
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgb(pixels),
    );
    Image::from_layer(layer)
        .write()
        .to_buffered(out)
        .map_err(|e| EnvMapError::encode(path, e))
}

/// An OpenEXR latlong image looked up by OpenEXR's own formulas.
#[derive(Clone, Debug)]
pub struct ExrLatLong {
    plane: BorderedImage,
}

impl ExrLatLong {
    /// Wraps an image in OpenEXR's latlong convention.
    pub fn new(img: &Rgb32FImage) -> Self {
        Self {
            plane: BorderedImage::from_image(img, Border::Clamp),
        }
    }

    /// The direction of pixel centre `(px, py)` (OpenEXR's `LatLongMap::direction`).
    pub fn pixel_direction(width: u32, height: u32, px: f32, py: f32) -> Vec3 {
        let lon = -TAU * (px / (width.max(2) - 1) as f32 - 0.5);
        let lat = -PI * (py / (height.max(2) - 1) as f32 - 0.5);
        let (sl, cl) = lon.sin_cos();
        let (sa, ca) = lat.sin_cos();
        Vec3::new(ca * sl, sa, ca * cl)
    }

    /// Renders any environment into a `width` x `height` image in OpenEXR's convention.
    pub fn render(
        env: &dyn Environment,
        width: u32,
        height: u32,
        opts: &crate::resample::ConvertOptions<'_>,
    ) -> Rgb32FImage {
        let mut p = BorderedImage::new(width as usize, height as usize);
        crate::resample::fill_plane(
            &mut p,
            env,
            |x, y| Self::pixel_direction(width, height, x - 0.5, y - 0.5),
            opts,
        );
        p.to_image()
    }
}

impl Environment for ExrLatLong {
    fn sample(&self, dir: Vec3) -> Vec3 {
        let (w, h) = (self.plane.w as f32, self.plane.h as f32);
        let hz = (dir.x * dir.x + dir.z * dir.z).sqrt();
        let lon = atan2(dir.x, dir.z);
        let lat = atan2(dir.y, hz);
        let px = (lon / -TAU + 0.5) * (w - 1.0);
        let py = (lat / -PI + 0.5) * (h - 1.0);
        // Pixel centres are at integers here, at i + 0.5 in `BorderedImage`.
        to_vec3(self.plane.bilinear(px + 0.5, py + 0.5))
    }
}

/// An OpenEXR cube image (N x 6N) looked up by OpenEXR's own formulas.
#[derive(Clone, Debug)]
pub struct ExrCube {
    faces: [BorderedImage; 6],
}

impl ExrCube {
    /// Wraps an N x 6N image in OpenEXR's cube convention.
    pub fn new(img: &Rgb32FImage) -> Result<Self> {
        let n = img.width();
        if img.height() != 6 * n || n == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "an OpenEXR cube map is N x 6N, not {}x{}",
                img.width(),
                img.height()
            )));
        }
        Ok(Self {
            faces: std::array::from_fn(|k| {
                let sub = image::imageops::crop_imm(img, 0, k as u32 * n, n, n).to_image();
                BorderedImage::from_image(&sub, Border::Clamp)
            }),
        })
    }

    /// The direction of pixel centre `(c, r)` of face `face` (0..6 = +X −X +Y −Y +Z −Z),
    /// OpenEXR's `CubeMap::direction`.
    pub fn pixel_direction(n: u32, face: usize, c: f32, r: f32) -> Vec3 {
        let k = (n.max(2) - 1) as f32;
        let (a, b) = (2.0 * c / k - 1.0, 2.0 * r / k - 1.0);
        match face {
            0 => Vec3::new(1.0, -b, a),
            1 => Vec3::new(-1.0, -b, -a),
            2 => Vec3::new(a, 1.0, -b),
            3 => Vec3::new(a, -1.0, b),
            4 => Vec3::new(-a, -b, 1.0),
            _ => Vec3::new(a, -b, -1.0),
        }
    }

    /// Renders any environment into an N x 6N image in OpenEXR's cube convention.
    pub fn render(
        env: &dyn Environment,
        n: u32,
        opts: &crate::resample::ConvertOptions<'_>,
    ) -> Rgb32FImage {
        let mut out = Rgb32FImage::new(n, 6 * n);
        for face in 0..6 {
            let mut p = BorderedImage::new(n as usize, n as usize);
            crate::resample::fill_plane(
                &mut p,
                env,
                |x, y| Self::pixel_direction(n, face, x - 0.5, y - 0.5),
                opts,
            );
            image::imageops::replace(&mut out, &p.to_image(), 0, (face as u32 * n) as i64);
        }
        out
    }
}

impl Environment for ExrCube {
    fn sample(&self, dir: Vec3) -> Vec3 {
        // Inverse of `pixel_direction`: the face of the major axis, then its (c', r').
        let a = dir.abs();
        let (face, cc, rr) = if a.x >= a.y && a.x >= a.z {
            let inv = 1.0 / a.x;
            if dir.x > 0.0 {
                (0, dir.z * inv, -dir.y * inv)
            } else {
                (1, -dir.z * inv, -dir.y * inv)
            }
        } else if a.y >= a.z {
            let inv = 1.0 / a.y;
            if dir.y > 0.0 {
                (2, dir.x * inv, -dir.z * inv)
            } else {
                (3, dir.x * inv, dir.z * inv)
            }
        } else {
            let inv = 1.0 / a.z;
            if dir.z > 0.0 {
                (4, -dir.x * inv, -dir.y * inv)
            } else {
                (5, dir.x * inv, -dir.y * inv)
            }
        };
        let p = &self.faces[face];
        let k = (p.w.max(2) - 1) as f32;
        let (c, r) = ((cc + 1.0) * 0.5 * k, (rr + 1.0) * 0.5 * k);
        // Edge pixels of adjacent faces are the same directions, so clamping inside the
        // face is already seamless.
        to_vec3(p.bilinear(c + 0.5, r + 0.5))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn latlong_formulas_put_the_centre_at_plus_z_and_the_corners_where_the_readme_says() {
        let d = ExrLatLong::pixel_direction(1025, 513, 512.0, 256.0);
        assert!((d - Vec3::Z).length() < 1e-6, "centre {d}");
        let d = ExrLatLong::pixel_direction(1025, 513, 256.0, 256.0);
        assert!((d - Vec3::X).length() < 1e-6, "W/4 {d}");
        let d = ExrLatLong::pixel_direction(1025, 513, 768.0, 256.0);
        assert!((d - Vec3::NEG_X).length() < 1e-6, "3W/4 {d}");
        let d = ExrLatLong::pixel_direction(1025, 513, 0.0, 256.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-6, "left edge {d}");
        let d = ExrLatLong::pixel_direction(1025, 513, 0.0, 0.0);
        assert!((d - Vec3::Y).length() < 1e-6, "top {d}");
    }

    #[test]
    fn exr_lookups_invert_the_pixel_directions() {
        // Pixel i of a map whose pixels hold their own direction reads back that direction.
        let n = 16;
        let img = Rgb32FImage::from_fn(n, 6 * n, |x, y| {
            let d =
                ExrCube::pixel_direction(n, (y / n) as usize, x as f32, (y % n) as f32).normalize();
            image::Rgb(d.to_array())
        });
        let cube = ExrCube::new(&img).unwrap();
        let (w, h) = (64, 32);
        let img = Rgb32FImage::from_fn(w, h, |x, y| {
            image::Rgb(
                ExrLatLong::pixel_direction(w, h, x as f32, y as f32)
                    .normalize()
                    .to_array(),
            )
        });
        let ll = ExrLatLong::new(&img);
        for k in 0..500 {
            let d = fibonacci_direction(k, 500);
            // Bilinear blends of neighbouring pixel directions: within a pixel's angle.
            assert!((cube.sample(d).normalize() - d).length() < 0.05, "cube {d}");
            if d.y.abs() < 0.95 {
                assert!((ll.sample(d).normalize() - d).length() < 0.1, "latlong {d}");
            }
        }
    }
}
