//! Error figures of plain value buffers (linear radiance, sRGB bytes, f64 samples) and of
//! environments over the sphere: what the tests, the benchmarks and the examples measure when
//! they compare values rather than PNG-ready images. [`crate::Metrics`] is the image-level
//! measure on 8-bit sRGB.

use envmap::Environment;
use envmap::metrics::fibonacci_direction;

/// A value the buffer metrics compare: it says how far it is from another.
pub trait Value: Copy {
    /// `self − other` as f64 (its absolute value for unsigned bytes). An f32 difference is
    /// taken in f32, then widened.
    fn diff(self, other: Self) -> f64;
}

impl Value for f32 {
    #[inline]
    fn diff(self, other: f32) -> f64 {
        (self - other) as f64
    }
}

impl Value for f64 {
    #[inline]
    fn diff(self, other: f64) -> f64 {
        self - other
    }
}

impl Value for u8 {
    #[inline]
    fn diff(self, other: u8) -> f64 {
        self.abs_diff(other) as f64
    }
}

/// Mean squared difference of two buffers of one length: `Σ (a_i − b_i)² / n`; 0 for empty
/// buffers.
///
/// # Panics
/// When the buffers' lengths differ.
pub fn mse<T: Value>(a: &[T], b: &[T]) -> f64 {
    assert_eq!(a.len(), b.len(), "psnr of buffers of different lengths");
    a.iter()
        .zip(b)
        .map(|(&x, &y)| x.diff(y).powi(2))
        .sum::<f64>()
        / a.len().max(1) as f64
}

/// Peak signal-to-noise ratio in dB of `a` against `b` (buffers of one length, e.g. flat
/// RGB) for a signal peak of `peak` (1 for values in [0, 1], 255 for bytes):
/// `10 log10(peak² / MSE)`; infinite when they are equal.
///
/// # Panics
/// When the buffers' lengths differ.
pub fn psnr<T: Value>(a: &[T], b: &[T], peak: f64) -> f64 {
    let mse = mse(a, b);
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (peak.powi(2) / mse).log10()
    }
}

/// The largest absolute difference of two buffers of one length; 0 for empty ones.
///
/// # Panics
/// When the buffers' lengths differ.
pub fn max_abs<T: Value>(a: &[T], b: &[T]) -> f64 {
    assert_eq!(a.len(), b.len(), "max_abs of buffers of different lengths");
    a.iter()
        .zip(b)
        .map(|(&x, &y)| x.diff(y).abs())
        .fold(0.0, f64::max)
}

/// Error of `env` against an exact `reference` over `n` evenly spread directions
/// (`envmap::metrics::fibonacci_direction`): `(PSNR with peak 1, largest channel error)`.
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

/// Writes `img` as `name` into the folder the `SPECULUM_TEST_IMAGES` environment variable
/// names, when it is set, so that a test's images can be looked at; does nothing otherwise.
/// What every crate's image tests call.
pub fn save_for_inspection(name: &str, img: &image::Rgb32FImage) {
    if let Some(dir) = std::env::var_os("SPECULUM_TEST_IMAGES") {
        let dir = std::path::Path::new(&dir);
        // Best effort: a test must not fail because its picture could not be kept.
        let _ = std::fs::create_dir_all(dir);
        let _ = envmap::io::save_image(dir.join(name), img);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_offset_gives_the_textbook_psnr() {
        // Every value off by 0.1: MSE 0.01, PSNR = 10 log10(1 / 0.01) = 20 dB.
        let a = [0.2f32; 30];
        let b = [0.3f32; 30];
        assert!((mse(&a, &b) - 0.01).abs() < 1e-8);
        assert!((psnr(&a, &b, 1.0) - 20.0).abs() < 1e-5);
        // With peak 2 the same error is 6.02 dB better: 10 log10(4).
        assert!((psnr(&a, &b, 2.0) - 20.0 - 10.0 * 4f64.log10()).abs() < 1e-5);
        assert!((max_abs(&a, &b) - 0.1).abs() < 1e-7);
    }

    #[test]
    fn bytes_match_the_image_metrics() {
        // One byte of 300 off by 255 at peak 255: MSE = 255² / 300, PSNR = 10 log10(300).
        let a = [0u8; 300];
        let mut b = a;
        b[17] = 255;
        assert!((psnr(&a, &b, 255.0) - 10.0 * 300f64.log10()).abs() < 1e-9);
        assert_eq!(max_abs(&a, &b), 255.0);
        // Unsigned: the order does not matter.
        assert_eq!(psnr(&b, &a, 255.0), psnr(&a, &b, 255.0));
    }

    #[test]
    fn equal_buffers_have_infinite_psnr_and_empty_ones_no_error() {
        let a = [0.5f64, 0.25, 1.0];
        assert!(psnr(&a, &a, 1.0).is_infinite());
        assert_eq!(max_abs(&a, &a), 0.0);
        assert_eq!(mse::<f32>(&[], &[]), 0.0);
    }

    #[test]
    #[should_panic(expected = "different lengths")]
    fn buffers_of_different_lengths_are_refused() {
        psnr(&[0.0f32; 3], &[0.0f32; 6], 1.0);
    }

    #[test]
    fn an_environment_against_itself_and_against_another() {
        let c = envmap::procedural::Constant(glam::Vec3::splat(0.5));
        let (p, worst) = env_error(&c, &c, 1000);
        assert!(p.is_infinite() && worst == 0.0);
        // Off by 0.25 in every channel everywhere: 20 log10(4) = 12.04 dB.
        let d = envmap::procedural::Constant(glam::Vec3::splat(0.75));
        let (p, worst) = env_error(&c, &d, 1000);
        assert!((p - 20.0 * 4f64.log10()).abs() < 1e-6, "{p}");
        assert!((worst - 0.25).abs() < 1e-7, "{worst}");
    }
}
