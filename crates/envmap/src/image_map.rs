//! [`ImageMap`]: the map type of the projections that store one image (equirect, sphere,
//! octahedral). A projection supplies its direction <-> image formulas as an
//! [`ImageProjection`]; the storage, mip chain, lookups and texel access are written once
//! here. The type is generic, not dynamic: each projection's lookups are compiled with its
//! formulas inlined, with no virtual call or branch per texel.

use glam::{Vec2, Vec3, Vec3A, Vec4};
use image::Rgb32FImage;

use crate::environment::Environment;
use crate::filter::Filter;
use crate::lanes::Vec3x4;
use crate::texels::Texels;
use crate::texture::{BorderedImage, Mips, sample_levels4, to_vec3};

/// The formulas of a single-image projection: where a direction lands in the image and back.
/// Image coordinates `(u, v)` lie in `[0, 1]²` with `u` to the right and `v` down (row 0 at
/// the top).
pub trait ImageProjection: Clone + std::fmt::Debug + Send + Sync {
    /// Image `(u, v)` of a world direction (need not be unit length).
    fn uv(&self, dir: Vec3) -> (f32, f32);

    /// The world unit direction through image `(u, v)`.
    fn direction(&self, u: f32, v: f32) -> Vec3;

    /// [`ImageProjection::uv`] of four directions in SIMD lanes, for projections that have a
    /// lane version (the same values as four calls); `None` where four scalar lookups are as
    /// fast. Decided per projection at compile time.
    #[inline]
    fn uv4(&self, dirs: &Vec3x4) -> Option<(Vec4, Vec4)> {
        let _ = dirs;
        None
    }

    /// The footprint of a lookup with screen derivatives `ddx`, `ddy` in a level 0 of
    /// `width` x `height` texels (see [`Environment::footprint`]).
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, width: f32, height: f32) -> Vec2;

    /// [`ImageProjection::footprint`] of four lookups in SIMD lanes, for projections that have
    /// a lane version (the same values as four calls); `None` where four scalar ones are as
    /// fast.
    #[inline]
    fn footprint4(
        &self,
        dirs: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        width: f32,
        height: f32,
    ) -> Option<(Vec4, Vec4)> {
        let _ = (dirs, ddx, ddy, width, height);
        None
    }
}

/// A map stored as one image of projection `P`, with an optional mip chain. Used as
/// [`crate::Equirect`], [`crate::SphereMap`] and [`crate::Octahedral`].
#[derive(Clone, Debug)]
pub struct ImageMap<P> {
    pub(crate) mips: Mips,
    pub(crate) projection: P,
}

impl<P: ImageProjection> ImageMap<P> {
    /// The map holding `mips`, whose levels are bordered by `projection`'s rule.
    pub(crate) fn from_mips(mips: Mips, projection: P) -> Self {
        Self { mips, projection }
    }

    /// Level 0, for the specialized conversions.
    pub(crate) fn base_plane(&self) -> &BorderedImage {
        self.mips.base()
    }

    /// Mutable level 0 (the mips are dropped); call [`ImageMap::finish_level0`] after
    /// writing.
    pub(crate) fn base_plane_mut(&mut self) -> &mut BorderedImage {
        self.mips.base_mut()
    }

    /// Rebuilds level 0's border after its texels were written.
    pub(crate) fn finish_level0(&mut self) {
        let border = self.mips.border();
        self.mips.base_mut().fill_border(border);
    }

    /// Width in texels (level 0).
    pub fn width(&self) -> u32 {
        self.mips.base().w as u32
    }

    /// Height in texels (level 0).
    pub fn height(&self) -> u32 {
        self.mips.base().h as u32
    }

    /// Level 0 as an image (row 0 at the top).
    pub fn to_image(&self) -> Rgb32FImage {
        self.mips.base().to_image()
    }

    /// Level-0 texel `(i, j)` (column, row).
    pub fn texel(&self, i: u32, j: u32) -> Vec3 {
        to_vec3(self.mips.base().get(i as usize, j as usize))
    }

    /// Builds the mip chain down to 1x1 (box filter, each level bordered by the
    /// projection's rule).
    pub fn build_mips(&mut self) {
        self.mips.build();
    }

    /// How the map holds its texels.
    pub fn texels(&self) -> Texels {
        self.mips.texels()
    }

    /// Holds the texels of every level in `format` (see [`Texels`]): to half floats after
    /// the mip chain is built, so that each level is filtered from exact texels; a chain
    /// built later is held as level 0 is.
    pub fn set_texels(&mut self, format: Texels) {
        self.mips.set_texels(format);
    }

    /// The world unit direction through continuous level-0 texel coordinates `(x, y)`
    /// (texel `(i, j)` has its centre at `(i + 0.5, j + 0.5)`).
    pub fn texel_direction(&self, x: f32, y: f32) -> Vec3 {
        self.projection
            .direction(x / self.width() as f32, y / self.height() as f32)
    }

    /// The continuous level-0 texel coordinates a world direction looks up.
    pub fn direction_to_texel(&self, dir: Vec3) -> (f32, f32) {
        let (u, v) = self.projection.uv(dir);
        (u * self.width() as f32, v * self.height() as f32)
    }
}

impl<P: ImageProjection> Environment for ImageMap<P> {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        let (u, v) = self.projection.uv(dir);
        let p = self.mips.base();
        to_vec3(p.bilinear(u * p.w as f32, v * p.h as f32))
    }

    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        match self.projection.uv4(dirs) {
            Some((u, v)) => {
                let p = self.mips.base();
                p.bilinear4(u * p.w as f32, v * p.h as f32)
            }
            None => dirs.to_array().map(|d| Vec3A::from(self.sample(d))),
        }
    }

    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        to_vec3(self.mips.sample(self.projection.uv(dir), filter, lod))
    }

    #[inline]
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        match self.projection.uv4(dirs) {
            Some((u, v)) => {
                let levels = &self.mips.levels;
                sample_levels4(levels.len(), |_, l| &levels[l], true, u, v, filter, lod)
            }
            None => {
                let d = dirs.to_array();
                std::array::from_fn(|i| Vec3A::from(self.sample_lod(d[i], filter, lod[i])))
            }
        }
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        let p = self.mips.base();
        self.projection
            .footprint(dir, ddx, ddy, p.w as f32, p.h as f32)
    }

    #[inline]
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        let p = self.mips.base();
        let (w, h) = (p.w as f32, p.h as f32);
        match self.projection.footprint4(dirs, ddx, ddy, w, h) {
            Some(f) => f,
            None => {
                let (d, x, y) = (dirs.to_array(), ddx.to_array(), ddy.to_array());
                let f: [Vec2; 4] =
                    std::array::from_fn(|i| self.projection.footprint(d[i], x[i], y[i], w, h));
                (
                    Vec4::new(f[0].x, f[1].x, f[2].x, f[3].x),
                    Vec4::new(f[0].y, f[1].y, f[2].y, f[3].y),
                )
            }
        }
    }

    fn levels(&self) -> u32 {
        self.mips.levels.len() as u32
    }
}
