//! The data model's maths: camera conventions and orbits, transforms, planar-mirror
//! geometry and polygon checks, the analytic environments, checkers and lights.

use glam::{Mat3, Mat4, Vec3, Vec4};
use scene::mirror::PolygonError;
use scene::object::{axis_angle_degrees, euler_xyz_degrees, trs};
use scene::{Attenuation, Camera, CameraAnimation, Checker, Light, Mirror, Settings};

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn camera_looks_down_minus_z_with_depth_zero_to_one() {
    let cam = Camera {
        eye: Vec3::new(0.0, 0.6, 3.2),
        ..Camera::default()
    };
    let view = cam.view();
    assert!(close(view.transform_point3(cam.eye), Vec3::ZERO, 1e-6));
    // The target is straight ahead, on −z, at its distance.
    let t = view.transform_point3(cam.target);
    assert!(
        close(t, Vec3::new(0.0, 0.0, -cam.eye.length()), 1e-5),
        "{t}"
    );
    // Up stays up in view space.
    assert!(view.transform_vector3(Vec3::Y).y > 0.0);
    // Near maps to depth 0, far to 1 (glam's right-handed [0, 1] perspective).
    let p = cam.projection(16.0 / 9.0);
    for (z, depth) in [(-cam.near, 0.0), (-cam.far, 1.0)] {
        let c = p * Vec4::new(0.0, 0.0, z, 1.0);
        assert!(
            (c.z / c.w - depth).abs() < 1e-6,
            "z {z}: depth {}",
            c.z / c.w
        );
    }
    // The top of the vertical field of view maps to NDC y = 1.
    let half = (cam.fov_y_degrees / 2.0).to_radians();
    let c = p * Vec4::new(0.0, half.tan(), -1.0, 1.0);
    assert!((c.y / c.w - 1.0).abs() < 1e-6);
    assert!((cam.forward() - (cam.target - cam.eye).normalize()).length() < 1e-6);
}

#[test]
fn orbit_turns_the_eye_about_the_up_axis_through_the_target() {
    let cam = Camera {
        eye: Vec3::new(0.0, 2.0, 5.0),
        target: Vec3::new(0.0, 1.0, 0.0),
        ..Camera::default()
    };
    // +90° about +y (counter-clockwise from above) takes +z to +x.
    let o = cam.orbit(std::f32::consts::FRAC_PI_2);
    assert!(close(o.eye, Vec3::new(5.0, 2.0, 0.0), 1e-5), "{}", o.eye);
    assert_eq!((o.target, o.up), (cam.target, cam.up));
    for i in 0..8 {
        let f = cam.turntable_frame(i, 8);
        assert!(((f.eye - f.target).length() - (cam.eye - cam.target).length()).abs() < 1e-5);
        assert!((f.eye.y - cam.eye.y).abs() < 1e-5);
    }
    assert!(close(cam.turntable_frame(8, 8).eye, cam.eye, 1e-5));
    let anim = Camera {
        animation: Some(CameraAnimation {
            frames: 4,
            degrees: 180.0,
        }),
        ..cam.clone()
    };
    assert_eq!(anim.frame_count(), 4);
    assert!(close(
        anim.frame(2).eye,
        cam.orbit(std::f32::consts::FRAC_PI_2).eye,
        1e-5
    ));
    assert_eq!(cam.frame(3), cam, "no animation: the camera itself");
}

