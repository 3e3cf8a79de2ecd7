//! `speculum bench`: render a scene repeatedly and report milliseconds per frame.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use raster::Framebuffer;
use render::Renderer;

use crate::common::{Size, frame_size, load_scene};

/// Arguments of `speculum bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Frames timed (after the warm-up).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Frames rendered first and not timed.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub warmup: u32,
    #[command(flatten)]
    pub technique: super::render::TechniqueArgs,
}

/// Runs the subcommand. The last line printed is exactly `median_ms=<number>`.
pub fn run(args: Args) -> Result<()> {
    let scene = load_scene(args.scene.as_deref())?;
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
    let mut fb = Framebuffer::new(size.width, size.height)?;
    for _ in 0..args.warmup {
        renderer.render(&mut fb, &scene.camera, &options)?;
    }
    let mut times = Vec::with_capacity(args.frames as usize);
    for _ in 0..args.frames {
        let t = Instant::now();
        renderer.render(&mut fb, &scene.camera, &options)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    let median = if times.len() % 2 == 1 {
        times[times.len() / 2]
    } else {
        0.5 * (times[times.len() / 2 - 1] + times[times.len() / 2])
    };
    let name = args
        .scene
        .as_ref()
        .map_or("default scene".to_string(), |p| p.display().to_string());
    outln!(
        "{name} at {size}, {} threads: {} frames after {} warm-up",
        rayon::current_num_threads(),
        args.frames,
        args.warmup
    )?;
    outln!(
        "min {:.2} ms, median {:.2} ms, max {:.2} ms per frame",
        times[0],
        median,
        times[times.len() - 1]
    )?;
    outln!("median_ms={median:.3}")?;
    Ok(())
}
