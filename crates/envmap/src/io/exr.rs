//! OpenEXR files through the `exr` crate (the `image` crate reads only the largest level and
//! no attributes): pixels, the `envmap` attribute and our own tags. The conventions the
//! `envmap` attribute names are [`crate::ExrLatLong`] and [`crate::ExrCube`]: a file in one
//! of them is read as that map, sampled through OpenEXR's own formulas, not resampled.

use std::io::{BufReader, Seek, Write};
use std::path::Path;

use exr::prelude::*;
use image::Rgb32FImage;

use crate::error::{EnvMapError, Result};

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
