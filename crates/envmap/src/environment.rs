//! The one interface every environment implements: radiance by direction.

use glam::{Mat3, Vec3, Vec3A};

use crate::filter::Filter;
use crate::lanes::Vec3x4;

/// The most lookups [`Environment::sample_grad`] averages along a stretched footprint (the
/// value of GL's `TEXTURE_MAX_ANISOTROPY` it uses; 16 is the usual hardware limit).
pub const MAX_ANISOTROPY: u32 = 16;

/// Radiance arriving from a direction at infinity: an environment map, in any projection,
/// or a procedural sky.
///
/// Directions are in world space (right-handed, +y up, see `docs/conventions.md`) and need not be unit
/// length: every implementation normalizes where its formula needs it. Colours are linear
/// RGB. A zero or non-finite direction returns some finite colour of the map, never panics.
///
/// The renderer calls this per pixel through `&dyn Environment`: one virtual call per lookup,
/// no allocation, the projection maths inlined behind it.
pub trait Environment: Send + Sync {
    /// Bilinear lookup in the finest level: the value `texture(env, dir)` of GL.
    fn sample(&self, dir: Vec3) -> Vec3;

    /// Filtered lookup at mip level of detail `lod` (0 = finest; fractional for trilinear;
    /// clamped to the levels the map has). Procedural environments ignore both arguments.
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        let _ = (filter, lod);
        self.sample(dir)
    }

    /// The level of detail a lookup should use when the direction changes by `ddx` and
    /// `ddy` from one screen pixel to the next (the screen-space derivatives of `dir`): the
    /// log2 of the larger footprint side measured in this projection's level-0 texels, as in
    /// the OpenGL specification (§8.14, "scale factor" ρ = max(|∂uv/∂x|, |∂uv/∂y|)); the
    /// equirectangular map measures its u extent in equator texels (see [`crate::Equirect`]).
    /// Negative values mean magnification. Procedural environments return 0.
    fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
        let _ = (dir, ddx, ddy);
        0.0
    }

    /// The filtered lookup for a pixel whose lookup direction changes by `ddx` and `ddy` to
    /// its neighbours: OpenGL's anisotropic filter (GL 4.6 §8.14.1, the
    /// `TEXTURE_MAX_ANISOTROPY` equations, after EXT_texture_filter_anisotropic). With
    /// `P_x`, `P_y` the footprint's two sides in texels ([`Environment::lod`] of each
    /// derivative alone), `N = min(ceil(P_max/P_min), ceil(P_max), MAX_ANISOTROPY)` lookups at
    /// `λ = log2(P_max/N)` are spread evenly along the longer side and averaged. An
    /// isotropic footprint is one lookup at `log2 P_max`, the plain GL level; a stretched
    /// one (a sphere's rim, a grazing view) is no longer blurred across its short side to
    /// the length of its long side.
    fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, filter: Filter) -> Vec3 {
        let lx = self.lod(dir, ddx, Vec3::ZERO);
        let ly = self.lod(dir, ddy, Vec3::ZERO);
        let (lmax, lmin, major) = if lx >= ly {
            (lx, ly, ddx)
        } else {
            (ly, lx, ddy)
        };
        // ceil(P_max/P_min), NaN (a zero footprint) and infinity clamped to the limit; and
        // no more lookups than the long side has texels, so a magnified footprint
        // (P_max ≤ 1) stays one lookup, GL's magnification.
        let ratio = (lmax - lmin).exp2().min(lmax.exp2()).ceil();
        let n = if ratio >= 1.0 {
            (ratio.min(MAX_ANISOTROPY as f32)) as u32
        } else {
            1
        };
        if n == 1 {
            return self.sample_lod(dir, filter, lmax);
        }
        let lod = lmax - (n as f32).log2();
        let mut sum = Vec3::ZERO;
        for i in 0..n {
            // Centres of n equal parts of the footprint's long side, from −1/2 to +1/2.
            let t = (i as f32 + 0.5) / n as f32 - 0.5;
            sum += self.sample_lod(dir + major * t, filter, lod);
        }
        sum / n as f32
    }

    /// Number of mip levels available (1 when no chain was built; 1 for procedural maps).
    fn levels(&self) -> u32 {
        1
    }

    /// Four [`Environment::sample`] lookups at once, e.g. the 2x2 quad a rasterizer shades
    /// together: the same values as four calls, in one virtual call. The directions come in
    /// SIMD lanes, as a shader computes them, and projections compute the four in those
    /// lanes; the colours come back one per lane, ready to store (`w` unspecified).
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        dirs.to_array().map(|d| Vec3A::from(self.sample(d)))
    }
}

/// Environments behind a reference or a box are environments, every method forwarded.
macro_rules! forward_environment {
    ($($pointer:ty),*) => {$(
        impl<E: Environment + ?Sized> Environment for $pointer {
            #[inline]
            fn sample(&self, dir: Vec3) -> Vec3 {
                (**self).sample(dir)
            }
            #[inline]
            fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
                (**self).sample_lod(dir, filter, lod)
            }
            #[inline]
            fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
                (**self).lod(dir, ddx, ddy)
            }
            #[inline]
            fn levels(&self) -> u32 {
                (**self).levels()
            }
            #[inline]
            fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
                (**self).sample4(dirs)
            }
        }
    )*};
}

forward_environment!(&E, Box<E>);

