//! Octahedral environment maps: the sphere projected onto an octahedron, unfolded into a
//! square (T. Engelhardt and C. Dachsbacher, "Octahedron Environment Maps", VMV 2008; the
//! encoding as in Z. Cigolle et al., "A Survey of Efficient Representations for Independent
//! Unit Vectors", JCGT 3(2), 2014, listing 1).
//!
//! Orientation (ours; neither paper fixes one for a y-up world): with `p = d / (|x|+|y|+|z|)`
//! the upper hemisphere (y ≥ 0) is the inner diamond `(px, pz)`; the lower hemisphere is
//! folded out into the four corner triangles, `(px, pz) -> ((1 − |pz|) sgn px, (1 − |px|)
//! sgn pz)`. Image `u = (px + 1)/2` runs right, `v = (pz + 1)/2` runs down (row 0 at the top).
//! So the centre of the image is the zenith (+y), the midpoints of the right, bottom, left
//! and top edges are +x, +z, −x, −z (the top of the image is straight ahead of the default
//! camera, as on a map seen from above), and all four corners are the nadir (−y).
//!
//! The square's border folds onto itself (a point just outside an edge is the mirrored point
//! just inside it, a point beyond a corner is the opposite corner), which the border ring
//! stores, so bilinear lookups are seamless everywhere.

use glam::{Vec2, Vec3, Vec4};
use image::Rgb32FImage;

use crate::environment::{Environment, footprint_of};
use crate::error::{EnvMapError, Result};
use crate::image_map::{ImageMap, ImageProjection};
use crate::lanes::Vec3x4;
use crate::resample::{ConvertOptions, fill_plane};
use crate::texture::{Border, BorderedImage, Mips, check_map_size};

#[inline]
fn sign(x: f32) -> f32 {
    if x >= 0.0 { 1.0 } else { -1.0 }
}

/// Image `(u, v)` in `[0, 1]²` (v down) of a direction (need not be unit length).
#[inline]
pub fn octahedral_uv(dir: Vec3) -> (f32, f32) {
    let l1 = dir.x.abs() + dir.y.abs() + dir.z.abs();
    let inv = if l1 > 0.0 { 1.0 / l1 } else { 0.0 };
    let (mut px, mut pz) = (dir.x * inv, dir.z * inv);
    if dir.y < 0.0 {
        (px, pz) = ((1.0 - pz.abs()) * sign(px), (1.0 - px.abs()) * sign(pz));
    }
    (px * 0.5 + 0.5, pz * 0.5 + 0.5)
}

/// The unit direction at image `(u, v)` (v down): the inverse of [`octahedral_uv`].
#[inline]
pub fn octahedral_direction(u: f32, v: f32) -> Vec3 {
    let (mut px, mut pz) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    let y = 1.0 - px.abs() - pz.abs();
    if y < 0.0 {
        (px, pz) = ((1.0 - pz.abs()) * sign(px), (1.0 - px.abs()) * sign(pz));
    }
    Vec3::new(px, y, pz).normalize()
}

/// The octahedral projection (this module's formulas), as an [`ImageProjection`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Octahedron;

/// A square octahedral environment map with an optional mip chain.
pub type Octahedral = ImageMap<Octahedron>;

impl ImageProjection for Octahedron {
    #[inline]
    fn uv(&self, dir: Vec3) -> (f32, f32) {
        octahedral_uv(dir)
    }

    #[inline]
    fn direction(&self, u: f32, v: f32) -> Vec3 {
        octahedral_direction(u, v)
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, n: f32, _height: f32) -> Vec2 {
        // p = d/|d|₁ (homogeneous of degree 0): dp = (dd − p (sgn(d)·dd)) / |d|₁, then the
        // fold's derivative for the lower hemisphere.
        let sg = Vec3::new(sign(dir.x), sign(dir.y), sign(dir.z));
        let l1 = dir.abs().element_sum().max(1e-30);
        let p = dir / l1;
        let jac = |dd: Vec3| {
            let dp = (dd - p * sg.dot(dd)) / l1;
            let (dx, dz) = if dir.y < 0.0 {
                (-sg.x * sg.z * dp.z, -sg.z * sg.x * dp.x)
            } else {
                (dp.x, dp.z)
            };
            Vec2::new(dx, dz) * (0.5 * n)
        };
        footprint_of(jac(ddx), jac(ddy))
    }

    #[inline]
    fn uv4(&self, d: &Vec3x4) -> Option<(Vec4, Vec4)> {
        // `octahedral_uv` in SIMD lanes: the same operations, so the same values.
        let l1 = d.x.abs() + d.y.abs() + d.z.abs();
        let inv = Vec4::select(l1.cmpgt(Vec4::ZERO), Vec4::ONE / l1, Vec4::ZERO);
        let (px, pz) = (d.x * inv, d.z * inv);
        let lower = d.y.cmplt(Vec4::ZERO);
        let (fx, fz) = (
            (Vec4::ONE - pz.abs()) * sign4(px),
            (Vec4::ONE - px.abs()) * sign4(pz),
        );
        let (px, pz) = (Vec4::select(lower, fx, px), Vec4::select(lower, fz, pz));
        Some((px * 0.5 + 0.5, pz * 0.5 + 0.5))
    }

