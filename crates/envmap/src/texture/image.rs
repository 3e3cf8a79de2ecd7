//! [`BorderedImage`]: a float RGB image stored with a one-texel border, in f32 or half
//! floats ([`Texels`]), and its plain (checked) texel access.

use glam::{Vec3, Vec3A};
use image::Rgb32FImage;
use rayon::prelude::*;

use std::sync::Mutex;

use super::alloc::{PoolTexel, recycle, recycled_texels, zeroed_texels};
use crate::progress::Progress;
use crate::texels::Texels;

/// A texel held in half floats: RGB as IEEE 754 binary16 bits and a zero pad, 8 bytes, so
/// the two texels of a 2x2 block's row are one 16-byte load (what `RGBA16F` is to a GPU).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(8))]
pub(crate) struct Half4(pub(crate) [u16; 4]);

impl Half4 {
    /// `v` rounded to the nearest half float (ties to even), each channel first clamped to
    /// ±[`half::f16::MAX`] (65504) so that no finite texel becomes infinite. Below 2⁻¹⁴ the
    /// halves are subnormal: the error is then at most 2⁻²⁵ rather than 2⁻¹¹ of the value.
    #[inline]
    pub(crate) fn encode(v: Vec3A) -> Self {
        let max = f32::from(half::f16::MAX);
        let h = |x: f32| half::f16::from_f32(x.clamp(-max, max)).to_bits();
        Half4([h(v.x), h(v.y), h(v.z), 0])
    }

    /// The texel as f32: exact, every half float is an f32.
    #[inline]
    pub(crate) fn decode(self) -> Vec3A {
        let f = |b: u16| f32::from(half::f16::from_bits(b));
        Vec3A::new(f(self.0[0]), f(self.0[1]), f(self.0[2]))
    }
}

// SAFETY: all-zero bytes are four zero half floats, black.
unsafe impl PoolTexel for Half4 {
    fn pool() -> &'static Mutex<Vec<Vec<Self>>> {
        // Half-float buffers of dropped large images, kept as the f32 ones are.
        static POOL: Mutex<Vec<Vec<Half4>>> = Mutex::new(Vec::new());
        &POOL
    }
}

/// The texels of a [`BorderedImage`], border included, in its [`Texels`] format.
#[derive(Debug)]
pub(crate) enum Store {
    /// 16 bytes a texel (RGB f32 and a pad: glam's `Vec3A`).
    F32(Vec<Vec3A>),
    /// 8 bytes a texel.
    F16(Vec<Half4>),
}

/// A `w` x `h` RGB float image stored with a one-texel border (`(w+2) x (h+2)` texels).
/// Interior texel `(i, j)` is column `i` (left to right), row `j` (top to bottom).
///
/// Images are made and filtered in f32; [`BorderedImage::set_texels`] then holds one in
/// half floats for lookups, and anything that writes it again goes back to f32 first, but
/// for the two writers that keep the format: the border rules (`set_padded`) and the
/// conversions' streamed rows ([`super::kernel::Band`]), which write every texel.
///
/// Invariant (the unchecked lookups of [`super::kernel`] rely on it): `stride == w + 2` and
/// `data.len() == stride * (h + 2)`, in either format; only this module sets the fields.
#[derive(Clone, Debug)]
pub(crate) struct BorderedImage {
    pub(crate) w: usize,
    pub(crate) h: usize,
    pub(super) stride: usize,
    pub(super) data: Store,
}

impl BorderedImage {
    /// A black image.
    pub(crate) fn new(w: usize, h: usize) -> Self {
        let stride = w + 2;
        Self {
            w,
            h,
            stride,
            data: Store::F32(zeroed_texels(stride * (h + 2))),
        }
    }

    /// An image holding its texels in `format` whose every texel, border included, the
    /// caller writes before any is read: its texels are left as they come, black or the
    /// values of a dropped image of the same size and format (see [`recycled_texels`]). A
    /// writer that produces half floats directly ([`super::kernel::Band::stream`]) then
    /// never holds the image in f32.
    pub(crate) fn for_overwrite(w: usize, h: usize, format: Texels) -> Self {
        let stride = w + 2;
        let n = stride * (h + 2);
        let data = match format {
            Texels::F32 => Store::F32(overwritable_texels(n)),
            Texels::F16 => Store::F16(overwritable_texels(n)),
        };
        Self { w, h, stride, data }
    }

    /// How the texels are held.
    pub(crate) fn texels(&self) -> Texels {
        match self.data {
            Store::F32(_) => Texels::F32,
            Store::F16(_) => Texels::F16,
        }
    }

