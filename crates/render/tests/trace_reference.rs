//! The rasterizer against the ray-traced reference: where environment mapping is exact they
//! must agree; where it is not (a box next to a chrome sphere) the comparison must show it, on
//! the side of the sphere that faces the box. (Here rather than in the tracer's tests, so
//! that the tracer does not depend on what it checks.)

use crate::common;

use compare::{ErrorMap, Metrics};
use trace::progress::NoProgress;
use trace::{Surface, TraceOptions};

const W: u32 = 160;
const H: u32 = 120;

/// The benchmark's env-sphere view (docs/bench-scenes.md scenes a–c) with a chrome UV sphere of
/// `segments` × `segments / 2` at the origin, under `environment`, plus `extra` objects.
fn chrome_scene(segments: u32, environment: &str, extra: &str) -> scene::Scene {
    common::scene(
        &include_str!("../../trace/tests/data/chrome-sphere.toml")
            .replace("SEGMENTS", &segments.to_string())
            .replace("RINGS", &(segments / 2).to_string())
            .replace("ENVIRONMENT", environment)
            .replace("EXTRA", extra),
    )
}

#[test]
fn rasterized_and_traced_diffuse_scenes_agree() {
    // Lit boxes, a ball and a checker floor under the sky: no env mapping at all, so the two
    // differ only where rasterization does. Both sample pixel centres, but the rasterizer
    // snaps vertices to 1/256 px and breaks edge ties by the top-left rule, so a centre within
    // a hair of an edge (a silhouette, or a checker edge through the pixel) may land on the
    // other side; and the interpolated attributes round differently (screen-space
    // perspective-correct interpolation against ray barycentrics). Today no pixel is off by
    // more than 0.0039 and the images agree to 82.7 dB; any shading difference (a wrong
    // light, normal or checker) is far more.
    let scene = common::scene(include_str!("data/lit-boxes.toml"));
    let raster = common::rasterize(&scene, W, H);
    let traced = common::trace(&scene, W, H);
    common::dump("diffuse_raster.png", &raster);
    common::dump("diffuse_trace.png", &traced);
    let m = Metrics::of_linear(&raster, &traced, 0.05).unwrap();
    println!("diffuse scene, raster vs trace: {m}");
    // measured 82.72 dB; 81 dB allows 1.49x the squared error of today's render
    assert!(m.psnr >= 81.0, "{m}");
    // measured 0 of 19 200 pixels over 0.05; the bound allows none
    assert!(m.over_threshold == 0.0, "{m}");
}

