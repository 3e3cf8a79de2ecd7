//! Four 3-vectors in SIMD lanes (structure of arrays), for shading a 2x2 quad's pixels at
//! once: what a GPU's shader core does, on SSE/AVX through glam's `Vec4`. Shaders compute
//! their lookup directions in these lanes and [`crate::Environment::sample4`] takes them as
//! they are, so no lane is moved between the two.

use glam::{BVec4A, Mat3, Vec3, Vec3A, Vec4, Vec4Swizzles};

/// Four 3-vectors, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct Vec3x4 {
    /// The x components.
    pub x: Vec4,
    /// The y components.
    pub y: Vec4,
    /// The z components.
    pub z: Vec4,
}

impl Vec3x4 {
    /// Lanes from four vectors.
    #[inline(always)]
    pub fn from_array(v: [Vec3; 4]) -> Self {
        Vec3x4 {
            x: Vec4::new(v[0].x, v[1].x, v[2].x, v[3].x),
            y: Vec4::new(v[0].y, v[1].y, v[2].y, v[3].y),
            z: Vec4::new(v[0].z, v[1].z, v[2].z, v[3].z),
        }
    }

    /// Lanes from four lookups' results (`w` ignored): [`Vec3x4::from_array`] as a 4x4
    /// transpose in registers (seven shuffles), not through memory.
    #[inline(always)]
    pub fn from_lanes(v: [Vec3A; 4]) -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let [r0, r1, r2, r3] = v.map(__m128::from);
            // SAFETY: SSE is part of x86-64; these are register shuffles.
            unsafe {
                let (t0, t1) = (_mm_unpacklo_ps(r0, r1), _mm_unpacklo_ps(r2, r3));
                let (t2, t3) = (_mm_unpackhi_ps(r0, r1), _mm_unpackhi_ps(r2, r3));
                Vec3x4 {
                    x: _mm_movelh_ps(t0, t1).into(),
                    y: _mm_movehl_ps(t1, t0).into(),
                    z: _mm_movelh_ps(t2, t3).into(),
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Self::from_array(v.map(Vec3::from))
    }

    /// Back to four vectors in SIMD registers (`w` a copy of `z`): [`Vec3x4::to_array`] as a
    /// transpose in registers.
    #[inline(always)]
    pub fn to_lanes(self) -> [Vec3A; 4] {
        self.to_vec4s(self.z).map(Vec3A::from_vec4)
    }

    /// Four 4-vectors `(x, y, z, w)`, one per lane, `w` from its own lanes: the 4x4
    /// transpose in registers, as a shader's colours go out with their alpha.
    #[inline(always)]
    pub fn to_vec4s(self, w: Vec4) -> [Vec4; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            let (x, y, z, w): (__m128, __m128, __m128, __m128) =
                (self.x.into(), self.y.into(), self.z.into(), w.into());
            // SAFETY: SSE is part of x86-64; these are register shuffles.
            unsafe {
                let (t0, t1) = (_mm_unpacklo_ps(x, y), _mm_unpackhi_ps(x, y));
                let (t2, t3) = (_mm_unpacklo_ps(z, w), _mm_unpackhi_ps(z, w));
                [
                    _mm_movelh_ps(t0, t2),
                    _mm_movehl_ps(t2, t0),
                    _mm_movelh_ps(t1, t3),
                    _mm_movehl_ps(t3, t1),
                ]
                .map(Vec4::from)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let w = w.to_array();
            let v = self.to_array();
            std::array::from_fn(|i| v[i].extend(w[i]))
        }
    }

    /// The same vector in every lane.
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        Vec3x4 {
            x: Vec4::splat(v.x),
            y: Vec4::splat(v.y),
            z: Vec4::splat(v.z),
        }
    }

    /// `origin + k · step` in lane `k` (0..4): four pixels along a row of a linear field.
    #[inline(always)]
    pub fn ramp(origin: Vec3, step: Vec3) -> Self {
        let k = Vec4::new(0.0, 1.0, 2.0, 3.0);
        Vec3x4 {
            x: k * step.x + origin.x,
            y: k * step.y + origin.y,
            z: k * step.z + origin.z,
        }
    }

    /// `base + d1 · w1 + d2 · w2` per lane: barycentric interpolation, the operations in the
    /// order `Vec3` arithmetic does them, so the lanes equal the four `Vec3` results.
    #[inline(always)]
    pub fn interpolate(base: Vec3, d1: Vec3, w1: Vec4, d2: Vec3, w2: Vec4) -> Self {
        Vec3x4 {
            x: Vec4::splat(base.x) + Vec4::splat(d1.x) * w1 + Vec4::splat(d2.x) * w2,
            y: Vec4::splat(base.y) + Vec4::splat(d1.y) * w1 + Vec4::splat(d2.y) * w2,
            z: Vec4::splat(base.z) + Vec4::splat(d1.z) * w1 + Vec4::splat(d2.z) * w2,
        }
    }

