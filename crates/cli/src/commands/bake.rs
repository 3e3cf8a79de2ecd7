//! `speculum bake`: render a scene's cube map from a point (the lecture's "cube map
//! generation": six 90° views) and write it in any layout `speculum convert` writes.

use crate::out::outln;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use envmap::{ConvertOptions, Layout, Progress as _};
use glam::Vec3;
use render::Renderer;

use crate::common::{duration, load_scene};
use crate::flags::{ExposureArg, QuietArg, TechniqueArgs, image_output_help};
use crate::progress::{Bar, Units};

/// Arguments of `speculum bake`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  speculum bake --at 0,1,0 -o cube/\n  \
speculum bake scenes/dynamic.toml --at 0,0.8,0 --face-size 256 -o probe.hdr --to equirect\n  \
speculum bake --object \"chrome sphere\" -o cross.png --to hcross\n  \
speculum bake --probe showroom -o probe.exr --to equirect --ibl probe-ibl/")]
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
    /// Capture this `[[probe]]` of the scene: from its capture point, without the objects
    /// that use it, mirrors to its `mirror_depth` (what the renderer's probe holds).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["at", "object"])]
    pub probe: Option<String>,
    /// With --probe: also write the probe's prefiltered set (the specular chain and
    /// irradiance `pbr` materials read, by its `ibl` key) into this folder, as `speculum
    /// ibl` writes one (KTX2). The cube and the set are written all or none.
    #[arg(long, value_name = "DIR", requires = "probe")]
    pub ibl: Option<PathBuf>,
    /// Face edge in texels of the rendered cube (the other layouts are written at the
    /// equivalent resolution: an equirect 4x as wide) [default: 512; with --probe, the
    /// probe's `size`].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub face_size: Option<u32>,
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
    let mut scene = load_scene(args.scene.as_deref())?;
    args.technique.apply_storage(&mut scene);
    let probe = match &args.probe {
        None => None,
        Some(name) => Some(
            scene
                .probes
                .iter()
                .enumerate()
                .find(|(_, p)| &p.name == name)
                .with_context(|| {
                    let names: Vec<&str> = scene.probes.iter().map(|p| p.name.as_str()).collect();
                    if names.is_empty() {
                        format!("no probe named {name:?}: the scene has no [[probe]]")
                    } else {
                        format!("no probe named {name:?} (probes: {})", names.join(", "))
                    }
                })?,
        ),
    };
    let (at, hidden) = match (&args.at, &args.object, probe) {
        (_, _, Some((_, p))) => (p.position, None),
        (Some(p), _, _) => (*p, None),
        (None, Some(name), _) => {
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
        (None, None, None) => {
            anyhow::bail!("say where to bake from: --at X,Y,Z, --object NAME or --probe NAME")
        }
    };
    let face_size = args.face_size.or(probe.map(|(_, p)| p.size)).unwrap_or(512);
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
    let ibl_write = envmap::ibl::files::WriteOptions::default();
    if let (Some(dir), Some((_, p))) = (&args.ibl, probe) {
        if dir.exists() && !dir.is_dir() {
            anyhow::bail!(
                "{}: exists and is not a folder; --ibl names the folder the probe's                  prefiltered set goes into",
                dir.display()
            );
        }
        let levels = p.ibl.levels;
        envmap::io::FileSet::check_all(
            envmap::ibl::files::output_paths(dir, levels, &ibl_write)
                .iter()
                .map(PathBuf::as_path),
        )?;
    }
    let size = envmap::equivalent_size(face_size, layout.projection());
    let options = args.technique.frame_options();
    let mut bake = budget::Estimate::new();
    bake.add(
        format!("the {0}x{0} cube map", face_size),
        scene::memory::cube_map_bytes(face_size),
    )
    .add(
        format!("the {layout} written"),
        envmap::io::written_map_bytes(layout, size),
    );
    if args.ibl.is_some() {
        bake.add(
            "the probe's prefiltered set",
            2 * scene::memory::cube_map_bytes(face_size),
        );
    }
    render::memory::check(&scene, face_size, face_size, &options, bake)?;
    let quiet = args.quiet.quiet;
    let bar = Bar::spinner(quiet, "resampling", Units::Percent, "baking");
    let renderer = Renderer::new(&scene)?;
    bar.suspend(|| crate::common::warn_clamped(renderer.clamped_inputs()));
    crate::ibl_prep::prepare_ibl(&renderer, &args.cache, quiet, Some(&bar))?;
    let (cube, ibl) = match probe {
        Some((k, p)) => {
            bar.phase(&format!("capturing probe {:?}", p.name));
            renderer.capture_probe(
                k,
                face_size,
                &options,
                args.ibl.is_some(),
                &mut render::mirrors::PassLog::none(),
            )?
        }
        None => (
            renderer.bake_cube(at, face_size, hidden.as_slice(), &options)?,
            None,
        ),
    };
    // The probe's set is staged first and committed after the cube is written: a failure
    // before leaves every old file as it was.
    let mut ibl_set = envmap::io::FileSet::new();
    if let (Some(dir), Some(ibl)) = (&args.ibl, &ibl) {
        envmap::ibl::files::stage_ibl(ibl, dir, &ibl_write, &mut ibl_set)?;
    }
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
    let ibl_files = ibl_set.commit()?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    if let Some(dir) = &args.ibl {
        outln!(
            "wrote the probe's prefiltered set ({} files) into {}",
            ibl_files.len(),
            dir.display()
        )?;
    }
    outln!(
        "baked a {0}x{0} cube map at ({1}, {2}, {3}) into {4} ({layout}, {5} file{6}) in {7}",
        face_size,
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
