//! Dual-paraboloid environment maps (W. Heidrich and H.-P. Seidel, "View-independent
//! Environment Maps", Eurographics/SIGGRAPH Workshop on Graphics Hardware 1998, §3).
//!
//! Each hemisphere is the image of a reflecting paraboloid `f(x, y) = 1/2 − (x² + y²)/2`
//! seen orthographically along its axis: a unit direction d in the hemisphere around the
//! axis a maps to `(x, y) / (1 + d·a)` in the unit disc.
//!
//! Layout and orientation (ours): one image twice as wide as it is high; the left square is
//! the *front* hemisphere (around −z, straight ahead of the default camera), the right square
//! the *back* one (around +z). Each square is drawn as seen from the centre looking along its
//! axis with +y up, so neither is mirrored:
//! - front (d.z ≤ 0): `a = x/(1 − z)`, `b = y/(1 − z)`;
//! - back (d.z > 0): `a = −x/(1 + z)`, `b = y/(1 + z)`;
//!
//! and image `u = (a + 1)/2` runs right, `v = (1 − b)/2` runs down (row 0 at the top). The
//! two rims (z = 0) are the same great circle, mirrored left-right.
//!
//! Outside its unit disc each square continues the paraboloid formula into the other
//! hemisphere (the point at radius r there is the other map's point at radius 1/r), so every
//! texel holds a real direction and bilinear lookups near the rim are seamless. Maps read
//! from files have their out-of-disc texels (usually black) refilled that way.

use glam::{BVec4A, Vec2, Vec3, Vec3A, Vec4};
use image::Rgb32FImage;

use crate::environment::{
    Environment, footprint_of, normalized_derivative, normalized_derivative4,
};
use crate::error::{EnvMapError, Result};
use crate::filter::Filter;
use crate::lanes::Vec3x4;
use crate::resample::{ConvertOptions, fill_plane};
use crate::texels::Texels;
use crate::texture::{
    Border, BorderedImage, border_ring, check_map_size, mip_sizes, sample_levels, sample_levels4,
    to_vec3,
};

/// Which hemisphere a direction looks up and its `(u, v)` in that square (v down).
/// `true` is the front (−z) hemisphere, the left square.
#[inline]
pub fn paraboloid_uv(dir: Vec3) -> (bool, f32, f32) {
    let d = dir.normalize_or_zero();
    if d.z <= 0.0 {
        let k = 1.0 / (1.0 - d.z);
        (true, (d.x * k + 1.0) * 0.5, (1.0 - d.y * k) * 0.5)
    } else {
        let k = 1.0 / (1.0 + d.z);
        (false, (1.0 - d.x * k) * 0.5, (1.0 - d.y * k) * 0.5)
    }
}

/// [`paraboloid_uv`] of four directions in SIMD lanes (the same operations, so the same
/// values): which lanes look into the front square, and their `(u, v)`.
#[inline(always)]
fn paraboloid_uv4(dir: &Vec3x4) -> (BVec4A, Vec4, Vec4) {
    // glam's normalize_or_zero: 1/length when finite and positive, else the zero vector.
    let rcp = Vec4::ONE / dir.dot(*dir).sqrt();
    let ok = rcp.is_finite_mask() & rcp.cmpgt(Vec4::ZERO);
    let d = Vec3x4::select(ok, dir.scale(rcp), Vec3x4::splat(Vec3::ZERO));
    let front = d.z.cmple(Vec4::ZERO);
    let kf = Vec4::ONE / (Vec4::ONE - d.z);
    let kb = Vec4::ONE / (Vec4::ONE + d.z);
    let u = Vec4::select(front, (d.x * kf + 1.0) * 0.5, (Vec4::ONE - d.x * kb) * 0.5);
    let k = Vec4::select(front, kf, kb);
    (front, u, (Vec4::ONE - d.y * k) * 0.5)
}

/// The unit direction at `(u, v)` of the front (`front = true`) or back square; outside the
/// disc this is the continuation into the other hemisphere.
#[inline]
pub fn paraboloid_direction(front: bool, u: f32, v: f32) -> Vec3 {
    let (a, b) = (2.0 * u - 1.0, 1.0 - 2.0 * v);
    let r2 = a * a + b * b;
    let k = 1.0 / (1.0 + r2);
    if front {
        Vec3::new(2.0 * a * k, 2.0 * b * k, -(1.0 - r2) * k)
    } else {
        Vec3::new(-2.0 * a * k, 2.0 * b * k, (1.0 - r2) * k)
    }
}

