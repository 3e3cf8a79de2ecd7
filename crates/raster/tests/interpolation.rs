//! Perspective-correct interpolation and derivatives against analytic values.

use glam::{Mat4, Vec2, Vec3, Vec4};
use raster::{ClipVertex, DrawState, Fragment, Frame, Framebuffer, Shader};

const W: u32 = 200;
const H: u32 = 150;

/// A quad with texture coordinates; the fragment writes (u, v, du/dx, dv/dy).
struct TexturedQuad {
    vp: Mat4,
    corners: [Vec3; 4],
}

const UVS: [Vec2; 4] = [
    Vec2::new(0.0, 0.0),
    Vec2::new(1.0, 0.0),
    Vec2::new(1.0, 1.0),
    Vec2::new(0.0, 1.0),
];

impl Shader for TexturedQuad {
    type Varyings = Vec2;
    fn vertex(&self, i: u32) -> ClipVertex<Vec2> {
        ClipVertex {
            position: self.vp * self.corners[i as usize].extend(1.0),
            varyings: UVS[i as usize],
        }
    }
    fn fragment(&self, f: &Fragment<Vec2>) -> Option<Vec4> {
        Some(Vec4::new(f.varyings.x, f.varyings.y, f.ddx.x, f.ddy.y))
    }
}

#[test]
fn tilted_textured_quad_matches_ray_plane_uvs() {
    let eye = Vec3::new(0.0, 1.5, 2.5);
    let proj = glam::camera::rh::proj::directx::perspective(
        55f32.to_radians(),
        W as f32 / H as f32,
        0.1,
        100.0,
    );
    let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::new(0.0, 0.0, -2.0), Vec3::Y);
    let vp = proj * view;
    // A 4x6 quad on the ground, receding steeply: strong perspective.
    let corners = [
        Vec3::new(-2.0, 0.0, 1.0),
        Vec3::new(2.0, 0.0, 1.0),
        Vec3::new(2.0, 0.0, -5.0),
        Vec3::new(-2.0, 0.0, -5.0),
    ];
    let shader = TexturedQuad { vp, corners };
    let mut fb = Framebuffer::new(W, H).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::splat(-1.0)), Some(1.0), Some(0));
    frame
        .draw(&DrawState::default(), &shader, 4, &[[0, 1, 2], [0, 2, 3]])
        .unwrap();
    frame.finish();

    let inv = vp.inverse();
    // Exact uv: intersect the pixel's ray with the plane y = 0, map x, z to u, v.
    let exact = |x: f32, y: f32| -> Vec2 {
        let ndc = Vec2::new(2.0 * x / W as f32 - 1.0, 1.0 - 2.0 * y / H as f32);
        let far = inv.project_point3(ndc.extend(1.0));
        let d = far - eye;
        let p = eye + d * (-eye.y / d.y);
        Vec2::new((p.x + 2.0) / 4.0, (1.0 - p.z) / 6.0)
    };
    let mut checked = 0;
    let mut worst_affine = 0.0f32;
    for y in 0..H {
        for x in 0..W {
            let c = fb.color(x, y);
            if c.x < 0.0 {
                continue;
            }
            let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
            let uv = exact(px, py);
            if !(0.01..0.99).contains(&uv.x) || !(0.01..0.99).contains(&uv.y) {
                continue; // edge pixels: the exact point may be outside the quad
            }
            checked += 1;
            let err = (Vec2::new(c.x, c.y) - uv).abs().max_element();
            assert!(err < 2e-4, "uv at ({x}, {y}): {:?} vs {uv}", (c.x, c.y));
            // Derivatives: differences to the neighbouring pixel centres in the quad.
            let (qx, qy) = ((x & !1) as f32 + 0.5, (y & !1) as f32 + 0.5);
            let du = exact(qx + 1.0, py).x - exact(qx, py).x;
            let dv = exact(px, qy + 1.0).y - exact(px, qy).y;
            assert!(
                (c.z - du).abs() < 2e-4,
                "du/dx at ({x}, {y}): {} vs {du}",
                c.z
            );
            assert!(
                (c.w - dv).abs() < 2e-4,
                "dv/dy at ({x}, {y}): {} vs {dv}",
                c.w
            );
            // How wrong screen-space (affine) interpolation would be here, to show the test
            // can tell the difference: v linear in screen y between the near and far edges.
            let near_y = vp.project_point3(corners[0]).y;
            let far_y = vp.project_point3(corners[3]).y;
            let ndc_y = 1.0 - 2.0 * py / H as f32;
            let affine_v = (ndc_y - near_y) / (far_y - near_y);
            worst_affine = worst_affine.max((affine_v - uv.y).abs());
        }
    }
    assert!(checked > 10_000, "only {checked} pixels checked");
    assert!(
        worst_affine > 0.1,
        "the view is not perspective enough ({worst_affine})"
    );
}
