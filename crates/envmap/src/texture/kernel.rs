//! The per-texel kernels, where the time of every lookup and conversion goes: bilinear
//! fetches without bounds checks, and streaming (non-temporal) stores of output rows.
//!
//! The lookups are safe functions that clamp their coordinates themselves: the clamp is the
//! same two instructions the callers used to do before calling an unchecked fetch, so keeping
//! it inside costs nothing and no caller can get it wrong. NaN coordinates clamp to 0 by
//! documented semantics (`f32::max` returns the other operand; x86's `MAXPS` returns its
//! second operand), not by an accident of argument order.

use glam::{Vec3A, Vec4};
use rayon::prelude::*;

use super::image::{BorderedImage, Half4, Store};

/// A texel as stored, which the 2x2 blend reads.
trait Texel: Copy {
    /// The bilinear blend of the 2x2 texels at `p` (top left), `p + 1`, `p + stride` and
    /// `p + stride + 1` with weights `tx` across and `ty` down: down first, then across,
    /// one fused multiply-add each, in f32.
    ///
    /// # Safety
    /// The four texels must lie inside one allocation.
    unsafe fn blend_2x2(p: *const Self, stride: usize, tx: f32, ty: f32) -> Vec3A;
}

impl Texel for Vec3A {
    /// With AVX the two texels of a row are one 32-byte load and both columns blend down
    /// in one instruction.
    #[inline(always)]
    unsafe fn blend_2x2(p: *const Self, stride: usize, tx: f32, ty: f32) -> Vec3A {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
        // SAFETY: the caller guarantees texels p, p + 1, p + stride, p + stride + 1 are in
        // bounds: each row's pair is 32 contiguous bytes; AVX and FMA are enabled at compile
        // time.
        unsafe {
            use std::arch::x86_64::*;
            let top = _mm256_loadu_ps(p.cast::<f32>());
            let bottom = _mm256_loadu_ps(p.add(stride).cast::<f32>());
            blend_rows(top, bottom, tx, ty)
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma")))]
        // SAFETY: as above.
        unsafe {
            blend_texels([*p, *p.add(1), *p.add(stride), *p.add(stride + 1)], tx, ty)
        }
    }
}

impl Texel for Half4 {
    /// With F16C a row's two texels are one 16-byte load, widened to f32 in one
    /// instruction (exactly: every half float is an f32); then the blend of f32 texels.
    #[inline(always)]
    unsafe fn blend_2x2(p: *const Self, stride: usize, tx: f32, ty: f32) -> Vec3A {
        #[cfg(all(
            target_arch = "x86_64",
            target_feature = "avx",
            target_feature = "fma",
            target_feature = "f16c"
        ))]
        // SAFETY: the caller guarantees the four texels are in bounds: each row's pair is
        // 16 contiguous bytes; AVX, FMA and F16C are enabled at compile time.
        unsafe {
            use std::arch::x86_64::*;
            let top = _mm256_cvtph_ps(_mm_loadu_si128(p.cast::<__m128i>()));
            let bottom = _mm256_cvtph_ps(_mm_loadu_si128(p.add(stride).cast::<__m128i>()));
            blend_rows(top, bottom, tx, ty)
        }
        #[cfg(not(all(
            target_arch = "x86_64",
            target_feature = "avx",
            target_feature = "fma",
            target_feature = "f16c"
        )))]
        // SAFETY: as above.
        unsafe {
            let t = [*p, *p.add(1), *p.add(stride), *p.add(stride + 1)].map(Half4::decode);
            blend_texels(t, tx, ty)
        }
    }
}

/// The blend of two rows of two f32 texels each (left texel in the low half).
#[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
#[inline(always)]
fn blend_rows(
    top: std::arch::x86_64::__m256,
    bottom: std::arch::x86_64::__m256,
    tx: f32,
    ty: f32,
) -> Vec3A {
    use std::arch::x86_64::*;
    // SAFETY: AVX and FMA are enabled at compile time; these are register operations.
    unsafe {
        let down = _mm256_fmadd_ps(_mm256_sub_ps(bottom, top), _mm256_set1_ps(ty), top);
        let (left, right) = (
            _mm256_castps256_ps128(down),
            _mm256_extractf128_ps::<1>(down),
        );
        Vec3A::from(_mm_fmadd_ps(_mm_sub_ps(right, left), _mm_set1_ps(tx), left))
    }
}

