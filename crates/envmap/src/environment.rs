//! The one interface every environment implements: radiance by direction, one lookup at a
//! time or four in SIMD lanes, with the mip level chosen from screen-space derivatives as
//! OpenGL chooses it (GL 4.6 §8.14, anisotropic filtering as in §8.14.1).

use glam::{BVec4A, Mat3, Vec2, Vec3, Vec3A, Vec4};

use crate::filter::{Filter, Sampler};
use crate::lanes::Vec3x4;
use crate::math::log2_lanes;
use crate::texture::trunc_positive;

/// Radiance arriving from a direction at infinity: an environment map, in any projection,
/// or a procedural sky.
///
/// Directions are in world space (right-handed, +y up, see `docs/conventions.md`) and need not be unit
/// length: every implementation normalizes where its formula needs it. Colours are linear
/// RGB. A zero or non-finite direction returns some finite colour of the map, never panics.
///
/// The renderer calls this through `&dyn Environment`, once per 2x2 quad of pixels: the
/// `sample4*` methods take the quad's four directions in SIMD lanes, and a map implements
/// them with its projection's maths in those lanes. Every lane method returns, lane by
/// lane, bit for bit what the one-direction method returns (each projection's tests check
/// it).
pub trait Environment: Send + Sync {
    /// Bilinear lookup in the finest level: the value `texture(env, dir)` of GL.
    fn sample(&self, dir: Vec3) -> Vec3;

    /// Filtered lookup at mip level of detail `lod` (0 = finest; fractional for trilinear;
    /// clamped to the levels the map has, NaN to 0): the value `textureLod(env, dir, lod)`
    /// of GL. Procedural environments ignore `filter` and `lod`.
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        let _ = (filter, lod);
        self.sample(dir)
    }

    /// The footprint of a lookup whose direction changes by `ddx` and `ddy` from one screen
    /// pixel to the next (the screen-space derivatives of `dir`): the squared lengths, in
    /// this projection's level-0 texels, of the two sides `J·ddx` and `J·ddy` (`J` the
    /// Jacobian of the map from direction to texel coordinates), i.e. GL's
    /// `(∂u/∂x)² + (∂v/∂x)²` and `(∂u/∂y)² + (∂v/∂y)²` (GL 4.6 §8.14.1, eq. 8.7). The
    /// equirectangular map measures its u extent in equator texels (see [`crate::Equirect`]).
    /// Procedural environments have none: zero.
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        let _ = (dir, ddx, ddy);
        Vec2::ZERO
    }

    /// [`Environment::footprint`] of four lookups in lanes: `(|J·ddx|², |J·ddy|²)` per lane.
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        let (d, x, y) = (dirs.to_array(), ddx.to_array(), ddy.to_array());
        let f: [Vec2; 4] = std::array::from_fn(|i| self.footprint(d[i], x[i], y[i]));
        (
            Vec4::new(f[0].x, f[1].x, f[2].x, f[3].x),
            Vec4::new(f[0].y, f[1].y, f[2].y, f[3].y),
        )
    }

    /// The OpenGL level of detail of that footprint, without anisotropy: `log2 ρ` with
    /// `ρ = max(|J·ddx|, |J·ddy|)` (GL 4.6 §8.14.1, eq. 8.7). Negative values mean
    /// magnification; −∞ no footprint (procedural environments).
    fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
        AnisotropyPlan::new(self.footprint(dir, ddx, ddy), 1).lod
    }

    /// The filtered lookup for a pixel whose lookup direction changes by `ddx` and `ddy` to
    /// its neighbours: `textureGrad(env, dir, ddx, ddy)` of GL, with its anisotropic filter
    /// (GL 4.6 §8.14.1, the `TEXTURE_MAX_ANISOTROPY` equations, after
    /// EXT_texture_filter_anisotropic). With `P_x`, `P_y` the footprint's two sides in texels
    /// ([`Environment::footprint`]), `N = min(ceil(P_max/P_min), ceil(P_max),
    /// sampler.max_anisotropy)` lookups at `λ = log2(P_max/N)` are spread evenly along the
    /// longer side and averaged. An isotropic footprint (or `max_anisotropy` 1) is one
    /// lookup at `log2 P_max`, the plain GL level; a stretched one (a sphere's rim, a grazing
    /// view) is no longer blurred across its short side to the length of its long side.
    fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, sampler: Sampler) -> Vec3 {
        let plan = AnisotropyPlan::new(self.footprint(dir, ddx, ddy), sampler.max_anisotropy);
        if plan.n == 1 {
            return self.sample_lod(dir, sampler.filter, plan.lod);
        }
        let major = if plan.major_x { ddx } else { ddy };
        let n = plan.n as f32;
        let mut sum = Vec3::ZERO;
        for k in 0..plan.n {
            // Centres of n equal parts of the footprint's long side, from −1/2 to +1/2.
            let t = (k as f32 + 0.5) / n - 0.5;
            sum += self.sample_lod(dir + major * t, sampler.filter, plan.lod);
        }
        sum / n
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

    /// Eight [`Environment::sample`] lookups along a row of pixels whose direction steps by
    /// `step` from `start` (a sky's row, where the view ray is linear across the screen):
    /// lanes `4h .. 4h + 4` are `sample4(&Vec3x4::ramp(start + step · 4h, step))`, the same
    /// values. A projection whose lookups are cheaper eight at a time (AVX's eight f32 lanes)
    /// overrides it.
    fn sample_row8(&self, start: Vec3, step: Vec3) -> [Vec3A; 8] {
        row8_by_quads(start, step, |d| self.sample4(d))
    }

    /// Four [`Environment::sample_lod`] lookups, one level of detail per lane (an explicit
    /// level per pixel, as a roughness-indexed chain is read): the level of each lane, its
    /// two levels' bilinear taps and their blend computed in lanes where the projection has
    /// them. The same values as four calls.
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        let d = dirs.to_array();
        std::array::from_fn(|i| Vec3A::from(self.sample_lod(d[i], filter, lod[i])))
    }

    /// Four [`Environment::sample_grad`] lookups with per-lane derivatives: the footprints,
    /// the anisotropic plan and the lookups in lanes. The same values as four calls.
    fn sample4_grad(
        &self,
        dirs: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        sampler: Sampler,
    ) -> [Vec3A; 4] {
        let (px, py) = self.footprint4(dirs, ddx, ddy);
        let plan = AnisotropyPlan4::new(px, py, sampler.max_anisotropy);
        if plan.n.cmpeq(Vec4::ONE).all() {
            return self.sample4_lod(dirs, sampler.filter, plan.lod);
        }
        anisotropic4(self, dirs, ddx, ddy, &plan, sampler.filter)
    }

    /// An upper bound `B` on how far a lookup moves in level-0 texels as its direction
    /// turns: every footprint side ([`Environment::footprint`]) is at most
    /// `B·|dd|/|d|` for a direction `d` and derivative `dd`. A shader uses it to know that a
    /// whole block of pixels is magnified (each lookup then reads level 0 bilinearly, which
    /// is [`Environment::sample4`]) without computing every footprint. `None`: no bound.
    fn texel_density_bound(&self) -> Option<f32> {
        None
    }
}

