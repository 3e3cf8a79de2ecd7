//! Helpers of the render tests: scenes from text, rendering and tracing, image metrics (the
//! compare crate's, on the pixels of a mask).
#![allow(dead_code)]

use std::path::Path;

use glam::{Vec2, Vec3};
use image::Rgb32FImage;
use render::{FrameOptions, Renderer};

/// A scene from TOML text, paths relative to the repository root.
pub fn scene(text: &str) -> scene::Scene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    scene::from_str(text, "test.toml", &root).unwrap()
}

/// Renders `scene` at `w x h` with `options` to a linear image.
pub fn render(scene: &scene::Scene, w: u32, h: u32, options: &FrameOptions) -> Rgb32FImage {
    let renderer = Renderer::new(scene).unwrap();
    let mut fb = options.framebuffer(&scene.settings, w, h).unwrap();
    renderer.render(&mut fb, &scene.camera, options).unwrap();
    render::color_image(&fb)
}

/// Rasterizes a scene at `w` × `h` with bilinear environment lookups (the tracer samples
/// the finest level bilinearly).
pub fn rasterize(scene: &scene::Scene, w: u32, h: u32) -> Rgb32FImage {
    let options = FrameOptions {
        filter: Some(envmap::Filter::Bilinear),
        ..FrameOptions::default()
    };
    render(scene, w, h, &options)
}

/// The ray tracer for `scene`.
pub fn tracer(scene: &scene::Scene) -> trace::Tracer {
    trace::Tracer::new(scene).expect("tracer")
}

/// Traces a scene at `w` × `h` with default options (one sample at each pixel centre).
pub fn trace(scene: &scene::Scene, w: u32, h: u32) -> Rgb32FImage {
    tracer(scene)
        .render(
            &scene.camera,
            w,
            h,
            &trace::TraceOptions::default(),
            &trace::progress::NoProgress,
        )
        .expect("trace")
        .image
}

/// Writes an image to the folder SPECULUM_TEST_IMAGES names, when it is set, for looking at.
pub fn dump(name: &str, img: &Rgb32FImage) {
    compare::save_for_inspection(name, img);
}

/// The unit ray from the eye through the centre of pixel `(x, y)`.
pub fn pixel_ray(camera: &scene::Camera, w: u32, h: u32, x: u32, y: u32) -> Vec3 {
    let inv = camera.view_projection(w as f32 / h as f32).inverse();
    let ndc = Vec2::new(
        2.0 * (x as f32 + 0.5) / w as f32 - 1.0,
        1.0 - 2.0 * (y as f32 + 0.5) / h as f32,
    );
    (inv.project_point3(ndc.extend(1.0)) - camera.eye).normalize()
}

/// Where the ray from `o` along unit `d` first meets the sphere `(c, r)`.
pub fn hit_sphere(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<Vec3> {
    let oc = o - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    (disc >= 0.0).then(|| o + d * (-b - disc.sqrt()))
}

/// The channels of `a` and `b` at the pixels where `mask` is true, in pixel order.
fn masked(
    a: &Rgb32FImage,
    b: &Rgb32FImage,
    mask: &dyn Fn(u32, u32) -> bool,
) -> (Vec<f32>, Vec<f32>) {
    let (mut va, mut vb) = (Vec::new(), Vec::new());
    for (x, y, pa) in a.enumerate_pixels() {
        if mask(x, y) {
            va.extend_from_slice(&pa.0);
            vb.extend_from_slice(&b.get_pixel(x, y).0);
        }
    }
    (va, vb)
}

/// PSNR (dB, peak 1) between two linear images over the pixels where `mask` is true
/// ([`compare::psnr`] on their linear values).
pub fn psnr(a: &Rgb32FImage, b: &Rgb32FImage, mask: &dyn Fn(u32, u32) -> bool) -> f64 {
    let (va, vb) = masked(a, b, mask);
    assert!(!va.is_empty(), "empty mask");
    compare::psnr(&va, &vb, 1.0)
}

/// Largest channel difference over the pixels where `mask` is true ([`compare::max_abs`]).
pub fn max_error(a: &Rgb32FImage, b: &Rgb32FImage, mask: &dyn Fn(u32, u32) -> bool) -> f32 {
    let (va, vb) = masked(a, b, mask);
    compare::max_abs(&va, &vb) as f32
}
