//! `speculum compare`: rasterize and ray-trace the same scene, write both, their heatmap and
//! a report of what environment mapping gets wrong in it, measured (by the compare crate's
//! [`SurfaceReport`]; this prints it).

use crate::out::{out, outln};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use compare::{DEFAULT_HEATMAP_SCALE, DEFAULT_THRESHOLD, ErrorMap, Metrics, SurfaceReport};
use envmap::Progress;
use render::Renderer;
use scene::Scene;
use trace::{TraceOptions, Tracer};

use crate::common::{Size, check_outputs, duration, ensure_dir, load_scene};
use crate::flags::RenderFlags;
use crate::progress::{Bar, Units};

/// Arguments of `speculum compare`.
#[derive(clap::Args)]
#[command(
    after_help = "The technique flags choose the rasterizer's technique; those that \
describe the world (--ior, --mirror-depth) change both pictures. The tracer samples the finest \
level of the environment bilinearly, so with mip levels (image environments) small bright \
features differ a little by --envmap-filter alone. --exposure and --tonemap (else the scene's \
[settings]) apply to both pictures alike before they are compared: the numbers are of what the \
PNGs show."
)]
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
    /// Monte Carlo samples the trace takes per pixel, all through the pixel centre (so the
    /// comparison stays pixel for pixel): physically based (`pbr`) surfaces need 256 or
    /// more; other surfaces are exact at 1. With `--msaa N` the trace sends them through
    /// the rasterizer's N sample positions in turn (at least N, rounded up to a multiple of
    /// N), so the two are compared sample for sample.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub spp: u32,
    /// A pixel counts as different when a channel is off by more than this (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_THRESHOLD, value_name = "T")]
    pub threshold: f64,
    /// The error shown at the top of the heatmap's colour scale (sRGB, 0-1).
    #[arg(long, default_value_t = DEFAULT_HEATMAP_SCALE, value_name = "E")]
    pub scale: f32,
    /// The old name of `--envmap-filter` (`--filter` is convert's resampling).
    #[arg(long = "filter", hide = true, value_parser = crate::flags::renamed(
        "--envmap-filter (the environment lookup; --filter is convert's resampling)"))]
    pub old_filter: Option<String>,
    #[command(flatten)]
    pub cache: crate::ibl_prep::CacheArgs,
    #[command(flatten)]
    pub flags: RenderFlags,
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
    let mut scene = load_scene(args.scene.as_deref())?;
    args.flags.technique.apply_to_scene(&mut scene);
    let size = match args.size {
        Some(s) => s,
        None => default_size(&scene)?,
    };
    let dir = ensure_dir(&args.output)?;
    let paths = [
        dir.join("raster.png"),
        dir.join("trace.png"),
        dir.join("diff.png"),
    ];
    let report_path = dir.join("report.txt");
    check_outputs(&[paths.to_vec(), vec![report_path.clone()]].concat())?;

    // Both pictures are point-sampled at the pixel centres: every sample of the trace goes
    // through the centre (Monte Carlo samples, no antialiasing), so the comparison is pixel
    // for pixel.
    let quiet = args.flags.quiet.quiet;
    let frame = args.flags.technique.frame_options();
    // Both run one after the other: each is checked on its own.
    render::memory::check(&scene, size.width, size.height, &frame, Default::default())?;
    trace::memory::check(&scene, size.width, size.height)?;
    let bar = Bar::spinner(quiet, "tracing", Units::Counted("rows"), "rasterizing");
    let t = Instant::now();
    let renderer = Renderer::new(&scene)?;
    bar.suspend(|| crate::common::warn_clamped(renderer.clamped_inputs()));
    crate::ibl_prep::prepare_ibl(&renderer, &args.cache, quiet, Some(&bar))?;
    let mut fb = frame.framebuffer(&scene.settings, size.width, size.height)?;
    renderer.render(&mut fb, &scene.camera, &frame)?;
    let raster = render::color_image(&fb);
    let raster_time = t.elapsed();

    let t = Instant::now();
    let tracer = Tracer::new(&scene)?;
    // Multisampled, the trace goes through the same sample positions, each as often.
    let samples = frame.samples(&scene.settings);
    let n = samples.count();
    let spp = args.spp.max(n).div_ceil(n) * n;
    let options = TraceOptions {
        spp,
        jitter: false,
        positions: (n > 1).then_some(samples),
        max_depth: args.max_depth,
        ..TraceOptions::default()
    };
    let has_pbr = scene
        .objects
        .iter()
        .any(|o| matches!(o.material, scene::Material::Pbr(_)));
    if has_pbr && spp < 256 && !quiet {
        bar.suspend(|| {
            crate::out::errln!(
                "note: the physically based surfaces are traced by Monte Carlo: at {} sample{} \
                 per pixel their noise is in the figures; use --spp 256 or more",
                spp,
                if spp == 1 { "" } else { "s" }
            )
        });
    }
    let traced = tracer.render(&scene.camera, size.width, size.height, &options, &bar)?;
    let trace_time = t.elapsed();
    bar.phase("measuring");
    let census = tracer.census(&scene.camera, size.width, size.height);

    // Both pictures through the same exposure and tone mapper, then measured as 8-bit sRGB
    // (the compare crate's one convention: what the PNGs hold).
    let look = args.flags.look.look(&scene);
    let ev = look.exposure;
    let (r8, t8) = (
        envmap::io::encode_srgb8_look(&raster, look),
        envmap::io::encode_srgb8_look(&traced.image, look),
    );
    let whole = Metrics::of_rgb8(&r8, &t8, args.threshold)?;
    let map = ErrorMap::of_rgb8(&r8, &t8)?;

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
        "size {size}; raster: {} environment lookups, {}; trace: {} sample{} per pixel {}, \
         max depth {}, mirror depth {}, shadows {}; tone map {}{}",
        args.flags
            .technique
            .envmap_filter
            .unwrap_or(envmap::Filter::Trilinear),
        if n == 1 {
            "1 sample per pixel".to_string()
        } else {
            format!("{n}x MSAA")
        },
        spp,
        if spp == 1 { "" } else { "s" },
        if n == 1 {
            "centre".to_string()
        } else {
            format!("through the rasterizer's {n} sample positions")
        },
        args.max_depth.unwrap_or(settings.trace_depth),
        settings.mirror_depth,
        if settings.shadows { "on" } else { "off" },
        look.tone_map,
        if ev == 0.0 {
            String::new()
        } else {
            format!("; exposure {ev:+} EV")
        }
    )?;
    if let Some(ior) = args.flags.technique.ior {
        writeln!(
            report,
            "every glass material given index of refraction {} ({}), in both pictures",
            ior.value, ior.name
        )?;
    }
    writeln!(
        report,
        "timings: raster {:.1} ms; trace {} ({:.2} M rays, BVH over {} triangles built \
         in {:.1} ms)",
        raster_time.as_secs_f64() * 1e3,
        duration(trace_time),
        traced.rays as f64 / 1e6,
        tracer.scene().triangle_count(),
        tracer.build_time().as_secs_f64() * 1e3
    )?;
    writeln!(report)?;
    writeln!(
        report,
        "Whole image (sRGB 8-bit values in 0-1, as the PNGs hold, after the tone map):"
    )?;
    report.push_str(&super::diff::describe(&whole));
    writeln!(report)?;
    writeln!(
        report,
        "Per surface (the pixels whose centre sees it first in the trace):"
    )?;
    let surfaces = SurfaceReport::new(
        &scene,
        &census,
        &r8,
        &t8,
        &map,
        args.threshold,
        args.max_depth.unwrap_or(settings.trace_depth),
    )?
    .with_trace_spp(spp);
    write!(report, "{}", surfaces.table())?;
    writeln!(report)?;
    if !surfaces.pbr.is_empty() {
        writeln!(
            report,
            "Physically based surfaces (split-sum raster against the trace):"
        )?;
        write!(report, "{}", surfaces.split_sum())?;
        writeln!(report)?;
    }
    writeln!(report, "What environment mapping misses here:")?;
    write!(report, "{}", surfaces.misses())?;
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
    // The four files all or none: a failure leaves an earlier comparison's files as they were.
    let mut set = envmap::io::FileSet::new();
    for (path, img) in paths.iter().zip([&r8, &t8, &map.heatmap(args.scale)]) {
        set.add_bytes(path, &envmap::io::encode_rgb8(path, img)?)?;
    }
    set.add_bytes(&report_path, report.as_bytes())
        .with_context(|| format!("cannot write {}", report_path.display()))?;
    set.commit()?;
    bar.finish();
    if quiet {
        return Ok(());
    }
    out!("{report}")?;
    outln!("wrote {}", dir.display())?;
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
