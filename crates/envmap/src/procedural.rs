//! Procedural environments: the benchmark's analytic environment, a plain sky, and two
//! test fields; plus the exact 8-bit bakes of the benchmark environment that
//! `docs/bench-scenes.md` defines, so the renderer can reproduce the benchmark images.

use glam::{DMat3, DVec3, Mat3, Vec3};
use image::RgbImage;

use crate::cube::{CubeMap, Face};
use crate::environment::Environment;
use crate::error::Result;
use crate::sphere::SphereMap;

/// The benchmark's analytic environment `env(d)` of `docs/bench-scenes.md` (and
/// `gl_reference.env_color`): a sky/ground gradient with a 12 x 6 latitude-longitude checker
/// whose odd cells are tinted by the direction (+x reddish, +y greenish, +z bluish):
///
/// ```text
/// base = y >= 0 ? mix(SKY_HORIZON, SKY_ZENITH, y) : mix(GROUND_HORIZON, GROUND_NADIR, -y)
/// cell = floor(atan2(x, z) / 30°) + floor(asin(y) / 30°)
/// env  = cell odd ? 0.35 base + 0.65 (0.5 + 0.5 d) : base
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct BenchChecker;

/// `SKY_HORIZON` of `docs/bench-scenes.md`.
pub const SKY_HORIZON: [f64; 3] = [0.80, 0.87, 1.00];
/// `SKY_ZENITH` of `docs/bench-scenes.md`.
pub const SKY_ZENITH: [f64; 3] = [0.15, 0.35, 0.80];
/// `GROUND_HORIZON` of `docs/bench-scenes.md`.
pub const GROUND_HORIZON: [f64; 3] = [0.50, 0.45, 0.38];
/// `GROUND_NADIR` of `docs/bench-scenes.md`.
pub const GROUND_NADIR: [f64; 3] = [0.18, 0.14, 0.10];

impl BenchChecker {
    /// `env(d)` in f64 for a unit direction, operation for operation as `env_color` in
    /// `gl_reference.py` (numpy float64), so bakes round to the same bytes.
    pub fn eval_f64(d: DVec3) -> DVec3 {
        let (x, y, z) = (d.x, d.y, d.z);
        let mix =
            |a: [f64; 3], b: [f64; 3], t: f64| DVec3::from(a) * (1.0 - t) + DVec3::from(b) * t;
        let base = if y >= 0.0 {
            mix(SKY_HORIZON, SKY_ZENITH, y.clamp(0.0, 1.0))
        } else {
            mix(GROUND_HORIZON, GROUND_NADIR, (-y).clamp(0.0, 1.0))
        };
        let cell_size = std::f64::consts::PI / 6.0;
        let lon = x.atan2(z);
        let lat = y.clamp(-1.0, 1.0).asin();
        let cell = (lon / cell_size).floor() + (lat / cell_size).floor();
        if cell.rem_euclid(2.0) == 1.0 {
            (1.0 - 0.65) * base + 0.65 * (DVec3::splat(0.5) + 0.5 * d)
        } else {
            base
        }
    }
}

impl Environment for BenchChecker {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        let d = dir.normalize_or_zero();
        let y = d.y;
        let mix = |a: [f64; 3], b: [f64; 3], t: f32| {
            Vec3::from(a.map(|c| c as f32)) * (1.0 - t) + Vec3::from(b.map(|c| c as f32)) * t
        };
        let base = if y >= 0.0 {
            mix(SKY_HORIZON, SKY_ZENITH, y.min(1.0))
        } else {
            mix(GROUND_HORIZON, GROUND_NADIR, (-y).min(1.0))
        };
        let cell_size = std::f32::consts::PI / 6.0;
        let cell =
            (d.x.atan2(d.z) / cell_size).floor() + (y.clamp(-1.0, 1.0).asin() / cell_size).floor();
        if cell.rem_euclid(2.0) == 1.0 {
            0.35 * base + 0.65 * (Vec3::splat(0.5) + 0.5 * d)
        } else {
            base
        }
    }
}

