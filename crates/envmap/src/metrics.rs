//! Measuring environment maps: direction sets and error figures, used by the tests, the
//! benchmark and anyone checking a conversion.

use glam::Vec3;

use crate::environment::Environment;

/// The `k`-th of `n` directions spread evenly over the sphere (a Fibonacci lattice, points
/// at equal-area latitudes and golden-angle longitudes; Swinbank & Purser 2006).
pub fn fibonacci_direction(k: usize, n: usize) -> Vec3 {
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    let y = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = golden * k as f64;
    Vec3::new((r * phi.cos()) as f32, y as f32, (r * phi.sin()) as f32)
}

/// Peak signal-to-noise ratio in dB of `a` against `b` (flat RGB buffers of one length) for
/// a signal peak of `peak`: `10 log10(peak² / MSE)`; infinite when they are equal.
pub fn psnr(a: &[f32], b: &[f32], peak: f32) -> f64 {
    assert_eq!(a.len(), b.len(), "psnr of buffers of different lengths");
    let mse = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        / a.len().max(1) as f64;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * ((peak as f64).powi(2) / mse).log10()
    }
}

/// Error of `env` against an exact `reference` over `n` evenly spread directions:
/// `(psnr with peak 1, max abs channel error)`.
pub fn env_error(env: &dyn Environment, reference: &dyn Environment, n: usize) -> (f64, f32) {
    let mut a = Vec::with_capacity(3 * n);
    let mut b = Vec::with_capacity(3 * n);
    let mut worst = 0.0f32;
    for k in 0..n {
        let d = fibonacci_direction(k, n);
        let (x, y) = (env.sample(d), reference.sample(d));
        worst = worst.max((x - y).abs().max_element());
        a.extend_from_slice(&x.to_array());
        b.extend_from_slice(&y.to_array());
    }
    (psnr(&a, &b, 1.0), worst)
}
