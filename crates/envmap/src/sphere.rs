//! Sphere maps (the mirror ball of the lecture; OpenGL's `GL_SPHERE_MAP` texgen).
//!
//! Formula (lecture 9, "Indexing Sphere Maps"; OpenGL 2.1 §2.11.4): for the reflection
//! vector R in *eye space* (viewer along +z, so R = (0, 0, 1) points back at the viewer),
//! `m = sqrt(Rx² + Ry² + (Rz + 1)²)`, `u = Rx/(2m) + 1/2`, `v = Ry/(2m) + 1/2`, with v
//! running UP: image row 0 is v = 1. The centre of the disc is R = (0, 0, 1); the rim is the
//! singular direction R = (0, 0, −1), straight through the ball away from the viewer.
//!
//! The inverse, used to make a sphere map from another environment (the lecture's "mapping
//! a cubic environment map onto a sphere") is the one `docs/conventions.md` gives: the disc point
//! (nx, ny) = (2u − 1, 2v − 1) is the ball's normal N = (nx, ny, √(1 − nx² − ny²)) and
//! R = 2 nz N − (0, 0, 1) = (2nz nx, 2nz ny, 2nz² − 1). Texels outside the disc are given the
//! rim value (their point is scaled onto the unit circle), so bilinear filtering at the rim
//! never blends in black.
//!
//! A sphere map is only right for the view it was made for: [`SphereMap::view`] is the
//! world-to-eye rotation, and lookups take world-space directions.

use glam::{Mat3, Vec2, Vec3, Vec3A, Vec4};
use image::Rgb32FImage;

use crate::environment::{
    Environment, footprint_of, normalized_derivative, normalized_derivative4,
};
use crate::error::{EnvMapError, Result};
use crate::image_map::{ImageMap, ImageProjection};
use crate::lanes::Vec3x4;
use crate::resample::{ConvertOptions, fill_plane};
use crate::texture::{Border, BorderedImage, Mips, check_map_size};

/// The sphere-map `(u, v)` of an eye-space unit direction (v up). At the singular
/// direction (0, 0, −1) it returns a point on the rim.
#[inline]
pub fn sphere_uv(r_eye: Vec3) -> (f32, f32) {
    let m2 = r_eye.x * r_eye.x + r_eye.y * r_eye.y + (r_eye.z + 1.0) * (r_eye.z + 1.0);
    if m2 < 1e-24 {
        return (1.0, 0.5);
    }
    let k = 0.5 / m2.sqrt();
    (r_eye.x * k + 0.5, r_eye.y * k + 0.5)
}

/// The eye-space unit direction at sphere-map `(u, v)` (v up); outside the disc, the rim
/// direction (0, 0, −1).
#[inline]
pub fn sphere_direction(u: f32, v: f32) -> Vec3 {
    let (mut nx, mut ny) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    let r2 = nx * nx + ny * ny;
    if r2 > 1.0 {
        let k = r2.sqrt().recip();
        nx *= k;
        ny *= k;
    }
    let nz = (1.0 - nx * nx - ny * ny).max(0.0).sqrt();
    Vec3::new(2.0 * nz * nx, 2.0 * nz * ny, 2.0 * nz * nz - 1.0)
}

/// The world-to-eye rotation of a camera looking along `forward` with `up` as its up hint
/// (gluLookAt's rotation: rows s, u, −f). `forward` (0, 0, −1) gives the identity.
pub fn view_rotation(forward: Vec3, up: Vec3) -> Result<Mat3> {
    let f = forward.normalize_or_zero();
    if f == Vec3::ZERO || !f.is_finite() {
        return Err(EnvMapError::InvalidArgument(format!(
            "view direction {forward} has no length"
        )));
    }
    let mut s = f.cross(up).normalize_or_zero();
    if s == Vec3::ZERO {
        // Looking straight along `up`: take +z (or +x) as the up hint instead.
        let alt = if f.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
        s = f.cross(alt).normalize();
    }
    let u = s.cross(f);
    Ok(Mat3::from_cols(s, u, -f).transpose())
}

/// The sphere-map projection for one view (this module's formulas, with image rows
/// running down), as an [`ImageProjection`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereView {
    /// World to eye.
    view: Mat3,
    /// Eye to world.
    view_t: Mat3,
}

impl SphereView {
    /// The projection for a camera with world-to-eye rotation `view`.
    pub fn new(view: Mat3) -> Self {
        Self {
            view,
            view_t: view.transpose(),
        }
    }
}

/// A square sphere map for one view.
pub type SphereMap = ImageMap<SphereView>;

impl ImageProjection for SphereView {
    /// Image `(u, y)` in `[0, 1]` (y down) of a world direction.
    #[inline]
    fn uv(&self, dir: Vec3) -> (f32, f32) {
        let r = (self.view * dir).normalize_or_zero();
        let (u, v) = sphere_uv(r);
        (u, 1.0 - v)
    }

    #[inline]
    fn direction(&self, u: f32, y: f32) -> Vec3 {
        self.view_t * sphere_direction(u, 1.0 - y)
    }

