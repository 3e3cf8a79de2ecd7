//! How the one-texel border of a [`BorderedImage`] continues the image, and the images
//! made from pictures with such a border.

use glam::Vec3A;
use image::Rgb32FImage;
use rayon::prelude::*;

use super::image::BorderedImage;

/// How the one-texel border of a [`BorderedImage`] continues the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Border {
    /// Repeat the edge texel (GL `CLAMP_TO_EDGE`).
    Clamp,
    /// Equirectangular: wrap left/right; above the top row (and below the bottom row) lies
    /// the same row half a turn round, across the pole.
    Equirect,
    /// Octahedral: the square's edges fold onto themselves mirrored, the corners onto the
    /// opposite corner (Engelhardt & Dachsbacher 2008, §3.2).
    Octahedral,
    /// Left alone: the owner fills it (cube maps and paraboloids).
    External,
}

impl BorderedImage {
    /// From an image (row 0 at the top), borders by `border`.
    pub(crate) fn from_image(img: &Rgb32FImage, border: Border) -> Self {
        let (w, h) = (img.width() as usize, img.height() as usize);
        let mut p = Self::new(w, h);
        let raw = img.as_raw();
        p.rows_mut().for_each(|(j, row)| {
            let src = &raw[j * w * 3..(j + 1) * w * 3];
            for (dst, px) in row.iter_mut().zip(src.chunks_exact(3)) {
                *dst = Vec3A::new(px[0], px[1], px[2]);
            }
        });
        p.fill_border(border);
        p
    }

    /// Fills the border ring by `border`.
    pub(crate) fn fill_border(&mut self, border: Border) {
        if border == Border::External {
            return;
        }
        let (w, h) = (self.w as isize, self.h as isize);
        let ring = border_ring(self.w, self.h);
        for (i, j) in ring {
            let v = match border {
                Border::Clamp => self.get(i.clamp(0, w - 1) as usize, j.clamp(0, h - 1) as usize),
                Border::Equirect => self.equirect_border(i, j),
                Border::Octahedral => {
                    let n = w;
                    let (ii, jj) = match (i < 0 || i >= n, j < 0 || j >= n) {
                        (true, true) => {
                            (if i < 0 { n - 1 } else { 0 }, if j < 0 { n - 1 } else { 0 })
                        }
                        (true, false) => (i.clamp(0, n - 1), n - 1 - j),
                        (false, true) => (n - 1 - i, j.clamp(0, n - 1)),
                        (false, false) => (i, j),
                    };
                    self.get(ii as usize, jj as usize)
                }
                Border::External => unreachable!("returned above"),
            };
            self.set_padded((i + 1) as usize, (j + 1) as usize, v);
        }
    }

    /// The value just outside an equirectangular image at interior coordinates `(i, j)`
    /// (one of them one step outside): columns wrap, and the row above the top is the top
    /// row half a turn round (across the pole), likewise below the bottom.
    fn equirect_border(&self, i: isize, j: isize) -> Vec3A {
        let (w, h) = (self.w as isize, self.h as isize);
        if j >= 0 && j < h {
            return self.get(i.rem_euclid(w) as usize, j as usize);
        }
        let row = if j < 0 { 0 } else { h - 1 } as usize;
        // Half a turn is w/2 columns; with an odd width the opposite point falls between
        // two columns, so take their mean.
        let a = (i + w / 2).rem_euclid(w) as usize;
        if w % 2 == 0 {
            self.get(a, row)
        } else {
            let b = (i + w / 2 + 1).rem_euclid(w) as usize;
            (self.get(a, row) + self.get(b, row)) * 0.5
        }
    }
}

/// The interior coordinates of the border ring of a `w` x `h` image: rows −1 and h, then
/// columns −1 and w (corners once).
pub(crate) fn border_ring(w: usize, h: usize) -> Vec<(isize, isize)> {
    let (w, h) = (w as isize, h as isize);
    let mut v = Vec::with_capacity(2 * (w + h + 2) as usize);
    for i in -1..=w {
        v.push((i, -1));
        v.push((i, h));
    }
    for j in 0..h {
        v.push((-1, j));
        v.push((w, j));
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equirect_border_crosses_the_pole_and_wraps() {
        let mut p = BorderedImage::new(8, 4);
        for j in 0..4 {
            for i in 0..8 {
                p.set(i, j, Vec3A::splat((10 * j + i) as f32));
            }
        }
        p.fill_border(Border::Equirect);
        // Left of column 0 is column 7; above row 0 at column 1 is row 0 at column 5.
        assert_eq!(p.padded(0, 2).x, 17.0);
        assert_eq!(p.padded(9, 2).x, 10.0);
        assert_eq!(p.padded(2, 0).x, 5.0);
        assert_eq!(p.padded(2, 5).x, 35.0);
    }
}
