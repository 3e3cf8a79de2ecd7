//! `speculum bench`: render a scene repeatedly and report milliseconds per frame.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use render::Renderer;

use crate::common::{Size, frame_size, load_scene};
use crate::flags::{QuietArg, TechniqueArgs};
use crate::progress::{Bar, Units};
use envmap::Progress;

/// Arguments of `speculum bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Frames timed (after the warm-up).
    #[arg(long, value_name = "N", default_value_t = 20,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frame_count: u32,
    /// Frames rendered first and not timed.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub warmup: u32,
    #[command(flatten)]
    pub technique: TechniqueArgs,
    #[command(flatten)]
    pub cache: crate::ibl_prep::CacheArgs,
    // Quiet prints the result line alone.
    #[command(flatten)]
    pub quiet: QuietArg,
}

/// Runs the subcommand. The last line printed is exactly `median_ms=<number>` (with
/// `--quiet`, the only one).
pub fn run(args: Args) -> Result<()> {
    let mut scene = load_scene(args.scene.as_deref())?;
    args.technique.apply_storage(&mut scene);
    let size = frame_size(args.size, &scene)?;
    let options = args.technique.frame_options();
    render::memory::check(
        &scene,
        size.width,
        size.height,
        &options,
        Default::default(),
    )?;
    let renderer = Renderer::new(&scene)?;
    crate::ibl_prep::prepare_ibl(&renderer, &args.cache, args.quiet.quiet, None)?;
    let mut fb = options.framebuffer(&scene.settings, size.width, size.height)?;
    let bar = Bar::new(args.quiet.quiet, "benchmarking", Units::Counted("frames"));
    bar.start(u64::from(args.warmup) + u64::from(args.frame_count));
    for _ in 0..args.warmup {
        renderer.render(&mut fb, &scene.camera, &options)?;
        bar.advance(1);
    }
    let mut times = Vec::with_capacity(args.frame_count as usize);
    for _ in 0..args.frame_count {
        let t = Instant::now();
        renderer.render(&mut fb, &scene.camera, &options)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        bar.advance(1);
    }
    bar.finish();
    times.sort_by(f64::total_cmp);
    // `--frame-count` is at least 1, so there is a first, a last and a middle.
    let (Some(&min), Some(&max)) = (times.first(), times.last()) else {
        anyhow::bail!("no frames were timed");
    };
    let half = times.len() / 2;
    let median = match (
        times.len() % 2,
        times.get(half.wrapping_sub(1)),
        times.get(half),
    ) {
        (0, Some(&a), Some(&b)) => 0.5 * (a + b),
        (_, _, Some(&m)) => m,
        _ => min,
    };
    if args.quiet.quiet {
        outln!("median_ms={median:.3}")?;
        return Ok(());
    }
    let name = args
        .scene
        .as_ref()
        .map_or("default scene".to_string(), |p| p.display().to_string());
    outln!(
        "{name} at {size}, {} threads: {} frames after {} warm-up",
        rayon::current_num_threads(),
        args.frame_count,
        args.warmup
    )?;
    outln!(
        "min {:.2} ms, median {:.2} ms, max {:.2} ms per frame",
        min,
        median,
        max
    )?;
    if let Some(peak) = budget::peak_resident_bytes() {
        outln!(
            "peak memory {:.1} MiB (resident, the whole process)",
            peak as f64 / f64::from(1 << 20)
        )?;
    }
    outln!("median_ms={median:.3}")?;
    Ok(())
}