/// The anisotropic part of [`Environment::sample4_grad`] once the plan has more than one
/// lookup in some lane: the lookups of every lane along its footprint's long side, in
/// lanes, each lane averaging its own `n` (lanes of one lookup read at their own direction,
/// as [`Environment::sample_grad`] does).
#[inline(always)]
pub(crate) fn anisotropic4<E: Environment + ?Sized>(
    env: &E,
    dirs: &Vec3x4,
    ddx: &Vec3x4,
    ddy: &Vec3x4,
    plan: &AnisotropyPlan4,
    filter: Filter,
) -> [Vec3A; 4] {
    let one = plan.n.cmpeq(Vec4::ONE);
    let major = Vec3x4::select(plan.major_x, *ddx, *ddy);
    let n = plan.n.to_array();
    let steps = plan.n.max_element() as u32;
    let mut sum = [Vec3A::ZERO; 4];
    for k in 0..steps {
        // Centres of n equal parts of the footprint's long side, from −1/2 to +1/2.
        let t = Vec4::splat(k as f32 + 0.5) / plan.n - Vec4::splat(0.5);
        let at = Vec3x4::select(one, *dirs, dirs.add_scaled(major, t));
        let c = env.sample4_lod(&at, filter, plan.lod);
        for i in 0..4 {
            if n[i] == 1.0 {
                if k == 0 {
                    sum[i] = c[i];
                }
            } else if (k as f32) < n[i] {
                sum[i] += c[i];
            }
        }
    }
    std::array::from_fn(|i| if n[i] == 1.0 { sum[i] } else { sum[i] / n[i] })
}

/// GL's anisotropic filter for one footprint (GL 4.6 §8.14.1): how many lookups, at which
/// level, along which side: lane 0 of [`AnisotropyPlan4`], so that a lookup alone and the
/// same lookup in lanes choose the same levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AnisotropyPlan {
    /// Lookups, 1 to the sampler's maximum.
    pub(crate) n: u32,
    /// Their level of detail, `log2(P_max / N)`.
    pub(crate) lod: f32,
    /// Whether the long side is the x derivative's.
    pub(crate) major_x: bool,
}

impl AnisotropyPlan {
    #[inline(always)]
    pub(crate) fn new(footprint: Vec2, max_anisotropy: u32) -> Self {
        let p = AnisotropyPlan4::new(
            Vec4::splat(footprint.x),
            Vec4::splat(footprint.y),
            max_anisotropy,
        );
        AnisotropyPlan {
            n: p.n.x as u32,
            lod: p.lod.x,
            major_x: p.major_x.test(0),
        }
    }
}

