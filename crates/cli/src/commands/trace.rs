//! `speculum trace`: ray-trace a scene, the exact reference for the rasterized techniques.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use envmap::Progress;
use trace::{TraceOptions, Tracer};

use crate::common::{Size, duration, frame_size, load_scene};
use crate::flags::{RenderFlags, image_output_help};
use crate::progress::{Bar, Units};

/// Arguments of `speculum trace`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    #[arg(short, long, default_value = "trace.png", value_name = "PATH",
          help = image_output_help("Where to write the picture"))]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Samples per pixel: 1 traces each pixel centre (where the rasterizer samples, for
    /// pixel-exact comparisons); 2, 4 and 8 go through the standard multisample positions
    /// (where `render --msaa N` samples); other counts are stratified over the pixel
    /// (jittered). All are averaged (a box filter: antialiased). Physically based (`pbr`)
    /// surfaces are Monte Carlo estimates: they need 256 or more.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub spp: u32,
    /// Maximum chrome and glass bounces (default: the scene's `trace_depth`, 8); rays beyond
    /// it see the environment, so 0 gives environment mapping's look.
    #[arg(long, value_name = "N")]
    pub max_depth: Option<u32>,
    #[command(flatten)]
    pub flags: RenderFlags,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let start = Instant::now();
    // Refuse an unknown output format before spending the time to trace.
    envmap::io::Format::from_path(&args.output)?;
    let mut scene = load_scene(args.scene.as_deref())?;
    args.flags.technique.apply_to_scene(&mut scene);
    let size = frame_size(args.size, &scene)?;
    trace::memory::check(&scene, size.width, size.height)?;
    let tracer = Tracer::new(&scene)?;
    crate::common::warn_clamped(tracer.clamped_inputs());
    let options = TraceOptions {
        spp: args.spp,
        max_depth: args.max_depth,
        ..TraceOptions::default()
    };
    let quiet = args.flags.quiet.quiet;
    let bar = Bar::new(quiet, "tracing", Units::Counted("rows"));
    let traced = tracer.render(&scene.camera, size.width, size.height, &options, &bar)?;
    bar.phase(&format!("writing {}", args.output.display()));
    envmap::io::save_image_with(
        &args.output,
        &traced.image,
        &args.flags.look.save_options(&scene),
    )
    .with_context(|| format!("cannot write {}", args.output.display()))?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    let secs = traced.elapsed.as_secs_f64();
    outln!(
        "wrote {} ({size}, {} spp) in {} total: traced in {secs:.2} s, {:.1} M rays \
         ({:.1} M rays/s), {} triangles (BVH built in {:.1} ms)",
        args.output.display(),
        args.spp,
        duration(start.elapsed()),
        traced.rays as f64 / 1e6,
        traced.rays as f64 / 1e6 / secs.max(1e-9),
        tracer.scene().triangle_count(),
        tracer.build_time().as_secs_f64() * 1e3,
    )?;
    Ok(())
}
