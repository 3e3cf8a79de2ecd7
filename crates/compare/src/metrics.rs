//! Error metrics between two images of the same size, on sRGB-encoded 8-bit values.

use std::fmt;

use image::{Rgb32FImage, RgbImage};

use crate::error::{CompareError, same_size};

/// The default threshold of [`Metrics::over_threshold`]: a pixel counts as *different* when
/// one of its channels is off by more than 0.05 of the display range (13 of 255 levels).
///
/// Why 0.05: two correct renderings of the same surface differ by texture filtering and
/// rounding — bilinear against trilinear lookups, 8-bit quantization, f32 order of operations
/// — by 1 to 3 levels (≈ 0.01); a difference of 13 levels between neighbouring pixels is
/// plainly visible side by side on a normal display. The threshold sits between the two, so
/// the share counts what a viewer would call wrong, not noise.
pub const DEFAULT_THRESHOLD: f64 = 0.05;

/// How different two images are, on sRGB-encoded values in [0, 1] (what the PNGs hold; see
/// the crate documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Peak signal-to-noise ratio in dB with peak 1: `10 log10(1 / MSE)`, the MSE over every
    /// channel of every pixel compared. `+inf` for identical images (and for none compared).
    pub psnr: f64,
    /// Root-mean-square error over every channel of every pixel compared: `sqrt(MSE)`.
    pub rmse: f64,
    /// The largest absolute difference of any channel of any pixel compared.
    pub max_abs: f64,
    /// The share (0 to 1) of the pixels compared whose largest channel error exceeds
    /// [`Metrics::threshold`].
    pub over_threshold: f64,
    /// The threshold `over_threshold` was counted with.
    pub threshold: f64,
    /// How many pixels were compared (all of them, or those of the mask).
    pub pixels: usize,
}

/// A linear image encoded to 8-bit sRGB exactly as `envmap::io::save_image` writes a PNG
/// (clamped to [0, 1], correctly rounded).
pub fn srgb8(img: &Rgb32FImage) -> RgbImage {
    envmap::io::encode_srgb8(img, 0.0)
}

impl Metrics {
    /// The metrics of two 8-bit sRGB images (as decoded from PNG) over all pixels.
    pub fn of_rgb8(a: &RgbImage, b: &RgbImage, threshold: f64) -> Result<Metrics, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        Ok(accumulate(a.as_raw(), b.as_raw(), None, threshold))
    }

    /// The metrics of two 8-bit sRGB images over the pixels where `mask` is true (row-major,
    /// one entry per pixel; e.g. the pixels of one object).
    pub fn of_rgb8_masked(
        a: &RgbImage,
        b: &RgbImage,
        mask: &[bool],
        threshold: f64,
    ) -> Result<Metrics, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        check_mask(a.dimensions(), mask)?;
        Ok(accumulate(a.as_raw(), b.as_raw(), Some(mask), threshold))
    }

    /// The metrics of two linear images, each first encoded with [`srgb8`], over all pixels.
    pub fn of_linear(
        a: &Rgb32FImage,
        b: &Rgb32FImage,
        threshold: f64,
    ) -> Result<Metrics, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        Metrics::of_rgb8(&srgb8(a), &srgb8(b), threshold)
    }

    /// The metrics of two linear images (encoded with [`srgb8`]) over the pixels of `mask`.
    pub fn of_linear_masked(
        a: &Rgb32FImage,
        b: &Rgb32FImage,
        mask: &[bool],
        threshold: f64,
    ) -> Result<Metrics, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        check_mask(a.dimensions(), mask)?;
        Metrics::of_rgb8_masked(&srgb8(a), &srgb8(b), mask, threshold)
    }

    /// The PSNR as text: `41.27 dB`, or `inf dB (identical)`.
    pub fn psnr_text(&self) -> String {
        if self.psnr.is_infinite() {
            "inf dB (identical)".to_string()
        } else {
            format!("{:.2} dB", self.psnr)
        }
    }
}

impl fmt::Display for Metrics {
    /// One line: PSNR, RMSE, maximum error and the share over the threshold.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "PSNR {}, RMSE {:.5}, max error {:.4}, {:.2}% of {} pixels over {}",
            self.psnr_text(),
            self.rmse,
            self.max_abs,
            100.0 * self.over_threshold,
            self.pixels,
            self.threshold
        )
    }
}

pub(crate) fn check_mask((w, h): (u32, u32), mask: &[bool]) -> Result<(), CompareError> {
    let expected = w as usize * h as usize;
    if mask.len() == expected {
        Ok(())
    } else {
        Err(CompareError::MaskSize {
            expected,
            found: mask.len(),
        })
    }
}

/// Sums over the RGB bytes of two images, in integers (exact, and independent of order).
fn accumulate(a: &[u8], b: &[u8], mask: Option<&[bool]>, threshold: f64) -> Metrics {
    let mut sum_sq = 0u64;
    let mut max = 0u8;
    let mut over = 0usize;
    let mut pixels = 0usize;
    // A pixel is over the threshold when its largest byte difference d has d / 255 > t.
    for (i, (pa, pb)) in a.chunks_exact(3).zip(b.chunks_exact(3)).enumerate() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        pixels += 1;
        let mut pixel_max = 0u8;
        for k in 0..3 {
            let d = pa[k].abs_diff(pb[k]);
            sum_sq += d as u64 * d as u64;
            pixel_max = pixel_max.max(d);
        }
        max = max.max(pixel_max);
        if pixel_max as f64 / 255.0 > threshold {
            over += 1;
        }
    }
    let values = 3 * pixels;
    let mse = if values == 0 {
        0.0
    } else {
        sum_sq as f64 / (values as f64 * 255.0 * 255.0)
    };
    Metrics {
        psnr: if mse == 0.0 {
            f64::INFINITY
        } else {
            -10.0 * mse.log10()
        },
        rmse: mse.sqrt(),
        max_abs: max as f64 / 255.0,
        over_threshold: if pixels == 0 {
            0.0
        } else {
            over as f64 / pixels as f64
        },
        threshold,
        pixels,
    }
}