/// The bilinear taps of eight lanes at texel coordinates `(x, y)` in images of `w` x `h`
/// texels and storage rows of `stride` (per lane): the fractions across and down and the
/// offset of each 2x2 block's top-left texel. The lane operations of `bilinear4_in`:
/// `clamp_lanes` (MAXPS with 0 second, so NaN lanes become 0, then MINPS with the size),
/// + 0.5, `trunc_positive`, the fractions, `iy·stride + ix`; so the same values.
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[inline(always)]
fn taps8(
    x: std::arch::x86_64::__m256,
    y: std::arch::x86_64::__m256,
    w: std::arch::x86_64::__m256,
    h: std::arch::x86_64::__m256,
    stride: std::arch::x86_64::__m256,
) -> ([f32; 8], [f32; 8], [i32; 8]) {
    use std::arch::x86_64::*;
    // SAFETY: AVX is enabled at compile time; register operations and stores into local
    // arrays of eight lanes.
    unsafe {
        let clamp =
            |v: __m256, hi: __m256| _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), hi);
        let half = _mm256_set1_ps(0.5);
        let fx = _mm256_add_ps(clamp(x, w), half);
        let fy = _mm256_add_ps(clamp(y, h), half);
        let ix = _mm256_cvtepi32_ps(_mm256_cvttps_epi32(fx));
        let iy = _mm256_cvtepi32_ps(_mm256_cvttps_epi32(fy));
        let (mut tx, mut ty, mut base) = ([0f32; 8], [0f32; 8], [0i32; 8]);
        _mm256_storeu_ps(tx.as_mut_ptr(), _mm256_sub_ps(fx, ix));
        _mm256_storeu_ps(ty.as_mut_ptr(), _mm256_sub_ps(fy, iy));
        let offset = _mm256_add_ps(_mm256_mul_ps(iy, stride), ix);
        _mm256_storeu_si256(base.as_mut_ptr().cast(), _mm256_cvttps_epi32(offset));
        (tx, ty, base)
    }
}

/// The same blend of four f32 texels, top left, top right, bottom left, bottom right.
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma")))]
#[inline(always)]
fn blend_texels([t0, t1, b0, b1]: [Vec3A; 4], tx: f32, ty: f32) -> Vec3A {
    let tyv = Vec3A::splat(ty);
    let left = (b0 - t0).mul_add(tyv, t0);
    let right = (b1 - t1).mul_add(tyv, t1);
    (right - left).mul_add(Vec3A::splat(tx), left)
}

/// Truncation of four floats known to lie in [0, 2^31): the floor for them. Two instructions
/// on x86-64 (glam's `floor` emulates SSE4.1's rounding with a fix-up sequence).
#[inline(always)]
pub(crate) fn trunc_positive(v: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_cvtepi32_ps, _mm_cvttps_epi32};
        // SAFETY: SSE2 is part of x86-64; glam's Vec4 is an __m128 on this target.
        unsafe {
            let m: __m128 = v.into();
            _mm_cvtepi32_ps(_mm_cvttps_epi32(m)).into()
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        v.trunc()
    }
}

/// `clamp(v, 0, hi)` per lane, NaN lanes to 0.
#[inline(always)]
pub(crate) fn clamp_lanes(v: Vec4, hi: f32) -> Vec4 {
    clamp_lanes_to(v, Vec4::splat(hi))
}

/// `clamp(v[i], 0, hi[i])` per lane, NaN lanes to 0.
#[inline(always)]
pub(crate) fn clamp_lanes_to(v: Vec4, hi: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE is part of x86-64. MAXPS returns its second operand (here 0) where either
    // operand is NaN (Intel SDM, MAXPS), which is what turns NaN lanes into 0.
    let lo: Vec4 = unsafe {
        use std::arch::x86_64::{_mm_max_ps, _mm_setzero_ps};
        _mm_max_ps(v.into(), _mm_setzero_ps()).into()
    };
    // `cmpge` is false for NaN, so NaN lanes select 0.
    #[cfg(not(target_arch = "x86_64"))]
    let lo = Vec4::select(v.cmpge(Vec4::ZERO), v, Vec4::ZERO);
    lo.min(hi)
}