/// GL's anisotropic filter for four footprints in lanes (`n` as floats), written with
/// comparisons and selections only, so that every input, NaN included, has one answer.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AnisotropyPlan4 {
    pub(crate) n: Vec4,
    pub(crate) lod: Vec4,
    pub(crate) major_x: BVec4A,
}

impl AnisotropyPlan4 {
    /// From the squared footprint sides `px2`, `py2` in texels.
    #[inline(always)]
    pub(crate) fn new(px2: Vec4, py2: Vec4, max_anisotropy: u32) -> Self {
        let major_x = px2.cmpge(py2);
        let pmax2 = Vec4::select(major_x, px2, py2);
        let pmin2 = Vec4::select(major_x, py2, px2);
        // P_max/P_min, infinite for a line footprint; and no more lookups than the long
        // side has texels, so a magnified footprint (P_max ≤ 1) stays one lookup.
        let r1 = Vec4::select(
            pmin2.cmpgt(Vec4::ZERO),
            (pmax2 / pmin2).sqrt(),
            Vec4::INFINITY,
        );
        let r2 = pmax2.sqrt();
        let ratio = Vec4::select(r1.cmplt(r2), r1, r2);
        let max = Vec4::splat(max_anisotropy as f32);
        // ceil(min(ratio, max)) where ratio ≥ 1 (r is then in [1, 16]), else one lookup.
        let r = Vec4::select(ratio.cmplt(max), ratio, max);
        let t = trunc_positive(r);
        let ceil = Vec4::select(t.cmplt(r), t + Vec4::ONE, t);
        let n = Vec4::select(ratio.cmpge(Vec4::ONE), ceil, Vec4::ONE);
        let lod = log2_lanes(pmax2 / (n * n)) * 0.5;
        AnisotropyPlan4 { n, lod, major_x }
    }
}

/// [`Environment::sample_row8`] as two four-lane lookups `quad` of its halves, the ramp
/// of each from `start + step · 4h` as the trait documents it.
#[inline(always)]
pub(crate) fn row8_by_quads(
    start: Vec3,
    step: Vec3,
    quad: impl Fn(&Vec3x4) -> [Vec3A; 4],
) -> [Vec3A; 8] {
    let [a, b] = [0.0f32, 4.0].map(|h| quad(&Vec3x4::ramp(start + step * h, step)));
    [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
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
            fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
                (**self).footprint(dir, ddx, ddy)
            }
            #[inline]
            fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
                (**self).footprint4(dirs, ddx, ddy)
            }
            #[inline]
            fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
                (**self).lod(dir, ddx, ddy)
            }
            #[inline]
            fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, sampler: Sampler) -> Vec3 {
                (**self).sample_grad(dir, ddx, ddy, sampler)
            }
            #[inline]
            fn levels(&self) -> u32 {
                (**self).levels()
            }
            #[inline]
            fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
                (**self).sample4(dirs)
            }
            #[inline]
            fn sample_row8(&self, start: Vec3, step: Vec3) -> [Vec3A; 8] {
                (**self).sample_row8(start, step)
            }
            #[inline]
            fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
                (**self).sample4_lod(dirs, filter, lod)
            }
            #[inline]
            fn sample4_grad(
                &self,
                dirs: &Vec3x4,
                ddx: &Vec3x4,
                ddy: &Vec3x4,
                sampler: Sampler,
            ) -> [Vec3A; 4] {
                (**self).sample4_grad(dirs, ddx, ddy, sampler)
            }
            #[inline]
            fn texel_density_bound(&self) -> Option<f32> {
                (**self).texel_density_bound()
            }
        }
    )*};
}

forward_environment!(&E, Box<E>, std::sync::Arc<E>);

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
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        let m = self.matrix;
        self.inner.footprint(m * dir, m * ddx, m * ddy)
    }
    #[inline]
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        let m = &self.matrix;
        self.inner
            .footprint4(&dirs.transform(m), &ddx.transform(m), &ddy.transform(m))
    }
    #[inline]
    fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, sampler: Sampler) -> Vec3 {
        let m = self.matrix;
        self.inner.sample_grad(m * dir, m * ddx, m * ddy, sampler)
    }
    #[inline]
    fn levels(&self) -> u32 {
        self.inner.levels()
    }
    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        self.inner.sample4(&dirs.transform(&self.matrix))
    }
    #[inline]
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        self.inner
            .sample4_lod(&dirs.transform(&self.matrix), filter, lod)
    }
    #[inline]
    fn sample4_grad(
        &self,
        dirs: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        sampler: Sampler,
    ) -> [Vec3A; 4] {
        let m = &self.matrix;
        self.inner.sample4_grad(
            &dirs.transform(m),
            &ddx.transform(m),
            &ddy.transform(m),
            sampler,
        )
    }
    fn texel_density_bound(&self) -> Option<f32> {
        // Lengths and their ratios are kept only by an orthonormal matrix (a rotation or
        // a mirror, what the renderer uses).
        let m = self.matrix;
        let orthonormal = (m.transpose() * m).abs_diff_eq(Mat3::IDENTITY, 1e-5);
        self.inner.texel_density_bound().filter(|_| orthonormal)
    }
}

