//! `speculum compare`: rasterize and ray-trace the same scene, write both, their heatmap and
//! a report of what environment mapping gets wrong in it, measured.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use compare::{DEFAULT_HEATMAP_SCALE, DEFAULT_THRESHOLD, ErrorMap, Metrics};
use raster::Framebuffer;
use render::{FrameOptions, Renderer};
use scene::{Interfaces, Material, MirrorAlgorithm, MirrorShading, ObjectEnvironment, Scene};
use trace::{Census, Surface, TraceOptions, Tracer};

use super::trace::RowProgress;
use crate::common::{Size, ensure_dir, load_scene, save_png8};

/// Arguments of `speculum compare`.
#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML); the built-in default scene when omitted.
    pub scene: Option<PathBuf>,
    /// The folder to write raster.png, trace.png, diff.png and report.txt into.
    #[arg(short, long, default_value = "compare", value_name = "DIR")]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT (default: 640 wide at the scene's aspect ratio, else 640x360).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Maximum chrome and glass bounces of the trace (default: the scene's `trace_depth`).
    #[arg(long, value_name = "N")]
    pub max_depth: Option<u32>,
    /// A pixel counts as different when a channel is off by more than this (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_THRESHOLD, value_name = "T")]
    pub threshold: f64,
    /// The error shown at the top of the heatmap's colour scale (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_HEATMAP_SCALE, value_name = "E")]
    pub scale: f32,
    /// The rasterizer's environment filtering: trilinear (the default) is what `speculum
    /// render` draws; the tracer point-samples the finest level bilinearly, so with mip levels
    /// (image environments) small bright features differ a little by filtering alone.
    #[arg(long, value_enum, default_value_t = FilterArg::Trilinear)]
    pub filter: FilterArg,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Environment filtering of the rasterized image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FilterArg {
    /// Nearest texel.
    Nearest,
    /// Bilinear in the mip level nearest the footprint (GL's LINEAR_MIPMAP_NEAREST).
    Bilinear,
    /// Trilinear between mip levels, as `speculum render` does.
    Trilinear,
}