impl BorderedImage {
    /// Bilinear lookup at continuous texel coordinates `(x, y)`: texel `(i, j)` covers
    /// `[i, i+1) x [j, j+1)` and its centre is `(i + 0.5, j + 0.5)`. Coordinates are clamped
    /// to `[0, w] x [0, h]` (NaN to 0); beyond the centres of the edge texels the border ring
    /// supplies the far texel.
    #[inline]
    pub(crate) fn bilinear(&self, x: f32, y: f32) -> Vec3A {
        // In padded coordinates the centre of interior texel i sits at i + 1.5, so the
        // left texel of the 2x2 block is floor(x + 0.5) and lies in [0, w]. `f32::max`
        // returns 0 for a NaN `x` (it returns the operand that is not NaN).
        let fx = x.max(0.0).min(self.w as f32) + 0.5;
        let fy = y.max(0.0).min(self.h as f32) + 0.5;
        // SAFETY: fx, fy were just clamped to [0.5, w + 0.5] and [0.5, h + 0.5].
        unsafe { self.bilinear_padded(fx, fy) }
    }

    /// [`BorderedImage::bilinear`] at four points at once: the clamping, integer parts,
    /// fractions and storage offsets are computed in SIMD lanes, only the fetches and the
    /// blends per lane. The same values as four calls of `bilinear`.
    #[inline(always)]
    pub(crate) fn bilinear4(&self, x: Vec4, y: Vec4) -> [Vec3A; 4] {
        match &self.data {
            Store::F32(d) => self.bilinear4_in(d, x, y),
            Store::F16(d) => self.bilinear4_in(d, x, y),
        }
    }

    /// [`BorderedImage::bilinear`] of four lanes in four images, lane `i` in `planes[i]`
    /// (the levels and faces of a quad whose lanes differ): the clamping, integer parts,
    /// fractions and storage offsets in SIMD lanes, each lane's fetch and blend from its own
    /// image. The same values as `planes[i].bilinear(x[i], y[i])`.
    #[inline(always)]
    pub(crate) fn bilinear4_each(planes: [&BorderedImage; 4], x: Vec4, y: Vec4) -> [Vec3A; 4] {
        let (w, h) = (
            Vec4::from_array(planes.map(|p| p.w as f32)),
            Vec4::from_array(planes.map(|p| p.h as f32)),
        );
        let fx = clamp_lanes_to(x, w) + 0.5;
        let fy = clamp_lanes_to(y, h) + 0.5;
        if planes.iter().any(|p| p.stride * (p.h + 2) >= 1 << 24) {
            let (fx, fy) = (fx.to_array(), fy.to_array());
            // SAFETY: every lane was clamped to its image's [0.5, w + 0.5] x [0.5, h + 0.5].
            return [0, 1, 2, 3].map(|i| unsafe { planes[i].bilinear_padded(fx[i], fy[i]) });
        }
        let (ix, iy) = (trunc_positive(fx), trunc_positive(fy));
        let (tx, ty) = ((fx - ix).to_array(), (fy - iy).to_array());
        let stride = Vec4::from_array(planes.map(|p| p.stride as u32 as f32));
        let base = (iy * stride + ix).to_array();
        let lane = |i: usize| {
            // SAFETY: as in `bilinear4`, per lane: fx, fy were clamped to lane i's image,
            // so base is a whole number (exact below 2^24) with the 2x2 block at it inside
            // that image's padded data.
            unsafe { planes[i].blend_at(base[i].to_int_unchecked::<i32>() as usize, tx[i], ty[i]) }
        };
        [lane(0), lane(1), lane(2), lane(3)]
    }

    /// [`BorderedImage::bilinear4`] in `data`, this image's texels.
    #[inline(always)]
    fn bilinear4_in<T: Texel>(&self, data: &[T], x: Vec4, y: Vec4) -> [Vec3A; 4] {
        let fx = clamp_lanes(x, self.w as f32) + 0.5;
        let fy = clamp_lanes(y, self.h as f32) + 0.5;
        // Offsets are exact in f32 below 2^24 texels (faces up to 4094²); larger images take
        // the lane-by-lane path.
        if data.len() >= 1 << 24 {
            let (fx, fy) = (fx.to_array(), fy.to_array());
            // SAFETY: every lane was clamped to [0.5, w + 0.5] x [0.5, h + 0.5] above.
            return [0, 1, 2, 3].map(|i| unsafe { self.bilinear_padded(fx[i], fy[i]) });
        }
        let (ix, iy) = (trunc_positive(fx), trunc_positive(fy));
        let (tx, ty) = ((fx - ix).to_array(), (fy - iy).to_array());
        let base = (iy * self.stride as u32 as f32 + ix).to_array();
        let lane = |i: usize| {
            // SAFETY: as in `bilinear_padded`: fx, fy were clamped to [0.5, w + 0.5] and
            // [0.5, h + 0.5] above, so base is a whole number (exact below 2^24) with the
            // 2x2 block at it inside the padded data.
            unsafe {
                let b: usize = base[i].to_int_unchecked::<i32>() as usize;
                debug_assert!(b + self.stride + 1 < data.len());
                T::blend_2x2(data.as_ptr().add(b), self.stride, tx[i], ty[i])
            }
        };
        [lane(0), lane(1), lane(2), lane(3)]
    }

