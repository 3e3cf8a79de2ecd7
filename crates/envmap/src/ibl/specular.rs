//! The prefiltered specular chain: a cube map whose level `i` holds the environment
//! convolved with the GGX lobe of perceptual roughness `i / (L − 1)`.
//!
//! The split-sum approximation of Karis 2013 ("Real Shading in Unreal Engine 4", §
//! "Image Based Lighting"): with `N = V = R`, level `i` stores
//! `∫ L(l) D(h) (n·l) dl / ∫ D(h) (n·l) dl` for `α = roughness²`, the convention of the
//! Khronos glTF-IBL-Sampler and the glTF Sample Viewer (`lod = roughness · (mipCount − 1)`).
//! Level `i` has faces of `max(size >> i, 1)` texels; level 0 is the source unfiltered.
//!
//! The integral is estimated by importance sampling the GGX NDF at Hammersley points, every
//! sample read from the source's mip level whose texel covers the sample's share of the
//! lobe: filtered importance sampling (Křivánek & Colbert 2008, "Real-time Shading with
//! Filtered Importance Sampling", eq. 7: `lod = ½ log2(Ω_s / Ω_p) + bias`, `Ω_s = 1 / (N
//! pdf)`, `Ω_p = 4π / (6 w²)`), as Filament's cmgen and the Khronos sampler do. The sample
//! set is the same for every texel (rotated into its frame), so the result is deterministic
//! and free of per-texel noise.
//!
//! Rough levels are summed exactly instead ([`Strategy::Auto`]): where the lobe is wide
//! enough that a coarse copy of the source resolves it (source texels no wider than α/4
//! radians, a quarter of the lobe's angular radius in `h`) and summing every texel of that
//! copy costs no more than the samples would (one term is about an eighth of a trilinear
//! lookup), each output texel is `Σ L_k Ω_k D(h_k) (n·l_k)⁺ / Σ Ω_k D(h_k) (n·l_k)⁺` over
//! the copy's texels (solid-angle-weighted block means of the source). This is the
//! integral itself, without sampling noise: importance sampling a wide lobe of a map with
//! small bright lights (the studio HDRI's softboxes) is what leaves visible error at 1024
//! samples (measured: 32 dB at roughness 1 on a 16² studio source, against 51 dB summed).

use glam::{Mat3, Vec3, Vec3A, Vec4};

use crate::cube::CubeMap;
use crate::environment::Environment;
use crate::error::{EnvMapError, Result};
use crate::filter::Filter;
use crate::ibl::ggx::{alpha_of, d_ggx, hammersley, sample_ggx_half, tangent_frame};
use crate::ibl::progress::Forward;
use crate::ibl::texels::{Texel, texels};
use crate::lanes::Vec3x4;
use crate::progress::Progress;
use crate::resample::{ConvertOptions, Sampling};

/// The default lod bias of the filtered importance sampling: none, the level the sample's
/// solid angle asks for. Measured against the brute-force reference at 16² faces (worst
/// sampled level, bias 0 / 1): sky 63.2 / 47.4 dB, studio 32.0 / 25.1 dB; the bias of 1
/// that Colbert & Křivánek suggest blurs more than the lobe does.
pub const DEFAULT_LOD_BIAS: f32 = 0.0;

/// How the chain is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularOptions {
    /// Face edge of level 0 in texels.
    pub size: u32,
    /// Number of levels `L` (at most [`max_levels`] of `size`).
    pub levels: u32,
    /// Importance samples per texel of every filtered level.
    pub samples: u32,
    /// Added to each sample's source level of detail (see [`DEFAULT_LOD_BIAS`]).
    pub lod_bias: f32,
    /// Sampled everywhere, or summed where that is exact and cheaper.
    pub strategy: Strategy,
}

/// How a filtered level is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Strategy {
    /// Filtered importance sampling where the lobe is narrow, exact summation over a
    /// coarse copy of the source where it is wide (see the module documentation).
    #[default]
    Auto,
    /// Filtered importance sampling at every level.
    Sampled,
}

impl SpecularOptions {
    /// A chain of every level down to 1x1 with `samples` samples per texel.
    pub fn new(size: u32, samples: u32) -> Self {
        Self {
            size,
            levels: max_levels(size),
            samples,
            lod_bias: DEFAULT_LOD_BIAS,
            strategy: Strategy::Auto,
        }
    }

