//! The tracer on the project's scene files and on bad input: it runs, is deterministic for
//! any number of threads, and never panics or writes NaN.

use crate::common;

use std::sync::Arc;

use glam::Vec3;
use trace::TraceOptions;
use trace::progress::{CountProgress, NoProgress};

fn scene_file(name: &str) -> scene::Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_two_facing_mirrors_trace_at_mirror_depth_4() {
    let mut scene = scene_file("mirrors2.toml");
    scene.settings.mirror_depth = 4;
    let tracer = common::tracer(&scene);
    let progress = CountProgress::default();
    let traced = tracer
        .render(&scene.camera, 160, 90, &TraceOptions::default(), &progress)
        .unwrap();
    common::dump("mirrors2_trace.png", &traced.image);
    assert!(traced.image.as_raw().iter().all(|v| v.is_finite()));
    let done = progress.done.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!(done, 90, "one progress step per row");
    // The mirror region is tinted: the corridor is visible (the picture is not flat).
    let raw = traced.image.as_raw();
    let (lo, hi) = raw.iter().fold((f32::INFINITY, 0.0f32), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    assert!(hi - lo > 0.3, "{lo}..{hi}");
}

#[test]
fn the_default_scene_traces_the_same_on_one_thread_and_on_many() {
    let scene = scene::default_scene();
    let tracer = common::tracer(&scene);
    let options = TraceOptions {
        spp: 2,
        ..TraceOptions::default()
    };
    let render = |threads| common::trace_on(threads, &tracer, &scene, (96, 54), &options);
    let one = render(1);
    let three = render(3);
    common::dump("default_trace.png", &one);
    assert!(one == three, "the image depends on the thread count");
}

#[test]
fn bad_input_is_refused_or_skipped_never_a_panic() {
    let mut scene = common::scene(
        r#"
        [[object]]
        mesh = { primitive = "uv-sphere", segments = 16, rings = 8 }
        material = { type = "glass" }
        "#,
    );
    // A mesh poisoned with NaN positions (the scene loader would refuse them; a program
    // building scenes might not): those triangles are dropped.
    let mut mesh = (*scene.objects[0].mesh).clone();
    for p in mesh.positions.iter_mut().step_by(7) {
        *p = Vec3::NAN;
    }
    scene.objects[0].mesh = Arc::new(mesh);
    // A singular transform: the object is traced as empty.
    let mut flat = scene.objects[0].clone();
    flat.transform = glam::Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0));
    scene.objects.push(flat);
    let tracer = common::tracer(&scene);
    assert!(tracer.scene().dropped > 0);
    let img = tracer
        .render(&scene.camera, 32, 24, &TraceOptions::default(), &NoProgress)
        .unwrap()
        .image;
    assert!(img.as_raw().iter().all(|v| v.is_finite()));
    let bad = |o: TraceOptions| tracer.render(&scene.camera, 8, 8, &o, &NoProgress).is_err();
    assert!(bad(TraceOptions {
        spp: 0,
        ..TraceOptions::default()
    }));
    assert!(bad(TraceOptions {
        max_depth: Some(1000),
        ..TraceOptions::default()
    }));
    assert!(
        tracer
            .render(&scene.camera, 0, 8, &TraceOptions::default(), &NoProgress)
            .is_err()
    );
}