    #[inline]
    fn footprint4(
        &self,
        d: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        n: f32,
        _height: f32,
    ) -> Option<(Vec4, Vec4)> {
        // `footprint` in SIMD lanes: the same operations, so the same values.
        let sg = Vec3x4 {
            x: sign4(d.x),
            y: sign4(d.y),
            z: sign4(d.z),
        };
        let l1 = (d.x.abs() + d.y.abs() + d.z.abs()).max(Vec4::splat(1e-30));
        let p = Vec3x4 {
            x: d.x / l1,
            y: d.y / l1,
            z: d.z / l1,
        };
        let lower = d.y.cmplt(Vec4::ZERO);
        let half_n = 0.5 * n;
        let side = |dd: &Vec3x4| {
            let t = *dd - p.scale(sg.dot(*dd));
            let (dpx, dpz) = (t.x / l1, t.z / l1);
            let jx = Vec4::select(lower, -sg.x * sg.z * dpz, dpx) * half_n;
            let jz = Vec4::select(lower, -sg.z * sg.x * dpx, dpz) * half_n;
            jx * jx + jz * jz
        };
        Some((side(ddx), side(ddy)))
    }
}

/// [`sign`] per lane.
#[inline(always)]
fn sign4(x: Vec4) -> Vec4 {
    Vec4::select(x.cmpge(Vec4::ZERO), Vec4::ONE, Vec4::NEG_ONE)
}

impl Octahedral {
    /// From a square image in the orientation above.
    pub fn from_image(img: &Rgb32FImage) -> Result<Self> {
        if img.width() != img.height() || img.width() == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "an octahedral map must be square, not {}x{}",
                img.width(),
                img.height()
            )));
        }
        Ok(Self::with_level0(BorderedImage::from_image(
            img,
            Border::Octahedral,
        )))
    }

    fn with_level0(plane: BorderedImage) -> Self {
        Self::from_mips(Mips::new(plane, Border::Octahedral), Octahedron)
    }

    /// Resamples any environment onto a `size` x `size` octahedral map.
    pub fn from_env(env: &dyn Environment, size: u32) -> Result<Self> {
        Self::from_env_with(env, size, &ConvertOptions::bilinear())
    }

    /// [`Octahedral::from_env`] with sampling options.
    pub fn from_env_with(
        env: &dyn Environment,
        size: u32,
        opts: &ConvertOptions<'_>,
    ) -> Result<Self> {
        if size == 0 {
            return Err(EnvMapError::InvalidArgument(
                "an octahedral map must be at least 1x1".into(),
            ));
        }
        check_map_size("an octahedral map", size, size, 1)?;
        let n = size as usize;
        let mut plane = BorderedImage::new(n, n);
        let inv = 1.0 / size as f32;
        opts.progress.start(n as u64 * n as u64);
        fill_plane(
            &mut plane,
            env,
            |x, y| octahedral_direction(x * inv, y * inv),
            opts,
        );
        plane.fill_border(Border::Octahedral);
        Ok(Self::with_level0(plane))
    }

    /// Edge length in texels (level 0).
    pub fn size(&self) -> u32 {
        self.width()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn orientation_is_as_documented() {
        let close = |d: Vec3, u: f32, v: f32| {
            let (a, b) = octahedral_uv(d);
            assert!(
                (a - u).abs() < 1e-3 && (b - v).abs() < 1e-3,
                "{d}: ({a}, {b})"
            );
        };
        close(Vec3::Y, 0.5, 0.5);
        close(Vec3::X, 1.0, 0.5);
        close(Vec3::Z, 0.5, 1.0);
        close(Vec3::NEG_X, 0.0, 0.5);
        close(Vec3::NEG_Z, 0.5, 0.0);
        close(Vec3::new(1e-4, -1.0, 1e-4), 1.0, 1.0);
        close(Vec3::new(-1e-4, -1.0, -1e-4), 0.0, 0.0);
    }

    #[test]
    fn direction_texel_direction_round_trips() {
        let m = Octahedral::from_env(&crate::procedural::Constant(Vec3::ONE), 128).unwrap();
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let d = fibonacci_direction(k, 5000);
            let (x, y) = m.direction_to_texel(d * 3.0);
            worst = worst.max((m.texel_direction(x, y) - d).length());
        }
        assert!(worst < 2e-6, "max error {worst}");
    }

    #[test]
    fn lod_matches_finite_differences() {
        let m = Octahedral::from_env(&crate::procedural::Constant(Vec3::ONE), 256).unwrap();
        for d in [Vec3::new(0.2, 0.5, 0.3), Vec3::new(-0.6, -0.4, 0.2)] {
            let dd = Vec3::new(1e-3, -7e-4, 4e-4);
            let (x0, y0) = m.direction_to_texel(d);
            let (x1, y1) = m.direction_to_texel(d + dd);
            let fd = Vec2::new(x1 - x0, y1 - y0).length().log2();
            let an = m.lod(d, dd, Vec3::ZERO);
            assert!((fd - an).abs() < 2e-2, "{d}: fd {fd} analytic {an}");
        }
    }
}