    #[inline]
    fn uv4(&self, d: &Vec3x4) -> Option<(Vec4, Vec4)> {
        // `uv` in SIMD lanes: the same operations in the same order, so the same values.
        let (x, y, z) = (d.x, d.y, d.z);
        let m = &self.view;
        let rx = m.x_axis.x * x + m.y_axis.x * y + m.z_axis.x * z;
        let ry = m.x_axis.y * x + m.y_axis.y * y + m.z_axis.y * z;
        let rz = m.x_axis.z * x + m.y_axis.z * y + m.z_axis.z * z;
        // glam's normalize_or_zero: 1/length when finite and positive, else the zero vector.
        let rcp = Vec4::ONE / (rx * rx + ry * ry + rz * rz).sqrt();
        let ok = rcp.is_finite_mask() & rcp.cmpgt(Vec4::ZERO);
        let pick = |v: Vec4| Vec4::select(ok, v * rcp, Vec4::ZERO);
        let (rx, ry, rz) = (pick(rx), pick(ry), pick(rz));
        // sphere_uv, with its singular rim direction mapped to (1, 0.5).
        let zp = rz + 1.0;
        let m2 = rx * rx + ry * ry + zp * zp;
        let rim = m2.cmplt(Vec4::splat(1e-24));
        let k = Vec4::splat(0.5) / m2.sqrt();
        let u = Vec4::select(rim, Vec4::ONE, rx * k + 0.5);
        let v = Vec4::select(rim, Vec4::splat(0.5), ry * k + 0.5);
        Some((u, Vec4::ONE - v))
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, n: f32, _height: f32) -> Vec2 {
        // u = Rx/(2m) + 1/2 with p = (Rx, Ry, Rz + 1), m = |p|:
        // du = (dRx m − Rx dm)/(2m²), dm = p·dR/m; image y = 1 − v.
        let (r, drx) = normalized_derivative(self.view * dir, self.view * ddx);
        let (_, dry) = normalized_derivative(self.view * dir, self.view * ddy);
        let p = Vec3::new(r.x, r.y, r.z + 1.0);
        let m = p.length().max(1e-12);
        let jac = |dr: Vec3| {
            let dm = p.dot(dr) / m;
            let k = n / (2.0 * m * m);
            Vec2::new((dr.x * m - r.x * dm) * k, -(dr.y * m - r.y * dm) * k)
        };
        footprint_of(jac(drx), jac(dry))
    }

    #[inline]
    fn footprint4(
        &self,
        dir: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        n: f32,
        _height: f32,
    ) -> Option<(Vec4, Vec4)> {
        // `footprint` in SIMD lanes: the same operations, so the same values.
        let v = dir.transform(&self.view);
        let (r, drx) = normalized_derivative4(&v, &ddx.transform(&self.view));
        let (_, dry) = normalized_derivative4(&v, &ddy.transform(&self.view));
        let p = Vec3x4 {
            x: r.x,
            y: r.y,
            z: r.z + 1.0,
        };
        let m = p.dot(p).sqrt().max(Vec4::splat(1e-12));
        let side = |dr: &Vec3x4| {
            let dm = p.dot(*dr) / m;
            let k = Vec4::splat(n) / (2.0 * m * m);
            let ju = (dr.x * m - r.x * dm) * k;
            let jv = -(dr.y * m - r.y * dm) * k;
            ju * ju + jv * jv
        };
        Some((side(&drx), side(&dry)))
    }
}

impl SphereMap {
    /// From a square image whose inscribed circle is the ball (row 0 = v = 1), made for a
    /// camera with world-to-eye rotation `view`.
    pub fn from_image(img: &Rgb32FImage, view: Mat3) -> Result<Self> {
        if img.width() != img.height() || img.width() == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "a sphere map must be square, not {}x{}",
                img.width(),
                img.height()
            )));
        }
        let mut plane = BorderedImage::from_image(img, Border::Clamp);
        rim_fill(&mut plane);
        Ok(Self::with_plane(plane, view))
    }

    fn with_plane(plane: BorderedImage, view: Mat3) -> Self {
        Self::from_mips(Mips::new(plane, Border::Clamp), SphereView::new(view))
    }

    /// Makes a `size` x `size` sphere map of `env` as seen by a camera with world-to-eye
    /// rotation `view` (see [`view_rotation`]): one bilinear lookup per texel centre, in
    /// parallel. The renderer regenerates its per-view sphere map with this every frame.
    pub fn from_env(env: &dyn Environment, size: u32, view: Mat3) -> Result<Self> {
        Self::from_env_with(env, size, view, &ConvertOptions::bilinear())
    }

    /// [`SphereMap::from_env`] with sampling options (area filtering for downsizing).
    pub fn from_env_with(
        env: &dyn Environment,
        size: u32,
        view: Mat3,
        opts: &ConvertOptions<'_>,
    ) -> Result<Self> {
        if size == 0 {
            return Err(EnvMapError::InvalidArgument(
                "a sphere map must be at least 1x1".into(),
            ));
        }
        check_map_size("a sphere map", size, size, 1)?;
        let n = size as usize;
        let mut plane = BorderedImage::new(n, n);
        let view_t = view.transpose();
        let inv = 1.0 / size as f32;
        opts.progress.start(n as u64 * n as u64);
        fill_plane(
            &mut plane,
            env,
            |x, y| view_t * sphere_direction(x * inv, 1.0 - y * inv),
            opts,
        );
        plane.fill_border(Border::Clamp);
        Ok(Self::with_plane(plane, view))
    }

    /// The world-to-eye rotation the map was made for.
    pub fn view(&self) -> Mat3 {
        self.projection.view
    }

    /// Edge length in texels (level 0).
    pub fn size(&self) -> u32 {
        self.width()
    }
}

