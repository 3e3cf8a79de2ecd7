//! Conversion between projections: any [`Environment`] into any [`Projection`] (area
//! filtered when the output is coarser than the input, see [`Sampling::Area`]), and maps
//! of any projection ([`EnvMapImage`]), taking the equirect <-> cube fast paths where they
//! apply.

use std::sync::Arc;

use glam::Mat3;
use image::Rgb32FImage;

use crate::cube::CubeMap;
use crate::cube_equirect::{cube_from_equirect, equirect_from_cube};
use crate::environment::Environment;
use crate::equirect::Equirect;
use crate::error::{EnvMapError, Result};
use crate::octahedral::Octahedral;
use crate::openexr::{ExrCube, ExrLatLong};
use crate::paraboloid::DualParaboloid;
use crate::projection::Projection;
use crate::resample::{ConvertOptions, Sampling};
use crate::sphere::SphereMap;
use crate::texels::Texels;

/// An environment map in any of the projections.
#[derive(Clone, Debug)]
pub enum EnvMapImage {
    /// A cube map.
    Cube(CubeMap),
    /// An equirectangular panorama.
    Equirect(Equirect),
    /// A sphere map.
    Sphere(SphereMap),
    /// An octahedral map.
    Octahedral(Octahedral),
    /// A dual-paraboloid map.
    Paraboloid(DualParaboloid),
    /// A panorama in OpenEXR's latlong convention, sampled by its own formulas.
    ExrLatLong(ExrLatLong),
    /// A cube map in OpenEXR's convention, sampled by its own formulas.
    ExrCube(ExrCube),
}

impl EnvMapImage {
    /// As the common interface.
    pub fn as_env(&self) -> &dyn Environment {
        match self {
            EnvMapImage::Cube(m) => m,
            EnvMapImage::Equirect(m) => m,
            EnvMapImage::Sphere(m) => m,
            EnvMapImage::Octahedral(m) => m,
            EnvMapImage::Paraboloid(m) => m,
            EnvMapImage::ExrLatLong(m) => m,
            EnvMapImage::ExrCube(m) => m,
        }
    }

    /// Whether it is in one of OpenEXR's conventions (read from such a file).
    pub fn is_openexr(&self) -> bool {
        matches!(self, EnvMapImage::ExrLatLong(_) | EnvMapImage::ExrCube(_))
    }

    /// Its projection.
    pub fn projection(&self) -> Projection {
        match self {
            EnvMapImage::Cube(_) | EnvMapImage::ExrCube(_) => Projection::Cube,
            EnvMapImage::Equirect(_) | EnvMapImage::ExrLatLong(_) => Projection::Equirect,
            EnvMapImage::Sphere(_) => Projection::Sphere,
            EnvMapImage::Octahedral(_) => Projection::Octahedral,
            EnvMapImage::Paraboloid(_) => Projection::Paraboloid,
        }
    }

    /// Builds the mip chain of whichever map this is.
    pub fn build_mips(&mut self) {
        match self {
            EnvMapImage::Cube(m) => m.build_mips(),
            EnvMapImage::Equirect(m) => m.build_mips(),
            EnvMapImage::Sphere(m) => m.build_mips(),
            EnvMapImage::Octahedral(m) => m.build_mips(),
            EnvMapImage::Paraboloid(m) => m.build_mips(),
            EnvMapImage::ExrLatLong(m) => m.build_mips(),
            EnvMapImage::ExrCube(m) => m.build_mips(),
        }
    }

    /// How the map holds its texels.
    pub fn texels(&self) -> crate::texels::Texels {
        match self {
            EnvMapImage::Cube(m) => m.texels(),
            EnvMapImage::Equirect(m) => m.texels(),
            EnvMapImage::Sphere(m) => m.texels(),
            EnvMapImage::Octahedral(m) => m.texels(),
            EnvMapImage::Paraboloid(m) => m.texels(),
            EnvMapImage::ExrLatLong(m) => m.texels(),
            EnvMapImage::ExrCube(m) => m.texels(),
        }
    }

    /// Holds the texels of whichever map this is in `format`, every mip level built so far
    /// included (see [`crate::texels::Texels`]).
    pub fn set_texels(&mut self, format: crate::texels::Texels) {
        match self {
            EnvMapImage::Cube(m) => m.set_texels(format),
            EnvMapImage::Equirect(m) => m.set_texels(format),
            EnvMapImage::Sphere(m) => m.set_texels(format),
            EnvMapImage::Octahedral(m) => m.set_texels(format),
            EnvMapImage::Paraboloid(m) => m.set_texels(format),
            EnvMapImage::ExrLatLong(m) => m.set_texels(format),
            EnvMapImage::ExrCube(m) => m.set_texels(format),
        }
    }

