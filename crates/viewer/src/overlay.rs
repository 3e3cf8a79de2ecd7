//! Outlines drawn over the picture: the scene's reflection probes (key `v`), so that where
//! a probe is used and what it assumes the room to be can be seen against the objects.

use glam::{Mat4, Vec3, Vec4};
use scene::{Probe, ProbeShape};

/// The proxy's colour (cyan), `0x00RRGGBB`.
pub const PROXY_COLOR: u32 = 0x0000_e0ff;
/// The influence volume's colour (yellow).
pub const INFLUENCE_COLOR: u32 = 0x00ff_d000;
/// The capture point's colour (white).
pub const CAPTURE_COLOR: u32 = 0x00ff_ffff;

/// Segments of each great circle drawn for a sphere.
const CIRCLE_SEGMENTS: usize = 64;

/// Draws every probe's proxy, influence volume and capture point into `pixels` (`w` x `h`,
/// row 0 at the top), seen through `view_proj`.
pub fn draw_probes(pixels: &mut [u32], w: u32, h: u32, view_proj: Mat4, probes: &[Probe]) {
    let mut canvas = Canvas {
        pixels,
        w,
        h,
        view_proj,
    };
    for p in probes {
        if let Some(proxy) = &p.proxy {
            canvas.shape(proxy, PROXY_COLOR);
        }
        canvas.shape(&p.influence, INFLUENCE_COLOR);
        // A small cross at the capture point, a tenth of the influence's smallest extent.
        let b = p.influence.bounds();
        let r = 0.05 * b.size().min_element().max(1e-3);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            canvas.line(p.position - axis * r, p.position + axis * r, CAPTURE_COLOR);
        }
    }
}

struct Canvas<'a> {
    pixels: &'a mut [u32],
    w: u32,
    h: u32,
    view_proj: Mat4,
}

impl Canvas<'_> {
    fn shape(&mut self, s: &ProbeShape, color: u32) {
        match *s {
            ProbeShape::Box { .. } => {
                let c = s.corners().unwrap_or([Vec3::ZERO; 8]);
                // Corner i has bit 0 for x, 1 for y, 2 for z: edges join corners one bit apart.
                for i in 0..8usize {
                    for bit in [1usize, 2, 4] {
                        if i & bit == 0 {
                            self.line(c[i], c[i | bit], color);
                        }
                    }
                }
            }
            ProbeShape::Sphere { center, radius } => {
                for (u, v) in [(Vec3::X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::Z, Vec3::X)] {
                    let at = |k: usize| {
                        let a = std::f32::consts::TAU * k as f32 / CIRCLE_SEGMENTS as f32;
                        center + (u * a.cos() + v * a.sin()) * radius
                    };
                    for k in 0..CIRCLE_SEGMENTS {
                        self.line(at(k), at(k + 1), color);
                    }
                }
            }
        }
    }

    /// A world-space segment, clipped to the near plane (`z > −w` in GL clip space) and
    /// drawn with a DDA one pixel at a time inside the image.
    fn line(&mut self, a: Vec3, b: Vec3, color: u32) {
        let (mut ca, mut cb) = (
            self.view_proj * a.extend(1.0),
            self.view_proj * b.extend(1.0),
        );
        let near = |c: Vec4| c.z + c.w;
        let (da, db) = (near(ca), near(cb));
        if da < 0.0 && db < 0.0 {
            return;
        }
        if da < 0.0 {
            ca = ca + (cb - ca) * (da / (da - db));
        } else if db < 0.0 {
            cb = cb + (ca - cb) * (db / (db - da));
        }
        let screen = |c: Vec4| {
            let w = c.w.max(1e-6);
            (
                (c.x / w * 0.5 + 0.5) * self.w as f32,
                (0.5 - c.y / w * 0.5) * self.h as f32,
            )
        };
        let ((x0, y0), (x1, y1)) = (screen(ca), screen(cb));
        // Segments far off screen are cut to a bounded number of steps.
        let limit = 4.0 * (self.w + self.h) as f32;
        let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().min(limit) as usize;
        for k in 0..=steps {
            let t = if steps == 0 {
                0.0
            } else {
                k as f32 / steps as f32
            };
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            if x >= 0.0 && y >= 0.0 && x < self.w as f32 && y < self.h as f32 {
                self.pixels[y as usize * self.w as usize + x as usize] = color;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_in_front_of_the_camera_is_outlined_and_one_behind_it_is_not() {
        let camera = scene::Camera::default();
        let (w, h) = (64u32, 48u32);
        let view_proj = camera.view_projection(w as f32 / h as f32);
        let shape = ProbeShape::Box {
            center: camera.target,
            half_size: Vec3::splat(0.5),
            rotation: glam::Mat3::IDENTITY,
        };
        let probe = |shape: ProbeShape| Probe {
            name: "p".into(),
            position: shape.center(),
            proxy: Some(shape),
            influence: shape,
            blend: 0.0,
            size: 8,
            refresh: scene::ProbeRefresh::Once,
            mirror_depth: None,
            ibl: scene::IblSpec::default(),
        };
        let mut pixels = vec![0u32; (w * h) as usize];
        draw_probes(&mut pixels, w, h, view_proj, &[probe(shape)]);
        let drawn = pixels.iter().filter(|&&p| p != 0).count();
        println!("{drawn} pixels outlined");
        assert!(drawn > 50, "{drawn}");
        // The same box behind the eye: nothing.
        let behind = camera.eye + (camera.eye - camera.target);
        let shape = ProbeShape::Box {
            center: behind,
            half_size: Vec3::splat(0.5),
            rotation: glam::Mat3::IDENTITY,
        };
        let mut pixels = vec![0u32; (w * h) as usize];
        draw_probes(&mut pixels, w, h, view_proj, &[probe(shape)]);
        assert_eq!(pixels.iter().filter(|&&p| p != 0).count(), 0);
    }
}
