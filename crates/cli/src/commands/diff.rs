//! `speculum diff`: how different two images are, in numbers and as a heatmap.

use crate::out::{out, outln};
use std::path::PathBuf;

use anyhow::{Context, Result};
use compare::{DEFAULT_HEATMAP_SCALE, DEFAULT_THRESHOLD, ErrorMap, Metrics};

use crate::common::save_rgb8;
use crate::progress::{Bar, Units};
use envmap::Progress;

/// Arguments of `speculum diff`.
#[derive(clap::Args)]
pub struct Args {
    /// The first image (PNG, JPEG, .hdr or .exr).
    pub a: PathBuf,
    /// The second image, of the same size.
    pub b: PathBuf,
    #[arg(short, long, value_name = "HEATMAP", help = crate::flags::image_output_help(
        "Write the heatmap of the per-pixel error here (black is no error, pale yellow an \
         error of --scale or more; inferno colormap, linear)"))]
    pub output: Option<PathBuf>,
    /// A pixel counts as different when a channel is off by more than this (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_THRESHOLD, value_name = "T")]
    pub threshold: f64,
    /// The error shown at the top of the heatmap's colour scale (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_HEATMAP_SCALE, value_name = "E")]
    pub scale: f32,
    // Quiet: the heatmap alone (for scripts that only want the file).
    #[command(flatten)]
    pub quiet: crate::flags::QuietArg,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    anyhow::ensure!(
        (0.0..=1.0).contains(&args.threshold),
        "--threshold must be between 0 and 1, got {}",
        args.threshold
    );
    anyhow::ensure!(
        args.scale > 0.0 && args.scale.is_finite(),
        "--scale must be positive, got {}",
        args.scale
    );
    let bar = Bar::spinner(
        args.quiet.quiet,
        "comparing",
        Units::Percent,
        &format!("reading {}", args.a.display()),
    );
    let a = envmap::io::load_image(&args.a)?;
    bar.phase(&format!("reading {}", args.b.display()));
    let b = envmap::io::load_image(&args.b)?;
    bar.phase("comparing");
    if a.dimensions() != b.dimensions() {
        anyhow::bail!(
            "cannot compare {} ({}x{}) with {} ({}x{}): the images differ in size",
            args.a.display(),
            a.width(),
            a.height(),
            args.b.display(),
            b.width(),
            b.height()
        );
    }
    // Both are compared as their 8-bit sRGB encodings (what PNGs hold; see the compare crate).
    let (a8, b8) = (compare::srgb8(&a), compare::srgb8(&b));
    let m = Metrics::of_rgb8(&a8, &b8, args.threshold)?;
    let heatmap = match &args.output {
        Some(out) => {
            bar.phase(&format!("writing {}", out.display()));
            let map = ErrorMap::of_rgb8(&a8, &b8)?;
            save_rgb8(out, &map.heatmap(args.scale)).context("cannot write the heatmap")?;
            Some(out)
        }
        None => None,
    };
    bar.finish();
    let quiet = args.quiet.quiet;
    if !quiet {
        outln!(
            "{} vs {} ({}x{})",
            args.a.display(),
            args.b.display(),
            a.width(),
            a.height()
        )?;
        out!("{}", describe(&m))?;
    }
    if let Some(out) = heatmap
        && !quiet
    {
        outln!(
            "heatmap: {} (inferno, 0 to {} linear)",
            out.display(),
            args.scale
        )?;
    }
    Ok(())
}

/// The metrics, one per line, as `diff` and `compare` print them.
pub(crate) fn describe(m: &Metrics) -> String {
    format!(
        "  PSNR        {}\n  RMSE        {:.5}\n  max error   {:.4} ({} of 255)\n  \
         over {:<6} {:.2}% of {} pixels\n",
        m.psnr_text(),
        m.rmse,
        m.max_abs,
        (m.max_abs * 255.0).round(),
        m.threshold,
        100.0 * m.over_threshold,
        m.pixels
    )
}
