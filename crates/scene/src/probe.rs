//! Local reflection probes (`[[probe]]`): a cube map captured at a point inside the scene,
//! looked up through a parallax proxy so that what it holds is seen from the shaded point,
//! not from the capture point (Lagarde & Zanuttini 2012, "Local image-based lighting with
//! parallax-corrected cubemaps"), within an influence volume whose edge blends it into its
//! neighbours and the environment.
//!
//! This module holds the geometry (volumes, the corrected direction, the weights) once, for
//! every renderer: `render` captures and samples the cube maps.

use envmap::lanes::Vec3x4;
use glam::{BVec4A, Mat3, Vec3, Vec4};

use crate::environment::IblSpec;
use crate::mesh::Aabb;

/// A volume of a probe: its parallax proxy or its influence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProbeShape {
    /// A box: `center`, `half_size` along its own axes, turned by `rotation` (its axes are
    /// the matrix's columns in world coordinates).
    Box {
        /// Its centre.
        center: Vec3,
        /// Half its edges, along its own axes (each > 0).
        half_size: Vec3,
        /// Its axes in the world (orthonormal).
        rotation: Mat3,
    },
    /// A sphere.
    Sphere {
        /// Its centre.
        center: Vec3,
        /// Its radius (> 0).
        radius: f32,
    },
}

impl ProbeShape {
    /// The shape's centre.
    pub fn center(&self) -> Vec3 {
        match *self {
            ProbeShape::Box { center, .. } | ProbeShape::Sphere { center, .. } => center,
        }
    }

    /// How far `p` is inside the shape, measured to the nearest face (box) or to the
    /// surface (sphere): positive inside, 0 on the boundary, negative outside. For a box
    /// this is the distance to the nearest face plane, so the blend region along an edge is
    /// the same width on every face.
    pub fn inner_distance(&self, p: Vec3) -> f32 {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => {
                let q = rotation.transpose() * (p - center);
                (half_size - q.abs()).min_element()
            }
            ProbeShape::Sphere { center, radius } => radius - (p - center).length(),
        }
    }

    /// Whether `p` is inside or on the shape.
    pub fn contains(&self, p: Vec3) -> bool {
        self.inner_distance(p) >= 0.0
    }

    /// The distance along the unit direction `d` from `p` (inside or on the shape) to where
    /// the ray leaves it; `None` when `p` is outside. The box is the slab method's far
    /// distance (Kay & Kajiya 1986), `min_i max((h_i − q_i)/d_i, (−h_i − q_i)/d_i)` in the
    /// box's frame, as Lagarde & Zanuttini's listing computes it; the sphere the far root of
    /// `|p + t d − c|² = r²`.
    pub fn exit_distance(&self, p: Vec3, d: Vec3) -> Option<f32> {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => {
                let to_local = rotation.transpose();
                let q = to_local * (p - center);
                if (half_size - q.abs()).min_element() < 0.0 {
                    return None;
                }
                let r = to_local * d;
                // A zero component gives ±inf for both planes of its slab, and max picks
                // +inf: that axis never bounds the ray, as it should.
                let first = (half_size - q) / r;
                let second = (-half_size - q) / r;
                let t = first.max(second).min_element();
                (t.is_finite()).then_some(t.max(0.0))
            }
            ProbeShape::Sphere { center, radius } => {
                let oc = p - center;
                let c = oc.length_squared() - radius * radius;
                if c > 0.0 {
                    return None;
                }
                let b = oc.dot(d);
                Some((-b + (b * b - c).max(0.0).sqrt()).max(0.0))
            }
        }
    }

    /// [`ProbeShape::inner_distance`] of four points in SIMD lanes (a shader's quad).
    #[inline(always)]
    pub fn inner_distance4(&self, p: &Vec3x4) -> Vec4 {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => box_depth4(&local4(p, center, rotation), half_size),
            ProbeShape::Sphere { center, radius } => {
                let oc = *p - Vec3x4::splat(center);
                Vec4::splat(radius) - oc.dot(oc).sqrt()
            }
        }
    }

    /// [`ProbeShape::exit_distance`] of four rays in SIMD lanes, unit directions `d`: the
    /// distances, and which lanes start inside (the others' distances are meaningless).
    #[inline(always)]
    pub fn exit_distance4(&self, p: &Vec3x4, d: &Vec3x4) -> (Vec4, BVec4A) {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => {
                let q = local4(p, center, rotation);
                let r = if rotation == Mat3::IDENTITY {
                    *d
                } else {
                    d.transform(&rotation.transpose())
                };
                // The slab method, one axis at a time: a zero component divides into ±inf
                // for both planes, and max keeps +inf, so that axis never bounds the ray.
                let far = |h: f32, q: Vec4, r: Vec4| {
                    let inv = Vec4::ONE / r;
                    ((Vec4::splat(h) - q) * inv).max((Vec4::splat(-h) - q) * inv)
                };
                let t = far(half_size.x, q.x, r.x)
                    .min(far(half_size.y, q.y, r.y))
                    .min(far(half_size.z, q.z, r.z));
                let inside = box_depth4(&q, half_size).cmpge(Vec4::ZERO);
                (t.max(Vec4::ZERO), inside & t.is_finite_mask())
            }
            ProbeShape::Sphere { center, radius } => {
                let oc = *p - Vec3x4::splat(center);
                let c = oc.dot(oc) - Vec4::splat(radius * radius);
                let b = oc.dot(*d);
                let t = -b + (b * b - c).max(Vec4::ZERO).sqrt();
                (t.max(Vec4::ZERO), c.cmple(Vec4::ZERO))
            }
        }
    }

    /// The world-axis box around the shape.
    pub fn bounds(&self) -> Aabb {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => {
                // The extent along world axis i is Σ_j |R_ij| h_j.
                let abs = Mat3::from_cols(
                    rotation.x_axis.abs(),
                    rotation.y_axis.abs(),
                    rotation.z_axis.abs(),
                );
                let e = abs * half_size;
                Aabb {
                    min: center - e,
                    max: center + e,
                }
            }
            ProbeShape::Sphere { center, radius } => Aabb {
                min: center - Vec3::splat(radius),
                max: center + Vec3::splat(radius),
            },
        }
    }

    /// Whether the shape may meet the box `b`: exactly for a sphere (the box's nearest
    /// point within the radius), by the world-axis bounds for a turned box (conservative,
    /// which is all choosing the probes an object may use needs).
    pub fn may_meet(&self, b: &Aabb) -> bool {
        if let ProbeShape::Sphere { center, radius } = *self {
            return center.clamp(b.min, b.max).distance_squared(center) <= radius * radius;
        }
        let s = self.bounds();
        s.min.cmple(b.max).all() && b.min.cmple(s.max).all()
    }

    /// The shape's eight corners (a box) for drawing its outline; a sphere has none.
    pub fn corners(&self) -> Option<[Vec3; 8]> {
        match *self {
            ProbeShape::Box {
                center,
                half_size,
                rotation,
            } => Some(std::array::from_fn(|i| {
                let s = Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                center + rotation * (s * half_size)
            })),
            ProbeShape::Sphere { .. } => None,
        }
    }
}

