//! Clipping in homogeneous clip space, before the perspective divide: against the near and
//! far planes, a guard band around the viewport (so fixed-point coordinates stay small), a
//! `w > 0` plane, and the user's clip planes. A triangle crossing a plane is cut into a
//! convex polygon (Sutherland–Hodgman), which is then fanned back into triangles.

use glam::{DVec4, Vec4};

use crate::shader::{ClipVertex, Varyings};
use crate::state::{ClipPlane, MAX_CLIP_PLANES};

/// Guard band in NDC units: geometry is only clipped against x, y = ±GUARD·w, far outside the
/// viewport, so on-screen edges are never moved by x/y clipping.
const GUARD: f32 = 4.0;
/// Smallest `w` kept: protects the divide when depth clipping is off.
const MIN_W: f32 = 1e-6;

/// Built-in planes: near, far, four guard planes, `w > MIN_W`.
const BUILTIN: usize = 7;
/// Most planes a draw can clip against.
pub(crate) const MAX_PLANES: usize = BUILTIN + MAX_CLIP_PLANES;
/// Most vertices of a clipped polygon: each plane can add one.
const MAX_POLY: usize = 3 + MAX_PLANES;

/// A polygon vertex during clipping, in f64.
#[derive(Clone, Copy)]
struct PolyVertex<V> {
    position: DVec4,
    varyings: V,
}

/// The planes of one draw, as `dot(plane, position) - offset >= 0` inside.
#[derive(Clone, Debug)]
pub(crate) struct ClipSet {
    planes: [Vec4; MAX_PLANES],
    offsets: [f32; MAX_PLANES],
    /// Bit `i` set: plane `i` is active.
    active: u32,
}

impl ClipSet {
    pub(crate) fn new(depth_clip: bool, user: &[ClipPlane]) -> Self {
        let mut planes = [Vec4::ZERO; MAX_PLANES];
        let mut offsets = [0.0; MAX_PLANES];
        planes[0] = Vec4::new(0.0, 0.0, 1.0, 0.0); // near: z >= 0
        planes[1] = Vec4::new(0.0, 0.0, -1.0, 1.0); // far: z <= w
        planes[2] = Vec4::new(1.0, 0.0, 0.0, GUARD);
        planes[3] = Vec4::new(-1.0, 0.0, 0.0, GUARD);
        planes[4] = Vec4::new(0.0, 1.0, 0.0, GUARD);
        planes[5] = Vec4::new(0.0, -1.0, 0.0, GUARD);
        planes[6] = Vec4::new(0.0, 0.0, 0.0, 1.0);
        offsets[6] = MIN_W;
        let mut active: u32 = 0b111_1100;
        if depth_clip {
            active |= 0b11;
        }
        for (i, p) in user.iter().take(MAX_CLIP_PLANES).enumerate() {
            planes[BUILTIN + i] = p.0;
            active |= 1 << (BUILTIN + i);
        }
        ClipSet {
            planes,
            offsets,
            active,
        }
    }

    #[inline(always)]
    fn distance(&self, plane: usize, p: Vec4) -> f32 {
        self.planes[plane].dot(p) - self.offsets[plane]
    }

    /// The distance in f64: cutting an edge between far-apart vertices cancels digits.
    fn distance_f64(&self, plane: usize, p: DVec4) -> f64 {
        self.planes[plane].as_dvec4().dot(p) - f64::from(self.offsets[plane])
    }