    /// Its size parameter as [`convert()`] takes it (face edge, panorama width, ...).
    pub fn size(&self) -> u32 {
        match self {
            EnvMapImage::Cube(m) => m.size(),
            EnvMapImage::Equirect(m) => m.width(),
            EnvMapImage::Sphere(m) => m.size(),
            EnvMapImage::Octahedral(m) => m.size(),
            EnvMapImage::Paraboloid(m) => m.size(),
            EnvMapImage::ExrLatLong(m) => m.width(),
            EnvMapImage::ExrCube(m) => m.size(),
        }
    }

    /// Width and height of the whole image in its natural single-image layout (a cube
    /// map's as a horizontal cross, an OpenEXR cube's as its N x 6N strip).
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            EnvMapImage::Cube(m) => (4 * m.size(), 3 * m.size()),
            EnvMapImage::Equirect(m) => (m.width(), m.height()),
            EnvMapImage::Sphere(m) => (m.size(), m.size()),
            EnvMapImage::Octahedral(m) => (m.size(), m.size()),
            EnvMapImage::Paraboloid(m) => (2 * m.size(), m.size()),
            EnvMapImage::ExrLatLong(m) => (m.width(), m.height()),
            EnvMapImage::ExrCube(m) => (m.size(), 6 * m.size()),
        }
    }

    /// As a shared sampler, without a wrapper: the per-pixel call goes straight to the
    /// projection's own code.
    pub fn into_shared(self) -> Arc<dyn Environment> {
        match self {
            EnvMapImage::Cube(m) => Arc::new(m),
            EnvMapImage::Equirect(m) => Arc::new(m),
            EnvMapImage::Sphere(m) => Arc::new(m),
            EnvMapImage::Octahedral(m) => Arc::new(m),
            EnvMapImage::Paraboloid(m) => Arc::new(m),
            EnvMapImage::ExrLatLong(m) => Arc::new(m),
            EnvMapImage::ExrCube(m) => Arc::new(m),
        }
    }

    /// Whether a `width` x `height` image can hold a map of `projection` stored as one image
    /// (every projection but the cube, whose faces a layout packs): equirect about 2:1 (real
    /// panoramas are not always exact) or of an odd width `2h − 1`, as [`convert()`] makes
    /// one (its height is half the width rounded up), octahedral and sphere maps square (the
    /// circle inscribed in a sphere map's image is the ball; a mirror-ball photo is cropped to
    /// that square first, when asked: see [`crate::io::LoadOptions::crop`]), paraboloid 2:1.
    pub fn single_image_fits(projection: Projection, width: u32, height: u32) -> bool {
        let (w, h) = (u64::from(width), u64::from(height));
        match projection {
            Projection::Cube => false,
            // The odd width: a panorama written at width 3 is 3x2 (found by fuzzing).
            Projection::Equirect => {
                h > 0 && (((w as f64 / h as f64) - 2.0).abs() <= 0.02 || w + 1 == 2 * h)
            }
            Projection::Sphere | Projection::Octahedral => w == h && w > 0,
            Projection::Paraboloid => w == 2 * h,
        }
    }

    /// The map of `projection` held in one image `img` (see
    /// [`EnvMapImage::single_image_fits`]); `view` is the world-to-eye rotation a sphere map
    /// was made for. What a file reader calls for every projection but the cube.
    pub fn from_single_image(projection: Projection, img: Rgb32FImage, view: Mat3) -> Result<Self> {
        Ok(match projection {
            Projection::Cube => {
                return Err(EnvMapError::InvalidArgument(
                    "a cube map is six faces, not one image: unpack its layout first".into(),
                ));
            }
            Projection::Equirect => EnvMapImage::Equirect(Equirect::from_image(&img)?),
            Projection::Sphere => EnvMapImage::Sphere(SphereMap::from_image(&img, view)?),
            Projection::Octahedral => EnvMapImage::Octahedral(Octahedral::from_image(&img)?),
            Projection::Paraboloid => EnvMapImage::Paraboloid(DualParaboloid::from_image(&img)?),
        })
    }

    /// The map as one image in its own convention (OpenEXR's for the OpenEXR maps), with the
    /// view a sphere map was made for; `None` for a GL cube map (its layout packs the faces).
    pub fn single_image(&self) -> Option<(Rgb32FImage, Option<Mat3>)> {
        match self {
            EnvMapImage::Cube(_) => None,
            EnvMapImage::Equirect(m) => Some((m.to_image(), None)),
            EnvMapImage::Sphere(m) => Some((m.to_image(), Some(m.view()))),
            EnvMapImage::Octahedral(m) => Some((m.to_image(), None)),
            EnvMapImage::Paraboloid(m) => Some((m.to_image(), None)),
            EnvMapImage::ExrLatLong(m) => Some((m.to_image(), None)),
            EnvMapImage::ExrCube(m) => Some((m.to_image(), None)),
        }
    }

    /// The face edge of a cube map that keeps this map's resolution where it is coarsest:
    /// a face-centre texel subtends 2/n radians, a panorama's equator texel 2π/W, so a
    /// panorama of width W needs n = ⌈W/π⌉ (n = W/4 would be 1.27x coarser); a sphere,
    /// octahedral or paraboloid map of edge s, n = ⌈s/2⌉.
    pub fn cube_equivalent(&self) -> u32 {
        let s = self.size();
        match self.projection() {
            Projection::Cube => s,
            Projection::Equirect => (f64::from(s) / std::f64::consts::PI).ceil() as u32,
            Projection::Sphere | Projection::Octahedral | Projection::Paraboloid => s.div_ceil(2),
        }
    }

    /// The size parameter of [`convert()`] into `to` that keeps this map's resolution: its
    /// own size for its own projection, else [`equivalent_size`] of
    /// [`EnvMapImage::cube_equivalent`].
    pub fn size_keeping_resolution(&self, to: Projection) -> u32 {
        if to == self.projection() {
            self.size()
        } else {
            equivalent_size(self.cube_equivalent(), to)
        }
    }
}

