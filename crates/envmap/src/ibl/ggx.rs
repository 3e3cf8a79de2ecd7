//! The GGX (Trowbridge–Reitz) microfacet distribution: its normal distribution function,
//! the height-correlated Smith visibility, importance sampling of the NDF and the
//! Hammersley point set the samplers share.
//!
//! Sources: Walter, Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through
//! Rough Surfaces" (eq. 33, the NDF; eq. 35/36, its sampling); Heitz 2014, "Understanding
//! the Masking-Shadowing Function in Microfacet-Based BRDFs" (eq. 99, height-correlated
//! Smith G2); Karis 2013, "Real Shading in Unreal Engine 4" (the split sum, Hammersley
//! sampling of the lobe); the Khronos glTF-IBL-Sampler and glTF 2.0 Appendix B (the same
//! D and V, α = perceptual roughness²).

use glam::Vec3;
use std::f32::consts::PI;

/// The GGX normal distribution function `D(h)` for `n·h = cos θ_h` and `α` (Walter et al.
/// 2007 eq. 33): `α² / (π ((n·h)² (α² − 1) + 1)²)`. Integrates to 1 against `n·h dω_h`.
#[inline]
pub fn d_ggx(noh: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let k = noh * noh * (a2 - 1.0) + 1.0;
    a2 / (PI * k * k)
}

/// [`d_ggx`] in f64 (for the exact references).
#[inline]
pub fn d_ggx_f64(noh: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let k = noh * noh * (a2 - 1.0) + 1.0;
    a2 / (std::f64::consts::PI * k * k)
}

/// The height-correlated Smith visibility `V = G2 / (4 (n·l)(n·v))` (Heitz 2014 eq. 99 as
/// written in glTF 2.0 Appendix B and Filament): `0.5 / (n·v √((n·l)²(1−α²)+α²) + n·l
/// √((n·v)²(1−α²)+α²))`.
#[inline]
pub fn v_smith_correlated(nov: f64, nol: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let gv = nol * (nov * nov * (1.0 - a2) + a2).sqrt();
    let gl = nov * (nol * nol * (1.0 - a2) + a2).sqrt();
    let s = gv + gl;
    if s > 0.0 { 0.5 / s } else { 0.0 }
}

/// [`v_smith_correlated`] in f32, for shading.
#[inline]
pub fn v_smith(nov: f32, nol: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = nol * (nov * nov * (1.0 - a2) + a2).sqrt();
    let gl = nov * (nol * nol * (1.0 - a2) + a2).sqrt();
    let s = gv + gl;
    if s > 0.0 { 0.5 / s } else { 0.0 }
}

/// Point `i` of the `n`-point Hammersley set in `[0, 1)²`: `(i/n, radical inverse of i in
/// base 2)` (Van der Corput's sequence by bit reversal).
#[inline]
pub fn hammersley(i: u32, n: u32) -> (f32, f32) {
    let radical = i.reverse_bits() as f64 / 4_294_967_296.0;
    (i as f32 / n as f32, radical as f32)
}

/// The half vector sampled from the GGX NDF (pdf `D(h) (n·h)` over solid angle) for the
/// uniform point `(u, v)`, in the tangent frame where the normal is +z (Walter et al. 2007
/// eq. 35, 36: `cos θ = √((1−u)/(1+(α²−1)u))`, `φ = 2πv`).
#[inline]
pub fn sample_ggx_half(u: f32, v: f32, alpha: f32) -> Vec3 {
    let a2 = alpha * alpha;
    let cos2 = ((1.0 - u) / (1.0 + (a2 - 1.0) * u)).clamp(0.0, 1.0);
    let cos = cos2.sqrt();
    let sin = (1.0 - cos2).max(0.0).sqrt();
    let phi = 2.0 * PI * v;
    Vec3::new(sin * phi.cos(), sin * phi.sin(), cos)
}

/// A right-handed orthonormal frame `(t, b)` around the unit vector `n` (Duff et al. 2017,
/// "Building an Orthonormal Basis, Revisited", listing 3): continuous except across the
/// plane z = 0's sign change, branch-free.
#[inline]
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Perceptual roughness (glTF's `roughness`) to the GGX `α`: `α = roughness²` (Karis 2013,
/// glTF 2.0 Appendix B).
#[inline]
pub fn alpha_of(roughness: f32) -> f32 {
    roughness * roughness
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ndf_integrates_to_one_against_the_cosine() {
        // ∫ D(h) (n·h) dω_h = 1 (Walter et al. 2007 eq. 4), midpoint rule in cos θ.
        for alpha in [0.05f64, 0.2, 0.5, 1.0] {
            let n = 200_000;
            let mut s = 0.0;
            for k in 0..n {
                let mu = (k as f64 + 0.5) / n as f64;
                s += d_ggx_f64(mu, alpha) * mu * 2.0 * std::f64::consts::PI / n as f64;
            }
            assert!((s - 1.0).abs() < 1e-3, "α {alpha}: {s}");
        }
    }

    #[test]
    fn sampled_half_vectors_follow_the_cdf() {
        // cos θ falls as u grows, so the fraction of samples with cos θ above c is u(c).
        let alpha = 0.3f32;
        let n = 4096;
        let c = 0.98f32;
        let above = (0..n)
            .filter(|&i| {
                let (u, v) = hammersley(i, n);
                sample_ggx_half(u, v, alpha).z > c
            })
            .count() as f32
            / n as f32;
        // u(c) from cos² = (1−u)/(1+(α²−1)u): u = (1 − c²)/(1 + c²(α²−1)).
        let a2 = alpha * alpha;
        let u = (1.0 - c * c) / (1.0 + c * c * (a2 - 1.0));
        assert!((above - u).abs() < 2e-3, "{above} vs {u}");
    }

    #[test]
    fn the_frame_is_orthonormal_everywhere() {
        for k in 0..500 {
            let n = crate::testutil::fib_dir(k, 500);
            let (t, b) = tangent_frame(n);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-4, "{n}");
        }
    }
}