#[test]
fn rasterized_env_mapped_chrome_matches_the_trace_under_an_environment_at_infinity() {
    // The chrome sphere alone: nothing near it to reflect, the environment truly at
    // infinity, so env mapping is exact and only the sampling differs. The environment is
    // the benchmark's checker, evaluated analytically (no bake), with its sharp cell edges:
    // the worst case for small differences in R. Compared over the whole image (the sky is
    // the same lookup in both, so it adds agreement but no slack that could hide a sphere
    // error: over the sphere alone the PSNR is asserted too).
    let scene = chrome_scene(256, r#"procedural = "bench-checker""#, "");
    let raster = common::rasterize(&scene, W, H);
    let traced = common::trace(&scene, W, H);
    common::dump("chrome_raster.png", &raster);
    common::dump("chrome_trace.png", &traced);
    let m = Metrics::of_linear(&raster, &traced, 0.05).unwrap();
    println!("chrome sphere alone, raster vs trace: {m}");
    // measured 81.11 dB; 79.5 dB allows 1.45x the squared error of today's render
    assert!(m.psnr >= 79.5, "{m}");
    let census = common::tracer(&scene).census(&scene.camera, W, H);
    let mask = census.mask(Surface::Object(0));
    let s = Metrics::of_linear_masked(&raster, &traced, &mask, 0.05).unwrap();
    println!("  over the sphere: {s}");
    // measured 76.65 dB; 75 dB allows 1.46x the squared error of today's render
    assert!(s.psnr >= 75.0, "{s}");
}

#[test]
fn a_box_beside_the_sphere_shows_in_the_traced_reflection_but_not_in_the_env_map() {
    // A red box just right of the chrome sphere (+x). The trace reflects it on the sphere's
    // right half (normals toward +x, at about 45° from the view); the env map cannot.
    let boxed = r#"
        [[object]]
        name = "red box"
        mesh = { primitive = "box", size = [0.8, 1.6, 1.6] }
        translate = [1.6, 0, 0]
        material = { type = "phong", color = [0.9, 0.1, 0.1], ambient = 0.3 }
    "#;
    let scene = chrome_scene(128, r#"procedural = "sky""#, boxed);
    let raster = common::rasterize(&scene, W, H);
    let tracer = common::tracer(&scene);
    let traced = tracer
        .render(&scene.camera, W, H, &TraceOptions::default(), &NoProgress)
        .unwrap()
        .image;
    let map = ErrorMap::of_linear(&raster, &traced).unwrap();
    common::dump("box_raster.png", &raster);
    common::dump("box_trace.png", &traced);
    common::dump(
        "box_diff.png",
        &envmap::io::u8_linear_to_f32(&map.heatmap(0.25)),
    );
    let census = tracer.census(&scene.camera, W, H);
    let sphere = census.mask(Surface::Object(0));
    // The sphere's centre projects to the image centre column: split its pixels there.
    let half = |right: bool| -> Vec<bool> {
        sphere
            .iter()
            .enumerate()
            .map(|(i, &s)| s && (((i as u32 % W) as f32 + 0.5 > W as f32 / 2.0) == right))
            .collect()
    };
    let (near, far) = (half(true), half(false));
    let near_over = map.share_over(0.05, Some(&near)).unwrap();
    let far_over = map.share_over(0.05, Some(&far)).unwrap();
    let near_mean = map.mean(Some(&near)).unwrap();
    let far_mean = map.mean(Some(&far)).unwrap();
    println!(
        "box beside the sphere: near half {:.1}% over 0.05 (mean {near_mean:.4}), far half \
         {:.1}% (mean {far_mean:.4})",
        100.0 * near_over,
        100.0 * far_over
    );
    assert!(
        near_over > 0.10,
        "the box should show in the near half: {near_over}"
    );
    // measured 0.0 %; 0.1 % allows about 3 of the far half's 3 400 pixels over 0.05
    assert!(far_over < 0.001, "the far half should agree: {far_over}");
    assert!(near_mean > 10.0 * far_mean.max(1e-3));
    // The census says why: part of the sphere's reflection is the box.
    let seen = census.seen_by(0);
    assert!(
        seen.iter().any(|&(s, n)| s == Surface::Object(1) && n > 50),
        "{seen:?}"
    );
    // And the error is red: where the trace shows the box, it is redder than the raster.
    let (mut redder, mut n) = (0, 0);
    for (i, &m) in near.iter().enumerate() {
        if m && map.errors()[i] > 0.05 {
            n += 1;
            let (r, t) = (raster.as_raw(), traced.as_raw());
            let red = |img: &[f32]| img[3 * i] - 0.5 * (img[3 * i + 1] + img[3 * i + 2]);
            if red(t) > red(r) {
                redder += 1;
            }
        }
    }
    assert!(
        redder * 10 >= n * 9,
        "{redder} of {n} differing pixels are redder in the trace"
    );
    // At depth 0 the tracer is environment mapping, and agrees with the raster again.
    let env_only = tracer
        .render(
            &scene.camera,
            W,
            H,
            &TraceOptions {
                max_depth: Some(0),
                ..TraceOptions::default()
            },
            &NoProgress,
        )
        .unwrap()
        .image;
    let m = Metrics::of_linear_masked(&raster, &env_only, &sphere, 0.05).unwrap();
    println!("  trace at depth 0 vs raster over the sphere: {m}");
    // measured 69.10 dB; 67.5 dB allows 1.45x the squared error of today's render
    assert!(m.psnr >= 67.5, "{m}");
}
