//! User clip planes and the near plane, against analytic coverage.

use crate::common;

use common::{Colored, fullscreen, list};
use glam::{Mat4, Vec2, Vec3, Vec4};
use raster::{ClipPlane, ClipVertex, DrawState, Fragment, Frame, Framebuffer, Shader};

const W: u32 = 160;
const H: u32 = 120;

#[test]
fn user_clip_plane_cuts_at_the_analytic_line() {
    // In NDC (w = 1): keep 0.8x + 0.6y − 0.1 >= 0 (unit normal, so the distance in NDC is
    // the plane value; in pixels it scales per axis, handled below).
    let plane = Vec4::new(0.8, 0.6, 0.0, -0.1);
    let state = DrawState {
        clip_planes: vec![ClipPlane(plane)],
        ..DrawState::default()
    };
    let shader = Colored::flat(fullscreen(0.5), Vec4::ONE);
    let mut fb = Framebuffer::new(W, H).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.draw(&state, &shader, 3, &list(3)).unwrap();
    let stats = frame.finish();
    assert_eq!(stats.clipped, 1, "the triangle crosses the plane");
    // The plane in window coordinates: ndc = (2x/W − 1, 1 − 2y/H).
    let f = |x: f32, y: f32| {
        plane.x * (2.0 * x / W as f32 - 1.0) + plane.y * (1.0 - 2.0 * y / H as f32) + plane.w
    };
    // Gradient in pixels, to turn plane values into pixel distances.
    let grad = Vec2::new(2.0 * plane.x / W as f32, -2.0 * plane.y / H as f32).length();
    let (mut kept, mut cut) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let d = f(x as f32 + 0.5, y as f32 + 0.5) / grad;
            let drawn = fb.color(x, y) == Vec4::ONE;
            if drawn {
                kept += 1;
                assert!(
                    d >= -0.5,
                    "pixel ({x}, {y}) drawn {d} px on the clipped side"
                );
            } else {
                cut += 1;
                assert!(d <= 0.5, "pixel ({x}, {y}) not drawn {d} px inside");
            }
        }
    }
    assert!(kept > 1000 && cut > 1000, "kept {kept}, cut {cut}");
}

#[test]
fn world_space_clip_plane_through_a_perspective_camera() {
    // The plane y = 0.3 in world space, keeping y <= 0.3, seen through a perspective camera,
    // on a wall at z = −2 facing the camera. Analytic: the pixel's ray hits the wall at a
    // point whose y decides.
    let proj = glam::camera::rh::proj::directx::perspective(
        60f32.to_radians(),
        W as f32 / H as f32,
        0.1,
        100.0,
    );
    let view = glam::camera::rh::view::look_at_mat4(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::Y,
    );
    let vp = proj * view;
    let corners = [
        Vec3::new(-5.0, -5.0, -2.0),
        Vec3::new(5.0, -5.0, -2.0),
        Vec3::new(5.0, 5.0, -2.0),
        Vec3::new(-5.0, 5.0, -2.0),
    ];
    let shader = Colored::flat(
        corners.iter().map(|c| vp * c.extend(1.0)).collect(),
        Vec4::ONE,
    );
    let state = DrawState {
        clip_planes: vec![ClipPlane::from_world(Vec4::new(0.0, -1.0, 0.0, 0.3), vp)],
        ..DrawState::default()
    };
    let mut fb = Framebuffer::new(W, H).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame
        .draw(&state, &shader, 4, &[[0, 1, 2], [0, 2, 3]])
        .unwrap();
    frame.finish();
    let inv = vp.inverse();
    // Wall y at the pixel centre (x, y) in window coordinates.
    let wall_y = |x: f32, y: f32| {
        let ndc = Vec2::new(2.0 * x / W as f32 - 1.0, 1.0 - 2.0 * y / H as f32);
        let near = inv.project_point3(ndc.extend(0.0));
        let far = inv.project_point3(ndc.extend(1.0));
        let t = (-2.0 - near.z) / (far.z - near.z);
        near.y + t * (far.y - near.y)
    };
    for x in 0..W {
        for y in 0..H {
            let drawn = fb.color(x, y) == Vec4::ONE;
            // Half a pixel up or down moves the wall point by this much.
            let step =
                (wall_y(x as f32 + 0.5, y as f32) - wall_y(x as f32 + 0.5, y as f32 + 1.0)).abs();
            let d = (0.3 - wall_y(x as f32 + 0.5, y as f32 + 0.5)) / step;
            if drawn {
                assert!(d >= -0.5, "pixel ({x}, {y}) drawn {d} px above the plane");
            } else {
                assert!(d <= 0.5, "pixel ({x}, {y}) missing {d} px below the plane");
            }
        }
    }
}

