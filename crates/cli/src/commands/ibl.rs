//! `speculum ibl`: a thin front over `envmap::ibl`: the prefiltered specular chain, the
//! irradiance map and its spherical harmonics, and the DFG table, written into a folder.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use envmap::ibl::files::{IblFormat, WriteOptions, output_paths, write_ibl};
use envmap::ibl::specular::{Strategy, max_levels};
use envmap::ibl::{DEFAULT_SAMPLES, DEFAULT_SIZE, IblOptions};
use envmap::io::ktx2::Ktx2Format;
use envmap::{Layout, Progress};

use crate::common::duration;
use crate::flags::QuietArg;
use crate::progress::{Bar, Units};
use crate::vocab_arg::names;

/// Arguments of `speculum ibl`.
#[derive(clap::Args)]
#[command(
    after_help = "Writes into DIR: the specular chain (specular.ktx2 with every level, \
or specular_0.exr .. specular_{L-1}.exr in --layout), level i GGX-prefiltered for perceptual \
roughness i/(L-1) (alpha = roughness^2, N = V = R; look it up at lod = roughness * (L - 1)); \
irradiance.{ktx2,exr,hdr}, the cosine-weighted mean radiance E/pi (diffuse = albedo x value); \
sh.json, the same as 9 order-2 SH coefficients per channel (printed too); dfg.exr and dfg.png \
(16-bit linear), the split-sum table: x = N.V, y = roughness (row 0 at the top), red = scale A, \
green = bias B, specular = F0 * A + B; and ibl.json describing them. All files or none. \
docs/ibl.md states every convention.\n\
Examples:\n  speculum ibl data/hdri/studio.hdr -o out/\n  \
speculum ibl data/hdri/sunset.hdr -o sunset-ibl/ --format exr --layout equirect --face-size 128\n  \
speculum ibl data/cubemaps/humus_bridge2 -o bridge/ --samples 256 --levels 6"
)]
pub struct Args {
    /// Input: any environment map `speculum convert` reads (an image file, a KTX2 cube, or
    /// a folder of six face files).
    pub input: PathBuf,
    /// Output folder (created if needed).
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Layout of the input [default: OpenEXR `envmap` attribute, else the aspect ratio].
    #[arg(long, value_name = "LAYOUT", value_parser = names::<Layout>())]
    pub from: Option<Layout>,
    /// Face edge in texels of the chain's level 0 (the input resampled onto a cube).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_SIZE,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub face_size: u32,
    /// `--size` is WIDTHxHEIGHT elsewhere; a cube face's edge is `--face-size`.
    #[arg(long = "size", hide = true, value_parser = crate::flags::renamed(
        "--face-size N (a cube face's edge; --size is an image's WIDTHxHEIGHT)"))]
    pub old_size: Option<String>,
    /// Levels of the chain, 1 to log2(face size) + 1 [default: all, down to 1x1 faces].
    #[arg(long, value_name = "L", value_parser = clap::value_parser!(u32).range(1..=13))]
    pub levels: Option<u32>,
    /// Importance samples per texel of the filtered levels.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_SAMPLES,
          value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub samples: u32,
    /// `auto`: filtered importance sampling where the lobe is narrow, the exact sum over a
    /// coarse copy of the source where it is wide (no sampling noise); `sampled`: filtered
    /// importance sampling at every level (as the Khronos sampler does).
    #[arg(long, value_name = "HOW", default_value = "auto", value_parser = parse_strategy)]
    pub strategy: Strategy,
    /// Container of the chain and the irradiance: ktx2 (one file, every level), exr or hdr
    /// (one image per level in --layout).
    #[arg(long, value_name = "FORMAT", default_value = "ktx2", value_parser = parse_format)]
    pub format: IblFormat,
    /// Layout of the per-level images of `--format exr|hdr`: a single-image layout (hcross,
    /// vcross, hstrip, vstrip, equirect, octahedral, sphere, paraboloid).
    #[arg(long, value_name = "LAYOUT", default_value = "hcross", value_parser = names::<Layout>())]
    pub layout: Layout,
    /// Texel format of KTX2 files: rgba16f (VK_FORMAT_R16G16B16A16_SFLOAT) or rgba32f.
    #[arg(long, value_name = "FMT", default_value = "rgba16f", value_parser = parse_ktx2)]
    pub ktx2_format: Ktx2Format,
    /// Face edge of the irradiance map.
    #[arg(long, value_name = "N", default_value_t = 32,
          value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub irradiance_size: u32,
    /// Edge of the DFG table.
    #[arg(long, value_name = "N", default_value_t = 128,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub dfg_size: u32,
    #[command(flatten)]
    pub quiet: QuietArg,
}