/// When a probe is captured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ProbeRefresh {
    /// At the first frame, then kept: for what does not move.
    #[default]
    Once,
    /// Before every frame: what moves is seen moving, at six renders a frame.
    EveryFrame,
}

impl vocab::Vocabulary for ProbeRefresh {
    const CONCEPT: &'static str = "probe refresh";
    const ALL: &'static [Self] = &[ProbeRefresh::Once, ProbeRefresh::EveryFrame];

    fn name(self) -> &'static str {
        match self {
            ProbeRefresh::Once => "once",
            ProbeRefresh::EveryFrame => "every-frame",
        }
    }

    fn description(self) -> &'static str {
        match self {
            ProbeRefresh::Once => "captured at the first frame, then kept",
            ProbeRefresh::EveryFrame => "captured again before every frame",
        }
    }
}
vocab::display_and_from_str!(ProbeRefresh);

/// The face edge of a probe's cube map when the file gives none.
pub const DEFAULT_PROBE_SIZE: u32 = 256;

/// A reflection probe.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Its name (`speculum bake --probe NAME`).
    pub name: String,
    /// Where the six views are rendered from.
    pub position: Vec3,
    /// What the cube map is assumed to show: a lookup from point `p` along `d` reads the
    /// map toward where the ray leaves this shape. `None`: the map is at infinity (the
    /// plain lookup along `d`).
    pub proxy: Option<ProbeShape>,
    /// Where the probe is used: a shaded point inside it weighs the probe by
    /// [`Probe::weight`].
    pub influence: ProbeShape,
    /// The width of the band inside the influence's boundary over which the weight falls
    /// from 1 to 0 (0: a hard edge).
    pub blend: f32,
    /// Face edge of the cube map in texels.
    pub size: u32,
    /// When it is captured.
    pub refresh: ProbeRefresh,
    /// Mirror recursion inside the capture (`None`: the scene's `mirror_depth`).
    pub mirror_depth: Option<u32>,
    /// The prefiltered set `pbr` materials read from it.
    pub ibl: IblSpec,
}

