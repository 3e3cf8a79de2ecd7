//! The stencil mirror algorithm against the ray tracer on the same scenes: one mirror, two
//! mirrors at an angle, and two facing mirrors four reflections deep.
//!
//! The tracer's planar mirrors do exactly what the stencil algorithm draws (the tint blend,
//! the opaque mirror at the recursion cut), and at `max_depth = 0` its chrome and glass read
//! the environment as environment mapping does, so the two may differ only by rasterization:
//! pixel centres on or next to an edge, where one covers and the other does not. Those
//! pixels are left out (any pixel whose traced 3x3 neighbourhood spans more than 0.02 in
//! some channel), and over the rest the images must agree to within 2 dB of what they measure
//! (86-96 dB, printed). Multisampled at 4x, each scene is compared with the trace through
//! the same four sample positions per pixel, over the whole image: the stencil algorithm per
//! sample must see what the four rays see, edges included.

use crate::common;

use common::scene;
use compare::Metrics;
use image::Rgb32FImage;
use trace::{TraceOptions, Tracer, progress::NoProgress};

const W: u32 = 320;
const H: u32 = 180;

fn trace(s: &scene::Scene, spp: u32) -> Rgb32FImage {
    let options = TraceOptions {
        max_depth: Some(0),
        spp,
        ..TraceOptions::default()
    };
    Tracer::new(s)
        .unwrap()
        .render(&s.camera, W, H, &options, &NoProgress)
        .unwrap()
        .image
}

/// Pixels away from edges: the traced image is smooth over their 3x3 neighbourhood.
fn away_from_edges(img: &Rgb32FImage) -> Vec<bool> {
    let (w, h) = img.dimensions();
    let mut mask = vec![false; (w * h) as usize];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let c = img.get_pixel(x, y);
            let smooth = (0..3).all(|k| {
                (-1i32..=1).all(|dy| {
                    (-1i32..=1).all(|dx| {
                        let n = img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32);
                        (n[k] - c[k]).abs() <= 0.02
                    })
                })
            });
            mask[(y * w + x) as usize] = smooth;
        }
    }
    mask
}

/// Mirror pixels whose traced colour came through at least one reflection are most of what
/// these scenes show; measure the agreement there and over the whole smooth image.
fn compare(name: &str, s: &scene::Scene) -> Metrics {
    // The tracer samples the environment as loaded; so does the rasterizer here, where the
    // mirrors are measured, not the projection a map file is held in by default.
    let mut s = s.clone();
    s.settings.projection = Some(scene::EnvProjection(None));
    let s = &s;
    let raster = common::rasterize(s, W, H);
    let traced = trace(s, 1);
    let mask = away_from_edges(&traced);
    let kept = mask.iter().filter(|&&m| m).count();
    assert!(
        kept > (W * H) as usize / 2,
        "{name}: only {kept} smooth pixels"
    );
    let m = Metrics::of_linear_masked(&raster, &traced, &mask, 0.05).unwrap();
    println!(
        "{name}: {:.1} dB over {kept} of {} pixels, max error {:.3}",
        m.psnr,
        W * H,
        m.max_abs
    );
    m
}

/// The scene rasterized at 4x against the trace through the same four positions per pixel,
/// over every pixel, with its checkers taken off (a checker's edge inside a pixel is shaded
/// once at 4x but seen by each ray: a difference of shading, not of the mirrors).
fn compare_4x(name: &str, s: &scene::Scene) -> Metrics {
    let mut s = s.clone();
    for o in &mut s.objects {
        if let scene::Material::Phong(p) = &mut o.material {
            p.checker = None;
        }
    }
    s.settings.projection = Some(scene::EnvProjection(None));
    s.settings.msaa = raster::SampleCount::X4;
    let raster = common::rasterize(&s, W, H);
    let traced = trace(&s, 4);
    let m = Metrics::of_linear(&raster, &traced, 0.05).unwrap();
    println!("{name} at 4x: {m}");
    m
}

#[test]
fn a_single_mirror_matches_the_tracer() {
    let s = scene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/mirror.toml"
    ))
    .unwrap();
    assert_eq!(s.mirrors.len(), 1);
    // measured 86.0 dB; 84 dB allows 1.58x the squared error of today's render
    assert!(compare("single mirror", &s).psnr >= 84.0);
    // measured 50.9 dB
    assert!(compare_4x("single mirror", &s).psnr >= 49.0);
}

#[test]
fn two_mirrors_at_an_angle_match_the_tracer() {
    let s = scene(
        r#"
        [camera]
        eye = [2.0, 1.6, 4.5]
        target = [-0.3, 0.8, -0.5]
        fov_y = 55
        [environment]
        procedural = "sky"
        [[light]]
        type = "directional"
        direction = [-0.4, 1.0, 0.6]
        [[object]]
        name = "floor"
        mesh = { primitive = "plane", size = [8, 8] }
        material = { type = "phong", checker = { size = 0.5 } }
        [[object]]
        name = "red box"
        mesh = { primitive = "box" }
        translate = [0.4, 0.5, 0.3]
        rotate = [0, 30, 0]
        material = { type = "phong", color = [0.85, 0.2, 0.15] }
        [[object]]
        name = "green box"
        mesh = { primitive = "box" }
        translate = [-0.8, 0.35, 1.2]
        scale = [0.7, 0.7, 0.7]
        material = { type = "phong", color = [0.2, 0.7, 0.25] }
        # Two upright mirrors meeting at 90 degrees behind the boxes: reflections of
        # reflections in the corner.
        [[mirror]]
        name = "left"
        quad = { center = [-2.0, 1.2, 0.0], u = [0.0, 0.0, -2.0], v = [0.0, 1.2, 0.0] }
        [[mirror]]
        name = "back"
        quad = { center = [0.0, 1.2, -2.0], u = [2.0, 0.0, 0.0], v = [0.0, 1.2, 0.0] }
        [settings]
        mirror_depth = 3
        "#,
    );
    // measured 93.9 dB with the multiplying tint (95.7 dB with the lecture's blend, whose
    // 0.2 of flat tint hid a fifth of each level's difference); 92 dB allows 1.55x the
    // squared error of today's render
    assert!(compare("two mirrors at 90°", &s).psnr >= 92.0);
    // measured 61.6 dB
    assert!(compare_4x("two mirrors at 90°", &s).psnr >= 60.0);
}

#[test]
fn two_facing_mirrors_four_deep_match_the_tracer() {
    let mut s = scene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/bench/mirrors2.toml"
    ))
    .unwrap();
    s.settings.mirror_depth = 4;
    // measured 96.0 dB; 94 dB allows 1.58x the squared error of today's render
    assert!(compare("facing mirrors, depth 4", &s).psnr >= 94.0);
    // measured 44.5 dB
    assert!(compare_4x("facing mirrors, depth 4", &s).psnr >= 43.0);
}