/// Texels whose centre lies outside the disc get the value of the disc's rim point of the
/// same angle: the rim is one direction, so they all get the mean of the rim texels.
fn rim_fill(plane: &mut BorderedImage) {
    let n = plane.w;
    let c = n as f32 / 2.0;
    let inside = |i: usize, j: usize| {
        let (x, y) = (i as f32 + 0.5 - c, j as f32 + 0.5 - c);
        x * x + y * y <= c * c
    };
    let mut sum = Vec3A::ZERO;
    let mut count = 0usize;
    for j in 0..n {
        for i in 0..n {
            // The rim ring: inside texels with an outside 4-neighbour.
            if inside(i, j)
                && (i == 0
                    || j == 0
                    || i == n - 1
                    || j == n - 1
                    || !inside(i - 1, j)
                    || !inside(i + 1, j)
                    || !inside(i, j - 1)
                    || !inside(i, j + 1))
            {
                sum += plane.get(i, j);
                count += 1;
            }
        }
    }
    if count == 0 {
        return;
    }
    let rim = sum / count as f32;
    for j in 0..n {
        for i in 0..n {
            if !inside(i, j) {
                plane.set(i, j, rim);
            }
        }
    }
    plane.fill_border(Border::Clamp);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn reflection_back_at_the_viewer_is_the_centre_and_behind_is_the_rim() {
        let (u, v) = sphere_uv(Vec3::Z);
        assert!((u - 0.5).abs() < 1e-7 && (v - 0.5).abs() < 1e-7);
        for a in [0.0f32, 1.0, 2.5, 4.0] {
            let d = Vec3::new(1e-3 * a.cos(), 1e-3 * a.sin(), -1.0).normalize();
            let (u, v) = sphere_uv(d);
            let r = ((u - 0.5).powi(2) + (v - 0.5).powi(2)).sqrt();
            assert!((r - 0.5).abs() < 1e-3, "radius {r} for {d}");
        }
        // v is up: +y lands in the upper half, which is the image's top rows.
        let m = SphereMap::from_env(&crate::procedural::Constant(Vec3::ONE), 16, Mat3::IDENTITY)
            .unwrap();
        let (_, y) = m.direction_to_texel(Vec3::new(0.0, 1.0, 0.2));
        assert!(y < 8.0);
    }

    #[test]
    fn direction_texel_direction_round_trips() {
        let view = view_rotation(Vec3::new(0.3, -0.2, -1.0), Vec3::Y).unwrap();
        let m = SphereMap::from_env(&crate::procedural::Constant(Vec3::ONE), 512, view).unwrap();
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let d = fibonacci_direction(k, 5000);
            // The last sliver before the singular rim is ill-conditioned in f32.
            if (view * d).z < -0.999 {
                continue;
            }
            let (x, y) = m.direction_to_texel(d * 0.7);
            worst = worst.max((m.texel_direction(x, y) - d).length());
        }
        assert!(worst < 2e-3, "max error {worst}");
    }

    #[test]
    fn view_rotation_is_the_look_at_rotation() {
        assert!(
            view_rotation(-Vec3::Z, Vec3::Y)
                .unwrap()
                .abs_diff_eq(Mat3::IDENTITY, 1e-7)
        );
        let v = view_rotation(Vec3::X, Vec3::Y).unwrap();
        // Looking along +x, +x maps to eye −z and +y stays up.
        assert!((v * Vec3::X - Vec3::NEG_Z).length() < 1e-6);
        assert!((v * Vec3::Y - Vec3::Y).length() < 1e-6);
        assert!((v.determinant() - 1.0).abs() < 1e-6);
        assert!(view_rotation(Vec3::ZERO, Vec3::Y).is_err());
        assert!(view_rotation(Vec3::Y, Vec3::Y).is_ok());
    }

    #[test]
    fn lod_matches_finite_differences() {
        let m = SphereMap::from_env(&crate::procedural::Constant(Vec3::ONE), 512, Mat3::IDENTITY)
            .unwrap();
        for d in [Vec3::new(0.2, 0.3, 0.9), Vec3::new(-0.6, 0.1, -0.2)] {
            let dd = Vec3::new(1e-3, -7e-4, 4e-4);
            let (x0, y0) = m.direction_to_texel(d);
            let (x1, y1) = m.direction_to_texel(d + dd);
            let fd = Vec2::new(x1 - x0, y1 - y0).length().log2();
            let an = m.lod(d, dd, Vec3::ZERO);
            assert!((fd - an).abs() < 2e-2, "{d}: fd {fd} analytic {an}");
        }
    }
}
