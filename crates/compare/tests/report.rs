//! The per-surface report on images whose differences are known exactly: the traced census
//! says which pixel is which surface, the images are made to differ by a known amount there.

use std::path::Path;

use compare::{ErrorMap, SurfaceReport, Technique};
use image::{Rgb, RgbImage};
use trace::{Surface, Tracer};

const W: u32 = 64;
const H: u32 = 48;

/// A chrome sphere with a red box beside it (+x), a glass ball behind the camera (not
/// visible, but reflected) and one planar mirror out of view.
fn scene() -> scene::Scene {
    under_the_sky(
        r#"
        [camera]
        eye = [0, 0.6, 3.2]
        target = [0, 0, 0]
        fov_y = 45
        [[object]]
        name = "chrome"
        mesh = { primitive = "uv-sphere", segments = 64, rings = 32 }
        material = { type = "mirror" }
        [[object]]
        name = "red box"
        mesh = { primitive = "box", size = [0.8, 1.6, 1.6] }
        translate = [1.6, 0, 0]
        material = { type = "phong", color = [0.9, 0.1, 0.1] }
        [[object]]
        name = "hidden"
        mesh = { primitive = "uv-sphere", segments = 8, rings = 4 }
        translate = [0, 0, 10]
        material = { type = "glass", ior = "glass" }
        [[mirror]]
        name = "back"
        quad = { center = [0, 0, 9], u = [1, 0, 0], v = [0, 1, 0] }
        "#,
    )
}

/// A scene of `toml` (camera, objects, mirrors) under the procedural sky and one
/// directional light.
fn under_the_sky(toml: &str) -> scene::Scene {
    let sky = r#"
        [environment]
        procedural = "sky"
        [[light]]
        type = "directional"
        direction = [-0.4, 1.0, 0.6]
        "#;
    scene::from_str(&format!("{sky}{toml}"), "test.toml", Path::new("."))
        .unwrap_or_else(|e| panic!("bad test scene: {e}"))
}

#[test]
fn rows_measure_each_surfaces_pixels_and_only_those() {
    let scene = scene();
    let census = Tracer::new(&scene).unwrap().census(&scene.camera, W, H);
    let sphere = census.mask(Surface::Object(0));
    let n_sphere = census.pixels(Surface::Object(0));
    assert!(n_sphere > 100, "the sphere covers {n_sphere} px");
    // The raster is off by 51 of 255 (0.2) in every channel on the sphere, exact elsewhere.
    let traced = RgbImage::from_pixel(W, H, Rgb([100, 100, 100]));
    let mut raster = traced.clone();
    for (i, p) in raster.pixels_mut().enumerate() {
        if sphere[i] {
            *p = Rgb([151, 151, 151]);
        }
    }
    let map = ErrorMap::of_rgb8(&raster, &traced).unwrap();
    let r = SurfaceReport::new(&scene, &census, &raster, &traced, &map, 0.05, 8).unwrap();

    let labels: Vec<&str> = r.surfaces.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(
        labels,
        [
            "chrome (chrome)",
            "red box (lit)",
            "hidden (glass)",
            "back (planar mirror)",
            "environment (background)"
        ]
    );
    let chrome = r.surfaces[0].metrics.expect("the sphere is visible");
    assert_eq!(chrome.pixels, n_sphere);
    // PSNR = 20 log10(1 / 0.2) = 13.979 dB; every pixel over 0.05.
    assert!((chrome.psnr - 20.0 * 5f64.log10()).abs() < 1e-9, "{chrome}");
    assert_eq!(chrome.over_threshold, 1.0);
    assert!((r.surfaces[0].mean_error - 0.2).abs() < 1e-6);
    // The box and the background are exact; the hidden ball and the mirror are not visible.
    let red = r.surfaces[1].metrics.expect("the box is visible");
    assert!(red.psnr.is_infinite() && red.max_abs == 0.0, "{red}");
    assert_eq!(red.pixels, census.pixels(Surface::Object(1)));
    assert_eq!(r.surfaces[2].metrics, None);
    assert_eq!(r.surfaces[3].metrics, None);
    let env = r.surfaces[4].metrics.expect("the sky is visible");
    assert!(env.psnr.is_infinite(), "{env}");
    // Every pixel is in exactly one visible row.
    let counted: usize = r
        .surfaces
        .iter()
        .filter_map(|s| s.metrics)
        .map(|m| m.pixels)
        .sum();
    assert_eq!(counted, (W * H) as usize);

    let table = r.table().to_string();
    assert!(table.contains("PSNR  13.98 dB"), "{table}");
    assert!(
        table.contains("hidden (glass)            not visible"),
        "{table}"
    );
    assert_eq!(table.lines().count(), 5);
}

