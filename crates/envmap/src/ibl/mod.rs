//! Image-based lighting: what a physically based shader needs from an environment map.
//!
//! - [`specular`]: the GGX-prefiltered chain, level `i` for perceptual roughness
//!   `i / (L − 1)` (`lod = roughness · (mipCount − 1)`, the glTF-IBL-Sampler convention),
//!   by filtered importance sampling;
//! - [`irradiance`]: the cosine-convolved diffuse map, storing `E/π`;
//! - [`sh`]: the same as 9 order-2 spherical-harmonic coefficients per channel;
//! - [`dfg`]: the split-sum scale and bias table over (N·V, roughness);
//! - [`ggx`]: the distribution, visibility and sampling they share; [`texels`]: cube texels
//!   as quadrature points; [`reference`](mod@reference): the brute-force references the tests measure
//!   the fast paths against.
//!
//! [`compute`] makes all four from any environment. `docs/ibl.md` states every convention.

pub mod cache_file;
pub mod dfg;
pub mod files;
pub mod ggx;
pub mod irradiance;
mod progress;
pub mod reference;
pub mod sh;
pub mod specular;
pub mod texels;

use crate::cube::CubeMap;
use crate::environment::Environment;
use crate::error::{EnvMapError, Result};
use crate::ibl::dfg::DfgTable;
use crate::ibl::progress::Forward;
use crate::ibl::sh::Sh9;
use crate::ibl::specular::{SpecularChain, SpecularOptions};
use crate::progress::Progress;
use crate::resample::ConvertOptions;

/// The default face edge of the specular chain's level 0.
pub const DEFAULT_SIZE: u32 = 256;
/// The default importance samples per texel (the Khronos sampler's default, 1024).
pub const DEFAULT_SAMPLES: u32 = 1024;

/// The metadata key (KTX2 key/value data, EXR attribute) that states the chain's
/// roughness convention.
pub const ROUGHNESS_KEY: &str = "speculum.ibl.roughness";
/// Its value.
pub const ROUGHNESS_CONVENTION: &str = "GGX prefiltered, N = V = R, weighted by N.L; level i of \
L: perceptual roughness i/(L-1), alpha = roughness^2; lod = roughness * (mipCount - 1)";

/// What [`compute`] makes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IblOptions {
    /// The specular chain.
    pub specular: SpecularOptions,
    /// Face edge of the irradiance cube.
    pub irradiance_size: u32,
    /// Edge of the DFG table.
    pub dfg_size: u32,
    /// Samples per DFG entry.
    pub dfg_samples: u32,
}

impl IblOptions {
    /// Every level of a chain of `size` with `samples` samples; default irradiance and DFG.
    pub fn new(size: u32, samples: u32) -> Self {
        Self {
            specular: SpecularOptions::new(size, samples),
            irradiance_size: irradiance::DEFAULT_IRRADIANCE_SIZE.min(size.max(1)),
            dfg_size: dfg::DEFAULT_DFG_SIZE,
            dfg_samples: dfg::DEFAULT_DFG_SAMPLES,
        }
    }

    /// Refuses options that cannot be made, naming the bad one.
    pub fn check(&self) -> Result<()> {
        self.specular.check()?;
        if self.irradiance_size == 0 || self.irradiance_size > 1024 {
            return Err(EnvMapError::InvalidArgument(format!(
                "irradiance faces of {}: use 1 to 1024",
                self.irradiance_size
            )));
        }
        Ok(())
    }

    /// Units of work [`compute`] reports: the resampled source, the filtered texels and the
    /// irradiance texels.
    pub fn work(&self) -> u64 {
        6 * (self.specular.size as u64).pow(2)
            + specular::filtered_texels(&self.specular)
            + 6 * (self.irradiance_size as u64).pow(2)
    }
}

/// Everything a shader needs for image-based lighting from one environment.
#[derive(Clone, Debug)]
pub struct Ibl {
    /// The GGX-prefiltered specular chain.
    pub specular: SpecularChain,
    /// The diffuse map, `E/π` (see [`irradiance`]).
    pub irradiance: CubeMap,
    /// The diffuse lighting as order-2 SH, `E/π` (see [`sh`]).
    pub sh: Sh9,
    /// The split-sum DFG table.
    pub dfg: DfgTable,
}

/// Resamples `env` onto the chain's level-0 cube (area-filtered where `env` is finer: build
/// its mips first for that) and makes the chain, the irradiance, the SH and the DFG table.
/// `progress` gets one total, [`IblOptions::work`], and every unit of it.
pub fn compute(env: &dyn Environment, opts: &IblOptions, progress: &dyn Progress) -> Result<Ibl> {
    opts.check()?;
    progress.start(opts.work());
    let conv = ConvertOptions {
        progress: &Forward(progress),
        ..ConvertOptions::default()
    };
    let mut source = CubeMap::from_env_with(env, opts.specular.size, &conv)?;
    compute_from_cube_inner(&mut source, opts, progress)
}

/// [`compute`] from a cube map that already has the chain's size (no resampling).
pub fn compute_from_cube(
    source: &CubeMap,
    opts: &IblOptions,
    progress: &dyn Progress,
) -> Result<Ibl> {
    opts.check()?;
    progress.start(opts.work());
    progress.advance(6 * (opts.specular.size as u64).pow(2));
    let mut source = source.clone();
    compute_from_cube_inner(&mut source, opts, progress)
}

fn compute_from_cube_inner(
    source: &mut CubeMap,
    opts: &IblOptions,
    progress: &dyn Progress,
) -> Result<Ibl> {
    let sh = Sh9::from_cube(source);
    let irradiance = irradiance::irradiance_cube(source, opts.irradiance_size, progress)?;
    source.build_mips();
    let specular = specular::prefilter(source, &opts.specular, progress)?;
    let dfg = DfgTable::shared(opts.dfg_size, opts.dfg_samples)?;
    Ok(Ibl {
        specular,
        irradiance,
        sh,
        dfg,
    })
}