/// The size parameter of a `to` map at least as fine as a cube map with faces of
/// `cube_size` at their centres (2/n radians a texel): a panorama of width 4n (π/(2n) at
/// the equator; πn would be equal, 4n keeps a round number and the finer face corners
/// better), a sphere map of 2n (its centre has 4/size radians a texel), octahedral and
/// paraboloid maps of 2n.
pub fn equivalent_size(cube_size: u32, to: Projection) -> u32 {
    match to {
        Projection::Cube => cube_size,
        Projection::Equirect => 4 * cube_size,
        Projection::Sphere | Projection::Octahedral | Projection::Paraboloid => 2 * cube_size,
    }
}

/// The texels of a `to` map of size parameter `size` (as [`convert`] reads it), for memory
/// estimates made before converting.
pub fn texel_count(to: Projection, size: u32) -> u64 {
    let s = u64::from(size);
    match to {
        Projection::Cube => 6 * s * s,
        Projection::Equirect => s * s.div_ceil(2),
        Projection::Sphere | Projection::Octahedral => s * s,
        Projection::Paraboloid => 2 * s * s,
    }
}

/// Resamples `src` into projection `to`. `size` is the face edge of a cube map, the width
/// of a panorama (its height is half, rounded up), the edge of a sphere or octahedral map,
/// or the edge of one hemisphere of a dual-paraboloid map (the image is twice as wide).
pub fn convert(
    src: &dyn Environment,
    to: Projection,
    size: u32,
    opts: &ConvertOptions<'_>,
) -> Result<EnvMapImage> {
    if size == 0 {
        return Err(EnvMapError::InvalidArgument(
            "the output size must be at least 1".into(),
        ));
    }
    Ok(match to {
        Projection::Cube => EnvMapImage::Cube(CubeMap::from_env_with(src, size, opts)?),
        Projection::Equirect => {
            EnvMapImage::Equirect(Equirect::from_env_with(src, size, size.div_ceil(2), opts)?)
        }
        Projection::Sphere => {
            EnvMapImage::Sphere(SphereMap::from_env_with(src, size, opts.view, opts)?)
        }
        Projection::Octahedral => {
            EnvMapImage::Octahedral(Octahedral::from_env_with(src, size, opts)?)
        }
        Projection::Paraboloid => {
            EnvMapImage::Paraboloid(DualParaboloid::from_env_with(src, size, opts)?)
        }
    })
}

/// [`convert()`] from a map, taking the specialized equirect <-> cube paths where they apply
/// (bilinear sampling, cube <-> panorama).
pub fn convert_image(
    src: &EnvMapImage,
    to: Projection,
    size: u32,
    opts: &ConvertOptions<'_>,
) -> Result<EnvMapImage> {
    if opts.sampling == Sampling::Bilinear && size > 0 {
        match (src, to) {
            (EnvMapImage::Equirect(eq), Projection::Cube) => {
                return cube_from_equirect(eq, size, Texels::F32, opts.progress)
                    .map(EnvMapImage::Cube);
            }
            (EnvMapImage::Cube(cube), Projection::Equirect) => {
                let (w, h) = (size, size.div_ceil(2));
                return equirect_from_cube(cube, w, h, Texels::F32, opts.progress)
                    .map(EnvMapImage::Equirect);
            }
            _ => {}
        }
    }
    convert(src.as_env(), to, size, opts)
}
