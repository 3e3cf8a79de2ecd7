//! The error of every pixel, and its heatmap.

use image::{Rgb, Rgb32FImage, RgbImage};

use crate::colormap::inferno;
use crate::error::{CompareError, same_size};
use crate::metrics::{check_mask, srgb8};

/// The error that maps to the top of the heatmap's colour scale by default: 0.25 of the
/// display range (64 of 255 levels). Errors at [`crate::DEFAULT_THRESHOLD`] (0.05) are then
/// dark purple, 0.125 is red-orange, and 0.25 or more is pale yellow: small differences stay
/// visible without the big ones saturating most of the picture.
pub const DEFAULT_HEATMAP_SCALE: f32 = 0.25;

/// The error of every pixel: its largest channel difference, on sRGB-encoded values in
/// [0, 1] (see the crate documentation), row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorMap {
    width: u32,
    height: u32,
    errors: Vec<f32>,
}

impl ErrorMap {
    /// The errors between two 8-bit sRGB images of the same size.
    pub fn of_rgb8(a: &RgbImage, b: &RgbImage) -> Result<ErrorMap, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        let errors = a
            .as_raw()
            .chunks_exact(3)
            .zip(b.as_raw().chunks_exact(3))
            .map(|(pa, pb)| {
                let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap_or(0);
                d as f32 / 255.0
            })
            .collect();
        Ok(ErrorMap {
            width: a.width(),
            height: a.height(),
            errors,
        })
    }

    /// The errors between two linear images, each encoded with [`crate::srgb8`] first.
    pub fn of_linear(a: &Rgb32FImage, b: &Rgb32FImage) -> Result<ErrorMap, CompareError> {
        same_size(a.dimensions(), b.dimensions())?;
        ErrorMap::of_rgb8(&srgb8(a), &srgb8(b))
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The error of pixel (x, y) (0 outside the image).
    pub fn get(&self, x: u32, y: u32) -> f32 {
        if x < self.width && y < self.height {
            self.errors[(y as usize) * self.width as usize + x as usize]
        } else {
            0.0
        }
    }

    /// All errors, row-major.
    pub fn errors(&self) -> &[f32] {
        &self.errors
    }

    /// The mean error over the pixels of `mask` (all pixels with `None`); 0 over none.
    pub fn mean(&self, mask: Option<&[bool]>) -> Result<f64, CompareError> {
        let (sum, n) = self.fold(mask, |e| e as f64)?;
        Ok(if n == 0 { 0.0 } else { sum / n as f64 })
    }

    /// The share (0 to 1) of the pixels of `mask` (all with `None`) whose error exceeds
    /// `threshold`; 0 over none.
    pub fn share_over(&self, threshold: f64, mask: Option<&[bool]>) -> Result<f64, CompareError> {
        let (sum, n) = self.fold(mask, |e| f64::from(u8::from(e as f64 > threshold)))?;
        Ok(if n == 0 { 0.0 } else { sum / n as f64 })
    }

    fn fold(
        &self,
        mask: Option<&[bool]>,
        f: impl Fn(f32) -> f64,
    ) -> Result<(f64, usize), CompareError> {
        if let Some(m) = mask {
            check_mask((self.width, self.height), m)?;
        }
        let mut sum = 0.0;
        let mut n = 0;
        for (i, &e) in self.errors.iter().enumerate() {
            if mask.is_none_or(|m| m[i]) {
                sum += f(e);
                n += 1;
            }
        }
        Ok((sum, n))
    }

    /// The heatmap: each pixel's error `e` coloured `inferno(min(e / scale, 1))`, black for
    /// no error and pale yellow at `scale` or more ([`DEFAULT_HEATMAP_SCALE`] is 0.25). There
    /// is no legend in the picture: the scale is linear and documented here. A `scale` that is
    /// not positive and finite falls back to the default.
    pub fn heatmap(&self, scale: f32) -> RgbImage {
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            DEFAULT_HEATMAP_SCALE
        };
        let mut img = RgbImage::new(self.width, self.height);
        for (px, &e) in img.pixels_mut().zip(&self.errors) {
            *px = Rgb(inferno(e / scale));
        }
        img
    }
}
