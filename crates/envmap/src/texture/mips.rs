//! Mip chains: box-filtered downsampling, the chain of one image, and the one filtered
//! lookup across levels that every projection uses.

use glam::{Vec3A, Vec4};
use rayon::prelude::*;

use super::border::Border;
use super::image::BorderedImage;
use super::kernel::{clamp_lanes, trunc_positive};
use crate::filter::Filter;
use crate::texels::Texels;

impl BorderedImage {
    /// Box-filters this image down to `w2` x `h2` (each output texel is the area-weighted
    /// mean of the input texels it covers), with an exact 2x2 fast path. Borders by `border`.
    pub(crate) fn downsample(&self, w2: usize, h2: usize, border: Border) -> BorderedImage {
        let mut out = BorderedImage::new(w2, h2);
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

/// The filtered lookup at image coordinates `uv` in `[0, 1]²` (v down) in a chain of `count`
/// levels, `level(l)` being level `l` (level 0 the finest): `lod` is clamped to the chain
/// (NaN to 0); `Nearest` and `Bilinear` read the level nearest to it, `Trilinear` blends the
/// two around it (GL's `*_MIPMAP_NEAREST` and `LINEAR_MIPMAP_LINEAR`). Cube maps and
/// paraboloids pass their face's level; single images their chain.
#[inline]
pub(crate) fn sample_levels<'a>(
    count: usize,
    level: impl Fn(usize) -> &'a BorderedImage,
    uv: (f32, f32),
    filter: Filter,
    lod: f32,
) -> Vec3A {
    let last = (count - 1) as f32;
    let lod = if lod.is_nan() {
        0.0
    } else {
        lod.clamp(0.0, last)
    };
    match filter {
        Filter::Nearest => {
            let p = level((lod + 0.5) as usize);
            p.nearest(uv.0 * p.w as f32, uv.1 * p.h as f32)
        }
        Filter::Bilinear => {
            let p = level((lod + 0.5) as usize);
            p.bilinear(uv.0 * p.w as f32, uv.1 * p.h as f32)
        }
        Filter::Trilinear => {
            let l0 = lod as usize as f32; // lod >= 0: truncation is floor
            let t = lod - l0;
            let p0 = level(l0 as usize);
            let a = p0.bilinear(uv.0 * p0.w as f32, uv.1 * p0.h as f32);
            if t == 0.0 {
                return a;
            }
            let p1 = level(l0 as usize + 1);
            let b = p1.bilinear(uv.0 * p1.w as f32, uv.1 * p1.h as f32);
            a + (b - a) * t
        }
    }
}

/// [`sample_levels`] at four points at once, one level of detail per lane: `plane(lane, l)`
/// is level `l` of the image lane `lane` reads (one image for single-image maps, the lane's
/// face for cube maps), and `shared` says that every lane reads the same image at each level.
/// The levels, weights and texel coordinates are computed in lanes; when the lanes share
/// their image and lower level (nearly always, within a quad), each level's four bilinear
/// taps are one [`BorderedImage::bilinear4`]; otherwise one [`BorderedImage::bilinear4_each`]
/// per level reads each lane's own image (the nearest filter alone goes lane by lane).
/// The same values as four calls of `sample_levels`.
#[inline]
pub(crate) fn sample_levels4<'a>(
    count: usize,
    plane: impl Fn(usize, usize) -> &'a BorderedImage,
    shared: bool,
    u: Vec4,
    v: Vec4,
    filter: Filter,
    lod: Vec4,
) -> [Vec3A; 4] {
    let last = (count - 1) as f32;
    // `sample_levels`' clamp: NaN to 0, then to [0, last].
    let lod = clamp_lanes(lod, last);
    let (us, vs, lods) = (u.to_array(), v.to_array(), lod.to_array());
    let one_by_one = || -> [Vec3A; 4] {
        std::array::from_fn(|i| {
            sample_levels(count, |l| plane(i, l), (us[i], vs[i]), filter, lods[i])
        })
    };
    let level = |l: Vec4| trunc_positive(l).to_array().map(|l| l as usize);
    let same = |l: &[usize; 4]| l.iter().all(|&k| k == l[0]);
    // Level `l[i]` of each lane's image at the lanes' coordinates: one `bilinear4` where
    // the lanes share their image and level (nearly always, within a quad), else each lane
    // from its own image, still in lanes.
    let read = |l: [usize; 4], uniform: bool| {
        if uniform {
            let p = plane(0, l[0]);
            return p.bilinear4(u * p.w as f32, v * p.h as f32);
        }
        // Written out: a `from_fn` closure here is not always inlined.
        let planes: [&BorderedImage; 4] = [
            plane(0, l[0]),
            plane(1, l[1]),
            plane(2, l[2]),
            plane(3, l[3]),
        ];
        let (w, h) = (
            Vec4::from_array(planes.map(|p| p.w as f32)),
            Vec4::from_array(planes.map(|p| p.h as f32)),
        );
        BorderedImage::bilinear4_each(planes, u * w, v * h)
    };
    match filter {
        Filter::Nearest => one_by_one(),
        Filter::Bilinear => {
            let l = level(lod + Vec4::splat(0.5));
            read(l, shared && same(&l))
        }
        Filter::Trilinear => {
            let l0 = trunc_positive(lod);
            let t = lod - l0;
            let l = l0.to_array().map(|l| l as usize);
            let uniform = shared && same(&l);
            let blend = t.cmpne(Vec4::ZERO);
            // Lanes that share their image and level, blended toward the next: both levels'
            // lookups in eight lanes at once (the same values as the two `read`s below).
            #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
            if uniform
                && blend.any()
                && let Some((a, b)) =
                    BorderedImage::bilinear4_pair(plane(0, l[0]), plane(0, l[0] + 1), u, v)
            {
                return lerp_where(blend, a, b, t);
            }
            let a = read(l, uniform);
            if !blend.any() {
                return a;
            }
            // A lane with t > 0 has l < last, so its next level exists. Lanes that share a
            // level all read the one above it; otherwise a lane with t = 0 reads its own
            // again. Either way its value goes unused.
            let next = std::array::from_fn(|i| l[i] + usize::from(uniform || blend.test(i)));
            let b = read(next, uniform);
            lerp_where(blend, a, b, t)
        }
    }
}