    /// Refuses a size, level count or sample count that cannot be made, naming the bad one.
    pub fn check(&self) -> Result<()> {
        if self.size == 0 {
            return Err(EnvMapError::InvalidArgument(
                "the specular chain's size must be at least 1".into(),
            ));
        }
        let max = max_levels(self.size);
        if self.levels == 0 || self.levels > max {
            return Err(EnvMapError::InvalidArgument(format!(
                "{} levels for faces of {}: a chain has 1 to {max} levels at that size \
                 (each level halves the faces, down to 1x1)",
                self.levels, self.size
            )));
        }
        if self.samples == 0 {
            return Err(EnvMapError::InvalidArgument(
                "the specular chain needs at least 1 sample per texel".into(),
            ));
        }
        if !self.lod_bias.is_finite() {
            return Err(EnvMapError::InvalidArgument(
                "the lod bias must be a finite number".into(),
            ));
        }
        Ok(())
    }
}

/// The number of levels of a full chain from faces of `size` down to 1x1:
/// `floor(log2 size) + 1`.
pub fn max_levels(size: u32) -> u32 {
    if size == 0 {
        0
    } else {
        32 - size.leading_zeros()
    }
}

/// The face edge of level `level` of a chain of `size`: `max(size >> level, 1)`.
pub fn level_size(size: u32, level: u32) -> u32 {
    (size >> level.min(31)).max(1)
}

/// The perceptual roughness level `level` of an `levels`-level chain holds: `level /
/// (levels − 1)` (0 for a one-level chain).
pub fn level_roughness(level: u32, levels: u32) -> f32 {
    if levels <= 1 {
        0.0
    } else {
        level as f32 / (levels - 1) as f32
    }
}

/// A prefiltered specular chain: level `i` is GGX-filtered for perceptual roughness
/// `i / (L − 1)` (see the module documentation).
#[derive(Clone, Debug)]
pub struct SpecularChain {
    levels: Vec<CubeMap>,
}

impl SpecularChain {
    /// A chain from its levels, level 0 first, each half the size of the one before
    /// (`max(n >> 1, 1)`).
    pub fn from_levels(levels: Vec<CubeMap>) -> Result<Self> {
        let Some(first) = levels.first() else {
            return Err(EnvMapError::InvalidArgument(
                "a specular chain needs at least one level".into(),
            ));
        };
        let size = first.size();
        for (i, l) in levels.iter().enumerate() {
            let want = level_size(size, i as u32);
            if l.size() != want {
                return Err(EnvMapError::InvalidArgument(format!(
                    "level {i} of the specular chain is {0}x{0}, but a chain from {size}x{size} \
                     has {want}x{want} there",
                    l.size()
                )));
            }
        }
        Ok(Self { levels })
    }

    /// The chain as one cube map whose mip level `i` is level `i` (what a shader samples
    /// with `lod = roughness · (L − 1)`, lanes included): see [`CubeMap::from_mip_levels`].
    pub fn to_cube(&self) -> CubeMap {
        CubeMap::from_mip_levels(&self.levels).expect("a chain's levels halve")
    }

    /// The levels, level 0 (roughness 0, the largest) first.
    pub fn levels(&self) -> &[CubeMap] {
        &self.levels
    }

    /// The number of levels `L`.
    pub fn level_count(&self) -> u32 {
        self.levels.len() as u32
    }

    /// The face edge of level 0.
    pub fn size(&self) -> u32 {
        self.levels[0].size()
    }

    /// The perceptual roughness of level `level`.
    pub fn roughness(&self, level: u32) -> f32 {
        level_roughness(level, self.level_count())
    }

    /// The prefiltered radiance for perceptual roughness `roughness` (clamped to [0, 1])
    /// around `dir`: `lod = roughness · (L − 1)`, bilinear in the two levels around it and
    /// linear between them (what `textureLod` does on the GPU).
    pub fn sample_roughness(&self, dir: Vec3, roughness: f32) -> Vec3 {
        let last = self.levels.len() - 1;
        let r = if roughness.is_nan() {
            0.0
        } else {
            roughness.clamp(0.0, 1.0)
        };
        let lod = r * last as f32;
        let l0 = (lod as usize).min(last);
        let t = lod - l0 as f32;
        let a = self.levels[l0].sample(dir);
        if t <= 0.0 || l0 == last {
            return a;
        }
        a.lerp(self.levels[l0 + 1].sample(dir), t)
    }
}

