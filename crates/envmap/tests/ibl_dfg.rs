//! Oracles of the split-sum DFG table (`envmap::ibl::dfg`): Hammersley sampling against a
//! 64 x 64-point Gauss–Legendre integration, closed-form corners, and the white furnace
//! (A + B is the directional albedo, integrated independently over the hemisphere of l).

use std::f64::consts::PI;

use envmap::ibl::dfg::{DEFAULT_DFG_SAMPLES, DfgTable, integrate};
use envmap::ibl::ggx::{d_ggx_f64, v_smith_correlated};

/// The `n` Gauss–Legendre nodes and weights on [0, 1] (Newton's iteration on P_n from
/// the Chebyshev guesses; Abramowitz & Stegun 25.4.29).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (x + 1.0), 0.5 * w));
    }
    out
}

/// (A, B) by quadrature: the same integral as `integrate` (over h, through the GGX CDF
/// variable u, so the integrand `4 V (n·l)(v·h)/(n·h)` is smooth), with 64 Gauss–Legendre
/// nodes in u and 64 in φ ∈ [0, 2π].
fn quadrature(nov: f64, roughness: f64) -> (f64, f64) {
    let alpha = (roughness * roughness).max(1e-4);
    let a2 = alpha * alpha;
    let v = [(1.0 - nov * nov).sqrt(), 0.0, nov];
    let gl = gauss_legendre(64);
    let (mut a, mut b) = (0.0, 0.0);
    for &(u, wu) in &gl {
        let cos = ((1.0 - u) / (1.0 + (a2 - 1.0) * u)).sqrt();
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        for &(t, wt) in &gl {
            let phi = 2.0 * PI * t;
            let h = [sin * phi.cos(), sin * phi.sin(), cos];
            let voh = v[0] * h[0] + v[1] * h[1] + v[2] * h[2];
            let nol = 2.0 * voh * h[2] - v[2];
            if nol <= 0.0 || voh <= 0.0 {
                continue;
            }
            let w = 4.0 * v_smith_correlated(nov, nol, alpha) * nol * voh / cos;
            let fc = (1.0 - voh).powi(5);
            a += wu * wt * (1.0 - fc) * w;
            b += wu * wt * fc * w;
        }
    }
    (a, b)
}

/// The directional albedo `∫ D V (n·l) dl` at F = 1 over the hemisphere of l, midpoint
/// rule in (cos θ_l, φ_l): independent of any sampling of h.
fn albedo(nov: f64, roughness: f64) -> f64 {
    let alpha = roughness * roughness;
    let v = [(1.0 - nov * nov).sqrt(), 0.0, nov];
    let (nm, np) = (1000, 400);
    let mut s = 0.0;
    for i in 0..nm {
        let nol = (i as f64 + 0.5) / nm as f64;
        let sin = (1.0 - nol * nol).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let l = [sin * phi.cos(), sin * phi.sin(), nol];
            let h = [v[0] + l[0], v[1] + l[1], v[2] + l[2]];
            let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let noh = h[2] / len;
            let f = d_ggx_f64(noh, alpha) * v_smith_correlated(nov, nol, alpha);
            s += f * nol * (2.0 * PI / np as f64) / nm as f64;
        }
    }
    s
}

#[test]
fn sampling_matches_64_point_quadrature() {
    let mut worst = 0.0f64;
    for &nov in &[0.05, 0.2, 0.5, 0.8, 0.99] {
        for &r in &[0.1, 0.3, 0.5, 0.7, 1.0] {
            let (a, b) = integrate(nov as f32, r as f32, DEFAULT_DFG_SAMPLES);
            let (qa, qb) = quadrature(nov, r);
            worst = worst.max((a as f64 - qa).abs()).max((b as f64 - qb).abs());
        }
    }
    eprintln!(
        "DFG: {DEFAULT_DFG_SAMPLES} Hammersley samples vs 64x64 Gauss–Legendre: worst {worst:.2e}"
    );
    // Measured: 2.9e-3 (the worst at N·V = 0.05; 8.2e-3 with 1024 samples).
    assert!(worst < 3.5e-3, "worst {worst}");
}

#[test]
fn corners_match_their_closed_forms() {
    // Roughness 0: D is a delta at h = n, G = 1: A = 1 − (1 − μ)⁵, B = (1 − μ)⁵ (Schlick).
    for &nov in &[0.1f32, 0.5, 1.0] {
        let (a, b) = integrate(nov, 0.0, 1024);
        let fc = (1.0 - nov).powi(5);
        assert!(
            (a - (1.0 - fc)).abs() < 2e-3 && (b - fc).abs() < 2e-3,
            "μ {nov}: {a} {b}"
        );
    }
    // Roughness 1, N·V = 1: D = 1/π, V = 1/(2 (1 + n·l)), so A + B = ∫₀¹ μ/(1+μ) dμ =
    // 1 − ln 2, and B = ∫₀¹ μ/(1+μ) (1 − √((1+μ)/2))⁵ dμ (v·h = cos(θ_l/2)).
    let (a, b) = integrate(1.0, 1.0, 4096);
    let m = 100_000;
    let want_b: f64 = (0..m)
        .map(|k| {
            let mu = (k as f64 + 0.5) / m as f64;
            mu / (1.0 + mu) * (1.0 - ((1.0 + mu) / 2.0).sqrt()).powi(5) / m as f64
        })
        .sum();
    let total = 1.0 - 2f64.ln();
    eprintln!(
        "corner (1, 1): A + B {} vs {total}, B {b} vs {want_b}",
        a + b
    );
    // Measured: A + B off by 1.2e-4, B by 4e-11.
    assert!(((a + b) as f64 - total).abs() < 3e-4, "A + B = {}", a + b);
    assert!((b as f64 - want_b).abs() < 1e-6, "B = {b}");
}

#[test]
fn the_white_furnace_albedo_is_a_plus_b() {
    let table = DfgTable::new(32, DEFAULT_DFG_SAMPLES).unwrap();
    let mut worst = 0.0f64;
    for &(i, j) in &[
        (2u32, 16u32),
        (16, 16),
        (30, 16),
        (4, 24),
        (16, 31),
        (28, 31),
        (16, 8),
    ] {
        let nov = (i as f64 + 0.5) / 32.0;
        let r = (j as f64 + 0.5) / 32.0;
        let (a, b) = table.get(i, j);
        let e = albedo(nov, r);
        worst = worst.max(((a + b) as f64 - e).abs());
        // Energy is lost, never gained, by single scattering.
        assert!(a + b <= 1.0 + 1e-3, "A + B = {} at ({nov}, {r})", a + b);
    }
    eprintln!("DFG furnace: worst |A + B − albedo| {worst:.2e}");
    // Measured: 2.7e-3.
    assert!(worst < 3e-3, "worst {worst}");
    // The table is the integral at its texel centres, and lookups interpolate it.
    let (a, b) = table.lookup((16.5 / 32.0) as f32, (8.5 / 32.0) as f32);
    assert_eq!((a, b), table.get(16, 8));
}
