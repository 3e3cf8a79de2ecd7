//! Helpers shared by the tracer's tests.
#![allow(dead_code)]

use std::path::Path;

use image::Rgb32FImage;
use scene::Scene;
use trace::{TraceOptions, Tracer, progress::NoProgress};

/// A scene from TOML text (paths relative to the crate).
pub fn scene(toml: &str) -> Scene {
    scene::from_str(toml, "test.toml", Path::new(env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("bad test scene: {e}"))
}

/// A tracer for `scene`.
pub fn tracer(scene: &Scene) -> Tracer {
    Tracer::new(scene).expect("tracer")
}

/// Traces a scene at `w` × `h` with default options.
pub fn trace(scene: &Scene, w: u32, h: u32) -> Rgb32FImage {
    trace_with(scene, w, h, &TraceOptions::default())
}

/// Traces with options.
pub fn trace_with(scene: &Scene, w: u32, h: u32, options: &TraceOptions) -> Rgb32FImage {
    tracer(scene)
        .render(&scene.camera, w, h, options, &NoProgress)
        .expect("render")
        .image
}

/// Traces `scene` at `w` × `h` with `options` on a pool of `threads` workers (for the
/// thread-count independence tests).
pub fn trace_on(
    threads: usize,
    tracer: &Tracer,
    scene: &Scene,
    (w, h): (u32, u32),
    options: &TraceOptions,
) -> Rgb32FImage {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            tracer
                .render(&scene.camera, w, h, options, &NoProgress)
                .unwrap()
                .image
        })
}

/// Writes an image to the temp folder when SPECULUM_TEST_IMAGES is set, for looking at.
pub fn dump(name: &str, img: &Rgb32FImage) {
    compare::save_for_inspection(name, img);
}