/// One precomputed sample of a GGX lobe around +z (the normal, view and reflection).
#[derive(Clone, Copy, Debug)]
pub struct LobeSample {
    /// The light direction in the lobe's frame (+z the normal).
    pub dir: Vec3,
    /// Its weight, `n·l`.
    pub weight: f32,
    /// The source level of detail it reads (filtered importance sampling).
    pub lod: f32,
}

/// The `count` Hammersley samples of the GGX lobe of `alpha` with `N = V` around +z, for
/// a source with faces of `source_size`, those below the horizon dropped.
pub fn lobe_samples(alpha: f32, count: u32, source_size: u32, lod_bias: f32) -> Vec<LobeSample> {
    let texel = 4.0 * std::f32::consts::PI / (6.0 * (source_size as f32).powi(2));
    (0..count)
        .filter_map(|i| {
            let (u, v) = hammersley(i, count);
            let h = sample_ggx_half(u, v, alpha);
            // l = reflect(−v, h) with v = n = +z.
            let l = 2.0 * h.z * h - Vec3::Z;
            if l.z <= 0.0 {
                return None;
            }
            // pdf(l) = D(h) (n·h) / (4 v·h) = D(h) / 4 when n = v.
            let pdf = d_ggx(h.z, alpha) / 4.0;
            let omega_s = 1.0 / (count as f32 * pdf);
            let lod = (0.5 * (omega_s / texel).log2() + lod_bias).max(0.0);
            Some(LobeSample {
                dir: l,
                weight: l.z,
                lod,
            })
        })
        .collect()
}

/// A level's samples arranged for the estimator: those that read level 0 (lod 0, most of
/// them on the narrow lobes) four at a time in SIMD lanes, through [`Environment::sample4`]
/// (the same bilinear lookup as `sample_lod` at lod 0), the rest one by one.
struct SampleSet {
    /// Directions in the lobe's frame and weights (0 in the padding lanes).
    lanes: Vec<(Vec3x4, Vec4)>,
    /// The samples at lod > 0.
    rest: Vec<LobeSample>,
    /// The sum of every weight.
    weight: f32,
}

impl SampleSet {
    fn new(samples: &[LobeSample]) -> Self {
        let (base, rest): (Vec<LobeSample>, Vec<LobeSample>) =
            samples.iter().partition(|s| s.lod <= 0.0);
        let lanes = base
            .chunks(4)
            .map(|c| {
                let pick = |k: usize| c.get(k).map_or((Vec3::Z, 0.0), |s| (s.dir, s.weight));
                let p = [pick(0), pick(1), pick(2), pick(3)];
                (
                    Vec3x4::from_array(p.map(|q| q.0)),
                    Vec4::new(p[0].1, p[1].1, p[2].1, p[3].1),
                )
            })
            .collect();
        let weight = samples.iter().map(|s| s.weight).sum();
        Self {
            lanes,
            rest,
            weight,
        }
    }
}

/// The lobe's weighted mean of `src` around `n` (unit): the estimator of one texel.
#[inline]
fn filter_at(src: &CubeMap, set: &SampleSet, n: Vec3) -> Vec3 {
    let (t, b) = tangent_frame(n);
    let frame = Mat3::from_cols(t, b, n);
    let mut sum = Vec3A::ZERO;
    for (dirs, w) in &set.lanes {
        let c = src.sample4(&dirs.transform(&frame));
        sum += c[0] * w.x + c[1] * w.y + c[2] * w.z + c[3] * w.w;
    }
    for s in &set.rest {
        let l = frame * s.dir;
        sum += Vec3A::from(src.sample_lod(l, Filter::Trilinear, s.lod)) * s.weight;
    }
    if set.weight > 0.0 {
        Vec3::from(sum) / set.weight
    } else {
        src.sample(n)
    }
}

/// The filtered lookup as an environment, so that a level is filled by the same code as
/// every conversion (one evaluation per texel centre, in parallel, with progress).
struct Prefiltered<'a> {
    src: &'a CubeMap,
    samples: &'a SampleSet,
}

impl Environment for Prefiltered<'_> {
    fn sample(&self, dir: Vec3) -> Vec3 {
        filter_at(self.src, self.samples, dir.normalize())
    }
}

