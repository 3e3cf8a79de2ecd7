//! Ray–primitive intersections: triangles (Möller–Trumbore), spheres, axis-aligned boxes and
//! convex planar polygons (the planar mirrors). Each returns the distance along the ray of the
//! nearest hit inside the ray's `[t_min, t_max]`, or `None`.

use glam::Vec3;

use crate::ray::Ray;

/// A ray's hit on a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Distance along the ray.
    pub t: f32,
    /// Barycentric weight of the second vertex.
    pub u: f32,
    /// Barycentric weight of the third vertex (the first's is `1 − u − v`).
    pub v: f32,
    /// Whether the ray arrived on the front side: the side the triangle is counter-clockwise
    /// seen from, `(b − a) × (c − a)` pointing back at the ray.
    pub front: bool,
}

/// How far outside a triangle's edges (in barycentric units) a hit still counts. Two
/// triangles sharing an edge then overlap by a hair instead of leaving a crack that a ray
/// computed in f32 could slip through (a bright speck of sky on a chrome sphere).
pub const EDGE_TOLERANCE: f32 = 1e-6;

/// Möller–Trumbore ray–triangle intersection (T. Möller and B. Trumbore, "Fast, minimum
/// storage ray/triangle intersection", Journal of Graphics Tools 2(1), 1997), with the edges
/// `e1 = b − a`, `e2 = c − a` precomputed: `p = d × e2`, `det = e1 · p`, `s = o − a`,
/// `u = (s · p)/det`, `q = s × e1`, `v = (d · q)/det`, `t = (e2 · q)/det`. Both sides hit;
/// [`TriangleHit::front`] tells which (`det > 0`). A ray in the triangle's plane
/// (`det = 0`, grazing) misses: it sees the triangle edge-on, with no area.
#[inline]
pub fn ray_triangle(ray: &Ray, a: Vec3, e1: Vec3, e2: Vec3) -> Option<TriangleHit> {
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(-EDGE_TOLERANCE..=1.0 + EDGE_TOLERANCE).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < -EDGE_TOLERANCE || u + v > 1.0 + EDGE_TOLERANCE {
        return None;
    }
    let t = e2.dot(q) * inv;
    if t >= ray.t_min && t <= ray.t_max {
        Some(TriangleHit {
            t,
            u,
            v,
            front: det > 0.0,
        })
    } else {
        None
    }
}

/// Ray–sphere intersection: the smallest root `t` in the ray's range of
/// `|o + t d − c|² = r²`, i.e. `t = −b ± sqrt(b² − (|o − c|² − r²))` with `b = d · (o − c)`
/// (`d` unit). From inside the sphere the near root is behind the origin, so the far one
/// (the exit) is returned. A tangent (grazing) ray hits once, at `t = −b`.
pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - center;
    let b = ray.dir.dot(oc);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // The numerically stable pair: q = −(b + sign(b) root), t = q and c / q.
    let q = -(b + b.signum() * root);
    let (t0, t1) = if q != 0.0 {
        let (x, y) = (q, c / q);
        (x.min(y), x.max(y))
    } else {
        (0.0, 0.0)
    };
    [t0, t1]
        .into_iter()
        .find(|&t| t >= ray.t_min && t <= ray.t_max)
}

/// The outward unit normal of a sphere at a point on it.
pub fn sphere_normal(center: Vec3, point: Vec3) -> Vec3 {
    (point - center).normalize_or(Vec3::Y)
}

/// Slab test (Kay and Kajiya, "Ray tracing complex scenes", SIGGRAPH 1986): the interval
/// `[t_enter, t_exit]` of the ray inside the box `[min, max]`, clipped to `[t_min, t_max]`,
/// or `None`. `inv_dir` is `1 / dir` per component (infinite for zero components; the IEEE
/// rules make the test right for them, except a ray exactly in a slab's face plane, which may
/// go either way).
#[inline(always)]
pub fn ray_aabb(
    origin: Vec3,
    inv_dir: Vec3,
    min: Vec3,
    max: Vec3,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32)> {
    let t0 = (min - origin) * inv_dir;
    let t1 = (max - origin) * inv_dir;
    // `min`/`max` of f32 drop a NaN operand (0 · inf), treating that slab as unbounded.
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    (near <= far).then_some((near, far))
}

/// A convex planar polygon, set up for intersection: its plane and one inward-facing edge
/// plane per edge.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPolygon {
    /// Unit normal (the side the vertices are counter-clockwise seen from).
    pub normal: Vec3,
    /// The plane offset: points `x` of the plane have `normal · x = offset`.
    pub offset: f32,
    /// Per edge `(a, b)`: `n_e = normal × (b − a)`, pointing into the polygon, and
    /// `n_e · a`; inside means `n_e · x >= n_e · a` for every edge.
    edges: Vec<(Vec3, f32)>,
}

/// A ray's hit on a polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonHit {
    /// Distance along the ray.
    pub t: f32,
    /// Whether it arrived on the side the normal faces.
    pub front: bool,
}

impl ConvexPolygon {
    /// Sets up a convex polygon with vertices counter-clockwise about `normal` (unit). The
    /// vertices are projected onto the plane through their mean.
    pub fn new(vertices: &[Vec3], normal: Vec3) -> ConvexPolygon {
        let n = vertices.len().max(1) as f32;
        let center = vertices.iter().copied().sum::<Vec3>() / n;
        let edges = (0..vertices.len())
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
                let ne = normal.cross(b - a);
                (ne, ne.dot(a))
            })
            .collect();
        ConvexPolygon {
            normal,
            offset: normal.dot(center),
            edges,
        }
    }

    /// The nearest hit in the ray's range, from either side. A ray parallel to the plane
    /// misses.
    pub fn intersect(&self, ray: &Ray) -> Option<PolygonHit> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 || !denom.is_finite() {
            return None;
        }
        let t = (self.offset - self.normal.dot(ray.origin)) / denom;
        if !(t >= ray.t_min && t <= ray.t_max) {
            return None;
        }
        let p = ray.at(t);
        // Relative tolerance: shared edges of neighbouring mirrors leave no crack.
        let inside = self
            .edges
            .iter()
            .all(|&(ne, d)| ne.dot(p) >= d - 1e-6 * ne.length() * (1.0 + p.abs().max_element()));
        inside.then_some(PolygonHit {
            t,
            front: denom < 0.0,
        })
    }
}
