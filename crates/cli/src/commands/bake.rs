//! `speculum bake`: render a scene's cube map from a point (the lecture's "cube map
//! generation": six 90° views) and write it in any layout `speculum convert` writes.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use envmap::{ConvertOptions, Layout};
use glam::Vec3;
use render::Renderer;

use crate::common::{duration, load_scene};
use crate::flags::{ExposureArg, QuietArg, TechniqueArgs, image_output_help};
use crate::progress::{Bar, Units};

/// Arguments of `speculum bake`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  speculum bake --at 0,1,0 -o cube/\n  \
speculum bake scenes/dynamic.toml --at 0,0.8,0 --face-size 256 -o probe.hdr --to equirect\n  \
speculum bake --object \"chrome sphere\" -o cross.png --to hcross")]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Where the six views are rendered from, world coordinates X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_point)]
    pub at: Option<Vec3>,
    /// Render from this object's centre and leave it out of the views (what a dynamic
    /// cube map of that object sees).
    #[arg(long, value_name = "NAME", conflicts_with = "at")]
    pub object: Option<String>,
    /// Face edge in texels of the rendered cube (the other layouts are written at the
    /// equivalent resolution: an equirect 4x as wide).
    #[arg(long, value_name = "N", default_value_t = 512,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub face_size: u32,
    /// The old name of `--face-size` (`--size` is WIDTHxHEIGHT everywhere else).
    #[arg(long = "size", hide = true, value_parser = crate::flags::renamed(
        "--face-size N (a cube face's edge; --size is an image's WIDTHxHEIGHT)"))]
    pub old_size: Option<String>,
    #[arg(short, long, value_name = "PATH", help = image_output_help(
        "Output: an image file, or for `--to faces` a folder"))]
    pub output: PathBuf,
    /// Layout of the output [default: faces for a folder, else hcross].
    #[arg(long, value_name = "LAYOUT", value_parser = crate::vocab_arg::names::<Layout>())]
    pub to: Option<Layout>,
    #[command(flatten)]
    pub cache: crate::ibl_prep::CacheArgs,
    #[command(flatten)]
    pub technique: TechniqueArgs,
    // The map is radiance, read back as an environment: a linear --exposure, no tone
    // mapper (nor the scene's picture settings).
    #[command(flatten)]
    pub exposure: ExposureArg,
    #[command(flatten)]
    pub quiet: QuietArg,
}

/// `X,Y,Z` as a point.
fn parse_point(s: &str) -> Result<Vec3, String> {
    crate::common::parse_xyz(s)
        .ok_or_else(|| format!("expected three finite numbers X,Y,Z, got {s:?}"))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let start = Instant::now();
    let scene = load_scene(args.scene.as_deref())?;
    let (at, hidden) = match (&args.at, &args.object) {
        (Some(p), _) => (*p, None),
        (None, Some(name)) => {
            let (i, o) = scene
                .objects
                .iter()
                .enumerate()
                .find(|(_, o)| &o.name == name)
                .with_context(|| {
                    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
                    format!("no object named {name:?} (objects: {})", names.join(", "))
                })?;
            (o.center(), Some(i))
        }
        (None, None) => anyhow::bail!("say where to bake from: --at X,Y,Z or --object NAME"),
    };
    let layout = match args.to {
        Some(layout) => layout,
        None if args.output.extension().is_none() => Layout::Faces,
        None => Layout::HCross,
    };
    super::convert::check_faces_target(&args.output, layout)?;
    if layout != Layout::Faces {
        // A bad destination fails before the bake rather than after it.
        envmap::io::check_destination(&args.output)?;
    }
    let size = envmap::equivalent_size(args.face_size, layout.projection());
    let options = args.technique.frame_options();
    let mut bake = budget::Estimate::new();
    bake.add(
        format!("the {0}x{0} cube map", args.face_size),
        scene::memory::cube_map_bytes(args.face_size),
    )
    .add(
        format!("the {layout} written"),
        envmap::io::written_map_bytes(layout, size),
    );
    render::memory::check(&scene, args.face_size, args.face_size, &options, bake)?;
    let quiet = args.quiet.quiet;
    let bar = Bar::spinner(quiet, "resampling", Units::Percent, "baking");
    let renderer = Renderer::new(&scene)?;
    bar.suspend(|| crate::common::warn_clamped(renderer.clamped_inputs()));
    crate::ibl_prep::prepare_ibl(&renderer, &args.cache, quiet, Some(&bar))?;
    let cube = renderer.bake_cube(at, args.face_size, hidden.as_slice(), &options)?;
    let written = envmap::io::write_envmap(
        &cube,
        &args.output,
        layout,
        size,
        &ConvertOptions {
            progress: &bar,
            ..ConvertOptions::default()
        },
        &args.exposure.save_options(),
    )?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    outln!(
        "baked a {0}x{0} cube map at ({1}, {2}, {3}) into {4} ({layout}, {5} file{6}) in {7}",
        args.face_size,
        at.x,
        at.y,
        at.z,
        args.output.display(),
        written.files.len(),
        if written.files.len() == 1 { "" } else { "s" },
        duration(start.elapsed())
    )?;
    Ok(())
}
