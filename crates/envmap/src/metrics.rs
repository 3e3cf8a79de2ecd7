//! Measuring environment maps: direction sets, used by the tests, the benchmark and anyone
//! checking a conversion. The error figures themselves (PSNR, `env_error`) are the compare
//! crate's, the project's one implementation.

use glam::Vec3;

/// The `k`-th of `n` directions spread evenly over the sphere (a Fibonacci lattice, points
/// at equal-area latitudes and golden-angle longitudes; Swinbank & Purser 2006).
pub fn fibonacci_direction(k: usize, n: usize) -> Vec3 {
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    let y = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = golden * k as f64;
    Vec3::new((r * phi.cos()) as f32, y as f32, (r * phi.sin()) as f32)
}
