//! Helpers of the render tests: scenes from text, rendering, image metrics.
#![allow(dead_code)]

use std::path::Path;

use glam::{Vec2, Vec3};
use image::Rgb32FImage;
use raster::Framebuffer;
use render::{FrameOptions, Renderer};

/// A scene from TOML text, paths relative to the repository root.
pub fn scene(text: &str) -> scene::Scene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    scene::from_str(text, "test.toml", &root).unwrap()
}

/// Renders `scene` at `w x h` with `options` to a linear image.
pub fn render(scene: &scene::Scene, w: u32, h: u32, options: &FrameOptions) -> Rgb32FImage {
    let renderer = Renderer::new(scene).unwrap();
    let mut fb = Framebuffer::new(w, h).unwrap();
    renderer.render(&mut fb, &scene.camera, options).unwrap();
    render::color_image(&fb)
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

/// PSNR (dB, peak 1) between two linear images over the pixels where `mask` is true.
pub fn psnr(a: &Rgb32FImage, b: &Rgb32FImage, mask: &dyn Fn(u32, u32) -> bool) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (x, y, pa) in a.enumerate_pixels() {
        if !mask(x, y) {
            continue;
        }
        let pb = b.get_pixel(x, y);
        for k in 0..3 {
            sum += f64::from(pa[k] - pb[k]).powi(2);
        }
        n += 3;
    }
    assert!(n > 0, "empty mask");
    10.0 * (n as f64 / sum.max(1e-30)).log10()
}

/// Largest channel difference over the pixels where `mask` is true.
pub fn max_error(a: &Rgb32FImage, b: &Rgb32FImage, mask: &dyn Fn(u32, u32) -> bool) -> f32 {
    let mut m = 0.0f32;
    for (x, y, pa) in a.enumerate_pixels() {
        if mask(x, y) {
            let pb = b.get_pixel(x, y);
            for k in 0..3 {
                m = m.max((pa[k] - pb[k]).abs());
            }
        }
    }
    m
}