fn parse_strategy(s: &str) -> Result<Strategy, String> {
    match s {
        "auto" => Ok(Strategy::Auto),
        "sampled" => Ok(Strategy::Sampled),
        _ => Err(format!("{s:?}: use auto or sampled")),
    }
}

fn parse_format(s: &str) -> Result<IblFormat, String> {
    IblFormat::parse(s).ok_or_else(|| format!("{s:?}: use ktx2, exr or hdr"))
}

fn parse_ktx2(s: &str) -> Result<Ktx2Format, String> {
    match s.to_ascii_lowercase().as_str() {
        "rgba16f" => Ok(Ktx2Format::Rgba16Float),
        "rgba32f" => Ok(Ktx2Format::Rgba32Float),
        _ => Err(format!("{s:?}: use rgba16f or rgba32f")),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let max = max_levels(args.face_size);
    let levels = args.levels.unwrap_or(max);
    anyhow::ensure!(
        levels <= max,
        "--levels {levels}: faces of {0}x{0} have at most {max} levels (each halves the \
         faces, down to 1x1); lower --levels or raise --face-size",
        args.face_size
    );
    let mut opts = IblOptions::new(args.face_size, args.samples);
    opts.specular.levels = levels;
    opts.specular.strategy = args.strategy;
    opts.irradiance_size = args.irradiance_size;
    opts.dfg_size = args.dfg_size;
    let write = WriteOptions {
        format: args.format,
        layout: args.layout,
        ktx2: args.ktx2_format,
    };
    write.check()?;
    // Bad destinations fail before the work.
    if args.output.exists() && !args.output.is_dir() {
        anyhow::bail!(
            "{}: exists and is not a folder; -o names the folder the IBL files go into",
            args.output.display()
        );
    }
    if args.output.is_dir() {
        envmap::io::FileSet::check_all(
            output_paths(&args.output, levels, &write)
                .iter()
                .map(PathBuf::as_path),
        )?;
    }

    let quiet = args.quiet.quiet;
    let bar = Bar::spinner(
        quiet,
        "filtering",
        Units::Percent,
        &format!("reading {}", args.input.display()),
    );
    let input_bytes = envmap::io::map_bytes(envmap::io::envmap_pixels(&args.input)?);
    let n = u64::from(args.face_size) + 2;
    // The source cube with its mips, and the chain (each 16-byte texels, a third for mips).
    let cube_bytes = 6 * n * n * 16 * 4 / 3;
    let mut job = budget::Estimate::new();
    job.add(
        format!("the map read from {}", args.input.display()),
        input_bytes,
    )
    .add("the source cube and its mips", cube_bytes)
    .add("the specular chain", cube_bytes);
    job.check(&format!("filtering {}", args.input.display()))?;
    let load = envmap::io::LoadOptions {
        from: args.from,
        ..envmap::io::LoadOptions::default()
    };
    let mut loaded = envmap::io::load_envmap_with(&args.input, &load)?;
    if loaded.clamped > 0 && !quiet {
        bar.suspend(|| crate::common::warn_clamped(&[(args.input.clone(), loaded.clamped)]));
    }
    bar.phase("building mip levels");
    loaded.map.build_mips();
    let ibl = envmap::ibl::compute(loaded.map.as_env(), &opts, &bar)
        .with_context(|| format!("filtering {}", args.input.display()))?;
    bar.phase(&format!("writing {}", args.output.display()));
    let files = write_ibl(&ibl, &args.output, &write)?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    outln!(
        "order-2 SH of E/pi (cosine-weighted mean radiance; basis and order in sh.json):\n{}",
        ibl.sh.to_text().trim_end()
    )?;
    outln!(
        "wrote {} files into {} ({levels} levels from {2}x{2}, {3} samples, {4:?}; irradiance \
         {5}x{5}; DFG {6}x{6}) in {7}",
        files.len(),
        args.output.display(),
        args.face_size,
        args.samples,
        args.strategy,
        args.irradiance_size,
        args.dfg_size,
        duration(start.elapsed())
    )?;
    Ok(())
}