    /// [`BorderedImage::bilinear4`] at eight points in AVX's eight f32 lanes: the clamping,
    /// integer parts, fractions and offsets each one instruction for all eight, then the
    /// fetches and blends per lane. The same values as `bilinear4` of each half (the same
    /// operations in the same order); `None` for an image too large for exact f32 offsets.
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    pub(crate) fn bilinear8(
        &self,
        x: std::arch::x86_64::__m256,
        y: std::arch::x86_64::__m256,
    ) -> Option<[Vec3A; 8]> {
        match &self.data {
            Store::F32(d) => self.bilinear8_in(d, x, y),
            Store::F16(d) => self.bilinear8_in(d, x, y),
        }
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    fn bilinear8_in<T: Texel>(
        &self,
        data: &[T],
        x: std::arch::x86_64::__m256,
        y: std::arch::x86_64::__m256,
    ) -> Option<[Vec3A; 8]> {
        use std::arch::x86_64::*;
        if data.len() >= 1 << 24 {
            return None;
        }
        // SAFETY: AVX is enabled at compile time; each lane's block is inside the padded
        // data, as in `bilinear4_in` (`taps8` clamps each lane to the image).
        unsafe {
            let splat = _mm256_set1_ps;
            let (tx, ty, base) = taps8(
                x,
                y,
                splat(self.w as f32),
                splat(self.h as f32),
                splat(self.stride as u32 as f32),
            );
            Some(std::array::from_fn(|i| {
                let b = base[i] as usize;
                debug_assert!(b + self.stride + 1 < data.len());
                T::blend_2x2(data.as_ptr().add(b), self.stride, tx[i], ty[i])
            }))
        }
    }

    /// [`BorderedImage::bilinear4`] of the same four points `(u, v)` in `[0, 1]²` in two
    /// images, `(fine.bilinear4(u·w, v·h), coarse.bilinear4(u·w', v·h'))`, in AVX's eight
    /// lanes: the four coordinates of each image and their integer parts, fractions and
    /// offsets are one instruction for both (the two mip levels of a trilinear lookup). The
    /// same operations in the same order as `bilinear4` of each, so the same values; `None`
    /// when the images hold their texels in different formats or are too large for exact f32
    /// offsets.
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    pub(crate) fn bilinear4_pair(
        fine: &BorderedImage,
        coarse: &BorderedImage,
        u: Vec4,
        v: Vec4,
    ) -> Option<([Vec3A; 4], [Vec3A; 4])> {
        match (&fine.data, &coarse.data) {
            (Store::F32(a), Store::F32(b)) => Self::bilinear4_pair_in(fine, a, coarse, b, u, v),
            (Store::F16(a), Store::F16(b)) => Self::bilinear4_pair_in(fine, a, coarse, b, u, v),
            _ => None,
        }
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    fn bilinear4_pair_in<T: Texel>(
        fine: &BorderedImage,
        a: &[T],
        coarse: &BorderedImage,
        b: &[T],
        u: Vec4,
        v: Vec4,
    ) -> Option<([Vec3A; 4], [Vec3A; 4])> {
        use std::arch::x86_64::*;
        if a.len() >= 1 << 24 || b.len() >= 1 << 24 {
            return None;
        }
        // SAFETY: AVX is enabled at compile time. Lanes 0–3 are `bilinear4_in` of `fine`
        // (`u·w`, then `taps8`), lanes 4–7 of `coarse`; each lane's block is inside its own
        // image's padded data, as there.
        unsafe {
            let pair = |x: Vec4| -> __m256 {
                let x: __m128 = x.into();
                _mm256_insertf128_ps::<1>(_mm256_castps128_ps256(x), x)
            };
            let sizes = |f: f32, c: f32| _mm256_setr_ps(f, f, f, f, c, c, c, c);
            let (w, h) = (
                sizes(fine.w as f32, coarse.w as f32),
                sizes(fine.h as f32, coarse.h as f32),
            );
            let stride = sizes(fine.stride as u32 as f32, coarse.stride as u32 as f32);
            let (x, y) = (_mm256_mul_ps(pair(u), w), _mm256_mul_ps(pair(v), h));
            let (tx, ty, base) = taps8(x, y, w, h, stride);
            let lane = |data: &[T], image: &BorderedImage, i: usize| {
                let at = base[i] as usize;
                debug_assert!(at + image.stride + 1 < data.len());
                T::blend_2x2(data.as_ptr().add(at), image.stride, tx[i], ty[i])
            };
            // Written out: `array::from_fn` and `map` here are not always inlined.
            Some((
                [
                    lane(a, fine, 0),
                    lane(a, fine, 1),
                    lane(a, fine, 2),
                    lane(a, fine, 3),
                ],
                [
                    lane(b, coarse, 4),
                    lane(b, coarse, 5),
                    lane(b, coarse, 6),
                    lane(b, coarse, 7),
                ],
            ))
        }
    }

    /// `out[k] = self.bilinear(xs[k], ys[k])` for a run of points (a conversion's tile
    /// row): four at a time in SIMD lanes ([`BorderedImage::bilinear4`]), the format decided
    /// once for the run rather than per texel. The same values as the calls one by one.
    pub(crate) fn bilinear_run(&self, xs: &[f32], ys: &[f32], out: &mut [Vec3A]) {
        match &self.data {
            Store::F32(d) => self.bilinear_run_in(d, xs, ys, out),
            Store::F16(d) => self.bilinear_run_in(d, xs, ys, out),
        }
    }

    #[inline(always)]
    fn bilinear_run_in<T: Texel>(&self, data: &[T], xs: &[f32], ys: &[f32], out: &mut [Vec3A]) {
        let n = out.len().min(xs.len()).min(ys.len());
        let (xq, yq, oq) = (&xs[..n], &ys[..n], &mut out[..n]);
        let mut oc = oq.chunks_exact_mut(4);
        for ((o, x), y) in (&mut oc).zip(xq.chunks_exact(4)).zip(yq.chunks_exact(4)) {
            o.copy_from_slice(&self.bilinear4_in(data, Vec4::from_slice(x), Vec4::from_slice(y)));
        }
        let tail = n - n % 4;
        for (k, o) in oc.into_remainder().iter_mut().enumerate() {
            *o = self.bilinear(xq[tail + k], yq[tail + k]);
        }
    }

    /// The bilinear blend at padded coordinates `(fx, fy)`, without bounds checks.
    ///
    /// # Safety
    /// `fx` must lie in `[0.5, w + 0.5]` and `fy` in `[0.5, h + 0.5]` (so neither is NaN).
    #[inline(always)]
    unsafe fn bilinear_padded(&self, fx: f32, fy: f32) -> Vec3A {
        debug_assert!(
            (0.5..=self.w as f32 + 0.5).contains(&fx) && (0.5..=self.h as f32 + 0.5).contains(&fy),
            "({fx}, {fy}) outside the clamped range of a {}x{} image",
            self.w,
            self.h
        );
        // SAFETY: with fx, fy in range (the caller's promise) the truncations are in range
        // for i32 and are floors, ix <= w and iy <= h, and the 2x2 block at padded (ix, iy)
        // lies inside the (w + 2) x (h + 2) padded data (the invariant of BorderedImage).
        // This is the innermost loop of every environment lookup: the checked versions cost
        // more than the arithmetic.
        unsafe {
            let ix: i32 = fx.to_int_unchecked();
            let iy: i32 = fy.to_int_unchecked();
            let (tx, ty) = (fx - ix as f32, fy - iy as f32);
            // The four-lane paths blend the same way, so all give the same values.
            self.blend_at(iy as usize * self.stride + ix as usize, tx, ty)
        }
    }

    /// The blend of the 2x2 block whose top-left texel is at storage index `b`, in either
    /// format.
    ///
    /// # Safety
    /// `b + stride + 1` must lie inside the padded data.
    #[inline(always)]
    unsafe fn blend_at(&self, b: usize, tx: f32, ty: f32) -> Vec3A {
        debug_assert!(b + self.stride + 1 < self.stride * (self.h + 2));
        // SAFETY: the caller's promise: the four texels lie in the data, of either format.
        unsafe {
            match &self.data {
                Store::F32(d) => Texel::blend_2x2(d.as_ptr().add(b), self.stride, tx, ty),
                Store::F16(d) => Texel::blend_2x2(d.as_ptr().add(b), self.stride, tx, ty),
            }
        }
    }

    /// The interior in parallel bands of `rows` rows (the last may be shorter), for work
    /// that walks each band in column strips to keep its reads local and writes every
    /// interior texel ([`Band::stream`]), in the image's own format.
    pub(crate) fn bands_mut(&mut self, rows: usize) -> impl ParallelIterator<Item = Band<'_>> + '_ {
        let (w, h, stride) = (self.w, self.h, self.stride);
        let rows = rows.max(1);
        let interior = stride..stride * (h + 1);
        match &mut self.data {
            Store::F32(d) => rayon::iter::Either::Left(
                d[interior]
                    .par_chunks_mut(stride * rows)
                    .enumerate()
                    .map(move |(k, d)| Band::new(k * rows, w, stride, BandData::F32(d))),
            ),
            Store::F16(d) => rayon::iter::Either::Right(
                d[interior]
                    .par_chunks_mut(stride * rows)
                    .enumerate()
                    .map(move |(k, d)| Band::new(k * rows, w, stride, BandData::F16(d))),
            ),
        }
    }
}

/// Some consecutive interior rows of a [`BorderedImage`], from
/// [`BorderedImage::bands_mut`]. Dropping it orders its streamed stores before anything
/// the thread does next.
pub(crate) struct Band<'a> {
    /// Index of the band's first row.
    pub(crate) j0: usize,
    w: usize,
    stride: usize,
    data: BandData<'a>,
}

/// A band's rows as stored.
enum BandData<'a> {
    F32(&'a mut [Vec3A]),
    F16(&'a mut [Half4]),
}

impl<'a> Band<'a> {
    fn new(j0: usize, w: usize, stride: usize, data: BandData<'a>) -> Self {
        Self {
            j0,
            w,
            stride,
            data,
        }
    }

    /// Number of rows.
    pub(crate) fn rows(&self) -> usize {
        let len = match &self.data {
            BandData::F32(d) => d.len(),
            BandData::F16(d) => d.len(),
        };
        len / self.stride
    }

    /// Writes `values` to interior texels `i0..` of row `r` with non-temporal stores where
    /// the CPU has them: output that is not read again soon then goes straight to memory
    /// without first reading each destination cache line in (half the memory traffic of a
    /// write-only stream). A half-float image gets each value rounded as [`Half4::encode`]
    /// rounds it (F16C's conversion, to nearest, ties to even, after the same clamp to
    /// ±65504). The band's `Drop` fences them.
    #[inline]
    pub(crate) fn stream(&mut self, r: usize, i0: usize, values: &[Vec3A]) {
        // Sliced to the row first, so that too many values panic rather than run on into
        // the border and the next row.
        let (row, end) = (r * self.stride + 1, i0 + values.len());
        match &mut self.data {
            BandData::F32(d) => stream_f32(&mut d[row..row + self.w][i0..end], values),
            BandData::F16(d) => stream_f16(&mut d[row..row + self.w][i0..end], values),
        }
    }
}

/// `dst = values`, by non-temporal stores where the CPU has them.
#[inline]
fn stream_f32(dst: &mut [Vec3A], values: &[Vec3A]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_stream_ps};
        for (d, v) in dst.iter_mut().zip(values) {
            // SAFETY: `d` is a valid, exclusively borrowed Vec3A, which is 16-byte aligned
            // and 16 bytes long (an __m128), as `_mm_stream_ps` requires; SSE is part of
            // every x86_64 target.
            unsafe { _mm_stream_ps((d as *mut Vec3A).cast::<f32>(), __m128::from(*v)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst.copy_from_slice(values);
}

/// `dst = values` rounded to half floats, by non-temporal stores where the CPU has them.
#[inline]
fn stream_f16(dst: &mut [Half4], values: &[Vec3A]) {
    #[cfg(all(target_arch = "x86_64", target_feature = "f16c"))]
    {
        use std::arch::x86_64::*;
        // SAFETY: F16C is enabled at compile time and SSE2 is part of every x86_64 target;
        // `d` is a valid, exclusively borrowed Half4: 8 bytes, 8-byte aligned, as the
        // 64-bit store needs.
        unsafe {
            let max = _mm_set1_ps(f32::from(half::f16::MAX));
            let min = _mm_set1_ps(-f32::from(half::f16::MAX));
            for (d, v) in dst.iter_mut().zip(values) {
                // Operands in this order pass a NaN through, as `f32::clamp` does.
                let c = _mm_min_ps(max, _mm_max_ps(min, __m128::from(*v)));
                let h = _mm_cvtps_ph::<_MM_FROUND_TO_NEAREST_INT>(c);
                // The fourth half is the pad, zero in every Half4.
                let bits = _mm_cvtsi128_si64(h) & 0x0000_ffff_ffff_ffff;
                _mm_stream_si64((d as *mut Half4).cast::<i64>(), bits);
            }
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "f16c")))]
    for (d, v) in dst.iter_mut().zip(values) {
        *d = Half4::encode(*v);
    }
}

impl Drop for Band<'_> {
    /// Orders this thread's [`Band::stream`] stores before anything it does next, so the
    /// texels are visible to whoever joins the parallel loop: non-temporal stores are not
    /// ordered by the usual x86 rules, and rayon's join only orders ordinary memory accesses.
    #[inline]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a store fence has no preconditions; SSE is part of every x86_64 target.
        unsafe {
            std::arch::x86_64::_mm_sfence()
        };
    }
}