impl Probe {
    /// The probe's weight at `p` ([`influence_weight`] of its influence and blend).
    pub fn weight(&self, p: Vec3) -> f32 {
        influence_weight(&self.influence, self.blend, p)
    }

    /// The direction to look its cube map up in for a ray from `p` along `d`
    /// ([`parallax_direction`] through its proxy, from its capture point).
    pub fn lookup_direction(&self, p: Vec3, d: Vec3) -> Vec3 {
        parallax_direction(self.proxy.as_ref(), self.position, p, d)
    }
}

/// A volume's weight at `p`: 1 deeper than `blend` inside `influence`, 0 outside it, and
/// between them `smoothstep(0, blend, depth)` (depth [`ProbeShape::inner_distance`]):
/// continuous with a continuous slope, so a surface moving through the band changes
/// smoothly.
pub fn influence_weight(influence: &ProbeShape, blend: f32, p: Vec3) -> f32 {
    let depth = influence.inner_distance(p);
    if depth < 0.0 {
        return 0.0;
    }
    if depth >= blend {
        return 1.0;
    }
    let x = depth / blend;
    x * x * (3.0 - 2.0 * x)
}

/// The direction to look a cube map captured at `capture` up in, for a ray from `p` along
/// `d`: toward the point where the ray leaves the proxy, from the capture point (Lagarde &
/// Zanuttini 2012, "Parallax-corrected cubemap", `R' = (P + t·R) − C`). Exact when the proxy
/// is the geometry the map holds. Without a proxy, or from a point outside it, `d` (the map
/// at infinity).
pub fn parallax_direction(proxy: Option<&ProbeShape>, capture: Vec3, p: Vec3, d: Vec3) -> Vec3 {
    let Some(proxy) = proxy else {
        return d;
    };
    let unit = d.normalize_or_zero();
    match proxy.exit_distance(p, unit) {
        Some(t) => (p + unit * t - capture).try_normalize().unwrap_or(d),
        None => d,
    }
}

/// [`influence_weight`] of four points in SIMD lanes.
#[inline(always)]
pub fn influence_weight4(influence: &ProbeShape, blend: f32, p: &Vec3x4) -> Vec4 {
    let depth = influence.inner_distance4(p);
    if blend <= 0.0 {
        return Vec4::select(depth.cmpge(Vec4::ZERO), Vec4::ONE, Vec4::ZERO);
    }
    let x = (depth / blend).clamp(Vec4::ZERO, Vec4::ONE);
    x * x * (Vec4::splat(3.0) - 2.0 * x)
}

/// [`parallax_direction`] of four rays in SIMD lanes, unit directions `d`; the results are
/// unit vectors (lanes outside the proxy keep `d`).
#[inline(always)]
pub fn parallax_direction4(
    proxy: Option<&ProbeShape>,
    capture: Vec3,
    p: &Vec3x4,
    d: &Vec3x4,
) -> Vec3x4 {
    let Some(proxy) = proxy else {
        return *d;
    };
    let (t, inside) = proxy.exit_distance4(p, d);
    let hit = p.add_scaled(*d, t) - Vec3x4::splat(capture);
    let len2 = hit.dot(hit);
    let ok = inside & len2.cmpgt(Vec4::ZERO);
    Vec3x4::select(ok, hit.scale(Vec4::ONE / len2.sqrt()), *d)
}

/// [`blend_weights`] in SIMD lanes: `weights` scaled in place where they sum to more than 1;
/// returns the environment's weight per lane.
#[inline(always)]
pub fn blend_weights4(weights: &mut [Vec4]) -> Vec4 {
    let sum = weights.iter().fold(Vec4::ZERO, |a, &w| a + w);
    let over = sum.cmpgt(Vec4::ONE);
    let scale = Vec4::select(over, Vec4::ONE / sum, Vec4::ONE);
    for w in weights.iter_mut() {
        *w *= scale;
    }
    Vec4::select(over, Vec4::ZERO, Vec4::ONE - sum)
}

/// How far four points in a box's frame are inside it (to the nearest face).
#[inline(always)]
fn box_depth4(q: &Vec3x4, half_size: Vec3) -> Vec4 {
    (Vec4::splat(half_size.x) - q.x.abs())
        .min(Vec4::splat(half_size.y) - q.y.abs())
        .min(Vec4::splat(half_size.z) - q.z.abs())
}

/// Four points in a box's frame.
#[inline(always)]
fn local4(p: &Vec3x4, center: Vec3, rotation: Mat3) -> Vec3x4 {
    let q = *p - Vec3x4::splat(center);
    if rotation == Mat3::IDENTITY {
        q
    } else {
        q.transform(&rotation.transpose())
    }
}

