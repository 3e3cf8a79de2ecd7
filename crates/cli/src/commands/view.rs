//! `speculum view`: explore a scene in a window (the `viewer` crate does the work).

use crate::out::outln;
use std::path::PathBuf;

use anyhow::Result;

use crate::common::{Size, frame_size, load_scene, ms};
use crate::flags::{RenderFlags, image_output_help};

/// Arguments of `speculum view`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Window size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    // Also the starting point of the keys: p cycles the projection, n the index of
    // refraction, o the tone mapper, [ and ] the exposure.
    #[command(flatten)]
    pub flags: RenderFlags,
    #[command(flatten)]
    pub cache: crate::ibl_prep::CacheArgs,
    /// Buffer to show to start with (key b cycles).
    #[arg(long, value_enum, value_name = "BUFFER", default_value = "color")]
    pub show: ShowArg,
    /// Render at this fraction of the window's resolution while dragging, full resolution
    /// when the mouse is released (1: always full; key l toggles).
    #[arg(long, value_name = "F", default_value_t = 0.5)]
    pub drag_scale: f32,
    /// Start spinning: the camera turns about its target, N frames per full turn (frame i
    /// is `speculum render --turntable N`'s frame i). Key t starts and stops the spin, with
    /// this N (120 without the flag).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub turntable: Option<u32>,
    /// Close by itself after presenting N frames (with --screenshot: for scripts and tests).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub frame_count: Option<u32>,
    #[arg(long, value_name = "FILE", help = image_output_help(
        "Write the last frame shown to this file when the window closes"))]
    pub screenshot: Option<PathBuf>,
}

/// `--show` values.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum ShowArg {
    /// The colour buffer.
    Color,
    /// The depth buffer.
    Depth,
    /// The stencil buffer.
    Stencil,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    anyhow::ensure!(
        args.drag_scale > 0.0 && args.drag_scale <= 1.0,
        "--drag-scale must be in (0, 1], got {}",
        args.drag_scale
    );
    // The scene first: a broken scene is the thing to fix whatever the display.
    let mut scene = load_scene(args.scene.as_deref())?;
    args.flags.technique.apply_storage(&mut scene);
    if let Some(shot) = &args.screenshot {
        // A screenshot that could not be written fails now, not after the window closes.
        envmap::io::Format::from_path(shot)?;
    }
    viewer::check_display()?;
    let size = frame_size(args.size, &scene)?;
    let name = args
        .scene
        .as_ref()
        .and_then(|p| p.file_name())
        .map_or("default scene".to_string(), |n| {
            n.to_string_lossy().into_owned()
        });

    let mut settings = viewer::Techniques::from_scene(&scene);
    let technique = args.flags.technique.frame_options();
    if let Some(m) = technique.mirrors {
        settings.mirrors = m;
    }
    if let Some(d) = technique.mirror_depth {
        settings.mirror_depth = d;
    }
    if let Some(i) = technique.envmap_interp {
        settings.interp = i;
    }
    settings.projection = technique.projection;
    settings.projection_size = technique.projection_size;
    settings.filter = technique.filter;
    settings.anisotropy = technique.anisotropy;
    if let Some(n) = technique.msaa {
        settings.msaa = n;
    }
    if let Some(on) = technique.shadows {
        settings.shadows = on;
    }
    settings.ior = args.flags.technique.ior.map(|i| viewer::IorPreset {
        name: i.name,
        value: i.value,
    });
    let look = args.flags.look.look(&scene);
    settings.tone_map = look.tone_map;
    settings.exposure = look.exposure;
    settings.shown = match args.show {
        ShowArg::Color => viewer::Shown::Color,
        ShowArg::Depth => viewer::Shown::Depth,
        ShowArg::Stencil => viewer::Shown::Stencil,
    };

    let options = viewer::ViewerOptions {
        name,
        size: (size.width, size.height),
        techniques: Some(settings),
        drag_scale: args.drag_scale,
        spin_frames: args.turntable.unwrap_or(120),
        spin: args.turntable.is_some(),
        frames: args.frame_count,
        screenshot: args.screenshot,
        echo_settings: !args.flags.quiet.quiet,
        ibl_cache: args.cache.cache(),
    };
    if args.flags.quiet.quiet {
        viewer::run(&scene, &options)?;
        return Ok(());
    }
    if options.frames.is_none() {
        outln!("speculum view: press ? in the window for the keys")?;
    }
    // At the window's first size; a window made larger later grows its framebuffer.
    render::memory::check(
        &scene,
        size.width,
        size.height,
        &technique,
        Default::default(),
    )?;
    let report = viewer::run(&scene, &options)?;
    for at in report.sizes() {
        if let Some((render, present)) = report.median_at(at) {
            let n = report.frames.iter().filter(|f| f.size == at).count();
            outln!(
                "{n} frames at {}x{} on {} threads: median render {}, present {}",
                at.0,
                at.1,
                rayon::current_num_threads(),
                ms(std::time::Duration::from_secs_f64(render / 1e3)),
                ms(std::time::Duration::from_secs_f64(present / 1e3)),
            )?;
        }
    }
    if let Some((path, (w, h), source)) = &report.screenshot {
        let from = match source {
            viewer::ScreenshotSource::Window => "read back from the window",
            viewer::ScreenshotSource::Presented => "as presented",
        };
        outln!("wrote {} ({w}x{h}, {from})", path.display())?;
    }
    Ok(())
}
