//! What reflection probes cost: a box-projected lookup against the plain one (the envsphere
//! benchmark scene with a probe added, `scenes/bench/envsphere-probe.toml`), and a probe's
//! capture at 256² against six 256² renders of the same views.
//!
//! `cargo bench -p render --bench probes`; compare the pairs within one run.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use render::{FACE_VIEWS, FrameOptions, Renderer};

fn load(name: &str) -> scene::Scene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    scene::load(root.join("scenes/bench").join(name)).expect("bench scene")
}

fn lookups(c: &mut Criterion) {
    budget::keep_freed_memory();
    let options = FrameOptions::default();
    let mut g = c.benchmark_group("envsphere 1920x1080");
    g.sample_size(20);
    // The plain scene; its probe looked up as if at infinity (the same cube map, the same
    // filtered lookups, no proxy); and box-projected.
    let at_infinity = {
        let mut s = load("envsphere-probe.toml");
        s.probes[0].proxy = None;
        s
    };
    for (name, s) in [
        ("envsphere", load("envsphere.toml")),
        ("envsphere-probe-at-infinity", at_infinity),
        ("envsphere-probe", load("envsphere-probe.toml")),
    ] {
        let renderer = Renderer::new(&s).expect("renderer");
        let mut fb = options.framebuffer(&s.settings, 1920, 1080).expect("fb");
        // The first frame captures the probe (once); what is timed is the lookups.
        renderer
            .render(&mut fb, &s.camera, &options)
            .expect("frame");
        g.bench_function(name, |b| {
            b.iter(|| {
                renderer
                    .render(&mut fb, &s.camera, &options)
                    .expect("frame")
            })
        });
    }
    g.finish();
}

fn capture(c: &mut Criterion) {
    budget::keep_freed_memory();
    let options = FrameOptions::default();
    // The showroom: its probe is captured among the floor, the objects and the mirror.
    let s = scene::default_scene();
    let renderer = Renderer::new(&s).expect("renderer");
    let k = renderer
        .probe_index("showroom")
        .expect("the showroom's probe");
    let at = s.probes[k].position;
    let hidden = s.hidden_from_probe(k);
    let mut g = c.benchmark_group("showroom probe at 256x256");
    g.sample_size(10);
    g.bench_function("capture", |b| {
        b.iter(|| {
            renderer
                .capture_probe(
                    k,
                    256,
                    &options,
                    false,
                    &mut render::mirrors::PassLog::none(),
                )
                .expect("capture")
        })
    });
    // The same views of the scene without the probe's users (what the capture leaves out)
    // and without the probe, rendered as frames.
    let mut plain = s.clone();
    plain.probes.clear();
    for &i in hidden.iter().rev() {
        plain.objects.remove(i);
    }
    let plain_renderer = Renderer::new(&plain).expect("renderer");
    g.bench_function("six renders", |b| {
        let mut fb = raster::Framebuffer::new(256, 256).expect("fb");
        b.iter(|| {
            for (forward, up) in FACE_VIEWS {
                let camera = scene::Camera {
                    eye: at,
                    target: at + forward,
                    up,
                    fov_y_degrees: 90.0,
                    near: (s.camera.near * 0.1).max(1e-4),
                    far: s.camera.far,
                    animation: None,
                };
                plain_renderer
                    .render(&mut fb, &camera, &options)
                    .expect("frame");
            }
        })
    });
    g.finish();
}

criterion_group!(benches, lookups, capture);
criterion_main!(benches);
