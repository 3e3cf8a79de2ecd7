//! Small numeric kernels shared by the projections.

use std::f32::consts::{FRAC_PI_2, PI};

/// Coefficients of `atan(x)/x ≈ Σ c_k x^(2k)` on `[0, 1]`, a weighted least-squares
/// (Lawson-iterated, near-minimax) fit made for this crate: with Horner evaluation in f32
/// the absolute error of `atan` is below 1.5e-7 rad over the whole range (3e-7 for `atan2`
/// with the rounding of its division), i.e. at the level of f32 rounding itself (an ulp of π/2
/// is 1.2e-7), so it is exact for texture addressing.
const ATAN_COEFFS: [f32; 8] = [
    0.999_999_34,
    -0.333_298_6,
    0.199_465_65,
    -0.139_086_28,
    0.096_421_93,
    -0.055_912_275,
    0.021_862_92,
    -0.004_054_556_6,
];

/// `atan(t)` for `|t| <= 1` (no range reduction: a polynomial, branch-free, vectorizable).
#[inline]
pub fn atan_unit(t: f32) -> f32 {
    let c = &ATAN_COEFFS;
    let s = t * t;
    let p = c[0]
        + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * (c[5] + s * (c[6] + s * c[7]))))));
    p * t
}

/// `atan2(y, x)` in `(−π, π]` to within 3e-7 rad, several times faster than libm's and
/// branch-light, so the equirectangular lookup can afford two per texel. `atan2(0, 0)` = 0.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    // max and min by one comparison, as `atan2_lanes` selects them (NaN included).
    let (hi, lo) = if ay > ax { (ay, ax) } else { (ax, ay) };
    let a = if hi > 0.0 { lo / hi } else { 0.0 };
    let r = atan_unit(a);
    // The octant fix-ups as arithmetic on 0/1 factors, not branches: the octant of
    // neighbouring texels varies unpredictably (radially, on a cube's top face), and
    // mispredicted branches cost more than the whole polynomial.
    let swap = (ay > ax) as u32 as f32;
    let r = r + swap * (FRAC_PI_2 - 2.0 * r);
    let neg_x = (x < 0.0) as u32 as f32;
    let r = r + neg_x * (PI - 2.0 * r);
    r.copysign(y)
}

/// [`atan_unit`] of four values in SIMD lanes: the same operations, so the same values.
#[inline(always)]
pub fn atan_unit_lanes(t: glam::Vec4) -> glam::Vec4 {
    let c = &ATAN_COEFFS;
    let s = t * t;
    let p = s * (s * (s * (s * (s * (s * (s * c[7] + c[6]) + c[5]) + c[4]) + c[3]) + c[2]) + c[1])
        + c[0];
    p * t
}

/// [`atan2`] of four pairs in SIMD lanes: the same operations, so the same values.
#[inline(always)]
pub fn atan2_lanes(y: glam::Vec4, x: glam::Vec4) -> glam::Vec4 {
    use glam::Vec4;
    let (ax, ay) = (x.abs(), y.abs());
    let swap_mask = ay.cmpgt(ax);
    let (hi, lo) = (
        Vec4::select(swap_mask, ay, ax),
        Vec4::select(swap_mask, ax, ay),
    );
    let a = Vec4::select(hi.cmpgt(Vec4::ZERO), lo / hi, Vec4::ZERO);
    let r = atan_unit_lanes(a);
    let swap = Vec4::select(swap_mask, Vec4::ONE, Vec4::ZERO);
    let r = r + swap * (Vec4::splat(FRAC_PI_2) - 2.0 * r);
    let neg_x = Vec4::select(x.cmplt(Vec4::ZERO), Vec4::ONE, Vec4::ZERO);
    let r = r + neg_x * (Vec4::splat(PI) - 2.0 * r);
    r.copysign(y)
}

/// Coefficients of `log2(1 + x) ≈ x·Σ c_k x^k` on `[0, 1)`, a least-squares fit on
/// Chebyshev nodes made for this crate: absolute error below 1.7e-5 (the fit's; a level of
/// detail to within 1e-5 of a level, finer than the 8 fraction bits GPUs keep), and exactly 0
/// at x = 0, so powers of two have their exact logarithm.
const LOG2_COEFFS: [f32; 5] = [
    1.441_879_9,
    -0.708_865_2,
    0.415_245_56,
    -0.193_516_52,
    0.045_268_293,
];