#[cfg(test)]
mod tests {
    use super::super::border::Border;
    use super::*;
    use crate::Texels;

    #[test]
    fn bilinear_hits_texel_centres_and_interpolates_between() {
        let mut p = BorderedImage::new(4, 3);
        for j in 0..3 {
            for i in 0..4 {
                p.set(i, j, Vec3A::splat((10 * j + i) as f32));
            }
        }
        p.fill_border(Border::Clamp);
        assert_eq!(p.bilinear(1.5, 2.5).x, 21.0);
        assert!((p.bilinear(2.0, 1.5).x - 11.5).abs() < 1e-6);
        assert!((p.bilinear(1.5, 1.0).x - 6.0).abs() < 1e-6);
        // Beyond the edge centres it clamps, and NaN or huge inputs stay in range.
        assert_eq!(p.bilinear(0.0, 0.0).x, 0.0);
        assert_eq!(p.bilinear(4.0, 3.0).x, 23.0);
        assert_eq!(p.bilinear(f32::NAN, 1e30).x, 20.0);
        assert_eq!(p.nearest(3.99, 0.2).x, 3.0);
        // The four-lane lookup gives the same values, NaN and out-of-range lanes included.
        let xs = Vec4::new(1.5, f32::NAN, -7.0, 2.25);
        let ys = Vec4::new(2.5, 1e30, f32::NAN, 0.75);
        let four = p.bilinear4(xs, ys);
        for (i, v) in four.iter().enumerate() {
            let one = p.bilinear(xs[i], ys[i]);
            assert_eq!(v.to_array(), one.to_array(), "lane {i}");
        }
        assert_eq!(four[1].x, 20.0);
        assert_eq!(four[2].x, 0.0);
    }