/// Blends the weights of the probes at a point: when they sum to more than 1 they are
/// scaled to sum to 1; otherwise the environment takes what is left. Returns the
/// environment's weight, so that the probes' and the environment's always sum to 1. This
/// is how Godot accumulates reflection probes (a probe's blend weight adds up in the
/// alpha of `reflection_accum`, the sum is divided out past 1, the sky fills the rest):
/// continuous in every weight, so no seam where a volume's band starts or ends.
pub fn blend_weights(weights: &mut [f32]) -> f32 {
    let sum: f32 = weights.iter().sum();
    if sum > 1.0 {
        for w in weights.iter_mut() {
            *w /= sum;
        }
        0.0
    } else {
        1.0 - sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Probe {
        let shape = ProbeShape::Box {
            center: Vec3::new(0.0, 1.5, 0.0),
            half_size: Vec3::new(3.0, 1.5, 2.0),
            rotation: Mat3::IDENTITY,
        };
        Probe {
            name: "room".into(),
            position: Vec3::new(0.5, 1.0, -0.5),
            proxy: Some(shape),
            influence: shape,
            blend: 0.5,
            size: 64,
            refresh: ProbeRefresh::Once,
            mirror_depth: None,
            ibl: IblSpec::default(),
        }
    }

    #[test]
    fn a_ray_that_hits_a_wall_is_looked_up_toward_its_hit_point() {
        let probe = room();
        // From (1, 0.5, 1) along (1, 1, 0)/√2 the ray meets the ceiling y = 3 first (after
        // 2.5 in y, 2.5 in x: x = 3.5 > 3, so the wall x = 3 first, at t·/√2 = 2, y = 2.5).
        let p = Vec3::new(1.0, 0.5, 1.0);
        let d = Vec3::new(1.0, 1.0, 0.0).normalize();
        let hit = Vec3::new(3.0, 2.5, 1.0);
        let t = probe.proxy.unwrap().exit_distance(p, d).unwrap();
        assert!((t - 2.0 * std::f32::consts::SQRT_2).abs() < 1e-5, "{t}");
        let want = (hit - probe.position).normalize();
        let got = probe.lookup_direction(p, d);
        println!("lookup {got} want {want}");
        assert!((got - want).length() < 1e-6);
        // Every face, from several points: the lookup points at the hit, which lies on
        // the face.
        for (d, face) in [
            (Vec3::X, 0),
            (Vec3::NEG_X, 0),
            (Vec3::Y, 1),
            (Vec3::NEG_Y, 1),
            (Vec3::Z, 2),
            (Vec3::NEG_Z, 2),
        ] {
            for p in [Vec3::new(-2.0, 0.2, 1.5), Vec3::new(2.9, 2.9, -1.9)] {
                let t = probe.proxy.unwrap().exit_distance(p, d).unwrap();
                let hit = p + d * t;
                let on_face = (hit - Vec3::new(0.0, 1.5, 0.0)).abs()[face];
                let half = [3.0, 1.5, 2.0][face];
                assert!((on_face - half).abs() < 1e-5, "{p} {d}: {hit}");
                let l = probe.lookup_direction(p, d);
                assert!(l.cross(hit - probe.position).length() < 1e-5);
                assert!(l.dot(hit - probe.position) > 0.0);
            }
        }
    }

    #[test]
    fn a_rotated_box_and_a_sphere_are_left_where_they_are() {
        let rotation = crate::object::euler_xyz_degrees(Vec3::new(0.0, 30.0, 0.0));
        let b = ProbeShape::Box {
            center: Vec3::new(1.0, 0.0, 0.0),
            half_size: Vec3::new(2.0, 1.0, 0.5),
            rotation,
        };
        // Along the box's own x axis from its centre the exit is at 2.
        let t = b
            .exit_distance(Vec3::new(1.0, 0.0, 0.0), rotation.x_axis)
            .unwrap();
        assert!((t - 2.0).abs() < 1e-5, "{t}");
        let s = ProbeShape::Sphere {
            center: Vec3::ZERO,
            radius: 2.0,
        };
        let t = s
            .exit_distance(Vec3::new(1.0, 0.0, 0.0), Vec3::NEG_X)
            .unwrap();
        assert!((t - 3.0).abs() < 1e-6, "{t}");
        assert_eq!(s.exit_distance(Vec3::new(3.0, 0.0, 0.0), Vec3::NEG_X), None);
        assert_eq!(b.exit_distance(Vec3::new(9.0, 0.0, 0.0), Vec3::X), None);
        let bounds = b.bounds();
        for c in b.corners().unwrap() {
            assert!(c.cmpge(bounds.min - 1e-5).all() && c.cmple(bounds.max + 1e-5).all());
        }
    }

    #[test]
    fn the_lanes_compute_what_the_scalar_formulas_do() {
        let rotation = crate::object::euler_xyz_degrees(Vec3::new(10.0, 35.0, -20.0));
        let shapes = [
            ProbeShape::Box {
                center: Vec3::new(0.2, 1.0, -0.3),
                half_size: Vec3::new(2.0, 1.0, 1.5),
                rotation,
            },
            ProbeShape::Box {
                center: Vec3::new(0.2, 1.0, -0.3),
                half_size: Vec3::new(2.0, 1.0, 1.5),
                rotation: Mat3::IDENTITY,
            },
            ProbeShape::Sphere {
                center: Vec3::new(0.5, 0.8, 0.0),
                radius: 1.7,
            },
        ];
        let mut seed = 0x9e37_79b9_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32 * 2.0 - 1.0
        };
        let capture = Vec3::new(0.1, 1.1, 0.0);
        let mut worst = 0.0f32;
        for shape in &shapes {
            for _ in 0..500 {
                let p: [Vec3; 4] = std::array::from_fn(|_| {
                    Vec3::new(2.5 * next(), 1.0 + 1.2 * next(), 2.0 * next())
                });
                let d: [Vec3; 4] = std::array::from_fn(|_| {
                    Vec3::new(next(), next(), next()).normalize_or(Vec3::X)
                });
                let (pl, dl) = (Vec3x4::from_array(p), Vec3x4::from_array(d));
                let dirs = parallax_direction4(Some(shape), capture, &pl, &dl).to_array();
                let weights = influence_weight4(shape, 0.3, &pl).to_array();
                for i in 0..4 {
                    let want = parallax_direction(Some(shape), capture, p[i], d[i]);
                    worst = worst.max((dirs[i] - want.normalize()).length());
                    let w = influence_weight(shape, 0.3, p[i]);
                    worst = worst.max((weights[i] - w).abs());
                }
            }
        }
        println!("largest difference between lanes and scalar: {worst:e}");
        assert!(worst < 1e-4, "{worst}");
        let mut w = [Vec4::new(0.2, 0.9, 0.0, 1.0), Vec4::new(0.3, 0.6, 0.0, 1.0)];
        let env = blend_weights4(&mut w);
        for lane in 0..4 {
            let mut s = [w[0][lane], w[1][lane]];
            let sum: f32 = s.iter().sum::<f32>() + env[lane];
            assert!((sum - 1.0).abs() < 1e-6, "{lane}: {sum}");
            let _ = blend_weights(&mut s);
        }
    }

    #[test]
    fn weights_sum_to_one_and_change_continuously_across_the_blend_band() {
        let a = room();
        let mut b = room();
        b.influence = ProbeShape::Sphere {
            center: Vec3::new(2.5, 1.5, 0.0),
            radius: 1.5,
        };
        b.blend = 0.4;
        // March a point along x through both bands and out of the room.
        let steps = 4000;
        let mut last: Option<[f32; 3]> = None;
        let mut largest_jump = 0.0f32;
        for i in 0..=steps {
            let x = -4.0 + 9.0 * i as f32 / steps as f32;
            let p = Vec3::new(x, 1.5, 0.0);
            let mut w = [a.weight(p), b.weight(p)];
            let env = blend_weights(&mut w);
            let all = [w[0], w[1], env];
            assert!(all.iter().all(|w| (0.0..=1.0).contains(w)), "{all:?}");
            assert!((all.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{x}: {all:?}");
            if let Some(prev) = last {
                for k in 0..3 {
                    largest_jump = largest_jump.max((all[k] - prev[k]).abs());
                }
            }
            last = Some(all);
        }
        // The step is 9/4000 = 0.00225; smoothstep's steepest slope is 1.5/blend, so no
        // weight may move by more than 1.5 · 0.00225 / 0.4 ≈ 0.0084 in one step (a hard
        // edge would jump by up to 1).
        println!("largest weight change between neighbouring points: {largest_jump}");
        assert!(largest_jump < 0.009, "{largest_jump}");
        // Deep inside the room only, deep inside both, outside.
        let mut w = [a.weight(Vec3::new(-2.0, 1.5, 0.0)), 0.0];
        assert_eq!(blend_weights(&mut w), 0.0);
        let mut w = [a.weight(Vec3::new(9.0, 1.5, 0.0)), 0.0];
        assert_eq!(blend_weights(&mut w), 1.0);
    }
}
