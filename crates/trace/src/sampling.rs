//! Random numbers and the sampling routines of the Monte Carlo estimator of physically based
//! surfaces ([`crate::shade`]'s `pbr`): a seeded stream per pixel sample, the GGX visible
//! normals (Heitz 2018), the cosine lobe, and Veach's power heuristic.

use std::f32::consts::PI;

use glam::Vec3;

/// The splitmix64 finalizer (S. Vigna): a bijection of 64-bit words that mixes every bit.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A splitmix64 stream (S. Vigna, "splitmix64.c"): the state advances by the golden-ratio
/// increment and each output is the finalizer of the state. One stream per pixel sample,
/// seeded from the pixel and the sample index alone ([`Rng::for_sample`]), so an image is
/// the same for any number of threads and any order of the rows.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A stream from a 64-bit seed.
    pub fn new(seed: u64) -> Rng {
        Rng {
            state: mix64(seed ^ 0x6a09_e667_f3bc_c909),
        }
    }

    /// The stream of sample `s` of pixel `(x, y)`: each of the three in its own 21 bits
    /// (images up to 2²¹ pixels wide, which the size limit keeps them under), mixed.
    pub fn for_sample(x: u32, y: u32, s: u32) -> Rng {
        let key = (u64::from(x) & 0x1f_ffff)
            | (u64::from(y) & 0x1f_ffff) << 21
            | (u64::from(s) & 0x3f_ffff) << 42;
        Rng::new(mix64(key))
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }

    /// A uniform number in [0, 1) (24 bits, every value exact in f32).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// An orthonormal basis `(t, b)` completing the unit `n` (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited", listing 3): no division by zero anywhere on the sphere.