/// The footprint of a lookup from its two texel-space derivative vectors: their squared
/// lengths (see [`Environment::footprint`]).
#[inline(always)]
pub(crate) fn footprint_of(jx: Vec2, jy: Vec2) -> Vec2 {
    Vec2::new(jx.length_squared(), jy.length_squared())
}

/// The derivative of `normalize(d)` along `dd`: `(dd − d̂ (d̂·dd)) / |d|`.
#[inline]
pub(crate) fn normalized_derivative(d: Vec3, dd: Vec3) -> (Vec3, Vec3) {
    let len = d.length();
    let n = d / len;
    (n, (dd - n * n.dot(dd)) / len)
}

/// [`normalized_derivative`] of four lanes: the same operations, so the same values.
#[inline(always)]
pub(crate) fn normalized_derivative4(d: &Vec3x4, dd: &Vec3x4) -> (Vec3x4, Vec3x4) {
    let len = d.dot(*d).sqrt();
    let n = Vec3x4 {
        x: d.x / len,
        y: d.y / len,
        z: d.z / len,
    };
    let k = n.dot(*dd);
    let t = *dd - n.scale(k);
    (
        n,
        Vec3x4 {
            x: t.x / len,
            y: t.y / len,
            z: t.z / len,
        },
    )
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
        fn footprint(&self, _: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
            Vec2::new((64.0 * ddx).length_squared(), (64.0 * ddy).length_squared())
        }
    }

    fn lookups(ddx: Vec3, ddy: Vec3) -> Vec<(Vec3, f32)> {
        let r = Recorder(Mutex::new(Vec::new()));
        let c = r.sample_grad(Vec3::NEG_Z, ddx, ddy, Sampler::new(Filter::Trilinear));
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
        assert_eq!(l.len(), crate::filter::MAX_ANISOTROPY as usize);
        assert!(l.iter().all(|&(_, lod)| (lod - 4.0).abs() < 1e-6));
        // Magnified (under a texel along its long side), however stretched: one lookup.
        assert_eq!(lookups(Vec3::X / 128.0, Vec3::ZERO).len(), 1);
        // No footprint at all: one lookup; −∞ is clamped to level 0 by the lookup itself.
        let l = lookups(Vec3::ZERO, Vec3::ZERO);
        assert_eq!(l.len(), 1);
        assert_eq!(l[0].1, f32::NEG_INFINITY);
    }

    #[test]
    fn the_plan_follows_the_gl_equations_for_every_input() {
        // Random footprints over 60 binades against the equations in f64, and the special
        // values: zero, subnormal, infinite, NaN, equal sides.
        let mut seed = 0x9e37_79b9_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let special = [0.0, 1e-40, 1.0, 4.0, 255.9, f32::INFINITY, f32::NAN, 1e30];
        for k in 0..20_000 {
            let mut v = [0.0f32; 2];
            for x in &mut v {
                let r = next();
                *x = if r % 7 == 0 {
                    special[(r >> 8) as usize % special.len()]
                } else {
                    ((r >> 8) as f32 / (1 << 24) as f32 * 60.0 - 30.0).exp2()
                };
            }
            let max = 1 + k % 16;
            let plan = AnisotropyPlan::new(Vec2::new(v[0], v[1]), max);
            assert!((1..=max).contains(&plan.n), "{v:?}");
            let (px, py) = (f64::from(v[0]).sqrt(), f64::from(v[1]).sqrt());
            if px.is_nan() && py.is_nan() {
                assert_eq!(plan.n, 1, "a NaN footprint is one lookup");
                continue;
            }
            if px.is_nan() || py.is_nan() {
                // One side NaN: some number of lookups in range (checked above).
                continue;
            }
            let (pmax, pmin) = (px.max(py), px.min(py));
            let want_n = (pmax / pmin).min(pmax).ceil().clamp(1.0, f64::from(max));
            assert_eq!(f64::from(plan.n), want_n, "{v:?}");
            let want_lod = (pmax / want_n).log2();
            if want_lod.is_finite() && pmax > 1e-18 {
                assert!((f64::from(plan.lod) - want_lod).abs() < 2e-5, "{v:?}");
            }
            assert_eq!(plan.major_x, v[0] >= v[1]);
        }
    }
}