/// `a + (b − a)·t` in the lanes of `blend`, `a` in the others: the trilinear blend of
/// [`sample_levels`], lane by lane.
#[inline(always)]
fn lerp_where(blend: glam::BVec4A, a: [Vec3A; 4], b: [Vec3A; 4], t: Vec4) -> [Vec3A; 4] {
    let t = t.to_array();
    std::array::from_fn(|i| {
        if blend.test(i) {
            a[i] + (b[i] - a[i]) * t[i]
        } else {
            a[i]
        }
    })
}

/// A chain of [`BorderedImage`]s, level 0 the finest, all bordered by the same rule.
#[derive(Clone, Debug)]
pub(crate) struct Mips {
    pub(crate) levels: Vec<BorderedImage>,
    border: Border,
}

impl Mips {
    /// A chain holding level 0 only.
    pub(crate) fn new(level0: BorderedImage, border: Border) -> Self {
        Self {
            levels: vec![level0],
            border,
        }
    }

    /// Level 0.
    #[inline]
    pub(crate) fn base(&self) -> &BorderedImage {
        &self.levels[0]
    }

    /// Mutable level 0, dropping the coarser levels (they would no longer match it).
    pub(crate) fn base_mut(&mut self) -> &mut BorderedImage {
        self.levels.truncate(1);
        &mut self.levels[0]
    }

    /// The rule every level's border follows.
    pub(crate) fn border(&self) -> Border {
        self.border
    }

    /// Builds the whole chain down to 1x1 by box filtering (rebuilding it if already
    /// built).
    pub(crate) fn build(&mut self) {
        self.levels.truncate(1);
        let sizes = mip_sizes(self.levels[0].w, self.levels[0].h);
        for &(w, h) in &sizes[1..] {
            let next = self
                .levels
                .last()
                .expect("level 0")
                .downsample(w, h, self.border);
            self.levels.push(next);
        }
        // The new levels are held as level 0 is.
        self.set_texels(self.texels());
    }

    /// How the texels are held (level 0's, which every level shares).
    pub(crate) fn texels(&self) -> Texels {
        self.levels[0].texels()
    }

    /// Holds every level's texels in `format` ([`BorderedImage::set_texels`]).
    pub(crate) fn set_texels(&mut self, format: Texels) {
        for l in &mut self.levels {
            l.set_texels(format);
        }
    }

    /// Filtered lookup at image coordinates `uv` in `[0, 1]²` (see [`sample_levels`]).
    #[inline]
    pub(crate) fn sample(&self, uv: (f32, f32), filter: Filter, lod: f32) -> Vec3A {
        sample_levels(self.levels.len(), |l| &self.levels[l], uv, filter, lod)
    }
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
            // Each input cell is used with total weight m/n (the mean is preserved).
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
    fn downsample_preserves_the_mean() {
        let mut p = BorderedImage::new(9, 5);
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