impl FilterArg {
    fn name(self) -> &'static str {
        match self {
            FilterArg::Nearest => "nearest",
            FilterArg::Bilinear => "bilinear",
            FilterArg::Trilinear => "trilinear",
        }
    }

    fn filter(self) -> envmap::Filter {
        match self {
            FilterArg::Nearest => envmap::Filter::Nearest,
            FilterArg::Bilinear => envmap::Filter::Bilinear,
            FilterArg::Trilinear => envmap::Filter::Trilinear,
        }
    }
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
    let scene = load_scene(args.scene.as_deref())?;
    let size = match args.size {
        Some(s) => s,
        None => default_size(&scene)?,
    };
    let dir = ensure_dir(&args.output)?;

    // Both pictures are point-sampled at the pixel centres: the trace with 1 sample per
    // pixel, so the comparison is pixel for pixel.
    let t = Instant::now();
    let renderer = Renderer::new(&scene)?;
    let mut fb = Framebuffer::new(size.width, size.height)?;
    let frame = FrameOptions {
        filter: Some(args.filter.filter()),
        ..FrameOptions::default()
    };
    renderer.render(&mut fb, &scene.camera, &frame)?;
    let raster = render::color_image(&fb);
    let raster_time = t.elapsed();

    let t = Instant::now();
    let tracer = Tracer::new(&scene)?;
    let options = TraceOptions {
        max_depth: args.max_depth,
        ..TraceOptions::default()
    };
    let bar = RowProgress::new(args.quiet, "tracing");
    let traced = tracer.render(&scene.camera, size.width, size.height, &options, &bar)?;
    bar.finish();
    let trace_time = t.elapsed();
    let census = tracer.census(&scene.camera, size.width, size.height);

    let (r8, t8) = (compare::srgb8(&raster), compare::srgb8(&traced.image));
    let whole = Metrics::of_rgb8(&r8, &t8, args.threshold)?;
    let map = ErrorMap::of_rgb8(&r8, &t8)?;

    let paths = [
        dir.join("raster.png"),
        dir.join("trace.png"),
        dir.join("diff.png"),
    ];
    save_png8(&paths[0], &r8)?;
    save_png8(&paths[1], &t8)?;
    save_png8(&paths[2], &map.heatmap(args.scale))?;

    let mut report = String::new();
    let name = args
        .scene
        .as_deref()
        .map_or("the built-in default scene".to_string(), |p| {
            p.display().to_string()
        });
    let settings = &scene.settings;
    writeln!(report, "speculum compare: {name}")?;
    writeln!(
        report,
        "size {size}; raster: {} environment lookups; trace: 1 sample per pixel centre, \
         max depth {}, mirror depth {}, shadows {}",
        args.filter.name(),
        args.max_depth.unwrap_or(settings.trace_depth),
        settings.mirror_depth,
        if settings.shadows { "on" } else { "off" }
    )?;
    writeln!(
        report,
        "timings: raster {:.1} ms; trace {:.2} s ({:.2} M rays, BVH over {} triangles built \
         in {:.1} ms)",
        raster_time.as_secs_f64() * 1e3,
        trace_time.as_secs_f64(),
        traced.rays as f64 / 1e6,
        tracer.scene().triangle_count(),
        tracer.build_time().as_secs_f64() * 1e3
    )?;
    writeln!(report)?;
    writeln!(
        report,
        "Whole image (sRGB 8-bit values in 0-1, as the PNGs hold):"
    )?;
    report.push_str(&super::diff::describe(&whole));
    writeln!(report)?;
    writeln!(
        report,
        "Per surface (the pixels whose centre sees it first in the trace):"
    )?;
    let mut rows: Vec<(String, Surface)> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            (
                format!("{} ({})", o.name, kind(&o.material)),
                Surface::Object(i),
            )
        })
        .collect();
    rows.extend(
        scene
            .mirrors
            .iter()
            .enumerate()
            .map(|(j, m)| (format!("{} (planar mirror)", m.name), Surface::Mirror(j))),
    );
    rows.push(("environment (background)".to_string(), Surface::Environment));
    let width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    for (label, surface) in &rows {
        let mask = census.mask(*surface);
        let n = census.pixels(*surface);
        if n == 0 {
            writeln!(report, "  {label:<width$}  not visible")?;
            continue;
        }
        let m = Metrics::of_rgb8_masked(&r8, &t8, &mask, args.threshold)?;
        writeln!(
            report,
            "  {label:<width$}  {n:>7} px  PSNR {:>9}  mean error {:.4}  over {}: {:>5.1}%",
            if m.psnr.is_infinite() {
                "inf".to_string()
            } else {
                format!("{:.2} dB", m.psnr)
            },
            map.mean(Some(&mask))?,
            args.threshold,
            100.0 * m.over_threshold
        )?;
    }
    writeln!(report)?;
    writeln!(report, "What environment mapping misses here:")?;
    report.push_str(&misses(&scene, &census));
    writeln!(report)?;
    writeln!(
        report,
        "Pictures: {} (rasterized), {} (ray-traced), {} (per-pixel error, inferno colormap: \
         black = 0, pale yellow = {} or more of the sRGB range)",
        file_name(&paths[0]),
        file_name(&paths[1]),
        file_name(&paths[2]),
        args.scale
    )?;
    let report_path = dir.join("report.txt");
    envmap::io::write_atomic(&report_path, |f| {
        use std::io::Write;
        f.write_all(report.as_bytes())
            .map_err(|e| envmap::EnvMapError::io(&report_path, e))
    })
    .with_context(|| format!("cannot write {}", report_path.display()))?;
    print!("{report}");
    println!("wrote {}", dir.display());
    Ok(())
}

/// 640 pixels wide at the scene's aspect ratio (640x360 without one): big enough to see,
/// small enough to trace in a second or two.
fn default_size(scene: &Scene) -> Result<Size> {
    let (w, h) = scene.settings.size.unwrap_or((16, 9));
    let height = ((640.0 * h as f64 / w.max(1) as f64).round() as u32).max(1);
    let size = Size { width: 640, height };
    raster::check_size(size.width, size.height)?;
    Ok(size)
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn kind(m: &Material) -> &'static str {
    match m {
        Material::Phong(_) => "lit",
        Material::Mirror(m) if m.shading == MirrorShading::SphereMap => "chrome, sphere map",
        Material::Mirror(_) => "chrome",
        Material::Glass(_) => "glass",
    }
}