    #[test]
    fn a_run_of_lookups_is_the_lookups_one_by_one() {
        let mut rng = 5u64;
        let mut p = BorderedImage::new(37, 19);
        for j in 0..19 {
            for i in 0..37 {
                p.set(
                    i,
                    j,
                    Vec3A::new(next(&mut rng), 3.0 * next(&mut rng), -next(&mut rng)),
                );
            }
        }
        p.fill_border(Border::Clamp);
        // Points inside, at the edges, beyond them, NaN and huge: every run length from 0
        // to 13, so every tail (0 to 3 points after the groups of four) is taken.
        let mut pts: Vec<(f32, f32)> = (0..13)
            .map(|_| (40.0 * next(&mut rng) - 1.5, 22.0 * next(&mut rng) - 1.5))
            .collect();
        pts[2] = (f32::NAN, 3.0);
        pts[5] = (0.0, f32::INFINITY);
        pts[7] = (37.0, 19.0);
        pts[12] = (-1e30, f32::NAN);
        for format in [Texels::F32, Texels::F16] {
            p.set_texels(format);
            for len in 0..=pts.len() {
                let (xs, ys): (Vec<f32>, Vec<f32>) = pts[..len].iter().copied().unzip();
                let mut out = vec![Vec3A::splat(-9.0); len + 2];
                p.bilinear_run(&xs, &ys, &mut out);
                for k in 0..len {
                    let one = p.bilinear(xs[k], ys[k]);
                    assert_eq!(
                        out[k].to_array(),
                        one.to_array(),
                        "{format:?}, run {len}, point {k}"
                    );
                }
                // Nothing past the points is written.
                assert_eq!(out[len].x, -9.0);
            }
        }
    }