/// A dual-paraboloid map: two `size` x `size` squares, with an optional mip chain.
#[derive(Clone, Debug)]
pub struct DualParaboloid {
    /// `levels[l] = [front, back]`.
    levels: Vec<[BorderedImage; 2]>,
}

impl DualParaboloid {
    /// From a 2:1 image (front square left, back square right). Texels outside each disc
    /// are recomputed from the other hemisphere.
    pub fn from_image(img: &Rgb32FImage) -> Result<Self> {
        let (w, h) = (img.width(), img.height());
        if w != 2 * h || h == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "a dual-paraboloid map must be twice as wide as high, not {w}x{h}"
            )));
        }
        let half = |x0: u32| {
            let sub = image::imageops::crop_imm(img, x0, 0, h, h).to_image();
            BorderedImage::from_image(&sub, Border::External)
        };
        let mut m = Self {
            levels: vec![[half(0), half(h)]],
        };
        m.refill_outside(0, true);
        Ok(m)
    }

    /// Resamples any environment onto a dual-paraboloid map with `size` x `size` squares.
    pub fn from_env(env: &dyn Environment, size: u32) -> Result<Self> {
        Self::from_env_with(env, size, &ConvertOptions::bilinear())
    }

    /// [`DualParaboloid::from_env`] with sampling options.
    pub fn from_env_with(
        env: &dyn Environment,
        size: u32,
        opts: &ConvertOptions<'_>,
    ) -> Result<Self> {
        if size == 0 {
            return Err(EnvMapError::InvalidArgument(
                "a dual-paraboloid map must be at least 1x1 per hemisphere".into(),
            ));
        }
        check_map_size("a dual-paraboloid map", size, size, 2)?;
        let n = size as usize;
        let inv = 1.0 / size as f32;
        opts.progress.start(2 * n as u64 * n as u64);
        let mut planes = [BorderedImage::new(n, n), BorderedImage::new(n, n)];
        for (k, p) in planes.iter_mut().enumerate() {
            let front = k == 0;
            fill_plane(
                p,
                env,
                |x, y| paraboloid_direction(front, x * inv, y * inv),
                opts,
            );
        }
        let mut m = Self {
            levels: vec![planes],
        };
        m.refill_outside(0, false);
        Ok(m)
    }

    /// Fills the border ring (and, with `interior`, every interior texel whose centre lies
    /// outside the disc) from the other hemisphere: the nearest texel there to the same
    /// direction, pulled inside that disc so that only genuine in-disc texels are read.
    fn refill_outside(&mut self, l: usize, interior: bool) {
        let n = self.levels[l][0].w;
        let nf = n as f32;
        // Radius (in the unit-disc coordinates) of the innermost point read back: half a
        // texel diagonal inside the rim keeps the nearest texel's centre inside the disc.
        let r_max = (1.0 - 1.5 / nf).max(0.0);
        let mut positions: Vec<(isize, isize)> = border_ring(n, n);
        if interior {
            for j in 0..n as isize {
                for i in 0..n as isize {
                    let (a, b) = (
                        2.0 * (i as f32 + 0.5) / nf - 1.0,
                        1.0 - 2.0 * (j as f32 + 0.5) / nf,
                    );
                    if a * a + b * b > 1.0 {
                        positions.push((i, j));
                    }
                }
            }
        }
        let mut updates = Vec::with_capacity(2 * positions.len());
        for k in 0..2 {
            let front = k == 0;
            let other = &self.levels[l][1 - k];
            for &(i, j) in &positions {
                let d = paraboloid_direction(front, (i as f32 + 0.5) / nf, (j as f32 + 0.5) / nf);
                // r > 1 here, so d lies in the other hemisphere, at radius 1/r of its disc.
                let (_, u, v) = paraboloid_uv(d);
                let (mut a, mut b) = (2.0 * u - 1.0, 1.0 - 2.0 * v);
                let r = (a * a + b * b).sqrt();
                if r > r_max && r > 0.0 {
                    a *= r_max / r;
                    b *= r_max / r;
                }
                let x = ((a + 1.0) * 0.5 * nf).max(0.0) as usize;
                let y = ((1.0 - b) * 0.5 * nf).max(0.0) as usize;
                let value = other.get(x.min(n - 1), y.min(n - 1));
                updates.push((k, i, j, value));
            }
        }
        for (k, i, j, value) in updates {
            self.levels[l][k].set_padded((i + 1) as usize, (j + 1) as usize, value);
        }
    }

    /// Edge length of one hemisphere square (level 0); the image is twice as wide.
    pub fn size(&self) -> u32 {
        self.levels[0][0].w as u32
    }

    /// Level 0 as a 2:1 image (front left, back right).
    pub fn to_image(&self) -> Rgb32FImage {
        let n = self.size();
        let mut out = Rgb32FImage::new(2 * n, n);
        for (k, p) in self.levels[0].iter().enumerate() {
            image::imageops::replace(&mut out, &p.to_image(), (k as u32 * n) as i64, 0);
        }
        out
    }

    /// Builds the mip chain down to 1x1 per hemisphere.
    pub fn build_mips(&mut self) {
        self.levels.truncate(1);
        let n = self.levels[0][0].w;
        for (l, &(m, _)) in mip_sizes(n, n).iter().enumerate().skip(1) {
            let prev = &self.levels[l - 1];
            let next = [
                prev[0].downsample(m, m, Border::External),
                prev[1].downsample(m, m, Border::External),
            ];
            self.levels.push(next);
            self.refill_outside(l, false);
        }
        // The new levels are held as level 0 is.
        self.set_texels(self.texels());
    }

    /// How the map holds its texels.
    pub fn texels(&self) -> Texels {
        self.levels[0][0].texels()
    }

    /// Holds the texels of every level and hemisphere in `format` (see [`Texels`]; as for
    /// [`crate::CubeMap::set_texels`]).
    pub fn set_texels(&mut self, format: Texels) {
        self.levels
            .iter_mut()
            .flatten()
            .for_each(|half| half.set_texels(format));
    }

    /// The unit direction through continuous level-0 texel coordinates of the 2:1 image.
    pub fn texel_direction(&self, x: f32, y: f32) -> Vec3 {
        let n = self.size() as f32;
        if x < n {
            paraboloid_direction(true, x / n, y / n)
        } else {
            paraboloid_direction(false, (x - n) / n, y / n)
        }
    }

    /// The continuous level-0 texel coordinates of the 2:1 image a direction looks up.
    pub fn direction_to_texel(&self, dir: Vec3) -> (f32, f32) {
        let (front, u, v) = paraboloid_uv(dir);
        let n = self.size() as f32;
        (if front { u * n } else { n + u * n }, v * n)
    }

    #[inline]
    fn bilinear_at(&self, l: usize, front: bool, u: f32, v: f32) -> Vec3A {
        let p = &self.levels[l][if front { 0 } else { 1 }];
        let n = p.w as f32;
        p.bilinear(u * n, v * n)
    }
}

