//! [`BorderedImage`]: a float RGB image stored with a one-texel border, and its plain
//! (checked) texel access.

use glam::{Vec3, Vec3A};
use image::Rgb32FImage;
use rayon::prelude::*;

use super::alloc::{recycle, recycled_texels, zeroed_texels};
use crate::progress::Progress;

/// A `w` x `h` RGB float image stored with a one-texel border (`(w+2) x (h+2)` texels).
/// Interior texel `(i, j)` is column `i` (left to right), row `j` (top to bottom).
///
/// Invariant (the unchecked lookups of [`super::kernel`] rely on it): `stride == w + 2` and
/// `data.len() == stride * (h + 2)`; only this module's constructors set the fields.
#[derive(Clone, Debug)]
pub(crate) struct BorderedImage {
    pub(crate) w: usize,
    pub(crate) h: usize,
    pub(super) stride: usize,
    pub(super) data: Vec<Vec3A>,
}

impl BorderedImage {
    /// A black image.
    pub(crate) fn new(w: usize, h: usize) -> Self {
        let stride = w + 2;
        Self {
            w,
            h,
            stride,
            data: zeroed_texels(stride * (h + 2)),
        }
    }

    /// An image whose every texel, border included, the caller writes before any is read:
    /// its texels are left as they come, black or the values of a dropped image of the same
    /// size (see [`recycled_texels`]).
    pub(crate) fn for_overwrite(w: usize, h: usize) -> Self {
        let stride = w + 2;
        let n = stride * (h + 2);
        Self {
            w,
            h,
            stride,
            data: recycled_texels(n).unwrap_or_else(|| zeroed_texels(n)),
        }
    }

    /// The interior as an image (row 0 at the top).
    pub(crate) fn to_image(&self) -> Rgb32FImage {
        let mut raw = vec![0.0f32; self.w * self.h * 3];
        raw.par_chunks_mut(self.w * 3)
            .enumerate()
            .for_each(|(j, out)| {
                for (i, px) in out.chunks_exact_mut(3).enumerate() {
                    let v = self.get(i, j);
                    px.copy_from_slice(&[v.x, v.y, v.z]);
                }
            });
        Rgb32FImage::from_raw(self.w as u32, self.h as u32, raw)
            .expect("buffer size matches the image size")
    }

    /// Interior texel `(i, j)`.
    #[inline]
    pub(crate) fn get(&self, i: usize, j: usize) -> Vec3A {
        self.data[(j + 1) * self.stride + i + 1]
    }

    /// Sets interior texel `(i, j)`.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, j: usize, v: Vec3A) {
        self.data[(j + 1) * self.stride + i + 1] = v;
    }

    /// Texel at padded coordinates `(x, y)` = interior `(x − 1, y − 1)`.
    #[cfg(test)]
    pub(crate) fn padded(&self, x: usize, y: usize) -> Vec3A {
        self.data[y * self.stride + x]
    }

    /// Sets padded texel `(x, y)`.
    #[inline]
    pub(crate) fn set_padded(&mut self, x: usize, y: usize, v: Vec3A) {
        self.data[y * self.stride + x] = v;
    }

    /// The interior rows, in parallel, as `(row index, row texels)`.
    pub(crate) fn rows_mut(
        &mut self,
    ) -> impl IndexedParallelIterator<Item = (usize, &mut [Vec3A])> + '_ {
        let (w, h) = (self.w, self.h);
        self.data
            .par_chunks_mut(self.stride)
            .skip(1)
            .take(h)
            .enumerate()
            .map(move |(j, row)| (j, &mut row[1..=w]))
    }

    /// Fills every interior texel with `f(i, j)` in parallel, reporting rows of texels.
    pub(crate) fn fill(
        &mut self,
        f: impl Fn(usize, usize) -> Vec3A + Sync,
        progress: &dyn Progress,
    ) {
        let w = self.w as u64;
        self.rows_mut().for_each(|(j, row)| {
            for (i, t) in row.iter_mut().enumerate() {
                *t = f(i, j);
            }
            progress.advance(w);
        });
    }

    /// The texel containing `(x, y)` (clamped to the image).
    #[inline]
    pub(crate) fn nearest(&self, x: f32, y: f32) -> Vec3A {
        let i = (x.max(0.0) as usize).min(self.w - 1);
        let j = (y.max(0.0) as usize).min(self.h - 1);
        self.get(i, j)
    }

    /// The mean of the interior.
    #[cfg(test)]
    pub(crate) fn mean(&self) -> Vec3 {
        let mut s = glam::DVec3::ZERO;
        for j in 0..self.h {
            for i in 0..self.w {
                s += Vec3::from(self.get(i, j)).as_dvec3();
            }
        }
        (s / (self.w * self.h) as f64).as_vec3()
    }
}

impl Drop for BorderedImage {
    fn drop(&mut self) {
        recycle(std::mem::take(&mut self.data));
    }
}

/// Converts a stored [`Vec3A`] texel to the public [`Vec3`].
#[inline]
pub(crate) fn to_vec3(v: Vec3A) -> Vec3 {
    Vec3::from(v)
}
