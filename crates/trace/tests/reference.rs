//! The tracer against analytic images. Its comparisons with the rasterizer live in the
//! render crate's tests (`trace_reference.rs`), so that the tracer builds without it.

use crate::common;

use std::sync::Arc;

use compare::Metrics;
use envmap::Environment;
use envmap::procedural::DirectionColor;
use glam::Vec3;
use image::Rgb32FImage;
use scene::optics;
use trace::intersect::{ray_sphere, sphere_normal};
use trace::progress::NoProgress;
use trace::{CameraRays, TraceOptions, Tracer};

const W: u32 = 160;
const H: u32 = 120;

/// The benchmark's env-sphere view (docs/bench-scenes.md scenes a–c) with a chrome UV sphere of
/// `segments` × `segments / 2` at the origin, under `environment`, plus `extra` objects.
fn chrome_scene(segments: u32, environment: &str, extra: &str) -> scene::Scene {
    common::scene(
        &include_str!("data/chrome-sphere.toml")
            .replace("SEGMENTS", &segments.to_string())
            .replace("RINGS", &(segments / 2).to_string())
            .replace("ENVIRONMENT", environment)
            .replace("EXTRA", extra),
    )
}

/// The exact image of a mirror sphere (centre 0, radius 1) under `env`: per pixel centre, the
/// analytic ray–sphere hit, the exact normal, `env(R)`; `env(d)` where the ray misses.
fn analytic_sphere(scene: &scene::Scene, env: &dyn Environment) -> Rgb32FImage {
    let rays = CameraRays::new(&scene.camera, W, H);
    Rgb32FImage::from_fn(W, H, |x, y| {
        let ray = rays.pixel_center(x, y);
        let c = match ray_sphere(&ray, Vec3::ZERO, 1.0) {
            Some(t) => {
                let p = ray.at(t);
                env.sample(optics::reflect(sphere_normal(Vec3::ZERO, p), -ray.dir))
            }
            None => env.sample(ray.dir),
        };
        image::Rgb(c.to_array())
    })
}

#[test]
fn a_mirror_sphere_under_an_environment_at_infinity_matches_its_analytic_image() {
    // The triangle mesh (128 × 64, the benchmark's) with interpolated normals against the
    // exact sphere: the mesh's silhouette is within 0.02 px of the circle and its normals
    // within a few thousandths of a radian, so the pictures agree closely on a smooth
    // environment.
    let scene = chrome_scene(128, r#"procedural = "sky""#, "");
    let tracer = Tracer::with_environment(&scene, Arc::new(DirectionColor));
    let traced = tracer
        .render(&scene.camera, W, H, &TraceOptions::default(), &NoProgress)
        .unwrap()
        .image;
    let exact = analytic_sphere(&scene, &DirectionColor);
    common::dump("analytic_trace.png", &traced);
    common::dump("analytic_exact.png", &exact);
    let m = Metrics::of_linear(&traced, &exact, 0.05).unwrap();
    println!("mirror sphere, mesh vs analytic: {m}");
    // measured 62.80 dB; 61 dB allows 1.51x the squared error of today's trace
    assert!(m.psnr >= 61.0, "{m}");
}
