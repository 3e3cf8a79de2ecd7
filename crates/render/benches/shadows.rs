//! What shadow maps cost the showroom at 1280x720: its frame without shadows, with its sun's
//! map (drawn once and reused, as every frame of the unchanging scene does), and the
//! drawing of the map alone, which a frame pays when the map must be drawn again (a
//! camera-fitted map after the camera moved). The same for the sun replaced by a spot light
//! and by a point light (a cube of six maps), at the same place and colour.
//!
//! `cargo bench -p render --bench shadows`; compare within one run.

use criterion::{Criterion, criterion_group, criterion_main};
use render::{FrameOptions, Renderer};
use scene::{Attenuation, Light, Scene};

/// The showroom with its shadowed light (the sun) replaced by `kind`'s light.
fn showroom(kind: &str) -> Scene {
    let mut s = scene::default_scene();
    let Light::Directional { direction, color } = s.lights[0] else {
        panic!("the showroom's first light is its sun");
    };
    // Where a light would stand to shine the sun's way on the objects: 6 units up the sun's
    // direction from the middle of the floor.
    let position = direction * 6.0;
    s.lights[0] = match kind {
        "directional" => s.lights[0].clone(),
        "spot" => Light::Spot {
            position,
            axis: -direction,
            color,
            attenuation: Attenuation::default(),
            cos_inner: 30f32.to_radians().cos(),
            cos_outer: 40f32.to_radians().cos(),
        },
        "point" => Light::Point {
            position,
            color,
            attenuation: Attenuation::default(),
        },
        _ => unreachable!(),
    };
    s
}

fn frames(c: &mut Criterion) {
    budget::keep_freed_memory();
    let mut g = c.benchmark_group("showroom 1280x720");
    g.sample_size(20);
    let (with, without) = (
        FrameOptions {
            shadows: Some(true),
            ..FrameOptions::default()
        },
        FrameOptions {
            shadows: Some(false),
            ..FrameOptions::default()
        },
    );
    for kind in ["directional", "spot", "point"] {
        let s = showroom(kind);
        let renderer = Renderer::new(&s).expect("renderer");
        let mut fb = with.framebuffer(&s.settings, 1280, 720).expect("fb");
        // The first frame captures the probe (once) and draws the map.
        renderer.render(&mut fb, &s.camera, &with).expect("frame");
        if kind == "directional" {
            g.bench_function("no shadows", |b| {
                b.iter(|| {
                    renderer
                        .render(&mut fb, &s.camera, &without)
                        .expect("frame")
                })
            });
        }
        g.bench_function(format!("{kind}: frame, map reused"), |b| {
            b.iter(|| renderer.render(&mut fb, &s.camera, &with).expect("frame"))
        });
        g.bench_function(format!("{kind}: drawing the map"), |b| {
            b.iter(|| {
                renderer
                    .draw_shadow_maps(None, &mut render::mirrors::PassLog::none())
                    .expect("maps")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
