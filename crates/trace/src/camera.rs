//! Camera rays that match the rasterizer pixel for pixel.
//!
//! The rasterizer projects with `view_proj = camera.view_projection(W / H)`, puts pixel
//! centres at +0.5 and row 0 at the top, and draws the sky along
//! `normalize(inverse(view_proj) · (ndc_x, ndc_y, 1, 1) − eye)` (docs/bench-scenes.md, "The sky").
//! A camera ray through the continuous pixel position (x, y) is that same direction, with
//! `ndc_x = 2x / W − 1`, `ndc_y = 1 − 2y / H`; it starts at the near plane and ends at the
//! far plane, as the rasterizer clips there.

use glam::{Mat4, Vec3, Vec4};
use scene::Camera;

use crate::ray::Ray;

/// Generates the rays of one camera at one image size.
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    eye: Vec3,
    inv_view_proj: Mat4,
    width: f32,
    height: f32,
}

impl CameraRays {
    /// The rays of `camera` for a `width` × `height` image.
    pub fn new(camera: &Camera, width: u32, height: u32) -> CameraRays {
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        CameraRays {
            eye: camera.eye,
            inv_view_proj: camera.view_projection(aspect).inverse(),
            width: width.max(1) as f32,
            height: height.max(1) as f32,
        }
    }

    /// The eye.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The ray through the continuous pixel position (x, y): pixel (i, j)'s centre is
    /// (i + 0.5, j + 0.5). Its range runs from the near plane to the far plane.
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let ndc_x = 2.0 * x / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * y / self.height;
        let unproject = |z: f32| {
            let p = self.inv_view_proj * Vec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        let far = unproject(1.0) - self.eye;
        let near = unproject(0.0) - self.eye;
        let ray = Ray::new(self.eye, far);
        let (t_min, t_max) = (near.length(), far.length());
        if t_min.is_finite() && t_max.is_finite() && t_min < t_max {
            ray.with_range(t_min, t_max)
        } else {
            ray
        }
    }

    /// The ray through the centre of pixel (i, j).
    pub fn pixel_center(&self, i: u32, j: u32) -> Ray {
        self.ray(i as f32 + 0.5, j as f32 + 0.5)
    }
}
