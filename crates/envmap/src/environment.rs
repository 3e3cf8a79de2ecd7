//! The one interface every environment implements: radiance by direction.

use glam::{Mat3, Vec3, Vec3A};

use crate::filter::Filter;
use crate::lanes::Vec3x4;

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

    /// [`Environment::sample_lod`] at the level [`Environment::lod`] computes.
    fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, filter: Filter) -> Vec3 {
        self.sample_lod(dir, filter, self.lod(dir, ddx, ddy))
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