#[test]
fn rotations_follow_the_documented_order() {
    // Ry(a) = [[cos a, 0, sin a], [0, 1, 0], [−sin a, 0, cos a]] (docs/bench-scenes.md), row-major.
    let a = 20f32.to_radians();
    let ry = Mat3::from_cols_array_2d(&[
        [a.cos(), 0.0, -a.sin()],
        [0.0, 1.0, 0.0],
        [a.sin(), 0.0, a.cos()],
    ]);
    let r = euler_xyz_degrees(Vec3::new(0.0, 20.0, 0.0));
    assert!((r - ry).to_cols_array().iter().all(|d| d.abs() < 1e-7));
    // x first, then y: Rx(90) takes +y to +z, then Ry(90) takes +z to +x.
    let r = euler_xyz_degrees(Vec3::new(90.0, 90.0, 0.0));
    assert!(close(r * Vec3::Y, Vec3::X, 1e-6), "{}", r * Vec3::Y);
    // Axis-angle agrees with the Euler form about one axis.
    let aa = axis_angle_degrees(Vec3::new(0.0, 2.0, 0.0), 90.0);
    assert!(close(
        aa * Vec3::Z,
        euler_xyz_degrees(Vec3::new(0.0, 90.0, 0.0)) * Vec3::Z,
        1e-6
    ));
    assert_eq!(axis_angle_degrees(Vec3::ZERO, 30.0), Mat3::IDENTITY);
    // T · R · S: scale, then rotate, then translate.
    let m = trs(
        Vec3::new(0.0, 0.0, 1.0),
        euler_xyz_degrees(Vec3::new(0.0, 90.0, 0.0)),
        Vec3::splat(2.0),
    );
    assert!(close(
        m.transform_point3(Vec3::X),
        Vec3::new(0.0, 0.0, -1.0),
        1e-6
    ));
}

/// The lecture's construction `T(p) R(n) S(1,1,−1) R(n)⁻¹ T(−p)`, with R(n) taking z to n.
fn lecture_reflection(p: Vec3, n: Vec3) -> Mat4 {
    let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let b1 = helper.cross(n).normalize();
    let b2 = n.cross(b1);
    let r = Mat4::from_mat3(Mat3::from_cols(b1, b2, n));
    Mat4::from_translation(p)
        * r
        * Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0))
        * r.inverse()
        * Mat4::from_translation(-p)
}

#[test]
fn mirror_reflection_matrix_is_the_lectures() {
    let polys = [
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(2.0, 2.5, 3.0),
            Vec3::new(1.5, 3.0, 4.0),
        ],
        vec![
            Vec3::new(-2.5, 0.0, 3.5),
            Vec3::new(-2.5, 0.0, -3.5),
            Vec3::new(-2.5, 3.0, -3.5),
            Vec3::new(-2.5, 3.0, 3.5),
        ],
    ];
    for poly in polys {
        let m = Mirror::from_polygon("m", poly.clone()).expect("a valid mirror");
        let refl = m.reflection_matrix();
        let lecture = lecture_reflection(m.center, m.normal);
        let diff = (refl - lecture)
            .to_cols_array()
            .iter()
            .fold(0.0f32, |a, d| a.max(d.abs()));
        assert!(diff < 1e-5, "M differs from T R S R⁻¹ T⁻¹ by {diff}");
        assert!((refl.determinant() + 1.0).abs() < 1e-5, "det M = −1");
        assert!(
            (refl * refl - Mat4::IDENTITY)
                .to_cols_array()
                .iter()
                .all(|d| d.abs() < 1e-5),
            "M² = I"
        );
        for p in &poly {
            assert!(
                close(refl.transform_point3(*p), *p, 1e-5),
                "points of the plane stay"
            );
            assert!(
                m.plane().dot(p.extend(1.0)).abs() < 1e-5,
                "the plane contains the polygon"
            );
        }
        let front = m.center + m.normal;
        assert!(close(
            refl.transform_point3(front),
            m.center - m.normal,
            1e-5
        ));
        assert!(
            m.plane().dot(front.extend(1.0)) > 0.0,
            "positive on the reflecting side"
        );
        // Counter-clockwise seen from the reflecting side: the winding normal is the normal.
        let mesh = m.to_mesh();
        mesh.validate().expect("valid mesh");
        for k in 0..mesh.triangle_count() {
            let [a, b, c] = mesh.triangle_positions(k);
            assert!((b - a).cross(c - a).dot(m.normal) > 0.0);
        }
    }
}