/// A ground triangle in world space, shaded with its world position as varyings.
struct Ground {
    vp: Mat4,
    verts: [Vec3; 3],
}

impl Shader for Ground {
    type Varyings = Vec3;
    fn vertex(&self, i: u32) -> ClipVertex<Vec3> {
        let p = self.verts[i as usize];
        ClipVertex {
            position: self.vp * p.extend(1.0),
            varyings: p,
        }
    }
    fn fragment(&self, f: &Fragment<Vec3>) -> Option<Vec4> {
        Some(f.varyings.extend(1.0))
    }
}

#[test]
fn triangle_crossing_the_near_plane_is_cut_not_dropped() {
    // A ground triangle y = −1 with a vertex far behind the camera: the visible part must be
    // drawn with the right coverage, depth and perspective-correct varyings.
    let eye = Vec3::new(0.0, 0.0, 0.0);
    let (near, far) = (0.5, 50.0);
    let proj = glam::camera::rh::proj::directx::perspective(
        70f32.to_radians(),
        W as f32 / H as f32,
        near,
        far,
    );
    let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::new(0.0, -0.3, -1.0), Vec3::Y);
    let vp = proj * view;
    let verts = [
        Vec3::new(-6.0, -1.0, -20.0),
        Vec3::new(0.5, -1.0, 30.0), // behind the camera
        Vec3::new(6.0, -1.0, -15.0),
    ];
    let shader = Ground { vp, verts };
    let mut fb = Framebuffer::new(W, H).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
    frame
        .draw(&DrawState::default(), &shader, 3, &[[0, 1, 2]])
        .unwrap();
    let stats = frame.finish();
    assert_eq!(stats.clipped, 1);

    // Analytic: the ray through each pixel centre hits the triangle's plane at a point; the
    // pixel is covered when that point is inside the triangle and in front of the near plane.
    let inv = vp.inverse();
    let forward = (Vec3::new(0.0, -0.3, -1.0) - eye).normalize();
    let n = (verts[1] - verts[0]).cross(verts[2] - verts[0]);
    let inside = |p: Vec3| {
        (0..3).all(|k| {
            let (a, b) = (verts[k], verts[(k + 1) % 3]);
            (b - a).cross(p - a).dot(n) >= 0.0
        })
    };
    let hit = |x: f32, y: f32| -> Option<Vec3> {
        let ndc = Vec2::new(2.0 * x / W as f32 - 1.0, 1.0 - 2.0 * y / H as f32);
        let dir = (inv.project_point3(ndc.extend(1.0)) - eye).normalize();
        let t = (-1.0 - eye.y) / dir.y;
        (t > 0.0).then(|| eye + dir * t).filter(|p| {
            inside(*p) && (*p - eye).dot(forward) >= near && (*p - eye).dot(forward) <= far
        })
    };
    let mut covered = vec![false; (W * H) as usize];
    let mut analytic = vec![false; (W * H) as usize];
    let mut count = 0;
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            covered[i] = fb.depth(x, y) < 1.0;
            let exact = hit(x as f32 + 0.5, y as f32 + 0.5);
            analytic[i] = exact.is_some();
            if let (true, Some(p)) = (covered[i], exact) {
                count += 1;
                // Depth: the projected depth of the exact point.
                let z = vp.project_point3(p).z;
                assert!((fb.depth(x, y) - z).abs() < 2e-5, "depth at ({x}, {y})");
                // Perspective-correct world position.
                let got = fb.color(x, y).truncate();
                let tol = 1e-3 * (p - eye).length();
                assert!(
                    (got - p).abs().max_element() < tol,
                    "position at ({x}, {y}): {got} vs {p}"
                );
            }
        }
    }
    assert!(count > 4000, "only {count} pixels drawn");
    // Coverage may differ from the analytic one only on the boundary: every disagreeing
    // pixel has a neighbour on the other side of the analytic edge.
    for y in 0..H as i32 {
        for x in 0..W as i32 {
            let i = (y * W as i32 + x) as usize;
            if covered[i] == analytic[i] {
                continue;
            }
            let boundary = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..W as i32).contains(&nx)
                        && (0..H as i32).contains(&ny)
                        && analytic[(ny * W as i32 + nx) as usize] != analytic[i]
                })
            });
            assert!(
                boundary,
                "pixel ({x}, {y}) coverage {} vs analytic {}",
                covered[i], analytic[i]
            );
        }
    }
}