#[test]
fn what_environment_mapping_misses_is_counted_from_the_trace() {
    let scene = scene();
    let census = Tracer::new(&scene).unwrap().census(&scene.camera, W, H);
    let img = RgbImage::new(W, H);
    let map = ErrorMap::of_rgb8(&img, &img).unwrap();
    let r = SurfaceReport::new(&scene, &census, &img, &img, &map, 0.05, 8).unwrap();

    // The chrome sphere and the glass ball are env-mapped; the box is not.
    assert_eq!(r.env_mapped.len(), 2);
    let chrome = &r.env_mapped[0];
    assert_eq!(chrome.name, "chrome");
    assert_eq!(chrome.technique, Technique::EnvMap);
    assert_eq!(chrome.pixels, census.pixels(Surface::Object(0)));
    // Its reflections meet the box (nearer than the environment), never itself (convex).
    let seen = census.seen_by(0);
    let box_rays = seen
        .iter()
        .find(|s| s.0 == Surface::Object(1))
        .map_or(0, |s| s.1);
    assert!(box_rays > 0, "{seen:?}");
    // And the glass ball behind the camera, which a mirror sphere also reflects.
    let expected: Vec<(String, u32)> = seen
        .iter()
        .filter(|s| s.0 != Surface::Environment)
        .map(|&(s, n)| match s {
            Surface::Object(1) => ("red box".to_string(), n),
            Surface::Object(2) => ("hidden".to_string(), n),
            other => panic!("the sphere should not reflect {other:?}"),
        })
        .collect();
    assert_eq!(chrome.nearer, expected);
    assert_eq!(chrome.nearer[0], ("red box".to_string(), box_rays));
    assert_eq!(chrome.rays, seen.iter().map(|s| s.1).sum::<u32>());
    let share = box_rays as f64 / chrome.rays as f64;
    let nearer: u32 = expected.iter().map(|s| s.1).sum();
    assert!((chrome.nearer_share() - nearer as f64 / chrome.rays as f64).abs() < 1e-12);
    assert!(share > 0.01 && share < 0.5, "{share}");
    assert_eq!((chrome.self_rays, chrome.self_share()), (0, 0.0));
    let hidden = &r.env_mapped[1];
    assert_eq!(hidden.technique, Technique::Glass { single: true });
    assert_eq!((hidden.pixels, hidden.rays), (0, 0));
    let mirrors = r.mirrors.expect("one mirror");
    assert_eq!((mirrors.count, mirrors.depth), (1, 3));

    let text = r.misses().to_string();
    assert!(
        text.contains(&format!(
            "something nearer than the environment: red box {:.1}%,",
            100.0 * share
        )),
        "{text}"
    );
    assert!(
        text.contains("- hidden: not visible from this camera."),
        "{text}"
    );
    assert!(
        text.contains("- planar mirrors (1): the stencil algorithm"),
        "{text}"
    );
    assert!(!text.contains("nothing is env-mapped"), "{text}");
}