    /// Holds the texels, border included, in `format`: to half floats each rounds to the
    /// nearest (see [`Half4::encode`]); back to f32 exactly. The border stays a copy of the
    /// texels it continues, as both are rounded alike.
    pub(crate) fn set_texels(&mut self, format: Texels) {
        match (&self.data, format) {
            // Into a buffer on large pages, as every map's: a collected Vec would sit on
            // 4 KiB pages, and a lookup walking a panorama's rows then
            // misses the TLB at nearly every row. The old texels are freed, not kept for
            // reuse: holding them would keep the memory half floats are meant to save.
            (Store::F32(d), Texels::F16) => {
                self.data = Store::F16(mapped(d, |&v| Half4::encode(v)))
            }
            (Store::F16(d), Texels::F32) => self.data = Store::F32(mapped(d, |t| t.decode())),
            _ => {}
        }
    }

    /// The f32 texels, for writing: an image held in half floats goes back to f32 first.
    #[inline]
    pub(super) fn f32_mut(&mut self) -> &mut Vec<Vec3A> {
        if let Store::F16(_) = self.data {
            self.set_texels(Texels::F32);
        }
        match &mut self.data {
            Store::F32(d) => d,
            Store::F16(_) => unreachable!("set_texels(F32) just made the store f32"),
        }
    }

    /// The texel at storage index `k`.
    #[inline]
    fn at(&self, k: usize) -> Vec3A {
        match &self.data {
            Store::F32(d) => d[k],
            Store::F16(d) => d[k].decode(),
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
        self.at((j + 1) * self.stride + i + 1)
    }

    /// Sets interior texel `(i, j)`.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, j: usize, v: Vec3A) {
        let k = (j + 1) * self.stride + i + 1;
        self.f32_mut()[k] = v;
    }

    /// Texel at padded coordinates `(x, y)` = interior `(x − 1, y − 1)`.
    #[cfg(test)]
    pub(crate) fn padded(&self, x: usize, y: usize) -> Vec3A {
        self.at(y * self.stride + x)
    }

    /// Sets padded texel `(x, y)` in the image's own format (a half-float image rounds `v`
    /// as [`Half4::encode`] does): the border rules write through this, and a border copied
    /// from texels already rounded stays exactly their copy.
    #[inline]
    pub(crate) fn set_padded(&mut self, x: usize, y: usize, v: Vec3A) {
        let k = y * self.stride + x;
        match &mut self.data {
            Store::F32(d) => d[k] = v,
            Store::F16(d) => d[k] = Half4::encode(v),
        }
    }

    /// The interior rows, in parallel, as `(row index, row texels)`.
    pub(crate) fn rows_mut(
        &mut self,
    ) -> impl IndexedParallelIterator<Item = (usize, &mut [Vec3A])> + '_ {
        let (w, h, stride) = (self.w, self.h, self.stride);
        self.f32_mut()
            .par_chunks_mut(stride)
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

impl Clone for Store {
    /// A copy on large pages, as every map's buffer (`Vec::clone` would put it on 4 KiB
    /// pages, which a lookup walking a panorama's rows misses the TLB on).
    fn clone(&self) -> Self {
        match self {
            Store::F32(d) => Store::F32(mapped(d, |&t| t)),
            Store::F16(d) => Store::F16(mapped(d, |&t| t)),
        }
    }
}

/// `n` texels the caller overwrites every one of: a kept buffer of a dropped image, else
/// fresh zeroed memory advised onto large pages.
fn overwritable_texels<T: PoolTexel>(n: usize) -> Vec<T> {
    recycled_texels(n).unwrap_or_else(|| zeroed_texels(n))
}

/// `f` of every texel of `d`, in parallel, into fresh memory on large pages. Not into a kept
/// buffer: only the conversions take those (`tests/buffer_reuse.rs` counts them while the
/// other tests of its binary run).
fn mapped<S: Sync, T: PoolTexel + Send>(d: &[S], f: impl Fn(&S) -> T + Sync) -> Vec<T> {
    let mut out: Vec<T> = zeroed_texels(d.len());
    out.par_iter_mut().zip(d).for_each(|(o, s)| *o = f(s));
    out
}

impl Drop for BorderedImage {
    fn drop(&mut self) {
        match &mut self.data {
            Store::F32(d) => recycle(std::mem::take(d)),
            Store::F16(d) => recycle(std::mem::take(d)),
        }
    }
}

/// Converts a stored [`Vec3A`] texel to the public [`Vec3`].
#[inline]
pub(crate) fn to_vec3(v: Vec3A) -> Vec3 {
    Vec3::from(v)
}