#[test]
fn everything_behind_the_camera_is_dropped() {
    let proj = glam::camera::rh::proj::directx::perspective(60f32.to_radians(), 1.0, 0.1, 10.0);
    let verts = [
        Vec3::new(-1.0, -1.0, 2.0),
        Vec3::new(1.0, -1.0, 2.0),
        Vec3::new(0.0, 1.0, 2.0),
    ];
    let shader = Ground { vp: proj, verts };
    let mut fb = Framebuffer::new(16, 16).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame
        .draw(&DrawState::default(), &shader, 3, &[[0, 1, 2]])
        .unwrap();
    let stats = frame.finish();
    assert_eq!(stats.clipped_away, 1);
    assert!(fb.depth_buffer().iter().all(|&d| d == 1.0));
}

#[test]
fn a_draw_whose_clipped_triangles_outnumber_its_input_draws_them_all_in_order() {
    // 600 overlapping triangles, each with one corner behind the near plane: clipping turns
    // each into two, so a chunk of set-up triangles holds more than it was given. Drawn with
    // no depth test, the later of two overlapping triangles wins each pixel: one draw of all
    // of them must give the image of 600 draws of one each (which clip no chunk over).
    let n = 600usize;
    let mut positions = Vec::with_capacity(3 * n);
    let mut colors = Vec::with_capacity(3 * n);
    for k in 0..n {
        let t = k as f32 / n as f32;
        let (x, y) = (-0.8 + 1.6 * t, 0.6 * (7.0 * t).sin());
        // Two corners in front of the near plane (z ≥ 0), one behind it.
        positions.extend([
            Vec4::new(x - 0.3, y - 0.3, 0.5, 1.0),
            Vec4::new(x + 0.3, y - 0.2, 0.5, 1.0),
            Vec4::new(x, y + 0.4, -0.5, 1.0),
        ]);
        let c = Vec4::new(t, 1.0 - t, (k % 7) as f32 / 7.0, 1.0);
        colors.extend([c; 3]);
    }
    let shader = Colored { positions, colors };
    let state = DrawState {
        depth: raster::DepthState::DISABLED,
        ..DrawState::default()
    };
    let draw = |per_draw: usize| {
        let mut fb = Framebuffer::new(W, H).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
        let tris = list(3 * n);
        for group in tris.chunks(per_draw) {
            frame.draw(&state, &shader, (3 * n) as u32, group).unwrap();
        }
        let stats = frame.finish();
        assert_eq!(stats.clipped, n as u64);
        assert!(stats.rasterized > n as u64, "{stats:?}");
        fb.color_buffer()
    };
    let (together, apart) = (draw(n), draw(1));
    let drawn = together.iter().filter(|c| c.w > 0.0).count();
    assert!(drawn > 5_000, "{drawn} pixels drawn");
    assert!(
        together == apart,
        "one draw differs from one draw per triangle"
    );
}