/// A glass ball and a chrome sphere on a lit floor, both visible.
fn glass_and_chrome() -> scene::Scene {
    under_the_sky(
        r#"
        [camera]
        eye = [0, 1.2, 4]
        target = [0, 0.4, 0]
        fov_y = 45
        [[object]]
        name = "floor"
        mesh = { primitive = "plane", size = [8, 8] }
        material = { type = "phong", color = [0.6, 0.6, 0.6] }
        [[object]]
        name = "ball"
        mesh = { primitive = "uv-sphere", segments = 32, rings = 16 }
        translate = [-0.7, 0.5, 0]
        scale = 0.5
        material = { type = "glass", ior = "glass" }
        [[object]]
        name = "chrome"
        mesh = { primitive = "uv-sphere", segments = 32, rings = 16 }
        translate = [0.7, 0.5, 0]
        scale = 0.5
        material = { type = "mirror" }
        "#,
    )
}

#[test]
fn what_the_trace_is_said_to_show_follows_its_max_depth() {
    let scene = glass_and_chrome();
    let census = Tracer::new(&scene).unwrap().census(&scene.camera, W, H);
    let img = RgbImage::new(W, H);
    let map = ErrorMap::of_rgb8(&img, &img).unwrap();
    let misses = |depth: u32| {
        SurfaceReport::new(&scene, &census, &img, &img, &map, 0.05, depth)
            .unwrap()
            .misses()
            .to_string()
    };
    // Both see the floor: the census counts it whatever the depth.
    let r = SurfaceReport::new(&scene, &census, &img, &img, &map, 0.05, 0).unwrap();
    let [ball, chrome] = [&r.env_mapped[0], &r.env_mapped[1]];
    assert!(ball.pixels > 50 && chrome.pixels > 50, "{r:?}");
    assert!(
        ball.nearer_share() > 0.05 && chrome.nearer_share() > 0.05,
        "{r:?}"
    );
    let chrome_near = format!("{:.1}% of its pixels", 100.0 * chrome.nearer_share());
    let ball_near = format!("{:.1}% of its pixels", 100.0 * ball.nearer_share());

    // Depth 0: the trace env-maps too; nothing says it refracts out or shows what is nearer.
    let zero = misses(0);
    assert!(!zero.contains("refracts in and out"), "{zero}");
    assert!(!zero.contains("In the trace"), "{zero}");
    assert!(zero.contains("as the trace does at max depth 0"), "{zero}");
    assert!(
        zero.contains(&format!("{chrome_near} would reflect something nearer")),
        "{zero}"
    );
    assert!(
        zero.contains(&format!(
            "{ball_near} would show through it something nearer"
        )),
        "{zero}"
    );
    // Depth 1: chrome's reflection reaches the floor; through glass the trace refracts in
    // and out, but the ray out is past the depth.
    let one = misses(1);
    assert!(one.contains("refracts in and out"), "{one}");
    assert!(
        one.contains(&format!(
            "In the trace {chrome_near} reflect something nearer"
        )),
        "{one}"
    );
    assert!(
        one.contains(&format!("{ball_near} would show through it")),
        "{one}"
    );
    // The scene's own depth (8): all of it.
    let full = misses(scene.settings.trace_depth);
    assert!(full.contains("refracts in and out"), "{full}");
    assert!(!full.contains("would"), "{full}");
    assert!(
        full.contains(&format!(
            "In the trace {ball_near} show through it something nearer"
        )),
        "{full}"
    );
}

/// A rough gold sphere (pbr) beside a lit box under the sky.
fn pbr_scene() -> scene::Scene {
    under_the_sky(
        r#"
        [camera]
        eye = [0, 0.4, 3.4]
        target = [0, 0, 0]
        fov_y = 45
        [[object]]
        name = "gold"
        mesh = { primitive = "uv-sphere", segments = 64, rings = 32 }
        material = { type = "pbr", base_color = [1, 0.8, 0.4], metallic = 1, roughness = 0.35 }
        [[object]]
        name = "box"
        mesh = { primitive = "box", size = [0.6, 0.6, 0.6] }
        translate = [1.3, 0, 0]
        material = { type = "phong", color = [0.2, 0.4, 0.9] }
        "#,
    )
}

