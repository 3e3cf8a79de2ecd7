//! `speculum trace`: ray-trace a scene, the exact reference for the rasterized techniques.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use trace::{TraceOptions, Tracer};

use crate::common::{Size, frame_size, load_scene};

/// Arguments of `speculum trace`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Where to write the picture (PNG and JPEG are sRGB-encoded, radiance above 1 clipped to
    /// white: there is no tone mapping yet; .hdr and .exr linear, unclipped).
    #[arg(short, long, default_value = "trace.png")]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Samples per pixel: 1 traces each pixel centre (where the rasterizer samples, for
    /// pixel-exact comparisons); more are stratified over the pixel and averaged (antialiased).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub spp: u32,
    /// Maximum chrome and glass bounces (default: the scene's `trace_depth`, 8); rays beyond
    /// it see the environment, so 0 gives environment mapping's look.
    #[arg(long, value_name = "N")]
    pub max_depth: Option<u32>,
    /// Cast shadow rays toward the lights (the scene's `shadows` setting by default; the
    /// rasterizer has no shadows).
    #[arg(long)]
    pub shadows: bool,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let start = Instant::now();
    // Refuse an unknown output format before spending the time to trace.
    envmap::io::Format::from_path(&args.output)?;
    let scene = load_scene(args.scene.as_deref())?;
    let size = frame_size(args.size, &scene)?;
    trace::memory::check(&scene, size.width, size.height)?;
    let tracer = Tracer::new(&scene)?;
    let options = TraceOptions {
        spp: args.spp,
        max_depth: args.max_depth,
        shadows: args.shadows.then_some(true),
    };
    let bar = RowProgress::new(args.quiet, "tracing");
    let traced = tracer.render(&scene.camera, size.width, size.height, &options, &bar)?;
    bar.finish();
    envmap::io::save_image(&args.output, &traced.image)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let secs = traced.elapsed.as_secs_f64();
    outln!(
        "wrote {} ({size}, {} spp) in {:.2} s total: traced in {secs:.2} s, {:.1} M rays \
         ({:.1} M rays/s), {} triangles (BVH built in {:.1} ms)",
        args.output.display(),
        args.spp,
        start.elapsed().as_secs_f64(),
        traced.rays as f64 / 1e6,
        traced.rays as f64 / 1e6 / secs.max(1e-9),
        tracer.scene().triangle_count(),
        tracer.build_time().as_secs_f64() * 1e3,
    )?;
    Ok(())
}

/// The tracer's progress (rows) as an indicatif bar with an ETA on stderr (hidden when
/// stderr is not a terminal, or with `--quiet`).
pub(crate) struct RowProgress {
    bar: Option<indicatif::ProgressBar>,
}

impl RowProgress {
    pub(crate) fn new(quiet: bool, what: &str) -> Self {
        let bar = (!quiet).then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{spinner}} {what} [{{bar:40}}] {{pos}}/{{len}} rows {{elapsed_precise}} \
                     (eta {{eta}})"
                ))
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self { bar }
    }

    pub(crate) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl trace::progress::Progress for RowProgress {
    fn start(&self, total: u64) {
        if let Some(b) = &self.bar {
            b.set_position(0);
            b.set_length(total);
        }
    }

    fn advance(&self, n: u64) {
        if let Some(b) = &self.bar {
            b.inc(n);
        }
    }
}
