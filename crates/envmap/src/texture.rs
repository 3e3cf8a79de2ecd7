//! A float RGB image with a one-texel border, the storage under every projection.
//!
//! Every lookup reads a 2x2 block, so a one-texel ring around the image, filled by the
//! projection's own rule (wrap around the panorama, across the pole, onto the neighbouring
//! cube face, ...), makes bilinear filtering seamless with no branch and no per-lookup
//! clamping or wrapping: the fast path of every sampler is a face/coordinate computation,
//! four loads and three lerps.

use glam::{Vec3, Vec3A};
use image::Rgb32FImage;
use rayon::prelude::*;

use crate::progress::Progress;

/// A `w` x `h` RGB float image stored with a one-texel border (`(w+2) x (h+2)` texels).
/// Interior texel `(i, j)` is column `i` (left to right), row `j` (top to bottom).
#[derive(Clone, Debug)]
pub(crate) struct Plane {
    pub(crate) w: usize,
    pub(crate) h: usize,
    stride: usize,
    data: Vec<Vec3A>,
}

/// The bilinear blend of the 2x2 texels at `p` (top left), `p + 1`, `p + stride` and
/// `p + stride + 1` with weights `tx` across and `ty` down: down first, then across, one fused
/// multiply-add each. With AVX the two texels of a row are one 32-byte load and both columns
/// blend down in one instruction.
///
/// # Safety
/// The four texels must lie inside one allocation.
#[inline(always)]
unsafe fn blend_2x2(p: *const Vec3A, stride: usize, tx: f32, ty: f32) -> Vec3A {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma"))]
    // SAFETY: the caller guarantees texels p, p + 1, p + stride, p + stride + 1 are in
    // bounds: each row's pair is 32 contiguous bytes; AVX and FMA are enabled at compile time.
    unsafe {
        use std::arch::x86_64::*;
        let top = _mm256_loadu_ps(p.cast::<f32>());
        let bottom = _mm256_loadu_ps(p.add(stride).cast::<f32>());
        let down = _mm256_fmadd_ps(_mm256_sub_ps(bottom, top), _mm256_set1_ps(ty), top);
        let (left, right) = (
            _mm256_castps256_ps128(down),
            _mm256_extractf128_ps::<1>(down),
        );
        Vec3A::from(_mm_fmadd_ps(_mm_sub_ps(right, left), _mm_set1_ps(tx), left))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx", target_feature = "fma")))]
    // SAFETY: as above.
    unsafe {
        let (t0, t1) = (*p, *p.add(1));
        let (b0, b1) = (*p.add(stride), *p.add(stride + 1));
        let tyv = Vec3A::splat(ty);
        let left = (b0 - t0).mul_add(tyv, t0);
        let right = (b1 - t1).mul_add(tyv, t1);
        (right - left).mul_add(Vec3A::splat(tx), left)
    }
}

/// Truncation of four floats known to lie in [0, 2^31): the floor for them. Two instructions
/// on x86-64 (glam's `floor` emulates SSE4.1's rounding with a fix-up sequence).
#[inline(always)]
fn trunc_positive(v: glam::Vec4) -> glam::Vec4 {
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

/// Some consecutive interior rows of a [`Plane`], from [`Plane::bands_mut`].
pub(crate) struct Band<'a> {
    /// Index of the band's first row.
    pub(crate) j0: usize,
    w: usize,
    stride: usize,
    data: &'a mut [Vec3A],
}

impl Band<'_> {
    /// Number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.data.len() / self.stride
    }

    /// Writes `values` to interior texels `i0..` of row `r` with non-temporal stores where
    /// the CPU has them: output that is not read again soon then goes straight to memory
    /// without first reading each destination cache line in (half the memory traffic of a
    /// write-only stream). Call [`Band::fence`] when the band is done.
    #[inline]
    pub(crate) fn stream(&mut self, r: usize, i0: usize, values: &[Vec3A]) {
        let dst = self.segment(r, i0, i0 + values.len());
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{__m128, _mm_stream_ps};
            for (d, v) in dst.iter_mut().zip(values) {
                // SAFETY: `d` is a valid, exclusively borrowed Vec3A, which is 16-byte
                // aligned and 16 bytes long (an __m128), as `_mm_stream_ps` requires; SSE is
                // part of every x86_64 target.
                unsafe { _mm_stream_ps((d as *mut Vec3A).cast::<f32>(), __m128::from(*v)) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        dst.copy_from_slice(values);
    }

    /// Orders this thread's [`Band::stream`] stores before anything it does next (so the
    /// texels are visible to whoever joins the parallel loop).
    #[inline]
    pub(crate) fn fence(&self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a store fence has no preconditions; SSE is part of every x86_64 target.
        unsafe {
            std::arch::x86_64::_mm_sfence()
        };
    }

    /// Interior texels `i0..i1` of the band's row `r`.
    #[inline]
    pub(crate) fn segment(&mut self, r: usize, i0: usize, i1: usize) -> &mut [Vec3A] {
        let start = r * self.stride + 1;
        &mut self.data[start..start + self.w][i0..i1]
    }
}

/// How the one-texel border of a [`Plane`] continues the image.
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

impl Plane {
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
    /// its texels are left as they come, black or the values of a dropped plane of the same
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

    /// The interior in parallel bands of `rows` rows (the last may be shorter), for work
    /// that walks each band in column strips to keep its reads local.
    pub(crate) fn bands_mut(&mut self, rows: usize) -> impl ParallelIterator<Item = Band<'_>> + '_ {
        let (w, h, stride) = (self.w, self.h, self.stride);
        let interior = &mut self.data[stride..stride * (h + 1)];
        interior
            .par_chunks_mut(stride * rows.max(1))
            .enumerate()
            .map(move |(k, data)| Band {
                j0: k * rows.max(1),
                w,
                stride,
                data,
            })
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

    /// Bilinear lookup at continuous texel coordinates `(x, y)`: texel `(i, j)` covers
    /// `[i, i+1) x [j, j+1)` and its centre is `(i + 0.5, j + 0.5)`. Coordinates are clamped
    /// to `[0, w] x [0, h]` (NaN to 0); beyond the centres of the edge texels the border ring
    /// supplies the far texel.
    #[inline]
    pub(crate) fn bilinear(&self, x: f32, y: f32) -> Vec3A {
        // In padded coordinates the centre of interior texel i sits at i + 1.5, so the
        // left texel of the 2x2 block is floor(x + 0.5) and lies in [0, w]. `max` first
        // turns NaN into 0.
        let fx = x.max(0.0).min(self.w as f32) + 0.5;
        let fy = y.max(0.0).min(self.h as f32) + 0.5;
        self.bilinear_padded(fx, fy)
    }

    /// [`Plane::bilinear`] after its clamping: `fx`, `fy` are `clamp(x, 0, w) + 0.5` and
    /// `clamp(y, 0, h) + 0.5`, computed by the caller (in SIMD lanes, say).
    #[inline]
    pub(crate) fn bilinear_padded(&self, fx: f32, fy: f32) -> Vec3A {
        debug_assert!(
            (0.5..=self.w as f32 + 0.5).contains(&fx) && (0.5..=self.h as f32 + 0.5).contains(&fy),
            "({fx}, {fy}) outside the clamped range of a {}x{} plane",
            self.w,
            self.h
        );
        // SAFETY: fx, fy lie in [0.5, w + 0.5] and [0.5, h + 0.5] (the callers clamp them, NaN
        // included), so the truncations are in range for i32 and are floors, ix <= w and
        // iy <= h, and the 2x2 block at padded (ix, iy) lies inside the (w + 2) x (h + 2)
        // padded data. This is the innermost loop of every environment lookup: the checked
        // versions cost more than the arithmetic.
        unsafe {
            let ix: i32 = fx.to_int_unchecked();
            let iy: i32 = fy.to_int_unchecked();
            let (tx, ty) = (fx - ix as f32, fy - iy as f32);
            let base = iy as usize * self.stride + ix as usize;
            debug_assert!(base + self.stride + 1 < self.data.len());
            // The four-lane path below blends the same way, so both give the same values.
            blend_2x2(self.data.as_ptr().add(base), self.stride, tx, ty)
        }
    }

    /// [`Plane::bilinear_padded`] at four points of this plane at once: the integer parts,
    /// fractions and storage offsets are computed in SIMD lanes, only the fetches and the
    /// blends per lane.
    #[inline(always)]
    pub(crate) fn bilinear_padded4(&self, fx: glam::Vec4, fy: glam::Vec4) -> [Vec3A; 4] {
        // Offsets are exact in f32 below 2^24 texels (faces up to 4094²); larger planes take
        // the lane-by-lane path.
        if self.data.len() >= 1 << 24 {
            let (fx, fy) = (fx.to_array(), fy.to_array());
            return [0, 1, 2, 3].map(|i| self.bilinear_padded(fx[i], fy[i]));
        }
        let (ix, iy) = (trunc_positive(fx), trunc_positive(fy));
        let (tx, ty) = ((fx - ix).to_array(), (fy - iy).to_array());
        let base = (iy * self.stride as u32 as f32 + ix).to_array();
        let lane = |i: usize| {
            debug_assert!(
                (0.5..=self.w as f32 + 0.5).contains(&fx[i])
                    && (0.5..=self.h as f32 + 0.5).contains(&fy[i])
            );
            // SAFETY: as in `bilinear_padded`: the callers clamp fx to [0.5, w + 0.5] and fy
            // to [0.5, h + 0.5], so base is a whole number with the 2x2 block at it inside
            // the padded data.
            unsafe {
                let b: usize = base[i].to_int_unchecked::<i32>() as usize;
                debug_assert!(b + self.stride + 1 < self.data.len());
                blend_2x2(self.data.as_ptr().add(b), self.stride, tx[i], ty[i])
            }
        };
        [lane(0), lane(1), lane(2), lane(3)]
    }

    /// The texel containing `(x, y)` (clamped to the image).
    #[inline]
    pub(crate) fn nearest(&self, x: f32, y: f32) -> Vec3A {
        let i = (x.max(0.0) as usize).min(self.w - 1);
        let j = (y.max(0.0) as usize).min(self.h - 1);
        self.get(i, j)
    }

    /// Sets padded texel `(x, y)`.
    #[inline]
    pub(crate) fn set_padded(&mut self, x: usize, y: usize, v: Vec3A) {
        self.data[y * self.stride + x] = v;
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

    /// Box-filters this image down to `w2` x `h2` (each output texel is the area-weighted
    /// mean of the input texels it covers), with an exact 2x2 fast path. Borders by `border`.
    pub(crate) fn downsample(&self, w2: usize, h2: usize, border: Border) -> Plane {
        let mut out = Plane::new(w2, h2);
        if self.w == 2 * w2 && self.h == 2 * h2 {
            out.rows_mut().for_each(|(j, row)| {
                for (i, t) in row.iter_mut().enumerate() {
                    let s = self.get(2 * i, 2 * j)
                        + self.get(2 * i + 1, 2 * j)
                        + self.get(2 * i, 2 * j + 1)
                        + self.get(2 * i + 1, 2 * j + 1);
                    *t = s * 0.25;
                }
            });
        } else {
            let wx = box_weights(self.w, w2);
            let wy = box_weights(self.h, h2);
            out.rows_mut().for_each(|(j, row)| {
                let mut line = vec![Vec3A::ZERO; self.w];
                for &(sj, wgt) in &wy[j] {
                    for (i, l) in line.iter_mut().enumerate() {
                        *l += self.get(i, sj) * wgt;
                    }
                }
                for (i, t) in row.iter_mut().enumerate() {
                    *t = wx[i].iter().map(|&(si, wgt)| line[si] * wgt).sum();
                }
            });
        }
        out.fill_border(border);
        out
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

/// The most texels one map may hold, borders included: 2^29, 8 GiB of 16-byte texels (a
/// 16384x8192 panorama is 2^27, a cube of 8192² faces 3·2^27). A larger size is refused with
/// an error before anything is allocated, instead of exhausting memory.
pub const MAX_MAP_TEXELS: u64 = 1 << 29;

/// Refuses a map of `planes` planes of `w` x `h` texels that would exceed [`MAX_MAP_TEXELS`].
pub(crate) fn check_map_size(what: &str, w: u32, h: u32, planes: u32) -> crate::Result<()> {
    let texels = (u64::from(w) + 2) * (u64::from(h) + 2) * u64::from(planes);
    if texels > MAX_MAP_TEXELS {
        let gib = |t: u64| (t * 16) as f64 / f64::from(1u32 << 30);
        return Err(crate::EnvMapError::InvalidArgument(format!(
            "{what} of {w}x{h} texels{} would need {:.1} GiB; the limit is {:.0} GiB",
            if planes > 1 {
                format!(" x {planes}")
            } else {
                String::new()
            },
            gib(texels),
            gib(MAX_MAP_TEXELS)
        )));
    }
    Ok(())
}

impl Drop for Plane {
    fn drop(&mut self) {
        recycle(std::mem::take(&mut self.data));
    }
}

/// Texel buffers of dropped large planes, kept for the next plane of the same size made by
/// [`Plane::for_overwrite`]. A fresh 100 MB cube map costs a third of a conversion's time in
/// page faults and the kernel zeroing its pages; converting again (a batch of files, a
/// dynamic environment rebuilt each frame) then reuses the pages instead.
static RECYCLED: std::sync::Mutex<Vec<Vec<Vec3A>>> = std::sync::Mutex::new(Vec::new());

/// Buffers below this many texels (4 MiB) go back to the allocator: it serves them well.
const RECYCLE_MIN_TEXELS: usize = 1 << 18;

/// At most this many texels (256 MiB) are kept; the oldest buffers are freed first.
const RECYCLE_MAX_TEXELS: usize = 1 << 24;

/// Keeps a large buffer for reuse (or frees it).
fn recycle(data: Vec<Vec3A>) {
    if data.len() < RECYCLE_MIN_TEXELS || data.len() > RECYCLE_MAX_TEXELS {
        return;
    }
    let Ok(mut pool) = RECYCLED.lock() else {
        return;
    };
    pool.push(data);
    let mut total: usize = pool.iter().map(Vec::len).sum();
    while total > RECYCLE_MAX_TEXELS {
        total -= pool.remove(0).len();
    }
}

/// A kept buffer of exactly `n` texels, if there is one.
fn recycled_texels(n: usize) -> Option<Vec<Vec3A>> {
    if n < RECYCLE_MIN_TEXELS {
        return None;
    }
    let mut pool = RECYCLED.lock().ok()?;
    let k = pool.iter().rposition(|d| d.len() == n)?;
    Some(pool.swap_remove(k))
}

/// `n` zero texels from zeroed memory. `vec![Vec3A::ZERO; n]` would write every texel (Vec3A
/// is not one of the types `vec!` knows to be all-zero bytes), touching each page in one
/// thread before the parallel fill writes it again; fresh pages from the OS are already zero,
/// so here nothing is written until the fill, and the page faults of a large map (costly on a
/// virtual machine) happen in the parallel fill.
fn zeroed_texels(n: usize) -> Vec<Vec3A> {
    if n == 0 {
        return Vec::new();
    }
    let layout = std::alloc::Layout::array::<Vec3A>(n).expect("texel count overflows");
    // SAFETY: the layout has a non-zero size; all-zero bytes are a valid Vec3A (0.0, 0.0,
    // 0.0); the block comes from the global allocator with exactly the layout a Vec<Vec3A>
    // of capacity n uses, so the Vec may own and free it.
    unsafe {
        let p = std::alloc::alloc_zeroed(layout).cast::<Vec3A>();
        if p.is_null() {
            std::alloc::handle_alloc_error(layout);
        }
        advise_huge_pages(p.cast(), layout.size());
        Vec::from_raw_parts(p, n, n)
    }
}

/// Asks Linux to back a large fresh buffer with 2 MiB pages: a 1024² cube map is 100 MB,
/// and faulting it in 4 KiB pages costs more than filling it. Only a hint; elsewhere a no-op.
fn advise_huge_pages(p: *mut u8, len: usize) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        if len < 4 * HUGE {
            return;
        }
        let start = (p as usize).next_multiple_of(HUGE);
        let end = (p as usize + len) & !(HUGE - 1);
        if end > start {
            // SAFETY: the range lies inside the allocation just made; madvise only changes
            // how the kernel backs it, never its contents or validity.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (p, len);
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

/// For each of `m` output cells over `n` input cells, the input cells it overlaps and the
/// fraction of the output cell each covers (weights sum to 1).
fn box_weights(n: usize, m: usize) -> Vec<Vec<(usize, f32)>> {
    let scale = n as f64 / m as f64;
    (0..m)
        .map(|k| {
            let (a, b) = (k as f64 * scale, (k + 1) as f64 * scale);
            let first = a.floor() as usize;
            let last = ((b.ceil() as usize).max(first + 1)).min(n);
            (first..last)
                .map(|s| {
                    let cover = (b.min(s as f64 + 1.0) - a.max(s as f64)).max(0.0);
                    (s, (cover / scale) as f32)
                })
                .filter(|&(_, wgt)| wgt > 0.0)
                .collect()
        })
        .collect()
}

/// Sizes of a mip chain: halve (rounding down, never below 1) until both reach 1.
pub(crate) fn mip_sizes(w: usize, h: usize) -> Vec<(usize, usize)> {
    let mut v = vec![(w, h)];
    let (mut w, mut h) = (w, h);
    while w > 1 || h > 1 {
        w = (w / 2).max(1);
        h = (h / 2).max(1);
        v.push((w, h));
    }
    v
}

/// A chain of [`Plane`]s, level 0 the finest, all bordered by the same rule.
#[derive(Clone, Debug)]
pub(crate) struct Mips {
    pub(crate) levels: Vec<Plane>,
    border: Border,
}

impl Mips {
    /// A chain holding level 0 only.
    pub(crate) fn new(level0: Plane, border: Border) -> Self {
        Self {
            levels: vec![level0],
            border,
        }
    }

    /// Level 0.
    #[inline]
    pub(crate) fn base(&self) -> &Plane {
        &self.levels[0]
    }

    /// Builds the whole chain down to 1x1 by box filtering (a no-op if already built).
    /// `after` fixes up each new level (cube and paraboloid borders).
    pub(crate) fn build(&mut self, after: impl Fn(&mut Plane)) {
        self.levels.truncate(1);
        let sizes = mip_sizes(self.levels[0].w, self.levels[0].h);
        for &(w, h) in &sizes[1..] {
            let mut next = self
                .levels
                .last()
                .expect("level 0")
                .downsample(w, h, self.border);
            after(&mut next);
            self.levels.push(next);
        }
    }

    /// Filtered lookup: `at(plane, sx, sy)` gives the continuous texel coordinates of the
    /// lookup in a level from its size; `x`, `y` are in level-0 units scaled by the caller.
    #[inline]
    pub(crate) fn sample(&self, uv: (f32, f32), filter: crate::Filter, lod: f32) -> Vec3A {
        let last = (self.levels.len() - 1) as f32;
        let lod = if lod.is_nan() {
            0.0
        } else {
            lod.clamp(0.0, last)
        };
        match filter {
            crate::Filter::Nearest => {
                let p = &self.levels[(lod + 0.5) as usize];
                p.nearest(uv.0 * p.w as f32, uv.1 * p.h as f32)
            }
            crate::Filter::Bilinear => {
                let p = &self.levels[(lod + 0.5) as usize];
                p.bilinear(uv.0 * p.w as f32, uv.1 * p.h as f32)
            }
            crate::Filter::Trilinear => {
                let l0 = lod as usize as f32; // lod >= 0: truncation is floor
                let t = lod - l0;
                let p0 = &self.levels[l0 as usize];
                let a = p0.bilinear(uv.0 * p0.w as f32, uv.1 * p0.h as f32);
                if t == 0.0 {
                    return a;
                }
                let p1 = &self.levels[l0 as usize + 1];
                let b = p1.bilinear(uv.0 * p1.w as f32, uv.1 * p1.h as f32);
                a + (b - a) * t
            }
        }
    }
}

/// Converts a [`Vec3A`] texel to the public [`Vec3`].
#[inline]
pub(crate) fn v3(v: Vec3A) -> Vec3 {
    Vec3::from(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_weights_cover_each_output_once() {
        for (n, m) in [(10, 3), (7, 7), (1000, 333), (5, 2)] {
            let w = box_weights(n, m);
            for cell in &w {
                let s: f32 = cell.iter().map(|c| c.1).sum();
                assert!((s - 1.0).abs() < 1e-5, "{n}->{m}: weights sum {s}");
            }
            // Every input cell contributes n/m... in total m/n of its area overall: each input
            // is used with total weight m/n (the mean is preserved).
            let mut used = vec![0.0f64; n];
            for cell in &w {
                for &(s, wgt) in cell {
                    used[s] += wgt as f64;
                }
            }
            for u in used {
                assert!((u - m as f64 / n as f64).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn bilinear_hits_texel_centres_and_interpolates_between() {
        let mut p = Plane::new(4, 3);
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
    }

    #[test]
    fn equirect_border_crosses_the_pole_and_wraps() {
        let mut p = Plane::new(8, 4);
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

    #[test]
    fn downsample_preserves_the_mean() {
        let mut p = Plane::new(9, 5);
        for j in 0..5 {
            for i in 0..9 {
                p.set(i, j, Vec3A::new(i as f32, j as f32, (i * j) as f32));
            }
        }
        let m0 = p.mean();
        for (w, h) in [(4, 2), (3, 3), (1, 1)] {
            let q = p.downsample(w, h, Border::Clamp);
            assert!((q.mean() - m0).abs().max_element() < 1e-4, "{w}x{h}");
        }
    }
}
