//! `speculum render`: rasterize a scene to a picture.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use budget::Estimate;
use envmap::Progress;
use envmap::io::{SaveOptions, encode_rgb8};
use raster::Framebuffer;
use render::Renderer;

use crate::common::{
    Size, check_outputs, duration, ensure_dir, frame_size, is_finished, load_scene, ms,
    warn_clamped,
};
use crate::flags::{RenderFlags, image_output_help};
use crate::progress::{Bar, Units};
use crate::turntable;

/// Arguments of `speculum render`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    #[arg(short, long, value_name = "PATH", help = image_output_help(
        "Where to write the picture (default render.png; with --turntable: a folder for \
         numbered PNGs, default frames/, or an animated GIF, anim.gif)"))]
    pub output: Option<PathBuf>,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Also write the final depth buffer and the stencil as the mirrors left it (the level each
    /// pixel reached) as viewable PNGs into this folder (sample 0 of each pixel with --msaa).
    #[arg(long, value_name = "DIR")]
    pub buffers: Option<PathBuf>,
    /// Write the colour, depth and stencil buffers after every pass into this folder (with
    /// --msaa: the colour resolved, depth and stencil of sample 0); with shadows, each
    /// light's shadow map first, as a depth image (NN-shadow-lightK-depth.png, a point
    /// light's six faces NN-shadow-lightK-px-depth.png …), then each face of each
    /// reflection probe's capture (NN-probe-NAME-px-color.png …, shown upright).
    #[arg(long, value_name = "DIR")]
    pub passes: Option<PathBuf>,
    /// Render N frames orbiting the camera's target, a full turn (frame i turned by
    /// 360°·i/N about the camera's up axis): numbered PNGs frame_0000.png .. into the -o
    /// folder, or an animated GIF when -o ends in .gif.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000),
          conflicts_with_all = ["buffers", "passes"])]
    pub turntable: Option<u32>,
    /// Only these turntable frames: A..B is half-open (A to B-1), A..=B inclusive, A.. to
    /// the end, ..B from 0. Names keep the global index, so slices rendered on different
    /// machines fill one folder.
    #[arg(long, value_name = "A..B", requires = "turntable")]
    pub frames: Option<crate::turntable::FrameSlice>,
    /// Render only what is missing, leaving outputs already there as they are. With
    /// --turntable into a folder it works per frame (a sliced job that died resumes where it
    /// stopped); otherwise nothing is rendered when the GIF, or the picture and its --buffers
    /// files, are all there. A file at the name counts as complete: outputs are written
    /// whole, then renamed into place.
    #[arg(long, conflicts_with = "passes")]
    pub skip_existing: bool,
    /// GIF frame delay in milliseconds (stored in hundredths of a second).
    #[arg(long, value_name = "MS", default_value_t = 40,
          value_parser = clap::value_parser!(u32).range(10..=655_350))]
    pub delay: u32,
    #[command(flatten)]
    pub cache: crate::ibl_prep::CacheArgs,
    #[command(flatten)]
    pub flags: RenderFlags,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let start = Instant::now();
    let mut scene = load_scene(args.scene.as_deref())?;
    args.flags.technique.apply_storage(&mut scene);
    let size = frame_size(args.size, &scene)?;
    let options = args.flags.technique.frame_options();
    if let Some(frames) = args.turntable {
        // Arguments checked before the (slower) renderer is prepared.
        let output = args
            .output
            .clone()
            .unwrap_or_else(|| PathBuf::from("frames"));
        let job = turntable::Job {
            frames,
            range: args.frames.unwrap_or_default().resolve(frames)?,
            output: turntable::Output::from_path(&output)?,
            size,
            delay_ms: args.delay,
            look: args.flags.look.look(&scene),
            quiet: args.flags.quiet.quiet,
            skip_existing: args.skip_existing,
        };
        render::memory::check(&scene, size.width, size.height, &options, Estimate::new())?;
        let renderer = Renderer::new(&scene)?;
        warn_clamped(renderer.clamped_inputs());
        crate::ibl_prep::prepare_ibl(&renderer, &args.cache, args.flags.quiet.quiet, None)?;
        return turntable::render(&renderer, &options, &job);
    }
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("render.png"));
    // The picture, its buffers and its passes are one set, written all or none; the
    // destinations are checked (and the folders made) before the render.
    envmap::io::Format::from_path(&output)?;
    let mut destinations = vec![output.clone()];
    let buffers = match &args.buffers {
        Some(dir) => {
            let dir = ensure_dir(dir)?;
            let files = [dir.join("depth.png"), dir.join("stencil.png")];
            destinations.extend(files.iter().cloned());
            Some(files)
        }
        None => None,
    };
    if args.skip_existing && destinations.iter().all(|p| is_finished(p)) {
        let names: Vec<String> = destinations
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        outln!("--skip-existing: {} already written", names.join(", "))?;
        return Ok(());
    }
    check_outputs(&destinations)?;
    let passes_dir = args.passes.as_deref().map(ensure_dir).transpose()?;
    render::memory::check(&scene, size.width, size.height, &options, Estimate::new())?;
    let quiet = args.flags.quiet.quiet;
    let save = args.flags.look.save_options(&scene);
    let bar = Bar::spinner(quiet, "rendering", Units::Percent, "rendering");
    let renderer = Renderer::new(&scene)?;
    bar.suspend(|| warn_clamped(renderer.clamped_inputs()));
    crate::ibl_prep::prepare_ibl(&renderer, &args.cache, quiet, Some(&bar))?;
    let mut fb = options.framebuffer(&scene.settings, size.width, size.height)?;
    let mut set = envmap::io::FileSet::new();
    let mut passes = 0;
    let t = Instant::now();
    match &passes_dir {
        None => {
            renderer.render(&mut fb, &scene.camera, &options)?;
        }
        Some(dir) => {
            let mut failure = None;
            renderer.render_passes(&mut fb, &scene.camera, &options, &mut |name, fb| {
                if failure.is_none() {
                    failure = stage_buffers(&mut set, dir, name, fb, &save).err();
                    passes += 1;
                }
            })?;
            if let Some(e) = failure {
                return Err(e);
            }
        }
    }
    let frame_time = t.elapsed();
    bar.phase(&format!("writing {}", output.display()));
    let color = envmap::io::encode_image(&output, &render::color_image(&fb), &save)?;
    set.add_bytes(&output, &color)?;
    if let Some([depth, stencil]) = &buffers {
        set.add_bytes(depth, &encode_rgb8(depth, &render::depth_image(&fb))?)?;
        set.add_bytes(stencil, &encode_rgb8(stencil, &render::stencil_image(&fb))?)?;
    }
    set.commit()?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    if let Some(dir) = &passes_dir {
        outln!(
            "wrote {passes} passes (colour, depth, stencil) into {}",
            dir.display()
        )?;
    }
    outln!(
        "wrote {} ({size}) in {} (frame {})",
        output.display(),
        duration(start.elapsed()),
        ms(frame_time)
    )?;
    if let Some([depth, stencil]) = &buffers {
        outln!("wrote {} and {}", depth.display(), stencil.display())?;
    }
    Ok(())
}

/// Adds `NAME-color.png`, `NAME-depth.png` and `NAME-stencil.png` in `dir` to the set.
fn stage_buffers(
    set: &mut envmap::io::FileSet,
    dir: &std::path::Path,
    name: &str,
    fb: &Framebuffer,
    save: &SaveOptions,
) -> Result<()> {
    if name.contains("-shadow-") {
        // A shadow map is depth alone: its colour and stencil hold nothing.
        let depth = dir.join(format!("{name}-depth.png"));
        set.add_bytes(
            &depth,
            &encode_rgb8(&depth, &render::shadow_depth_image(fb))?,
        )?;
        return Ok(());
    }
    let color = dir.join(format!("{name}-color.png"));
    let bytes = envmap::io::encode_image(&color, &render::color_image(fb), save)?;
    set.add_bytes(&color, &bytes)?;
    let depth = dir.join(format!("{name}-depth.png"));
    set.add_bytes(&depth, &encode_rgb8(&depth, &render::depth_image(fb))?)?;
    let stencil = dir.join(format!("{name}-stencil.png"));
    set.add_bytes(
        &stencil,
        &encode_rgb8(&stencil, &render::stencil_image(fb))?,
    )?;
    Ok(())
}