#[test]
fn mirror_polygons_are_checked() {
    let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    assert_eq!(
        Mirror::from_polygon("m", vec![v(0.0, 0.0), v(1.0, 0.0)]).err(),
        Some(PolygonError::TooFewVertices(2))
    );
    assert_eq!(
        Mirror::from_polygon("m", vec![v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)]).err(),
        Some(PolygonError::Degenerate)
    );
    assert_eq!(
        Mirror::from_polygon(
            "m",
            vec![v(0.0, 0.0), v(0.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)]
        )
        .err(),
        Some(PolygonError::Degenerate)
    );
    // An arrow head is concave at its notch (vertex 2).
    let arrow = vec![
        v(0.0, 0.0),
        v(2.0, 1.0),
        v(1.0, 1.0),
        v(2.0, 2.0),
        v(0.0, 2.0),
    ];
    assert!(matches!(
        Mirror::from_polygon("m", arrow),
        Err(PolygonError::NotConvex { vertex: 2 })
    ));
    // A pentagram turns left at every vertex but winds twice.
    let star: Vec<Vec3> = (0..5)
        .map(|k| {
            let a = (k as f32 * 144.0).to_radians();
            v(a.cos(), a.sin())
        })
        .collect();
    assert!(matches!(
        Mirror::from_polygon("m", star),
        Err(PolygonError::NotConvex { .. })
    ));
    // Off the plane by 1 % of its size.
    let bent = vec![
        v(0.0, 0.0),
        v(1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.01),
        v(0.0, 1.0),
    ];
    assert!(matches!(
        Mirror::from_polygon("m", bent),
        Err(PolygonError::NotPlanar { .. })
    ));
    // Within the tolerance (1e-4 of its size), and with a straight (collinear) vertex: fine.
    let ok = vec![
        v(0.0, 0.0),
        v(0.5, 0.0),
        v(1.0, 0.0),
        Vec3::new(1.0, 1.0, 5e-5),
        v(0.0, 1.0),
    ];
    let m = Mirror::from_polygon("m", ok).expect("nearly planar is planar");
    assert!(close(m.normal, Vec3::Z, 1e-4));
    assert!((m.area() - 1.0).abs() < 1e-4);
    // Clockwise from +z: it reflects toward −z.
    let cw = Mirror::from_polygon(
        "m",
        vec![v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0), v(1.0, 0.0)],
    )
    .expect("valid");
    assert_eq!(cw.normal, Vec3::NEG_Z);
    let q = Mirror::quad(
        "q",
        Vec3::ZERO,
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, -3.0),
    )
    .expect("valid");
    assert_eq!((q.normal, q.center), (Vec3::Y, Vec3::ZERO));
    assert_eq!(
        Mirror::quad("q", Vec3::ZERO, Vec3::X, Vec3::X).err(),
        Some(PolygonError::Degenerate),
        "parallel u and v"
    );
}

#[test]
fn environment_rotation_and_exposure() {
    let env = scene::EnvironmentSpec {
        rotation: glam::Quat::from_mat3(&euler_xyz_degrees(Vec3::new(0.0, 90.0, 0.0))),
        exposure: -1.0,
        ..Default::default()
    };
    assert_eq!(env.scale(), 0.5);
    // The map's +z now faces +x: looking along +x reads the map's +z.
    assert!(close(env.source_direction(Vec3::X), Vec3::Z, 1e-6));
}

#[test]
fn checker_lights_and_defaults() {
    let c = Checker::default();
    assert_eq!(c.color_at(Vec3::new(0.5, 7.0, 0.5)), c.color_a);
    assert_eq!(c.color_at(Vec3::new(1.5, 0.0, 0.5)), c.color_b);
    assert_eq!(c.color_at(Vec3::new(-0.5, 0.0, -0.5)), c.color_a);
    assert_eq!(c.color_at(Vec3::new(-0.5, 0.0, 0.5)), c.color_b);
    let half = Checker {
        size: 0.5,
        ..Checker::default()
    };
    assert_eq!(half.color_at(Vec3::new(0.75, 0.0, 0.25)), half.color_b);

    let sun = Light::Directional {
        direction: Vec3::Y,
        color: Vec3::ONE,
    };
    assert_eq!(sun.incident(Vec3::new(5.0, 0.0, 0.0)), (Vec3::Y, Vec3::ONE));
    let bulb = Light::Point {
        position: Vec3::new(0.0, 2.0, 0.0),
        color: Vec3::splat(4.0),
        attenuation: Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
        },
    };
    let (l, c) = bulb.incident(Vec3::ZERO);
    assert!(
        close(l, Vec3::Y, 1e-6) && close(c, Vec3::ONE, 1e-6),
        "inverse square at distance 2"
    );
    assert_eq!(Attenuation::default().factor(100.0), 1.0);

    let s = Settings::default();
    assert_eq!((s.mirror_depth, s.background, s.shadows), (3, true, false));
}
