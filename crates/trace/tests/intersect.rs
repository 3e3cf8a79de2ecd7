//! Ray–primitive intersections against analytic cases: hits, misses, grazing rays, rays from
//! inside.

use glam::Vec3;
use trace::Ray;
use trace::intersect::{ConvexPolygon, ray_aabb, ray_sphere, ray_triangle};

const A: Vec3 = Vec3::new(0.0, 0.0, 0.0);
const B: Vec3 = Vec3::new(2.0, 0.0, 0.0);
const C: Vec3 = Vec3::new(0.0, 2.0, 0.0);

fn tri(ray: &Ray) -> Option<trace::intersect::TriangleHit> {
    ray_triangle(ray, A, B - A, C - A)
}

#[test]
fn triangle_hit_gives_distance_and_barycentrics() {
    // The triangle (0,0,0), (2,0,0), (0,2,0) faces +z. From z = 3 straight down at (0.5, 0.5).
    let h = tri(&Ray::new(Vec3::new(0.5, 0.5, 3.0), -Vec3::Z)).expect("hit");
    assert!((h.t - 3.0).abs() < 1e-6);
    assert!(
        (h.u - 0.25).abs() < 1e-6 && (h.v - 0.25).abs() < 1e-6,
        "{h:?}"
    );
    assert!(h.front);
    // An oblique ray: from (3, 1, 4) toward the point (0.4, 0.8, 0): t = |(2.6, 0.2, 4)|.
    let target = Vec3::new(0.4, 0.8, 0.0);
    let o = Vec3::new(3.0, 1.0, 4.0);
    let h = tri(&Ray::new(o, target - o)).expect("hit");
    assert!((h.t - (target - o).length()).abs() < 1e-5, "{h:?}");
    assert!(
        (h.u - 0.2).abs() < 1e-5 && (h.v - 0.4).abs() < 1e-5,
        "{h:?}"
    );
}

#[test]
fn triangle_back_side_is_reported() {
    let h = tri(&Ray::new(Vec3::new(0.5, 0.5, -1.0), Vec3::Z)).expect("hit from behind");
    assert!(!h.front);
    assert!((h.t - 1.0).abs() < 1e-6);
}

#[test]
fn triangle_misses() {
    // Beside the hypotenuse x + y = 2.
    assert!(tri(&Ray::new(Vec3::new(1.2, 1.2, 1.0), -Vec3::Z)).is_none());
    // Negative barycentric.
    assert!(tri(&Ray::new(Vec3::new(-0.1, 0.5, 1.0), -Vec3::Z)).is_none());
    // Pointing away.
    assert!(tri(&Ray::new(Vec3::new(0.5, 0.5, 1.0), Vec3::Z)).is_none());
    // Out of the ray's range: the hit at t = 1 is beyond t_max = 0.5.
    let r = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z).with_range(0.0, 0.5);
    assert!(tri(&r).is_none());
}

#[test]
fn triangle_grazing_and_edges() {
    // In the triangle's plane: edge-on, no area, a miss (not a NaN, not a panic).
    assert!(tri(&Ray::new(Vec3::new(-1.0, 0.5, 0.0), Vec3::X)).is_none());
    // Exactly through an edge and a vertex: hits (shared edges leave no crack).
    let h = tri(&Ray::new(Vec3::new(1.0, 0.0, 1.0), -Vec3::Z)).expect("edge hit");
    assert!(h.v.abs() < 1e-6);
    assert!(tri(&Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z)).is_some());
    // Nearly parallel but not quite: still exact.
    let o = Vec3::new(0.5, 0.5, 1e-3);
    let d = Vec3::new(1.0, 0.0, -1e-3);
    let h = tri(&Ray::new(o, d)).expect("shallow hit");
    assert!((h.t - d.length()).abs() < 1e-3, "{h:?}");
}

#[test]
fn triangle_rejects_non_finite_input() {
    let r = Ray::new(Vec3::new(0.5, 0.5, 1.0), -Vec3::Z);
    assert!(ray_triangle(&r, Vec3::NAN, B, C).is_none());
    assert!(
        ray_triangle(&r, A, Vec3::ZERO, Vec3::ZERO).is_none(),
        "zero area"
    );
}