/// An environment seen through a linear map of directions: `sample(d) = inner.sample(M d)`.
///
/// With `M` orthonormal this rotates (det +1) or mirrors (det −1) the environment, e.g.
/// [`Transformed::mirror_x`] turns a left-handed cube map (a photographed skybox, see the
/// crate README) into one that reads the right way round in our right-handed world, and the
/// renderer uses it to look up the environment from a mirrored world (`transpose(mat3(X))`).
#[derive(Clone, Debug)]
pub struct Transformed<E> {
    /// The environment looked up.
    pub inner: E,
    /// Applied to every direction before the lookup.
    pub matrix: Mat3,
}

impl<E: Environment> Transformed<E> {
    /// `sample(d) = inner.sample(matrix · d)`.
    pub fn new(inner: E, matrix: Mat3) -> Self {
        Self { inner, matrix }
    }

    /// The environment mirrored in x: `sample(x, y, z) = inner.sample(−x, y, z)`.
    pub fn mirror_x(inner: E) -> Self {
        Self::new(inner, Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)))
    }
}

impl<E: Environment> Environment for Transformed<E> {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        self.inner.sample(self.matrix * dir)
    }
    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        self.inner.sample_lod(self.matrix * dir, filter, lod)
    }
    #[inline]
    fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
        self.inner
            .lod(self.matrix * dir, self.matrix * ddx, self.matrix * ddy)
    }
    #[inline]
    fn levels(&self) -> u32 {
        self.inner.levels()
    }
    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        self.inner.sample4(&dirs.transform(&self.matrix))
    }
}

/// The OpenGL level-of-detail from a footprint's two texel-space derivative vectors:
/// `log2(max(|jx|, |jy|))` (GL 4.6 §8.14.1, eq. 8.7), without the anisotropic refinement.
#[inline]
pub(crate) fn lod_from_jacobian(jx: glam::Vec2, jy: glam::Vec2) -> f32 {
    0.5 * jx.length_squared().max(jy.length_squared()).log2()
}

/// The derivative of `normalize(d)` along `dd`: `(dd − d̂ (d̂·dd)) / |d|`.
#[inline]
pub(crate) fn normalized_derivative(d: Vec3, dd: Vec3) -> (Vec3, Vec3) {
    let len = d.length();
    let n = d / len;
    (n, (dd - n * n.dot(dd)) / len)
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;

    /// A map whose footprint is measured in units of 1/64 of a direction step (64 texels per
    /// unit of direction, every way), recording each lookup it is asked for.
    struct Recorder(Mutex<Vec<(Vec3, f32)>>);

    impl Environment for Recorder {
        fn sample(&self, dir: Vec3) -> Vec3 {
            self.sample_lod(dir, Filter::Bilinear, 0.0)
        }
        fn sample_lod(&self, dir: Vec3, _: Filter, lod: f32) -> Vec3 {
            self.0.lock().unwrap().push((dir, lod));
            Vec3::ONE
        }
        fn lod(&self, _: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
            (64.0 * ddx.length().max(ddy.length())).log2()
        }
    }

    fn lookups(ddx: Vec3, ddy: Vec3) -> Vec<(Vec3, f32)> {
        let r = Recorder(Mutex::new(Vec::new()));
        let c = r.sample_grad(Vec3::NEG_Z, ddx, ddy, Filter::Trilinear);
        assert_eq!(c, Vec3::ONE, "the lookups are averaged");
        r.0.into_inner().unwrap()
    }

    #[test]
    fn an_isotropic_footprint_is_one_lookup_at_the_gl_level() {
        // 4 texels each way: λ = log2 4 = 2.
        let l = lookups(Vec3::X / 16.0, Vec3::Y / 16.0);
        assert_eq!(l.len(), 1);
        assert_eq!(l[0], (Vec3::NEG_Z, 2.0));
    }

    #[test]
    fn a_stretched_footprint_is_sampled_along_its_long_side() {
        // 16 texels along y, 4 along x: N = 4 lookups at log2(16/4) = 2, at the centres of
        // four equal parts of the long side.
        let ddy = Vec3::Y / 4.0;
        let l = lookups(Vec3::X / 16.0, ddy);
        assert_eq!(l.len(), 4);
        for (i, &(d, lod)) in l.iter().enumerate() {
            assert!((lod - 2.0).abs() < 1e-6, "{lod}");
            let t = (i as f32 + 0.5) / 4.0 - 0.5;
            assert!((d - (Vec3::NEG_Z + ddy * t)).length() < 1e-6, "{d}");
        }
        // P_max/P_min = 3.2 rounds up to 4 lookups.
        assert_eq!(lookups(Vec3::X * 0.05, Vec3::Y * 0.16).len(), 4);
    }

    #[test]
    fn anisotropy_stops_at_its_limit_and_a_zero_footprint_reads_level_0() {
        // A line footprint (256 texels by 0): 16 lookups at log2(256/16) = 4.
        let l = lookups(Vec3::X * 4.0, Vec3::ZERO);
        assert_eq!(l.len(), MAX_ANISOTROPY as usize);
        assert!(l.iter().all(|&(_, lod)| (lod - 4.0).abs() < 1e-6));
        // Magnified (under a texel along its long side), however stretched: one lookup.
        assert_eq!(lookups(Vec3::X / 128.0, Vec3::ZERO).len(), 1);
        // No footprint at all: one lookup; −∞ is clamped to level 0 by the lookup itself.
        let l = lookups(Vec3::ZERO, Vec3::ZERO);
        assert_eq!(l.len(), 1);
        assert_eq!(l[0].1, f32::NEG_INFINITY);
    }
}