    /// Back to four vectors.
    #[inline(always)]
    pub fn to_array(self) -> [Vec3; 4] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        [
            Vec3::new(x[0], y[0], z[0]),
            Vec3::new(x[1], y[1], z[1]),
            Vec3::new(x[2], y[2], z[2]),
            Vec3::new(x[3], y[3], z[3]),
        ]
    }

    /// Per-lane dot product.
    #[inline(always)]
    pub fn dot(self, o: Self) -> Vec4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Per-lane `self * s`.
    #[inline(always)]
    pub fn scale(self, s: Vec4) -> Self {
        Vec3x4 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// The fine screen-space x derivative of a 2x2 quad's values (lanes 0 1 the top row,
    /// 2 3 the bottom): in each lane the difference along its row, right minus left
    /// (GLSL's `dFdxFine`).
    #[inline(always)]
    pub fn quad_ddx(self) -> Self {
        let d = |v: Vec4| v.yyww() - v.xxzz();
        Vec3x4 {
            x: d(self.x),
            y: d(self.y),
            z: d(self.z),
        }
    }

    /// The fine y derivative: in each lane the difference along its column, bottom minus
    /// top (GLSL's `dFdyFine`).
    #[inline(always)]
    pub fn quad_ddy(self) -> Self {
        let d = |v: Vec4| v.zwzw() - v.xyxy();
        Vec3x4 {
            x: d(self.x),
            y: d(self.y),
            z: d(self.z),
        }
    }

    /// Per-lane `self + o * t`, in the order `Vec3` arithmetic does `a + b * t`.
    #[inline(always)]
    pub fn add_scaled(self, o: Self, t: Vec4) -> Self {
        Vec3x4 {
            x: self.x + o.x * t,
            y: self.y + o.y * t,
            z: self.z + o.z * t,
        }
    }

    /// Per-lane `self * a + o * b`.
    #[inline(always)]
    pub fn mix(self, a: Vec4, o: Self, b: Vec4) -> Self {
        Vec3x4 {
            x: self.x * a + o.x * b,
            y: self.y * a + o.y * b,
            z: self.z * a + o.z * b,
        }
    }

    /// Per-lane `select(mask, self, o)`.
    #[inline(always)]
    pub fn select(mask: BVec4A, a: Self, b: Self) -> Self {
        Vec3x4 {
            x: Vec4::select(mask, a.x, b.x),
            y: Vec4::select(mask, a.y, b.y),
            z: Vec4::select(mask, a.z, b.z),
        }
    }

    /// Per-lane unit vectors; lanes of zero (or non-finite) length become `fallback`.
    #[inline(always)]
    pub fn normalize_or(self, fallback: Vec3) -> Self {
        let len2 = self.dot(self);
        let inv = Vec4::ONE / len2.sqrt();
        let ok = inv.is_finite_mask() & len2.cmpgt(Vec4::ZERO);
        Vec3x4::select(ok, self.scale(inv), Vec3x4::splat(fallback))
    }

    /// `m · v` per lane.
    #[inline(always)]
    pub fn transform(self, m: &Mat3) -> Self {
        let (c0, c1, c2) = (m.x_axis, m.y_axis, m.z_axis);
        Vec3x4 {
            x: self.x * c0.x + self.y * c1.x + self.z * c2.x,
            y: self.x * c0.y + self.y * c1.y + self.z * c2.y,
            z: self.x * c0.z + self.y * c1.z + self.z * c2.z,
        }
    }
}

impl std::ops::Add for Vec3x4 {
    type Output = Vec3x4;

    /// Per-lane sum.
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Vec3x4 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl std::ops::Mul for Vec3x4 {
    type Output = Vec3x4;

    /// Per-lane, per-component product (`Vec3 * Vec3` in each lane).
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Vec3x4 {
            x: self.x * o.x,
            y: self.y * o.y,
            z: self.z * o.z,
        }
    }
}

impl std::ops::Sub for Vec3x4 {
    type Output = Vec3x4;

    /// Per-lane difference.
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Vec3x4 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolate_equals_vec3_arithmetic_bit_for_bit() {
        // Shaders rely on it: a quad interpolated in lanes must equal the rasterizer's
        // per-pixel `base + d1 * w1 + d2 * w2`.
        let mut seed = 0x2545_f491_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed as f32 / u32::MAX as f32 - 0.5) * 37.0
        };
        for _ in 0..2000 {
            let v = |next: &mut dyn FnMut() -> f32| Vec3::new(next(), next(), next());
            let (base, d1, d2) = (v(&mut next), v(&mut next), v(&mut next));
            let w1 = Vec4::new(next(), next(), next(), next());
            let w2 = Vec4::new(next(), next(), next(), next());
            let lanes = Vec3x4::interpolate(base, d1, w1, d2, w2).to_array();
            for i in 0..4 {
                let one = base + d1 * w1[i] + d2 * w2[i];
                assert_eq!(
                    lanes[i].to_array().map(f32::to_bits),
                    one.to_array().map(f32::to_bits)
                );
            }
        }
    }

    #[test]
    fn transposes_in_registers_equal_the_array_forms() {
        let v: [Vec3A; 4] = std::array::from_fn(|i| {
            let k = i as f32;
            Vec3A::new(k + 0.25, -k - 1.5, f32::from_bits(0x7fc0_0001 + i as u32))
        });
        let lanes = Vec3x4::from_lanes(v);
        let array = Vec3x4::from_array(v.map(Vec3::from));
        for (a, b) in [(lanes.x, array.x), (lanes.y, array.y), (lanes.z, array.z)] {
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
        }
        let w = Vec4::new(1.0, 2.0, -0.0, f32::NAN);
        for (i, (row, one)) in lanes.to_vec4s(w).iter().zip(lanes.to_array()).enumerate() {
            assert_eq!(
                row.to_array().map(f32::to_bits),
                one.extend(w[i]).to_array().map(f32::to_bits)
            );
        }
        for (back, one) in lanes.to_lanes().iter().zip(lanes.to_array()) {
            assert_eq!(
                Vec3::from(*back).to_array().map(f32::to_bits),
                one.to_array().map(f32::to_bits)
            );
        }
    }
}