    /// Bit `i` set: the point is outside active plane `i`. NaN positions are outside all.
    #[inline]
    pub(crate) fn outcode(&self, p: Vec4) -> u32 {
        if !p.is_finite() {
            return self.active | 1 << 31;
        }
        // The built-in planes in two sets of lanes, branch-free: each one's dot product has
        // one or two terms that are not zero, so these are the sums `distance` makes.
        let g = GUARD * p.w;
        let first = Vec4::new(p.z, p.w - p.z, p.x + g, g - p.x);
        let rest = Vec4::new(p.y + g, g - p.y, p.w - MIN_W, 0.0);
        // Outside where not `>= 0`: a NaN distance counts as outside.
        let outside = (!first.cmpge(Vec4::ZERO)).bitmask()
            | ((!rest.cmpge(Vec4::ZERO)).bitmask() & 0b111) << 4;
        let mut code = outside & self.active;
        let mut bits = self.active >> BUILTIN << BUILTIN;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let d = self.distance(i, p);
            if d.is_nan() || d < 0.0 {
                code |= 1 << i;
            }
        }
        code
    }

    /// [`ClipSet::outcode`] by its definition, every active plane's distance in turn.
    #[cfg(test)]
    fn outcode_by_distance(&self, p: Vec4) -> u32 {
        if !p.is_finite() {
            return self.active | 1 << 31;
        }
        (0..MAX_PLANES)
            .filter(|&i| self.active >> i & 1 != 0)
            .filter(|&i| {
                let d = self.distance(i, p);
                d.is_nan() || d < 0.0
            })
            .fold(0, |code, i| code | 1 << i)
    }

    /// Clips a triangle against the planes in `planes` (a mask) and calls `emit` for each
    /// triangle of the fanned result, in order, with the original orientation.
    pub(crate) fn clip_triangle<V: Varyings>(
        &self,
        tri: [ClipVertex<V>; 3],
        planes: u32,
        mut emit: impl FnMut([ClipVertex<V>; 3]),
    ) {
        let blank = PolyVertex {
            position: DVec4::ZERO,
            varyings: V::zero(),
        };
        let mut a = [blank; MAX_POLY];
        let mut b = [blank; MAX_POLY];
        for (dst, src) in a.iter_mut().zip(&tri) {
            *dst = PolyVertex {
                position: src.position.as_dvec4(),
                varyings: src.varyings,
            };
        }
        let mut n = 3;
        let mut bits = planes & self.active;
        while bits != 0 {
            let plane = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let mut m = 0;
            for i in 0..n {
                let cur = a[i];
                let next = a[(i + 1) % n];
                let dc = self.distance_f64(plane, cur.position);
                let dn = self.distance_f64(plane, next.position);
                let cur_in = dc >= 0.0;
                let next_in = dn >= 0.0;
                if cur_in {
                    b[m] = cur;
                    m += 1;
                }
                if cur_in != next_in {
                    // Interpolate from the inside vertex so that an edge shared by two
                    // triangles is cut at exactly the same point in both.
                    let (inside, outside, di, do_) = if cur_in {
                        (cur, next, dc, dn)
                    } else {
                        (next, cur, dn, dc)
                    };
                    let t = di / (di - do_);
                    b[m] = PolyVertex {
                        position: inside.position + (outside.position - inside.position) * t,
                        varyings: inside.varyings.lerp(outside.varyings, t as f32),
                    };
                    m += 1;
                }
            }
            n = m;
            if n < 3 {
                return;
            }
            std::mem::swap(&mut a, &mut b);
        }
        let back = |v: &PolyVertex<V>| ClipVertex {
            position: v.position.as_vec4(),
            varyings: v.varyings,
        };
        for i in 1..n - 1 {
            emit([back(&a[0]), back(&a[i]), back(&a[i + 1])]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcodes_match_every_planes_distance() {
        // SplitMix64 in [-1, 1), spread over many magnitudes, with the values where a
        // distance is exactly zero mixed in.
        let mut state = 5u64;
        let mut next = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            let unit = (z >> 40) as f32 / (1u64 << 23) as f32 - 1.0;
            unit * 10f32.powi((z & 0xF) as i32 - 6)
        };
        let user = [ClipPlane(Vec4::new(0.3, -0.5, 0.1, 0.2))];
        for set in [ClipSet::new(true, &[]), ClipSet::new(false, &user)] {
            let mut outside = 0;
            for i in 0..200_000 {
                let mut p = Vec4::new(next(), next(), next(), next());
                match i % 5 {
                    0 => p.z = 0.0,
                    1 => p.z = p.w,
                    2 => p.x = -GUARD * p.w,
                    3 => p.w = MIN_W,
                    _ => {}
                }
                let code = set.outcode(p);
                assert_eq!(code, set.outcode_by_distance(p), "{p}");
                outside += usize::from(code != 0);
            }
            assert!(outside > 50_000, "only {outside} points outside a plane");
        }
        let nan = Vec4::new(f32::NAN, 0.0, 0.0, 1.0);
        let set = ClipSet::new(true, &[]);
        assert_eq!(set.outcode(nan), set.outcode_by_distance(nan));
    }
}