/// A plain sky for default lit scenes: `zenith` overhead blending to `horizon`
/// (`mix(horizon, zenith, √y)`, which keeps a bright band near the horizon as real skies
/// have), and below the horizon a quick fade to `ground` (over the first ~7°).
#[derive(Clone, Copy, Debug)]
pub struct Sky {
    /// Straight up.
    pub zenith: Vec3,
    /// At the horizon.
    pub horizon: Vec3,
    /// Below the horizon.
    pub ground: Vec3,
}

impl Default for Sky {
    fn default() -> Self {
        Self {
            zenith: Vec3::new(0.20, 0.40, 0.85),
            horizon: Vec3::new(0.85, 0.90, 1.00),
            ground: Vec3::new(0.30, 0.27, 0.24),
        }
    }
}

impl Environment for Sky {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        let y = dir.normalize_or_zero().y;
        if y >= 0.0 {
            self.horizon.lerp(self.zenith, y.sqrt())
        } else {
            self.horizon.lerp(self.ground, (-8.0 * y).min(1.0))
        }
    }
}

/// `0.5 + 0.5 d` for unit d: smooth, with no edges, and every direction a different
/// colour, so it isolates interpolation and texel-placement errors (the "smooth" variant of
/// `conv_reference.py`).
#[derive(Clone, Copy, Debug, Default)]
pub struct DirectionColor;

impl Environment for DirectionColor {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        Vec3::splat(0.5) + 0.5 * dir.normalize_or_zero()
    }
}

/// The same colour from every direction.
#[derive(Clone, Copy, Debug, Default)]
pub struct Constant(pub Vec3);

impl Environment for Constant {
    #[inline]
    fn sample(&self, _dir: Vec3) -> Vec3 {
        self.0
    }
}

/// `round(255 c)` with numpy's round-half-to-even, after clamping to [0, 1] (GL unorm).
fn to_u8(c: DVec3) -> [u8; 3] {
    let q = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round_ties_even() as u8;
    [q(c.x), q(c.y), q(c.z)]
}

/// The benchmark cube map faces exactly as `docs/bench-scenes.md` bakes them, in GL order: texel
/// `(i, j)` is `round(255 env(normalize(dir)))` at `s = (i + 0.5)/n`, `t = (j + 0.5)/n`,
/// stored as plain linear bytes (not sRGB), row 0 = t = 0.
pub fn bench_cube_faces_u8(size: u32) -> [RgbImage; 6] {
    let n = size as f64;
    Face::ALL.map(|face| {
        RgbImage::from_fn(size, size, |i, j| {
            let d = face
                .direction_f64((i as f64 + 0.5) / n, (j as f64 + 0.5) / n)
                .normalize();
            image::Rgb(to_u8(BenchChecker::eval_f64(d)))
        })
    })
}

/// [`bench_cube_faces_u8`] as a [`CubeMap`] (each byte b as the linear value b/255), the
/// texture the benchmark's GL reference samples. `docs/bench-scenes.md` uses size 512.
pub fn bench_cube_map(size: u32) -> Result<CubeMap> {
    CubeMap::from_faces(bench_cube_faces_u8(size).map(|f| crate::io::u8_linear_to_f32(&f)))
}

/// The benchmark's sphere camera (`SPHERE_CAM` of `gl_reference.py`): eye, target, up.
pub const BENCH_SPHERE_CAM: ([f64; 3], [f64; 3], [f64; 3]) =
    ([0.0, 0.6, 3.2], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);

/// The world-to-eye rotation `mat3(V)` of the benchmark's sphere camera, in f64.
pub fn bench_sphere_view_f64() -> DMat3 {
    let (eye, target, up) = BENCH_SPHERE_CAM;
    let f = (DVec3::from(target) - DVec3::from(eye)).normalize();
    let s = f.cross(DVec3::from(up)).normalize();
    let u = s.cross(f);
    DMat3::from_cols(s, u, -f).transpose()
}