/// The block of source texels an exact sum of the lobe of `alpha` would use, if that sum
/// resolves the lobe and costs no more than `samples` trilinear lookups (see the module
/// documentation): the smallest block dividing `size` within that cost, if its face of
/// `size / block` texels has texels no wider than `α/4` radians (a face spans π/2).
fn summation_block(size: u32, alpha: f32, samples: u32) -> Option<u32> {
    let needed = (2.0 * std::f32::consts::PI / alpha).ceil() as u32;
    // The finest copy the budget allows; it must still resolve the lobe.
    let block = (1..=size).find(|&b| {
        let k = (size / b) as u64;
        size.is_multiple_of(b) && 6 * k * k <= 8 * samples as u64
    })?;
    (size / block >= needed).then_some(block)
}

/// The exact lobe sum over a texel list as an environment (see [`Prefiltered`]).
struct Summed<'a> {
    texels: &'a [Texel],
    alpha: f32,
}

impl Environment for Summed<'_> {
    fn sample(&self, dir: Vec3) -> Vec3 {
        let n = Vec3A::from(dir.normalize());
        let a2 = self.alpha * self.alpha;
        let mut sum = Vec3A::ZERO;
        let mut wsum = 0.0f32;
        for t in self.texels {
            let nol = n.dot(Vec3A::from(t.dir));
            if nol <= 0.0 {
                continue;
            }
            // With N = V, h = normalize(n + l) and (n·h)² = (1 + n·l)/2: D needs no h.
            // The constant α²/π of D cancels in the normalization.
            let k = 0.5 * (1.0 + nol) * (a2 - 1.0) + 1.0;
            let w = t.solid_angle * nol / (k * k);
            sum += Vec3A::from(t.radiance) * w;
            wsum += w;
        }
        if wsum > 0.0 {
            Vec3::from(sum / wsum)
        } else {
            Vec3::ZERO
        }
    }
}

/// The texels of the filtered levels of a chain (level 0 is a copy): for progress totals.
pub fn filtered_texels(opts: &SpecularOptions) -> u64 {
    (1..opts.levels)
        .map(|l| 6 * (level_size(opts.size, l) as u64).pow(2))
        .sum()
}

/// Prefilters `source` (faces of `opts.size`; its mip chain is built here if it has none)
/// into a chain of `opts.levels` levels. `progress` is told about every filtered texel
/// (the total, [`filtered_texels`], is the caller's to announce).
pub fn prefilter(
    source: &CubeMap,
    opts: &SpecularOptions,
    progress: &dyn Progress,
) -> Result<SpecularChain> {
    opts.check()?;
    if source.size() != opts.size {
        return Err(EnvMapError::InvalidArgument(format!(
            "the source cube has faces of {0}x{0}, but the chain asks for {1}x{1}",
            source.size(),
            opts.size
        )));
    }
    let with_mips;
    let src = if source.levels() > 1 {
        source
    } else {
        let mut c = source.clone();
        c.build_mips();
        with_mips = c;
        &with_mips
    };
    let mut levels = Vec::with_capacity(opts.levels as usize);
    levels.push(source_level0(src));
    let conv = ConvertOptions {
        sampling: Sampling::Bilinear,
        progress: &Forward(progress),
        ..ConvertOptions::default()
    };
    for l in 1..opts.levels {
        let alpha = alpha_of(level_roughness(l, opts.levels));
        let size = level_size(opts.size, l);
        let block = match opts.strategy {
            Strategy::Auto => summation_block(opts.size, alpha, opts.samples),
            Strategy::Sampled => None,
        };
        let level = match block {
            Some(block) => {
                let list = texels(source, block);
                let env = Summed {
                    texels: &list,
                    alpha,
                };
                CubeMap::from_env_with(&env, size, &conv)?
            }
            None => {
                let samples = lobe_samples(alpha, opts.samples, opts.size, opts.lod_bias);
                let set = SampleSet::new(&samples);
                let env = Prefiltered { src, samples: &set };
                CubeMap::from_env_with(&env, size, &conv)?
            }
        };
        levels.push(level);
    }
    SpecularChain::from_levels(levels)
}

/// Level 0 of `src` alone (without its mips).
fn source_level0(src: &CubeMap) -> CubeMap {
    let faces = src.faces();
    CubeMap::from_faces(faces).unwrap_or_else(|_| unreachable!("faces of a valid cube"))
}