#[inline]
pub(crate) fn basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A direction about unit `n` from the cosine-weighted hemisphere (Malley's method: a
/// uniform point of the unit disc lifted onto the hemisphere), pdf `n·l / π`.
#[inline]
pub(crate) fn sample_cosine(n: Vec3, u1: f32, u2: f32) -> Vec3 {
    let (t, b) = basis(n);
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let z = (1.0 - u1).max(0.0).sqrt();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize_or(n)
}

/// Smith's masking `G1(v) = 2 (n·v) / (n·v + √(α² + (1 − α²)(n·v)²))` of the GGX
/// distribution (Walter et al. 2007, eq. 34 with Λ of Heitz 2014), the `G1` of the
/// visible-normal distribution.
#[inline]
pub(crate) fn g1_ggx(nov: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    2.0 * nov / (nov + (a2 + (1.0 - a2) * nov * nov).sqrt())
}

/// A GGX microfacet normal sampled from the distribution of normals visible from `v`
/// (Heitz 2018, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4), listing 1),
/// isotropic `α`, about unit `n`; `v` with `n·v > 0`. Its density is
/// `D_v(h) = G1(v) max(0, v·h) D(h) / (n·v)`, so the reflected `l = 2(v·h)h − v` has
/// pdf `G1(v) D(h) / (4 n·v)` ([`pdf_vndf_l`]).
pub(crate) fn sample_vndf(n: Vec3, v: Vec3, alpha: f32, u1: f32, u2: f32) -> Vec3 {
    let (t, b) = basis(n);
    let ve = Vec3::new(v.dot(t), v.dot(b), v.dot(n));
    // The view direction in the hemisphere configuration (stretched to α = 1).
    let vh = Vec3::new(alpha * ve.x, alpha * ve.y, ve.z).normalize_or(Vec3::Z);
    let lensq = vh.x * vh.x + vh.y * vh.y;
    let t1 = if lensq > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    // A point on the projected hemisphere: a disc, its far half squashed by vh.z.
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * (r * phi.sin());
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    // Back to the ellipsoid configuration, then to world space.
    let ne = Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize_or(Vec3::Z);
    (t * ne.x + b * ne.y + n * ne.z).normalize_or(n)
}

/// The pdf (per solid angle) of `l` reflected about a visible normal drawn by
/// [`sample_vndf`]: `G1(v) D(h) / (4 n·v)` (Heitz 2018, eq. 17 with the reflection's
/// Jacobian `1 / (4 v·h)`); zero when `l` is below the surface.
#[inline]
pub(crate) fn pdf_vndf_l(n: Vec3, v: Vec3, l: Vec3, alpha: f32) -> f32 {
    let nov = n.dot(v);
    let nol = n.dot(l);
    if nov <= 0.0 || nol <= 0.0 {
        return 0.0;
    }
    let h = (v + l).normalize_or_zero();
    let noh = n.dot(h).clamp(0.0, 1.0);
    g1_ggx(nov, alpha) * scene::pbr::d_ggx(noh, alpha) / (4.0 * nov)
}

/// Veach's power heuristic with exponent 2 (Veach 1997, thesis §9.2.4, eq. 9.13) for one
/// sample from each of two strategies: the weight of the strategy of density `a` at a
/// point where the other has density `b`.
#[inline]
pub(crate) fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 && (a2 + b2).is_finite() {
        a2 / (a2 + b2)
    } else if a.is_infinite() {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The basis is orthonormal all over the sphere, poles included.
    #[test]
    fn basis_is_orthonormal() {
        let mut rng = Rng::new(7);
        for k in 0..2000 {
            let n = if k < 2 {
                Vec3::new(0.0, 0.0, if k == 0 { 1.0 } else { -1.0 })
            } else {
                sample_cosine(Vec3::Y, rng.next_f32(), rng.next_f32())
                    * if k % 2 == 0 { 1.0 } else { -1.0 }
            };
            let (t, b) = basis(n);
            for (x, y) in [(t, b), (t, n), (b, n)] {
                assert!(x.dot(y).abs() < 1e-5);
            }
            for x in [t, b] {
                assert!((x.length() - 1.0).abs() < 1e-5);
            }
        }
    }

    /// The visible-normal samples have the density [`pdf_vndf_l`] says: its integral over
    /// the hemisphere by the samples' own estimator `∫ g = E[g / pdf]` with `g = pdf` is 1
    /// minus the lost share (reflections below the surface), which a grid quadrature of the
    /// pdf measures independently.
    #[test]
    fn vndf_pdf_integrates_to_the_share_above_the_surface() {
        let n = Vec3::Z;
        for &(alpha, mu) in &[(0.09f32, 0.8f32), (0.49, 0.5), (1.0, 0.2)] {
            let v = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            // The share of samples whose reflection stays above the surface.
            let mut rng = Rng::new(11);
            let count = 200_000;
            let above = (0..count)
                .filter(|_| {
                    let h = sample_vndf(n, v, alpha, rng.next_f32(), rng.next_f32());
                    (2.0 * v.dot(h) * h - v).z > 0.0
                })
                .count() as f64
                / count as f64;
            // The pdf integrated over the hemisphere by a midpoint grid.
            let (nt, np) = (400, 400);
            let mut sum = 0.0f64;
            for i in 0..nt {
                let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                    let l = Vec3::new(
                        (th.sin() * ph.cos()) as f32,
                        (th.sin() * ph.sin()) as f32,
                        th.cos() as f32,
                    );
                    let dw = th.sin()
                        * (std::f64::consts::FRAC_PI_2 / nt as f64)
                        * (std::f64::consts::TAU / np as f64);
                    sum += pdf_vndf_l(n, v, l, alpha) as f64 * dw;
                }
            }
            assert!(
                (sum - above).abs() < 0.01,
                "α {alpha} μ {mu}: ∫pdf {sum:.4}, share above {above:.4}"
            );
        }
    }

    #[test]
    fn streams_differ_by_pixel_and_sample() {
        let a = Rng::for_sample(3, 4, 0).next_u64();
        assert_ne!(a, Rng::for_sample(4, 3, 0).next_u64());
        assert_ne!(a, Rng::for_sample(3, 4, 1).next_u64());
        assert_eq!(a, Rng::for_sample(3, 4, 0).next_u64());
    }
}