/// The benchmark sphere map exactly as `docs/bench-scenes.md` bakes it, as a normal picture (row 0 is
/// t = 1): texel `(i, j)` has `nx = 2s − 1`, `ny = 2t − 1` (scaled onto the unit circle when
/// outside it), `R_eye = (2nz nx, 2nz ny, 2nz² − 1)`, and the value
/// `round(255 env(normalize(Vᵀ R_eye)))`, plain linear bytes.
pub fn bench_sphere_map_u8(size: u32) -> RgbImage {
    let view = bench_sphere_view_f64();
    let n = size as f64;
    RgbImage::from_fn(size, size, |i, row| {
        let j = size - 1 - row; // GL t index: the picture is stored flipped
        let (mut nx, mut ny) = (
            (i as f64 + 0.5) / n * 2.0 - 1.0,
            (j as f64 + 0.5) / n * 2.0 - 1.0,
        );
        // numpy's operation order (scale = 1/r, then multiply): outside the disc the
        // direction is the singular rim, where the last bit decides the checker cell.
        let r = (nx * nx + ny * ny).sqrt();
        if r > 1.0 {
            let scale = 1.0 / r.max(1e-12);
            nx *= scale;
            ny *= scale;
        }
        let nz = (1.0 - nx * nx - ny * ny).clamp(0.0, 1.0).sqrt();
        let r_eye = DVec3::new(2.0 * nz * nx, 2.0 * nz * ny, 2.0 * nz * nz - 1.0);
        let r_world = (view.transpose() * r_eye).normalize();
        image::Rgb(to_u8(BenchChecker::eval_f64(r_world)))
    })
}

/// [`bench_sphere_map_u8`] as a [`SphereMap`] (bytes as linear values), with the sphere
/// camera's view. `docs/bench-scenes.md` uses size 512.
pub fn bench_sphere_map(size: u32) -> Result<SphereMap> {
    let img = crate::io::u8_linear_to_f32(&bench_sphere_map_u8(size));
    let view: Mat3 = bench_sphere_view_f64().as_mat3();
    SphereMap::from_image(&img, view)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `gl_reference.env_color(normalize(d))`, printed by numpy (see the crate README).
    const REFERENCE: [([f32; 3], [f64; 3]); 8] = [
        ([0.3, 0.2, 0.8], [0.651851251, 0.751481000, 0.954415769]),
        ([-0.7, 0.1, -0.2], [0.711546204, 0.799236963, 0.972783447]),
        ([0.1, -0.9, 0.3], [0.428402146, 0.073511671, 0.467749049]),
        ([0.5, 0.5, -0.5], [0.661291651, 0.712061088, 0.446946644]),
        ([-0.2, -0.1, 0.95], [0.467211807, 0.418236438, 0.351310331]),
        ([0.9, 0.05, 0.1], [0.764164340, 0.841331472, 0.988973643]),
        ([0.0, 1.0, 0.0], [0.377500000, 0.772500000, 0.605000000]),
        ([0.01, -1.0, 0.01], [0.180031995, 0.140030995, 0.100027996]),
    ];

    #[test]
    fn bench_checker_matches_gl_reference_env_color() {
        for (d, want) in REFERENCE {
            let want = glam::DVec3::from(want).as_vec3();
            let got = BenchChecker.sample(Vec3::from(d) * 2.0);
            assert!(
                (got - want).abs().max_element() < 1e-6,
                "{d:?}: {got} vs {want}"
            );
            let got64 = BenchChecker::eval_f64(Vec3::from(d).as_dvec3().normalize());
            assert!(
                (got64.as_vec3() - want).abs().max_element() < 1e-6,
                "{d:?} f64"
            );
        }
    }

    #[test]
    fn sky_is_continuous_at_the_horizon_and_zenith_overhead() {
        let s = Sky::default();
        let a = s.sample(Vec3::new(1.0, 1e-5, 0.0));
        let b = s.sample(Vec3::new(1.0, -1e-5, 0.0));
        assert!((a - b).abs().max_element() < 0.01);
        assert!((s.sample(Vec3::Y) - s.zenith).abs().max_element() < 1e-6);
        assert!((s.sample(Vec3::NEG_Y) - s.ground).abs().max_element() < 1e-6);
    }
}