    /// A pseudo-random number in [0, 1) (a 64-bit LCG's high bits).
    fn next(state: &mut u64) -> f32 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn streamed_half_floats_are_the_encoded_texels_bit_for_bit() {
        // Magnitudes across half floats' whole range and past it, both signs, zeros, and
        // ties: 1 + 2^-11 k lies halfway between two halves for odd k (to even: down or up).
        let mut rng = 11u64;
        let mut values: Vec<Vec3A> = (0..4000)
            .map(|_| {
                let mut c = || {
                    let m = 10f32.powf(13.0 * next(&mut rng) - 8.0);
                    if next(&mut rng) < 0.3 { -m } else { m }
                };
                Vec3A::new(c(), c(), c())
            })
            .collect();
        values.extend((0..64).map(|k| Vec3A::splat(1.0 + k as f32 / 2048.0)));
        values.extend([
            Vec3A::ZERO,
            Vec3A::new(-0.0, 65504.0, 65520.0),
            Vec3A::new(1e30, -1e30, 2f32.powi(-24) * 0.5),
        ]);
        let w = values.len();
        let mut img = BorderedImage::for_overwrite(w, 1, crate::texels::Texels::F16);
        img.bands_mut(1)
            .for_each(|mut band| band.stream(0, 0, &values));
        for (i, v) in values.iter().enumerate() {
            let Store::F16(d) = &img.data else {
                panic!("the image stays in half floats")
            };
            assert_eq!(d[img.stride + 1 + i], Half4::encode(*v), "{v}");
        }
    }

