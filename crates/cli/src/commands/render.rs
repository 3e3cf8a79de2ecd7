//! `speculum render`: rasterize a scene to a PNG.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use raster::Framebuffer;
use render::{FrameOptions, Renderer};

use crate::common::{Size, ensure_dir, frame_size, load_scene, ms, save_png8};

/// Arguments of `speculum render`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Where to write the picture (PNG, sRGB).
    #[arg(short, long, default_value = "render.png")]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT (default: the scene's, else 1280x720).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Also write the final depth and stencil buffers as viewable PNGs into this folder.
    #[arg(long, value_name = "DIR")]
    pub buffers: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let start = Instant::now();
    let scene = load_scene(args.scene.as_deref())?;
    let size = frame_size(args.size, &scene)?;
    let renderer = Renderer::new(&scene)?;
    let mut fb = Framebuffer::new(size.width, size.height)?;
    let t = Instant::now();
    renderer.render(&mut fb, &scene.camera, &FrameOptions::default())?;
    let frame_time = t.elapsed();
    envmap::io::save_image(&args.output, &render::color_image(&fb))?;
    println!(
        "wrote {} ({size}) in {} (frame {})",
        args.output.display(),
        ms(start.elapsed()),
        ms(frame_time)
    );
    if let Some(dir) = args.buffers {
        let dir = ensure_dir(&dir)?;
        let depth = dir.join("depth.png");
        let stencil = dir.join("stencil.png");
        save_png8(&depth, &render::depth_image(&fb))?;
        save_png8(&stencil, &render::stencil_image(&fb))?;
        println!("wrote {} and {}", depth.display(), stencil.display());
    }
    Ok(())
}