/// `log2` of four floats in SIMD lanes: the exponent plus a polynomial of the mantissa
/// (error below 1.7e-5, exact at powers of two). 0 gives −∞, +∞ gives +∞, NaN and negative
/// values NaN; subnormals give some value below −126. The level of detail of every lookup
/// comes from here, in lanes and one at a time alike (so both give the same levels).
#[inline(always)]
pub fn log2_lanes(v: glam::Vec4) -> glam::Vec4 {
    use glam::Vec4;
    // The exponent e and the mantissa m in [1, 2) of each lane: v = m·2^e.
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of every x86_64 target; glam's Vec4 is an __m128 there.
    let (e, m): (Vec4, Vec4) = unsafe {
        use std::arch::x86_64::*;
        let bits = _mm_castps_si128(v.into());
        let exponent = _mm_and_si128(_mm_srli_epi32::<23>(bits), _mm_set1_epi32(0xff));
        let mantissa = _mm_or_si128(
            _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff)),
            _mm_set1_epi32(0x3f80_0000),
        );
        (
            Vec4::from(_mm_cvtepi32_ps(exponent)) - Vec4::splat(127.0),
            Vec4::from(_mm_castsi128_ps(mantissa)),
        )
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (e, m) = {
        let b = v.to_array().map(f32::to_bits);
        (
            Vec4::from_array(b.map(|b| ((b >> 23) & 0xff) as f32)) - Vec4::splat(127.0),
            Vec4::from_array(b.map(|b| f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000))),
        )
    };
    let x = m - Vec4::ONE;
    let c = &LOG2_COEFFS;
    let p = x
        * (Vec4::splat(c[0])
            + x * (Vec4::splat(c[1])
                + x * (Vec4::splat(c[2]) + x * (Vec4::splat(c[3]) + x * c[4]))));
    let r = e + p;
    let r = Vec4::select(v.cmpeq(Vec4::ZERO), Vec4::NEG_INFINITY, r);
    let r = Vec4::select(v.cmpeq(Vec4::INFINITY), Vec4::INFINITY, r);
    Vec4::select(v.cmplt(Vec4::ZERO) | v.is_nan_mask(), Vec4::NAN, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log2_lanes_is_within_its_error_bound_and_exact_at_powers_of_two() {
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let v = (k as f32 * 1.7e-4 - 17.0).exp2();
            let got = log2_lanes(glam::Vec4::splat(v)).x as f64;
            worst = worst.max((got - (v as f64).log2()).abs());
        }
        assert!(worst < 2e-5, "max error {worst}");
        for e in -126..128 {
            let v = (e as f32).exp2();
            assert_eq!(log2_lanes(glam::Vec4::splat(v)).x, e as f32);
        }
        let s = log2_lanes(glam::Vec4::new(0.0, f32::INFINITY, f32::NAN, -1.0));
        assert_eq!(s.x, f32::NEG_INFINITY);
        assert_eq!(s.y, f32::INFINITY);
        assert!(s.z.is_nan() && s.w.is_nan());
        assert!(log2_lanes(glam::Vec4::splat(1e-40)).x < -126.0);
    }

    #[test]
    fn atan2_matches_libm_everywhere() {
        let mut worst = 0.0f64;
        let n = 20_000;
        for k in 0..n {
            let a = (k as f64 + 0.5) / n as f64 * std::f64::consts::TAU - std::f64::consts::PI;
            for r in [1e-3f64, 1.0, 7.5e4] {
                let (y, x) = ((a.sin() * r) as f32, (a.cos() * r) as f32);
                let exact = (y as f64).atan2(x as f64);
                worst = worst.max((atan2(y, x) as f64 - exact).abs());
            }
        }
        assert!(worst < 4e-7, "max error {worst}");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert!((atan2(0.0, -1.0) - PI).abs() < 1e-7);
        assert!((atan2(1.0, 0.0) - FRAC_PI_2).abs() < 1e-7);
        assert!((atan2(-1.0, 0.0) + FRAC_PI_2).abs() < 1e-7);
    }
}