    #[test]
    fn half_texels_are_the_rounded_texels_looked_up_alike() {
        use crate::texels::Texels;
        let (w, h) = (37, 23);
        let mut p = BorderedImage::new(w, h);
        let mut rng = 7u64;
        for j in 0..h {
            for i in 0..w {
                // Magnitudes from 1e-7 to 1e5: across half floats' whole range, subnormals
                // included, and past it.
                let mut c = || 10f32.powf(12.0 * next(&mut rng) - 7.0);
                p.set(i, j, Vec3A::new(c(), c(), c()));
            }
        }
        p.fill_border(Border::Clamp);
        // The oracle: the f32 image with every texel, border included, rounded to half.
        let mut rounded = p.clone();
        for y in 0..h + 2 {
            for x in 0..w + 2 {
                rounded.set_padded(x, y, Half4::encode(p.padded(x, y)).decode());
            }
        }
        let mut half = p.clone();
        half.set_texels(Texels::F16);
        assert_eq!(half.texels(), Texels::F16);
        // Rounding: within 2^-11 of each value from 2^-14 (the smallest normal half) up to
        // 65504, within 2^-25 (half the subnormals' spacing) below, larger ones held at 65504.
        let (mut held, mut subnormal) = (0, 0);
        for y in 0..h + 2 {
            for x in 0..w + 2 {
                let (exact, r) = (p.padded(x, y), half.padded(x, y));
                for c in 0..3 {
                    if exact[c] > 65504.0 {
                        assert_eq!(r[c], 65504.0);
                        held += 1;
                    } else if exact[c] < 2f32.powi(-14) {
                        assert!((r[c] - exact[c]).abs() <= 2f32.powi(-25), "{}", exact[c]);
                        subnormal += 1;
                    } else {
                        let rel = (r[c] - exact[c]).abs() / exact[c];
                        assert!(rel <= 1.0 / 2048.0, "{} -> {}", exact[c], r[c]);
                    }
                }
            }
        }
        assert!(held > 10, "some values lie above half's range: {held}");
        assert!(
            subnormal > 10,
            "some values lie below its normal range: {subnormal}"
        );
        // Lookups: bit for bit those of the rounded f32 image, one point or four at a time,
        // the clamped and NaN coordinates included.
        for _ in 0..2000 {
            let mut c = |n: usize| next(&mut rng) * (n as f32 + 2.0) - 1.0;
            let (xs, ys) = (
                Vec4::new(c(w), c(w), c(w), f32::NAN),
                Vec4::new(c(h), c(h), -3.0, c(h)),
            );
            let (a, b) = (half.bilinear4(xs, ys), rounded.bilinear4(xs, ys));
            for k in 0..4 {
                assert_eq!(a[k].to_array(), b[k].to_array(), "({}, {})", xs[k], ys[k]);
                let one = half.bilinear(xs[k], ys[k]);
                assert_eq!(one.to_array(), b[k].to_array());
            }
        }
        // Back to f32: exactly the rounded texels; and writing a half image makes it f32.
        let mut back = half.clone();
        back.set_texels(Texels::F32);
        assert_eq!(back.texels(), Texels::F32);
        assert_eq!(back.get(5, 7).to_array(), rounded.get(5, 7).to_array());
        half.set(0, 0, Vec3A::ONE);
        assert_eq!(half.texels(), Texels::F32);
        assert_eq!(half.get(0, 0), Vec3A::ONE);
        assert_eq!(half.get(5, 7).to_array(), rounded.get(5, 7).to_array());
    }
}