/// Names what a census surface is.
fn surface_name(scene: &Scene, s: Surface, me: usize) -> String {
    match s {
        Surface::Environment => "the environment".to_string(),
        Surface::Object(i) if i == me => "itself".to_string(),
        Surface::Object(i) => scene.objects[i].name.clone(),
        Surface::Mirror(j) => format!("{} (planar mirror)", scene.mirrors[j].name),
    }
}

/// The report's explanation: per env-mapped object, what its traced reflection or refraction
/// contains that its environment map cannot.
fn misses(scene: &Scene, census: &Census) -> String {
    let mut out = String::new();
    let mut any = false;
    for (i, object) in scene.objects.iter().enumerate() {
        if !object.material.uses_environment() {
            continue;
        }
        any = true;
        let pixels = census.pixels(Surface::Object(i));
        let name = &object.name;
        if pixels == 0 {
            let _ = writeln!(out, "- {name}: not visible from this camera.");
            continue;
        }
        let seen = census.seen_by(i);
        let total: u32 = seen.iter().map(|s| s.1).sum();
        let near: Vec<String> = seen
            .iter()
            .filter(|s| s.0 != Surface::Environment)
            .map(|&(s, n)| {
                format!(
                    "{} {:.1}%",
                    surface_name(scene, s, i),
                    100.0 * n as f64 / total.max(1) as f64
                )
            })
            .collect();
        let near_share = seen
            .iter()
            .filter(|s| s.0 != Surface::Environment)
            .map(|s| s.1)
            .sum::<u32>() as f64
            / total.max(1) as f64;
        let self_share = seen
            .iter()
            .find(|s| s.0 == Surface::Object(i))
            .map_or(0.0, |s| s.1 as f64 / total.max(1) as f64);
        let verb = match object.material {
            Material::Glass(_) => "show through it",
            _ => "reflect",
        };
        let what = match (&object.material, &object.environment) {
            (Material::Glass(g), _) => format!(
                "glass; the rasterizer refracts {} and looks the environment up along the \
                 refracted ray, the trace refracts in and out again (Fresnel and total internal \
                 reflection at both interfaces), so what is seen through it is shifted and \
                 inverted differently",
                if g.interfaces == Interfaces::Single {
                    "once (the lecture's single interface)"
                } else {
                    "twice through its bounding sphere"
                }
            ),
            (_, ObjectEnvironment::DynamicCube { .. }) => "chrome with a dynamic cube map: the \
                 map holds the other objects, but seen from the object's centre, not from each \
                 surface point (parallax), and never the object itself"
                .to_string(),
            (_, ObjectEnvironment::SphereMap(_)) => "chrome with a sphere map, right only for \
                 the view it was made for"
                .to_string(),
            _ => "chrome, env-mapped: the map is the world at infinity, so nearby objects and \
                  the object itself are missing from its reflection"
                .to_string(),
        };
        let _ = writeln!(out, "- {name} ({pixels} px): {what}.");
        if near.is_empty() {
            let _ = writeln!(
                out,
                "  In the trace all of its pixels {verb} the environment only: here the map \
                 is right but for parallax-free lookups and the refraction model."
            );
        } else {
            let _ = writeln!(
                out,
                "  In the trace {:.1}% of its pixels {verb} something nearer than the \
                 environment: {}.",
                100.0 * near_share,
                near.join(", ")
            );
        }
        if self_share > 0.0 {
            let _ = writeln!(
                out,
                "  {:.1}% see the object itself (self-reflection), which no environment map \
                 can show.",
                100.0 * self_share
            );
        }
    }
    if !scene.mirrors.is_empty() {
        if scene.settings.mirrors == MirrorAlgorithm::ReflectFirst {
            let _ = writeln!(
                out,
                "- planar mirrors ({}), drawn reflect-first (z-buffer only): the reflected world \
                 leaks outside the mirror wherever nothing real is drawn over it, and no mirror \
                 shows another; the trace shows the exact reflection (what the stencil \
                 algorithm draws).",
                scene.mirrors.len()
            );
        } else {
            let _ = writeln!(
                out,
                "- planar mirrors ({}): the stencil algorithm reflects the scene exactly (to \
                 mirror depth {}), as the trace does; differences there are the env-mapped \
                 objects seen in them.",
                scene.mirrors.len(),
                scene.settings.mirror_depth
            );
        }
    }
    if !any {
        let _ = writeln!(
            out,
            "- nothing is env-mapped here: remaining differences are rasterization (pixel \
             coverage at edges) and the trace's shadows if enabled."
        );
    }
    out
}