/// The pbr rows measure each pbr object's pixels (a known error there: the exact PSNR) and
/// name its factors; other objects have none.
#[test]
fn pbr_rows_measure_the_pbr_objects_pixels() {
    let pbr = pbr_scene();
    let census = Tracer::new(&pbr).unwrap().census(&pbr.camera, W, H);
    let gold = census.mask(Surface::Object(0));
    let traced = RgbImage::from_pixel(W, H, Rgb([100, 100, 100]));
    let mut raster = traced.clone();
    for (i, p) in raster.pixels_mut().enumerate() {
        if gold[i] {
            *p = Rgb([151, 151, 151]);
        }
    }
    let map = ErrorMap::of_rgb8(&raster, &traced).unwrap();
    let r = SurfaceReport::new(&pbr, &census, &raster, &traced, &map, 0.05, 8)
        .unwrap()
        .with_trace_spp(512);
    assert_eq!(r.pbr.len(), 1);
    let row = &r.pbr[0];
    assert_eq!(
        (row.name.as_str(), row.roughness, row.metallic),
        ("gold", 0.35, 1.0)
    );
    let m = row.metrics.expect("the sphere is visible");
    assert_eq!(m.pixels, census.pixels(Surface::Object(0)));
    assert!((m.psnr - 20.0 * 5f64.log10()).abs() < 1e-9, "{m}");
    let text = r.split_sum().to_string();
    assert!(
        text.contains("gold  roughness 0.35, metallic 1.00")
            && text.contains("PSNR 13.98 dB")
            && text.contains("split-sum approximation costs")
            && text.contains("512 samples per pixel centre.")
            && !text.contains("too few"),
        "{text}"
    );
    assert_eq!(r.surfaces[0].label, "gold (pbr)");
    // No pbr object, no section.
    let plain = scene();
    let census = Tracer::new(&plain).unwrap().census(&plain.camera, W, H);
    let img = RgbImage::new(W, H);
    let map = ErrorMap::of_rgb8(&img, &img).unwrap();
    let r = SurfaceReport::new(&plain, &census, &img, &img, &map, 0.05, 8).unwrap();
    assert!(r.pbr.is_empty() && r.split_sum().to_string().is_empty());
}

/// The report on two traces of the pbr scene (the raster does not shade pbr yet): a trace
/// at few samples against one at many measures the Monte Carlo noise on the sphere, whose
/// variance falls as 1/spp, so 8 times the samples gain about 9 dB (10 log10 8; asserted
/// over 6 dB, measured 25.7 → 34.9 dB).
#[test]
fn pbr_rows_on_two_traces_measure_the_monte_carlo_noise() {
    let scene = pbr_scene();
    let tracer = Tracer::new(&scene).unwrap();
    let census = tracer.census(&scene.camera, W, H);
    let trace = |spp| {
        let options = trace::TraceOptions {
            spp,
            jitter: false,
            ..Default::default()
        };
        let t = tracer
            .render(&scene.camera, W, H, &options, &trace::progress::NoProgress)
            .unwrap();
        compare::srgb8(&t.image)
    };
    let reference = trace(1024);
    let psnr = |spp| {
        let img = trace(spp);
        let map = ErrorMap::of_rgb8(&img, &reference).unwrap();
        let r = SurfaceReport::new(&scene, &census, &img, &reference, &map, 0.05, 8)
            .unwrap()
            .with_trace_spp(spp);
        let box_row = r.surfaces[1].metrics.expect("the box is visible");
        // The lit box is no Monte Carlo estimate: the same at any count, but for the
        // rounding of the mean.
        assert!(box_row.psnr > 50.0, "{box_row}");
        r.pbr[0].metrics.expect("visible").psnr
    };
    let (low, high) = (psnr(4), psnr(32));
    eprintln!("pbr sphere: 4 spp {low:.2} dB, 32 spp {high:.2} dB against 1024 spp");
    assert!(high - low > 6.0, "4 spp {low} dB, 32 spp {high} dB");
}
