//! `speculum bake`: render a scene's cube map from a point (the lecture's "cube map
//! generation": six 90° views) and write it in any layout `speculum convert` writes.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use envmap::io::SaveOptions;
use envmap::{ConvertOptions, Layout};
use glam::Vec3;
use render::Renderer;

use crate::common::{load_scene, ms};

/// Arguments of `speculum bake`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  speculum bake --at 0,1,0 -o cube/\n  \
speculum bake scenes/dynamic.toml --at 0,0.8,0 --size 256 -o probe.hdr --to equirect\n  \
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
    /// Face edge in texels of the rendered cube.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub size: u32,
    /// Output: an image file (format from the extension) or, for `--to faces`, a folder.
    /// PNG and JPEG clip radiance above 1 (no tone mapping yet).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Layout of the output [default: faces for a folder, else hcross].
    #[arg(long, value_name = "LAYOUT", value_parser = crate::vocab_arg::names::<Layout>())]
    pub to: Option<Layout>,
}

/// `X,Y,Z` as a point.
fn parse_point(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected X,Y,Z numbers, got {s:?}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers X,Y,Z, got {s:?}")),
    }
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
    let size = envmap::equivalent_size(args.size, layout.projection());
    let mut bake = budget::Estimate::new();
    bake.add(
        format!("the {0}x{0} cube map", args.size),
        scene::memory::cube_map_bytes(args.size),
    )
    .add(
        format!("the {layout} written"),
        // Texels, and the image encoded from them.
        envmap::texel_count(layout.projection(), size) * (16 + 12),
    );
    render::memory::check(
        &scene,
        args.size,
        args.size,
        &render::FrameOptions::default(),
        bake,
    )?;
    let renderer = Renderer::new(&scene)?;
    let cube = renderer.bake_cube(at, args.size, hidden, &render::FrameOptions::default())?;
    let written = envmap::io::write_envmap(
        &cube,
        &args.output,
        layout,
        size,
        &ConvertOptions::default(),
        &SaveOptions::default(),
    )?;
    outln!(
        "baked a {0}x{0} cube map at ({1}, {2}, {3}) into {4} ({layout}, {5} file{6}) in {7}",
        args.size,
        at.x,
        at.y,
        at.z,
        args.output.display(),
        written.files.len(),
        if written.files.len() == 1 { "" } else { "s" },
        ms(start.elapsed())
    )?;
    Ok(())
}
