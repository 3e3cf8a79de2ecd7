//! Conversion between projections: resample any [`Environment`] into any projection, with
//! area filtering when the output is coarser than the input.

use glam::{Mat3, Vec3, Vec3A};

use crate::cube::CubeMap;
use crate::environment::{Environment, Filter};
use crate::equirect::Equirect;
use crate::error::{EnvMapError, Result};
use crate::layout::Projection;
use crate::octahedral::Octahedral;
use crate::paraboloid::DualParaboloid;
use crate::progress::{NoProgress, Progress};
use crate::sphere::SphereMap;
use crate::texture::Plane;

/// How a conversion reads its source.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sampling {
    /// One nearest-texel lookup per output texel centre.
    Nearest,
    /// One bilinear lookup per output texel centre (what py360convert and a GPU blit do).
    Bilinear,
    /// Filter over the output texel's area in the source: where an output texel covers more
    /// than one source texel, average k x k bilinear lookups spread over it (k up to
    /// [`ConvertOptions::max_supersample`]) from the source mip level matching the rest of
    /// the footprint (trilinear, if the source has mips), so downsizing does not alias.
    /// Where the output is as fine as the source or finer it is one bilinear lookup.
    #[default]
    Area,
}

/// Options of a conversion.
#[derive(Clone, Copy)]
pub struct ConvertOptions<'a> {
    /// How the source is read.
    pub sampling: Sampling,
    /// Largest k of the k x k supersampling of [`Sampling::Area`] (beyond it the source's
    /// mip levels take over).
    pub max_supersample: u32,
    /// The world-to-eye rotation a sphere map is made for (identity: looking along −z).
    pub view: Mat3,
    /// Told about every output row.
    pub progress: &'a dyn Progress,
}

impl Default for ConvertOptions<'_> {
    fn default() -> Self {
        Self {
            sampling: Sampling::Area,
            max_supersample: 4,
            view: Mat3::IDENTITY,
            progress: &NoProgress,
        }
    }
}

impl std::fmt::Debug for ConvertOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvertOptions")
            .field("sampling", &self.sampling)
            .field("max_supersample", &self.max_supersample)
            .field("view", &self.view)
            .finish_non_exhaustive()
    }
}

impl ConvertOptions<'static> {
    /// One bilinear lookup per texel centre, no progress.
    pub fn bilinear() -> Self {
        Self {
            sampling: Sampling::Bilinear,
            ..Self::default()
        }
    }
}

/// Fills `plane` by sampling `env` along `texel_dir(x, y)`, the direction through continuous
/// texel coordinates `(x, y)` of the output (texel centres at `i + 0.5`).
pub(crate) fn fill_plane(
    plane: &mut Plane,
    env: &dyn Environment,
    texel_dir: impl Fn(f32, f32) -> Vec3 + Sync,
    opts: &ConvertOptions<'_>,
) {
    match opts.sampling {
        Sampling::Bilinear => plane.fill(
            |i, j| Vec3A::from(env.sample(texel_dir(i as f32 + 0.5, j as f32 + 0.5))),
            opts.progress,
        ),
        Sampling::Nearest => plane.fill(
            |i, j| {
                let d = texel_dir(i as f32 + 0.5, j as f32 + 0.5);
                Vec3A::from(env.sample_lod(d, Filter::Nearest, 0.0))
            },
            opts.progress,
        ),
        Sampling::Area => {
            let kmax = opts.max_supersample.clamp(1, 16) as f32;
            plane.fill(
                |i, j| {
                    let (x, y) = (i as f32 + 0.5, j as f32 + 0.5);
                    let d = texel_dir(x, y);
                    // The output texel's footprint in the source, in source texels (log2).
                    let ddx = texel_dir(x + 0.5, y) - texel_dir(x - 0.5, y);
                    let ddy = texel_dir(x, y + 0.5) - texel_dir(x, y - 0.5);
                    let lod = env.lod(d, ddx, ddy);
                    if lod.is_nan() || lod <= 0.0 {
                        return Vec3A::from(env.sample(d));
                    }
                    let k = lod.exp2().ceil().min(kmax).max(1.0);
                    let rest = (lod - k.log2()).max(0.0);
                    let n = k as usize;
                    let mut sum = Vec3A::ZERO;
                    for b in 0..n {
                        for a in 0..n {
                            let sx = i as f32 + (a as f32 + 0.5) / k;
                            let sy = j as f32 + (b as f32 + 0.5) / k;
                            sum += Vec3A::from(env.sample_lod(
                                texel_dir(sx, sy),
                                Filter::Trilinear,
                                rest,
                            ));
                        }
                    }
                    sum / (n * n) as f32
                },
                opts.progress,
            );
        }
    }
}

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
        }
    }

    /// Its projection.
    pub fn projection(&self) -> Projection {
        match self {
            EnvMapImage::Cube(_) => Projection::Cube,
            EnvMapImage::Equirect(_) => Projection::Equirect,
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
        }
    }

    /// Width and height of the whole image in its natural single-image layout (a cube
    /// map's as a horizontal cross).
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            EnvMapImage::Cube(m) => (4 * m.size(), 3 * m.size()),
            EnvMapImage::Equirect(m) => (m.width(), m.height()),
            EnvMapImage::Sphere(m) => (m.size(), m.size()),
            EnvMapImage::Octahedral(m) => (m.size(), m.size()),
            EnvMapImage::Paraboloid(m) => (2 * m.size(), m.size()),
        }
    }

    /// The face edge of a cube map of about the same resolution.
    pub fn cube_equivalent(&self) -> u32 {
        let s = self.size();
        match self.projection() {
            Projection::Cube => s,
            Projection::Equirect => s.div_ceil(4),
            Projection::Sphere | Projection::Octahedral | Projection::Paraboloid => s.div_ceil(2),
        }
    }
}

/// The size parameter of a `to` map with about the resolution of a cube map with faces of
/// `cube_size`: the same angle per texel at the centre of a face and at the equator of a
/// panorama (equirect width 4n, hence height 2n), at the centre of a sphere map (2n: its
/// centre has 4/size radians per texel), and of octahedral and paraboloid maps (2n).
pub fn equivalent_size(cube_size: u32, to: Projection) -> u32 {
    match to {
        Projection::Cube => cube_size,
        Projection::Equirect => 4 * cube_size,
        Projection::Sphere | Projection::Octahedral | Projection::Paraboloid => 2 * cube_size,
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
                return crate::fast::cube_from_equirect(eq, size, opts.progress)
                    .map(EnvMapImage::Cube);
            }
            (EnvMapImage::Cube(cube), Projection::Equirect) => {
                return crate::fast::equirect_from_cube(
                    cube,
                    size,
                    size.div_ceil(2),
                    opts.progress,
                )
                .map(EnvMapImage::Equirect);
            }
            _ => {}
        }
    }
    convert(src.as_env(), to, size, opts)
}
