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
    let hi = ax.max(ay);
    let lo = ax.min(ay);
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

#[cfg(test)]
mod tests {
    use super::*;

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