impl Environment for DualParaboloid {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        let (front, u, v) = paraboloid_uv(dir);
        to_vec3(self.bilinear_at(0, front, u, v))
    }

    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        let (front, u, v) = paraboloid_uv(dir);
        let k = if front { 0 } else { 1 };
        to_vec3(sample_levels(
            self.levels.len(),
            |l| &self.levels[l][k],
            (u, v),
            filter,
            lod,
        ))
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        // Front: a = x/(1 − z): da = (dx (1 − z) + x dz)/(1 − z)²; back: a = −x/(1 + z):
        // da = −(dx (1 + z) − x dz)/(1 + z)². Image u = (a + 1)/2, v = (1 − b)/2.
        let (d, dx) = normalized_derivative(dir, ddx);
        let (_, dy) = normalized_derivative(dir, ddy);
        let n = self.size() as f32;
        let jac = |dd: Vec3| {
            if d.z <= 0.0 {
                let q = 1.0 - d.z;
                let da = (dd.x * q + d.x * dd.z) / (q * q);
                let db = (dd.y * q + d.y * dd.z) / (q * q);
                Vec2::new(da, -db) * (0.5 * n)
            } else {
                let q = 1.0 + d.z;
                let da = -(dd.x * q - d.x * dd.z) / (q * q);
                let db = (dd.y * q - d.y * dd.z) / (q * q);
                Vec2::new(da, -db) * (0.5 * n)
            }
        };
        footprint_of(jac(dx), jac(dy))
    }

    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        self.sample4_lod(dirs, Filter::Bilinear, Vec4::ZERO)
    }

    #[inline]
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        let (front, u, v) = paraboloid_uv4(dirs);
        let levels = &self.levels;
        match front.bitmask() {
            0xF => sample_levels4(levels.len(), |_, l| &levels[l][0], true, u, v, filter, lod),
            0 => sample_levels4(levels.len(), |_, l| &levels[l][1], true, u, v, filter, lod),
            _ => sample_levels4(
                levels.len(),
                |i, l| &levels[l][usize::from(!front.test(i))],
                false,
                u,
                v,
                filter,
                lod,
            ),
        }
    }

    #[inline]
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        // `footprint` in SIMD lanes, both hemispheres' formulas selected per lane: the same
        // operations, so the same values.
        let (d, dx) = normalized_derivative4(dirs, ddx);
        let (_, dy) = normalized_derivative4(dirs, ddy);
        let half_n = 0.5 * self.size() as f32;
        let front = d.z.cmple(Vec4::ZERO);
        let side = |dd: &Vec3x4| {
            let qf = Vec4::ONE - d.z;
            let af = (dd.x * qf + d.x * dd.z) / (qf * qf);
            let bf = (dd.y * qf + d.y * dd.z) / (qf * qf);
            let qb = Vec4::ONE + d.z;
            let ab = -(dd.x * qb - d.x * dd.z) / (qb * qb);
            let bb = (dd.y * qb - d.y * dd.z) / (qb * qb);
            let ja = Vec4::select(front, af, ab) * half_n;
            let jb = -Vec4::select(front, bf, bb) * half_n;
            ja * ja + jb * jb
        };
        (side(&dx), side(&dy))
    }

    fn levels(&self) -> u32 {
        self.levels.len() as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn orientation_is_as_documented() {
        let m = DualParaboloid::from_env(&crate::procedural::Constant(Vec3::ONE), 64).unwrap();
        let at = |d: Vec3| m.direction_to_texel(d);
        let close = |(x, y): (f32, f32), (ex, ey): (f32, f32)| {
            assert!(
                (x - ex).abs() < 1e-3 && (y - ey).abs() < 1e-3,
                "({x}, {y}) vs ({ex}, {ey})"
            );
        };
        close(at(Vec3::NEG_Z), (32.0, 32.0)); // front centre
        close(at(Vec3::Z), (96.0, 32.0)); // back centre
        close(at(Vec3::new(1.0, 0.0, -1e-6)), (64.0, 32.0)); // +x: front's right rim
        close(at(Vec3::new(1.0, 0.0, 1e-6)), (64.0, 32.0)); // ... = back's left rim
        close(at(Vec3::new(0.0, 1.0, -1e-6)), (32.0, 0.0)); // up at the top
        close(at(Vec3::new(-1.0, 0.0, 1e-6)), (128.0, 32.0)); // −x: back's right rim
    }

    #[test]
    fn direction_texel_direction_round_trips() {
        let m = DualParaboloid::from_env(&crate::procedural::Constant(Vec3::ONE), 128).unwrap();
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let d = fibonacci_direction(k, 5000);
            let (x, y) = m.direction_to_texel(d * 0.3);
            worst = worst.max((m.texel_direction(x, y) - d).length());
        }
        assert!(worst < 2e-6, "max error {worst}");
    }

    #[test]
    fn rim_is_seamless() {
        let m = DualParaboloid::from_env(&crate::procedural::DirectionColor, 64).unwrap();
        for k in 0..64 {
            let a = k as f32 / 64.0 * std::f32::consts::TAU;
            let rim = Vec3::new(a.cos(), a.sin(), 0.0);
            let (f, b) = (
                rim + Vec3::new(0.0, 0.0, -1e-4),
                rim + Vec3::new(0.0, 0.0, 1e-4),
            );
            let jump = (m.sample(f) - m.sample(b)).abs().max_element();
            assert!(jump < 0.01, "jump {jump} at angle {a}");
        }
    }

    #[test]
    fn lod_matches_finite_differences() {
        let m = DualParaboloid::from_env(&crate::procedural::Constant(Vec3::ONE), 256).unwrap();
        for d in [Vec3::new(0.2, 0.5, -0.3), Vec3::new(-0.6, -0.4, 0.2)] {
            let dd = Vec3::new(1e-3, -7e-4, 4e-4);
            let (x0, y0) = m.direction_to_texel(d);
            let (x1, y1) = m.direction_to_texel(d + dd);
            let fd = Vec2::new(x1 - x0, y1 - y0).length().log2();
            let an = m.lod(d, dd, Vec3::ZERO);
            assert!((fd - an).abs() < 2e-2, "{d}: fd {fd} analytic {an}");
        }
    }
}