#[test]
fn sphere_hits_misses_grazes_and_from_inside() {
    let c = Vec3::new(0.0, 0.0, -5.0);
    // Head on: the near surface at distance 5 − 2.
    let t = ray_sphere(&Ray::new(Vec3::ZERO, -Vec3::Z), c, 2.0).expect("hit");
    assert!((t - 3.0).abs() < 1e-5);
    // Off to the side by 2.5 > r: miss.
    assert!(ray_sphere(&Ray::new(Vec3::new(2.5, 0.0, 0.0), -Vec3::Z), c, 2.0).is_none());
    // Tangent: grazes at the point (2, 0, −5), t = 5.
    let t = ray_sphere(&Ray::new(Vec3::new(2.0, 0.0, 0.0), -Vec3::Z), c, 2.0).expect("graze");
    assert!((t - 5.0).abs() < 1e-2, "{t}");
    // From the centre: the exit at distance r, in any direction.
    for d in [Vec3::X, -Vec3::Y, Vec3::new(1.0, 2.0, -3.0)] {
        let t = ray_sphere(&Ray::new(c, d), c, 2.0).expect("exit");
        assert!((t - 2.0).abs() < 1e-5, "{d}: {t}");
    }
    // From inside, off-centre: origin 1 from the centre, along the offset: exit at r − 1.
    let t = ray_sphere(&Ray::new(c + Vec3::X, Vec3::X), c, 2.0).expect("exit");
    assert!((t - 1.0).abs() < 1e-5);
    // Behind the origin: miss.
    assert!(ray_sphere(&Ray::new(Vec3::ZERO, Vec3::Z), c, 2.0).is_none());
}

#[test]
fn box_slabs() {
    let (min, max) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    let r = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
    let (t0, t1) = ray_aabb(r.origin, r.dir.recip(), min, max, 0.0, f32::INFINITY).unwrap();
    assert_eq!((t0, t1), (4.0, 6.0));
    let r = Ray::new(Vec3::new(1.5, 0.0, 5.0), -Vec3::Z);
    assert!(ray_aabb(r.origin, r.dir.recip(), min, max, 0.0, f32::INFINITY).is_none());
    // From inside: enters at t_min.
    let r = Ray::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0));
    let (t0, t1) = ray_aabb(r.origin, r.dir.recip(), min, max, 0.0, f32::INFINITY).unwrap();
    assert_eq!(t0, 0.0);
    assert!((t1 - 2f32.sqrt()).abs() < 1e-6);
    // Axis-parallel ray outside a slab (0 · inf cases): miss.
    let r = Ray::new(Vec3::new(0.0, 2.0, 5.0), -Vec3::Z);
    assert!(ray_aabb(r.origin, r.dir.recip(), min, max, 0.0, f32::INFINITY).is_none());
}

#[test]
fn convex_polygon_front_back_and_outside() {
    // The square x, y in [−1, 1] at z = 0, facing +z.
    let square = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    let p = ConvexPolygon::new(&square, Vec3::Z);
    let h = p
        .intersect(&Ray::new(Vec3::new(0.5, 0.5, 2.0), -Vec3::Z))
        .unwrap();
    assert!((h.t - 2.0).abs() < 1e-6 && h.front);
    let h = p
        .intersect(&Ray::new(Vec3::new(0.5, 0.5, -2.0), Vec3::Z))
        .unwrap();
    assert!(!h.front);
    assert!(
        p.intersect(&Ray::new(Vec3::new(1.5, 0.0, 2.0), -Vec3::Z))
            .is_none()
    );
    assert!(
        p.intersect(&Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::X))
            .is_none(),
        "parallel"
    );
    // On the edge x = 1: inside (no crack between neighbouring mirrors).
    assert!(
        p.intersect(&Ray::new(Vec3::new(1.0, 0.0, 2.0), -Vec3::Z))
            .is_some()
    );
}
