//! Resampling, the layer every projection's `from_env` is built on: how a conversion reads
//! its source ([`Sampling`], [`ConvertOptions`]) and the fill of one image by direction,
//! area-filtered when the output is coarser than the input.

use glam::{Mat3, Vec3, Vec3A};

use crate::environment::Environment;
use crate::filter::Filter;
use crate::progress::{NoProgress, Progress};
use crate::texture::BorderedImage;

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

impl vocab::Vocabulary for Sampling {
    const CONCEPT: &'static str = "resampling filter";
    const ALL: &'static [Self] = &[Sampling::Area, Sampling::Bilinear, Sampling::Nearest];

    fn name(self) -> &'static str {
        match self {
            Sampling::Nearest => "nearest",
            Sampling::Bilinear => "bilinear",
            Sampling::Area => "area",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Sampling::Nearest => "one nearest-texel lookup per output texel",
            Sampling::Bilinear => "one bilinear lookup per output texel",
            Sampling::Area => {
                "filtered over each output texel's area (no aliasing when downsizing)"
            }
        }
    }
}
vocab::display_and_from_str!(Sampling);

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
    plane: &mut BorderedImage,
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
