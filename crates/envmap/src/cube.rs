//! Cube maps in the OpenGL / Vulkan convention, sampled seamlessly across face edges.
//!
//! Face selection and face coordinates are those of the OpenGL 4.6 specification, §8.13
//! ("Cube Map Texture Selection", table 8.19), which Vulkan (§16.5.4) repeats:
//!
//! | major axis | face | sc  | tc  |
//! |---|---|---|---|
//! | +x | 0 | −rz | −ry |
//! | −x | 1 | +rz | −ry |
//! | +y | 2 | +rx | +rz |
//! | −y | 3 | +rx | −rz |
//! | +z | 4 | +rx | −ry |
//! | −z | 5 | −rx | −ry |
//!
//! `s = (sc/|ma| + 1)/2` runs left to right and `t = (tc/|ma| + 1)/2` top to bottom of the
//! face image (row 0 is t = 0). Ties in magnitude pick z over y over x. The lecture's example
//! R = (0.3, 0.2, 0.8) selects +z with (s, t) = (0.6875, 0.375).
//!
//! Seamless filtering (GL `TEXTURE_CUBE_MAP_SEAMLESS`, §8.13.1): every face is stored with a
//! one-texel ring copied from the faces it borders, so the 2x2 bilinear block of a lookup near
//! an edge reads the neighbouring face's edge texels; at a corner, where three faces meet and
//! the fourth texel of the block does not exist, the ring holds the mean of the three texels
//! that do (the choice the GL specification suggests for that case).

use glam::{DVec3, Vec2, Vec3, Vec3A, Vec4};
use image::Rgb32FImage;

use rayon::prelude::*;

use crate::environment::{AnisotropyPlan4, Environment, anisotropic4};
use crate::error::{EnvMapError, Result};
use crate::filter::{Filter, Sampler};
use crate::lanes::Vec3x4;
use crate::progress::{NoProgress, Progress};
use crate::resample::{ConvertOptions, fill_plane};
use crate::texels::Texels;
use crate::texture::{
    Border, BorderedImage, border_ring, check_map_size, mip_sizes, sample_levels, sample_levels4,
    to_vec3,
};

/// One face of a cube map, in GL order (the discriminant is the GL face index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Face {
    /// +X, `GL_TEXTURE_CUBE_MAP_POSITIVE_X`.
    PosX = 0,
    /// −X.
    NegX = 1,
    /// +Y (up).
    PosY = 2,
    /// −Y (down).
    NegY = 3,
    /// +Z.
    PosZ = 4,
    /// −Z (straight ahead of the default camera).
    NegZ = 5,
}

/// For each face, the unit vectors `(ma, sc, tc)` with `ma = ma·d > 0` on that face,
/// `sc = sc·d`, `tc = tc·d`: the GL table as linear forms, so that the texel direction is
/// `ma + sc_value·sc + tc_value·tc`.
const FACE_AXES: [[[f32; 3]; 3]; 6] = [
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]],
    [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
    [[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
];

impl Face {
    /// The six faces in GL order +X −X +Y −Y +Z −Z.
    pub const ALL: [Face; 6] = [
        Face::PosX,
        Face::NegX,
        Face::PosY,
        Face::NegY,
        Face::PosZ,
        Face::NegZ,
    ];

    /// The GL face index 0..6.
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The face with GL index `i` (taken mod 6).
    pub fn from_index(i: usize) -> Face {
        Self::ALL[i % 6]
    }

    /// The axis name, `+X` .. `−Z` (ASCII minus).
    pub fn axis_name(self) -> &'static str {
        ["+X", "-X", "+Y", "-Y", "+Z", "-Z"][self.index()]
    }

    /// The short file name stem, `px nx py ny pz nz`.
    pub fn short_name(self) -> &'static str {
        ["px", "nx", "py", "ny", "pz", "nz"][self.index()]
    }

    /// The unit vector of the face's major axis (the direction through its centre).
    pub fn axis(self) -> Vec3 {
        Vec3::from(FACE_AXES[self.index()][0])
    }

    /// The (unnormalized) direction through face coordinates `(s, t)`, both in `[0, 1]`, `s`
    /// to the right and `t` down: the inverse of the GL table, `ma + (2s−1) sc + (2t−1) tc`.
    #[inline]
    pub fn direction(self, s: f32, t: f32) -> Vec3 {
        let [ma, sc, tc] = FACE_AXES[self.index()];
        let (a, b) = (2.0 * s - 1.0, 2.0 * t - 1.0);
        Vec3::from(ma) + Vec3::from(sc) * a + Vec3::from(tc) * b
    }

    /// [`Face::direction`] in f64, for exact baking.
    pub fn direction_f64(self, s: f64, t: f64) -> DVec3 {
        let [ma, sc, tc] = FACE_AXES[self.index()];
        let f = |v: [f32; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        f(ma) + f(sc) * (2.0 * s - 1.0) + f(tc) * (2.0 * t - 1.0)
    }
}

/// GL cube-map face selection: the face `dir` points into and its `(s, t)` in `[0, 1]`.
/// Ties in magnitude pick z over y over x (the OpenGL rule). A zero direction gives −Z.
#[inline]
pub fn cube_coords(dir: Vec3) -> (Face, f32, f32) {
    let a = dir.abs();
    if a.z >= a.x && a.z >= a.y {
        let inv = 0.5 / a.z;
        if dir.z > 0.0 {
            (Face::PosZ, dir.x * inv + 0.5, -dir.y * inv + 0.5)
        } else {
            (Face::NegZ, -dir.x * inv + 0.5, -dir.y * inv + 0.5)
        }
    } else if a.y >= a.x {
        let inv = 0.5 / a.y;
        if dir.y > 0.0 {
            (Face::PosY, dir.x * inv + 0.5, dir.z * inv + 0.5)
        } else {
            (Face::NegY, dir.x * inv + 0.5, -dir.z * inv + 0.5)
        }
    } else {
        let inv = 0.5 / a.x;
        if dir.x > 0.0 {
            (Face::PosX, -dir.z * inv + 0.5, -dir.y * inv + 0.5)
        } else {
            (Face::NegX, dir.z * inv + 0.5, -dir.y * inv + 0.5)
        }
    }
}

/// [`cube_coords`] in f64 (used to build the seamless border rings exactly).
pub fn cube_coords_f64(dir: DVec3) -> (Face, f64, f64) {
    let a = dir.abs();
    let face = if a.z >= a.x && a.z >= a.y {
        if dir.z > 0.0 { Face::PosZ } else { Face::NegZ }
    } else if a.y >= a.x {
        if dir.y > 0.0 { Face::PosY } else { Face::NegY }
    } else if dir.x > 0.0 {
        Face::PosX
    } else {
        Face::NegX
    };
    let [ma, sc, tc] = FACE_AXES[face.index()];
    let f = |v: [f32; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    let m = f(ma).dot(dir);
    (
        face,
        (f(sc).dot(dir) / m + 1.0) * 0.5,
        (f(tc).dot(dir) / m + 1.0) * 0.5,
    )
}

/// `(m, a, b)`: the components of `v` along the major axis, `sc` and `tc` of `face` (the GL
/// table as signed components, so that `m = |major|` for a direction on that face). The
/// lane version is [`Faces4::components`], with the same operations.
#[inline(always)]
fn face_components(face: Face, v: Vec3) -> (f32, f32, f32) {
    match face {
        Face::PosX => (v.x, -v.z, -v.y),
        Face::NegX => (-v.x, v.z, -v.y),
        Face::PosY => (v.y, v.x, v.z),
        Face::NegY => (-v.y, v.x, -v.z),
        Face::PosZ => (v.z, v.x, -v.y),
        Face::NegZ => (-v.z, -v.x, -v.y),
    }
}

/// The footprint (see [`Environment::footprint`]) on `face` of a `n`-texel level 0:
/// `s = (a/m + 1)/2`, so `∂s = (∂a·m − a·∂m) / (2 m²)`, in texels × n; likewise t with b.
#[inline(always)]
fn face_footprint(face: Face, n: f32, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
    let (m, a, b) = face_components(face, dir);
    let k = 0.5 * n / (m * m);
    let side = |dd: Vec3| {
        let (dm, da, db) = face_components(face, dd);
        let (js, jt) = ((da * m - a * dm) * k, (db * m - b * dm) * k);
        js * js + jt * jt
    };
    Vec2::new(side(ddx), side(ddy))
}

/// The GL face selection of four directions in SIMD lanes (the rules of [`cube_coords`]).
struct Faces4 {
    zmaj: glam::BVec4A,
    ymaj: glam::BVec4A,
    zpos: glam::BVec4A,
    ypos: glam::BVec4A,
    xpos: glam::BVec4A,
    /// The face (GL index) when all four lanes look into it.
    uniform: Option<usize>,
}

impl Faces4 {
    #[inline(always)]
    fn new(d: &Vec3x4) -> Self {
        let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
        let zmaj = az.cmpge(ax) & az.cmpge(ay);
        let ymaj = !zmaj & ay.cmpge(ax);
        let (zpos, ypos, xpos) = (
            d.z.cmpgt(Vec4::ZERO),
            d.y.cmpgt(Vec4::ZERO),
            d.x.cmpgt(Vec4::ZERO),
        );
        let sign = |m: glam::BVec4A, pos: usize| match m.bitmask() {
            0xF => Some(pos),
            0 => Some(pos + 1),
            _ => None,
        };
        let uniform = match (zmaj.bitmask(), ymaj.bitmask()) {
            (0xF, _) => sign(zpos, 4),
            (0, 0xF) => sign(ypos, 2),
            (0, 0) => sign(xpos, 0),
            _ => None,
        };
        Faces4 {
            zmaj,
            ymaj,
            zpos,
            ypos,
            xpos,
            uniform,
        }
    }

    /// The face (GL index) of lane `i`: 4/5 for ±z, 2/3 for ±y, 0/1 for ±x.
    #[inline(always)]
    fn index(&self, i: usize) -> usize {
        if self.zmaj.test(i) {
            5 - usize::from(self.zpos.test(i))
        } else if self.ymaj.test(i) {
            3 - usize::from(self.ypos.test(i))
        } else {
            1 - usize::from(self.xpos.test(i))
        }
    }

    /// [`face_components`] of `v` on each lane's face.
    #[inline(always)]
    fn components(&self, v: &Vec3x4) -> (Vec4, Vec4, Vec4) {
        let (x, y, z) = (v.x, v.y, v.z);
        if let Some(face) = self.uniform {
            return match face {
                0 => (x, -z, -y),
                1 => (-x, z, -y),
                2 => (y, x, z),
                3 => (-y, x, -z),
                4 => (z, x, -y),
                _ => (-z, -x, -y),
            };
        }
        let m = Vec4::select(
            self.zmaj,
            Vec4::select(self.zpos, z, -z),
            Vec4::select(
                self.ymaj,
                Vec4::select(self.ypos, y, -y),
                Vec4::select(self.xpos, x, -x),
            ),
        );
        let a = Vec4::select(
            self.zmaj,
            Vec4::select(self.zpos, x, -x),
            Vec4::select(self.ymaj, x, Vec4::select(self.xpos, -z, z)),
        );
        let b = Vec4::select(self.ymaj, Vec4::select(self.ypos, z, -z), -y);
        (m, a, b)
    }

    /// The face coordinates `(s, t)` in `[0, 1]` of each lane's direction, as
    /// [`cube_coords`] computes them.
    #[inline(always)]
    fn coords(&self, d: &Vec3x4) -> (Vec4, Vec4) {
        let (m, a, b) = self.components(d);
        let half = Vec4::splat(0.5) / m;
        (a * half + 0.5, b * half + 0.5)
    }

    /// [`face_footprint`] per lane.
    #[inline(always)]
    fn footprint(&self, n: f32, d: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        let (m, a, b) = self.components(d);
        let k = Vec4::splat(0.5 * n) / (m * m);
        let side = |dd: &Vec3x4| {
            let (dm, da, db) = self.components(dd);
            let (js, jt) = ((da * m - a * dm) * k, (db * m - b * dm) * k);
            js * js + jt * jt
        };
        (side(ddx), side(ddy))
    }
}

/// A face image handed in or out: linear RGB f32, row 0 is t = 0 (the top).
pub type FaceImage = Rgb32FImage;

/// A cube map: six square faces of one size in the OpenGL convention, with an optional mip
/// chain (box-filtered per face, seamless at every level).
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// `levels[l][face]`: level `l` of each face, ring-bordered from its neighbours.
    levels: Vec<[BorderedImage; 6]>,
}

impl CubeMap {
    /// A black cube map with faces of `size` x `size`.
    pub fn new(size: u32) -> Result<Self> {
        Self::with_planes(size, BorderedImage::new)
    }

    /// A cube map of `size` holding its texels in `texels`, whose level 0, borders
    /// included, the caller overwrites entirely: its texels are left unspecified (see
    /// [`BorderedImage::for_overwrite`]).
    pub(crate) fn for_overwrite(size: u32, texels: Texels) -> Result<Self> {
        Self::with_planes(size, |w, h| BorderedImage::for_overwrite(w, h, texels))
    }

    fn with_planes(size: u32, make: impl Fn(usize, usize) -> BorderedImage + Sync) -> Result<Self> {
        if size == 0 {
            return Err(EnvMapError::InvalidArgument(
                "cube map faces must be at least 1x1".into(),
            ));
        }
        check_map_size("a cube map", size, size, 6)?;
        let n = size as usize;
        // Allocated in parallel: a recycled heap block is zeroed by `calloc` in the calling
        // thread, ~17 MB a face at 1024², which would otherwise be serial time.
        let planes: Vec<BorderedImage> = (0..6).into_par_iter().map(|_| make(n, n)).collect();
        let planes: [BorderedImage; 6] = planes
            .try_into()
            .unwrap_or_else(|_| unreachable!("six planes were made"));
        Ok(Self {
            levels: vec![planes],
        })
    }

    /// From six faces in GL order +X −X +Y −Y +Z −Z, each square, all the same size, row 0
    /// being t = 0 (as the rasterizer renders them and as the face files store them).
    pub fn from_faces(faces: [FaceImage; 6]) -> Result<Self> {
        let n = faces[0].width();
        for (f, img) in Face::ALL.iter().zip(&faces) {
            if img.width() != img.height() || img.width() != n || n == 0 {
                return Err(EnvMapError::InvalidArgument(format!(
                    "cube face {} is {}x{}, but every face must be {n}x{n} (square, all one size)",
                    f.axis_name(),
                    img.width(),
                    img.height()
                )));
            }
        }
        let planes =
            std::array::from_fn(|k| BorderedImage::from_image(&faces[k], Border::External));
        let mut cube = Self {
            levels: vec![planes],
        };
        cube.fill_borders(0);
        Ok(cube)
    }

    /// Builds a cube map by calling `f` with the (unnormalized) direction through every
    /// texel centre, in parallel.
    pub fn from_fn(size: u32, f: impl Fn(Vec3) -> Vec3 + Sync) -> Result<Self> {
        let mut cube = Self::new(size)?;
        let inv = 1.0 / size as f32;
        cube.fill_level0(
            |face, i, j| {
                let d = face.direction((i as f32 + 0.5) * inv, (j as f32 + 0.5) * inv);
                Vec3A::from(f(d))
            },
            &NoProgress,
        );
        Ok(cube)
    }

    /// Resamples any environment onto a cube map with `size` x `size` faces: one bilinear
    /// lookup at every texel centre. See [`crate::convert()`] for area filtering.
    pub fn from_env(env: &dyn Environment, size: u32) -> Result<Self> {
        Self::from_env_with(env, size, &ConvertOptions::bilinear())
    }

    /// Resamples any environment onto a cube map with the given sampling options.
    pub fn from_env_with(
        env: &dyn Environment,
        size: u32,
        opts: &ConvertOptions<'_>,
    ) -> Result<Self> {
        let mut cube = Self::new(size)?;
        let inv = 1.0 / size as f32;
        opts.progress.start(6 * size as u64 * size as u64);
        for face in Face::ALL {
            fill_plane(
                &mut cube.levels[0][face.index()],
                env,
                |x, y| face.direction(x * inv, y * inv),
                opts,
            );
        }
        cube.fill_borders(0);
        Ok(cube)
    }

    /// Level-0 plane of `face`, for the specialized conversions.
    pub(crate) fn level0_face(&self, face: Face) -> &BorderedImage {
        &self.levels[0][face.index()]
    }

    /// Mutable level-0 plane of `face`; call [`CubeMap::finish_level0`] after writing.
    pub(crate) fn level0_face_mut(&mut self, face: Face) -> &mut BorderedImage {
        self.levels.truncate(1);
        &mut self.levels[0][face.index()]
    }

    /// Rebuilds level 0's border rings after its texels were written.
    pub(crate) fn finish_level0(&mut self) {
        self.levels.truncate(1);
        self.fill_borders(0);
    }

    /// Fills level 0 from `f(face, i, j)` and rebuilds its border rings.
    pub(crate) fn fill_level0(
        &mut self,
        f: impl Fn(Face, usize, usize) -> Vec3A + Sync,
        progress: &dyn Progress,
    ) {
        self.levels.truncate(1);
        for face in Face::ALL {
            self.levels[0][face.index()].fill(|i, j| f(face, i, j), progress);
        }
        self.fill_borders(0);
    }

    /// The face edge length in texels (level 0).
    pub fn size(&self) -> u32 {
        self.levels[0][0].w as u32
    }

    /// Level-0 texel `(i, j)` (column, row) of `face`.
    pub fn texel(&self, face: Face, i: u32, j: u32) -> Vec3 {
        to_vec3(self.levels[0][face.index()].get(i as usize, j as usize))
    }

    /// One face of level 0 as an image (row 0 = t = 0).
    pub fn face_image(&self, face: Face) -> FaceImage {
        self.levels[0][face.index()].to_image()
    }

    /// The six faces of level 0 in GL order.
    pub fn faces(&self) -> [FaceImage; 6] {
        std::array::from_fn(|k| self.face_image(Face::from_index(k)))
    }

    /// The unit direction through continuous texel coordinates `(x, y)` of `face` at level
    /// 0 (texel `(i, j)` has its centre at `(i + 0.5, j + 0.5)`).
    pub fn texel_direction(&self, face: Face, x: f32, y: f32) -> Vec3 {
        let inv = 1.0 / self.size() as f32;
        face.direction(x * inv, y * inv).normalize()
    }

    /// The face and continuous level-0 texel coordinates `(x, y)` a direction looks up.
    pub fn direction_to_texel(&self, dir: Vec3) -> (Face, f32, f32) {
        let (f, s, t) = cube_coords(dir);
        let n = self.size() as f32;
        (f, s * n, t * n)
    }

    /// A cube map whose mip levels are the level 0 of each of `levels`, finest first, each
    /// `max(n >> 1, 1)` of the one before (a chain need not reach 1x1: lookups clamp to the
    /// last level). This is how a GGX-prefiltered chain is held for sampling: level `i`
    /// read by `textureLod(cube, dir, i)`, as on the GPU.
    pub fn from_mip_levels(levels: &[CubeMap]) -> Result<Self> {
        let Some(first) = levels.first() else {
            return Err(EnvMapError::InvalidArgument(
                "a mipmapped cube map needs at least one level".into(),
            ));
        };
        let n = first.size();
        let mut out = Vec::with_capacity(levels.len());
        for (i, l) in levels.iter().enumerate() {
            let want = (n >> i.min(31)).max(1);
            if l.size() != want {
                return Err(EnvMapError::InvalidArgument(format!(
                    "mip level {i} is {0}x{0}, but level {i} of a {n}x{n} cube map is \
                     {want}x{want}",
                    l.size()
                )));
            }
            out.push(l.levels[0].clone());
        }
        Ok(Self { levels: out })
    }

    /// Mip level `l` as a cube map of its own (no chain), `None` past the last level: a
    /// box-filtered copy at a coarser size, for filtering the map again at that size.
    pub fn level(&self, l: usize) -> Option<CubeMap> {
        self.levels.get(l).map(|planes| CubeMap {
            levels: vec![planes.clone()],
        })
    }

    /// Builds the mip chain down to 1x1 (box filter per face, borders rebuilt per level).
    pub fn build_mips(&mut self) {
        self.levels.truncate(1);
        let n = self.levels[0][0].w;
        for (k, &(m, _)) in mip_sizes(n, n).iter().enumerate().skip(1) {
            let prev = &self.levels[k - 1];
            let next: [BorderedImage; 6] =
                std::array::from_fn(|f| prev[f].downsample(m, m, Border::External));
            self.levels.push(next);
            self.fill_borders(k);
        }
        // The new levels are held as level 0 is.
        self.set_texels(self.texels());
    }

    /// How the map holds its texels.
    pub fn texels(&self) -> Texels {
        self.levels[0][0].texels()
    }

    /// Holds the texels of every level and face in `format` (see [`Texels`]): to half
    /// floats after the mip chain is built, so that each level is filtered from exact
    /// texels; a chain built later is held as level 0 is. Borders are rounded as the texels
    /// they copy, so lookups stay seamless.
    pub fn set_texels(&mut self, format: Texels) {
        self.levels
            .iter_mut()
            .flatten()
            .for_each(|face| face.set_texels(format));
    }

    /// Rebuilds the one-texel rings of every face of level `l` from the neighbouring faces.
    fn fill_borders(&mut self, l: usize) {
        let n = self.levels[l][0].w;
        let nf = n as f64;
        let ring = border_ring(n, n);
        let planes = &self.levels[l];
        // Each face's ring reads only the faces' interiors, so the six are found in
        // parallel (a ring column is one cache miss a texel, on big faces a few ms).
        let rings: Vec<Vec<(usize, usize, Vec3A)>> = Face::ALL
            .par_iter()
            .map(|&face| {
                let mut updates: Vec<(usize, usize, Vec3A)> = Vec::with_capacity(ring.len());
                let mut corners = Vec::new();
                for &(i, j) in &ring {
                    let outside_x = i < 0 || i >= n as isize;
                    let outside_y = j < 0 || j >= n as isize;
                    if outside_x && outside_y {
                        corners.push((i, j));
                        continue;
                    }
                    // The centre of the virtual texel beyond the edge projects onto the
                    // neighbouring face inside its edge texel (at (j+1)/(n+1) of the way
                    // along it), so flooring gives exactly the texel adjacent across the edge.
                    let d = face.direction_f64((i as f64 + 0.5) / nf, (j as f64 + 0.5) / nf);
                    let (g, s, t) = cube_coords_f64(d);
                    let gi = ((s * nf).floor() as usize).min(n - 1);
                    let gj = ((t * nf).floor() as usize).min(n - 1);
                    let v = planes[g.index()].get(gi, gj);
                    updates.push(((i + 1) as usize, (j + 1) as usize, v));
                }
                // Each corner of the ring: mean of the face's corner texel and the two real
                // texels across its two edges (the three texels that meet at the cube's
                // corner).
                for (i, j) in corners {
                    let ci = i.clamp(0, n as isize - 1);
                    let cj = j.clamp(0, n as isize - 1);
                    let own = planes[face.index()].get(ci as usize, cj as usize);
                    let find = |x: isize, y: isize| {
                        updates
                            .iter()
                            .rev()
                            .find(|u| u.0 == (x + 1) as usize && u.1 == (y + 1) as usize)
                            .map(|u| u.2)
                            .expect("edge ring texel computed before the corners")
                    };
                    let v = (own + find(i, cj) + find(ci, j)) / 3.0;
                    updates.push(((i + 1) as usize, (j + 1) as usize, v));
                }
                updates
            })
            .collect();
        self.levels[l]
            .par_iter_mut()
            .zip(rings)
            .for_each(|(plane, updates)| {
                for (x, y, v) in updates {
                    plane.set_padded(x, y, v);
                }
            });
    }

    /// Four bilinear lookups in level 0: face selection and face coordinates in SIMD lanes
    /// (the same rules as [`cube_coords`]: ties pick z over y over x), then the texel fetches
    /// per lane.
    #[inline]
    fn sample4_level0(&self, d: &Vec3x4) -> [Vec3A; 4] {
        let faces = Faces4::new(d);
        let (s, t) = faces.coords(d);
        let p0 = &self.levels[0];
        let n = p0[0].w as f32;
        // The four pixels of a quad nearly always look into one face: then the fetches
        // share one plane.
        if let Some(face) = faces.uniform {
            return p0[face].bilinear4(s * n, t * n);
        }
        let (fx, fy) = ((s * n).to_array(), (t * n).to_array());
        let lane = |i: usize| p0[faces.index(i)].bilinear(fx[i], fy[i]);
        [lane(0), lane(1), lane(2), lane(3)]
    }

    /// [`Environment::sample_row8`] when all eight directions look into one face (a sky's
    /// row nearly always does): the ramp, the face test and the face coordinates in AVX's
    /// eight lanes, each the operation [`Vec3x4::ramp`], [`Faces4`] and
    /// [`CubeMap::sample4_level0`] do in four, so the same values; `None` otherwise.
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    fn row8_one_face(&self, start: Vec3, step: Vec3) -> Option<[Vec3A; 8]> {
        use std::arch::x86_64::*;
        let next = start + step * 4.0;
        // SAFETY: AVX is enabled at compile time; these are register operations.
        unsafe {
            let k = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 0.0, 1.0, 2.0, 3.0);
            let ramp = |o0: f32, o1: f32, d: f32| {
                let origin = _mm256_setr_ps(o0, o0, o0, o0, o1, o1, o1, o1);
                _mm256_add_ps(_mm256_mul_ps(k, _mm256_set1_ps(d)), origin)
            };
            let x = ramp(start.x, next.x, step.x);
            let y = ramp(start.y, next.y, step.y);
            let z = ramp(start.z, next.z, step.z);
            let sign = _mm256_set1_ps(-0.0);
            let abs = |v: __m256| _mm256_andnot_ps(sign, v);
            let neg = |v: __m256| _mm256_xor_ps(sign, v);
            let (ax, ay, az) = (abs(x), abs(y), abs(z));
            let ge = |p: __m256, q: __m256| _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(p, q));
            let positive =
                |v: __m256| _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(v, _mm256_setzero_ps()));
            let zmaj = ge(az, ax) & ge(az, ay);
            let ymaj = !zmaj & ge(ay, ax) & 0xFF;
            let one_sign = |v: __m256, pos: usize| match positive(v) {
                0xFF => Some(pos),
                0 => Some(pos + 1),
                _ => None,
            };
            let face = match (zmaj, ymaj) {
                (0xFF, _) => one_sign(z, 4),
                (0, 0xFF) => one_sign(y, 2),
                (0, 0) => one_sign(x, 0),
                _ => None,
            }?;
            let (m, a, b) = match face {
                0 => (x, neg(z), neg(y)),
                1 => (neg(x), z, neg(y)),
                2 => (y, x, z),
                3 => (neg(y), x, neg(z)),
                4 => (z, x, neg(y)),
                _ => (neg(z), neg(x), neg(y)),
            };
            // `coords`: s = a·(0.5/m) + 0.5, t likewise; then `sample4_level0`'s scale by n.
            let half = _mm256_div_ps(_mm256_set1_ps(0.5), m);
            let plane = &self.levels[0][face];
            let n = _mm256_set1_ps(self.levels[0][0].w as f32);
            let coord = |c: __m256| {
                let st = _mm256_add_ps(_mm256_mul_ps(c, half), _mm256_set1_ps(0.5));
                _mm256_mul_ps(st, n)
            };
            plane.bilinear8(coord(a), coord(b))
        }
    }

    /// [`Environment::sample4_lod`] of directions whose faces are chosen.
    #[inline(always)]
    fn sample_faces4(
        &self,
        faces: &Faces4,
        dirs: &Vec3x4,
        filter: Filter,
        lod: Vec4,
    ) -> [Vec3A; 4] {
        let (s, t) = faces.coords(dirs);
        let levels = &self.levels;
        match faces.uniform {
            Some(f) => sample_levels4(levels.len(), |_, l| &levels[l][f], true, s, t, filter, lod),
            None => sample_levels4(
                levels.len(),
                |i, l| &levels[l][faces.index(i)],
                false,
                s,
                t,
                filter,
                lod,
            ),
        }
    }

    /// Bilinear lookup in level `l` at face coordinates.
    #[inline]
    fn bilinear_at(&self, l: usize, face: Face, s: f32, t: f32) -> Vec3A {
        let p = &self.levels[l][face.index()];
        let n = p.w as f32;
        p.bilinear(s * n, t * n)
    }
}

impl Environment for CubeMap {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        let (face, s, t) = cube_coords(dir);
        to_vec3(self.bilinear_at(0, face, s, t))
    }

    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        self.sample4_level0(dirs)
    }

    #[inline]
    fn sample_row8(&self, start: Vec3, step: Vec3) -> [Vec3A; 8] {
        #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
        if let Some(row) = self.row8_one_face(start, step) {
            return row;
        }
        crate::environment::row8_by_quads(start, step, |d| self.sample4_level0(d))
    }

    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        let (face, s, t) = cube_coords(dir);
        let f = face.index();
        to_vec3(sample_levels(
            self.levels.len(),
            |l| &self.levels[l][f],
            (s, t),
            filter,
            lod,
        ))
    }

    #[inline]
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        self.sample_faces4(&Faces4::new(dirs), dirs, filter, lod)
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        let (face, _, _) = cube_coords(dir);
        face_footprint(face, self.size() as f32, dir, ddx, ddy)
    }

    #[inline]
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        Faces4::new(dirs).footprint(self.size() as f32, dirs, ddx, ddy)
    }

    #[inline]
    fn sample4_grad(
        &self,
        dirs: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        sampler: Sampler,
    ) -> [Vec3A; 4] {
        // The default's steps, with the face selection made once for the footprint and
        // the lookup.
        let faces = Faces4::new(dirs);
        let (px, py) = faces.footprint(self.size() as f32, dirs, ddx, ddy);
        let plan = AnisotropyPlan4::new(px, py, sampler.max_anisotropy);
        if plan.n.cmpeq(Vec4::ONE).all() {
            return self.sample_faces4(&faces, dirs, sampler.filter, plan.lod);
        }
        anisotropic4(self, dirs, ddx, ddy, &plan, sampler.filter)
    }

    /// `√3·n`: on a face `|∂s|, |∂t| ≤ n·|dd|/(√2·m)` texels (from `∂s = (∂a·m − a·∂m)/(2m²)`
    /// with `|a| ≤ m`), so a footprint side is at most `n·|dd|/m`, and the major component
    /// `m` is at least `|d|/√3`.
    fn texel_density_bound(&self) -> Option<f32> {
        Some(3f32.sqrt() * self.size() as f32)
    }

    fn levels(&self) -> u32 {
        self.levels.len() as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_example_selects_pz_at_the_lectures_coordinates() {
        let (f, s, t) = cube_coords(Vec3::new(0.3, 0.2, 0.8));
        assert_eq!(f, Face::PosZ);
        assert!((s - 0.6875).abs() < 1e-6, "s = {s}");
        assert!((t - 0.375).abs() < 1e-6, "t = {t}");
        // The lecture's v runs up: v = 1 − t.
        assert!((1.0 - t - 0.625).abs() < 1e-6);
    }

    /// The GL table, written out independently of `FACE_AXES`: for each face, the direction
    /// at (sc, tc) as the spec's inverse (the table of `docs/conventions.md`).
    fn spec_direction(face: Face, sc: f32, tc: f32) -> Vec3 {
        match face {
            Face::PosX => Vec3::new(1.0, -tc, -sc),
            Face::NegX => Vec3::new(-1.0, -tc, sc),
            Face::PosY => Vec3::new(sc, 1.0, tc),
            Face::NegY => Vec3::new(sc, -1.0, -tc),
            Face::PosZ => Vec3::new(sc, -tc, 1.0),
            Face::NegZ => Vec3::new(-sc, -tc, -1.0),
        }
    }

    #[test]
    fn face_centres_and_corners_follow_the_gl_table() {
        for face in Face::ALL {
            // Centre.
            let (f, s, t) = cube_coords(face.axis());
            assert_eq!(f, face);
            assert!((s - 0.5).abs() < 1e-7 && (t - 0.5).abs() < 1e-7);
            // Four corners, nudged 1e-3 inside so the face is unambiguous.
            for (sc, tc) in [(-1.0f32, -1.0f32), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let (sc, tc) = (sc * 0.999, tc * 0.999);
                let d = spec_direction(face, sc, tc);
                let (f, s, t) = cube_coords(d * 3.7);
                assert_eq!(f, face, "corner ({sc}, {tc}) of {face:?}");
                assert!((s - (sc + 1.0) / 2.0).abs() < 1e-6, "{face:?} s");
                assert!((t - (tc + 1.0) / 2.0).abs() < 1e-6, "{face:?} t");
                let back = face.direction((sc + 1.0) / 2.0, (tc + 1.0) / 2.0);
                assert!((back - d).length() < 1e-6, "{face:?} inverse");
            }
        }
        // Ties: z over y over x.
        assert_eq!(cube_coords(Vec3::new(1.0, 1.0, 1.0)).0, Face::PosZ);
        assert_eq!(cube_coords(Vec3::new(1.0, -1.0, 0.5)).0, Face::NegY);
        assert_eq!(cube_coords(Vec3::new(-1.0, 0.0, -1.0)).0, Face::NegZ);
    }

    #[test]
    fn direction_texel_direction_round_trips() {
        let cube = CubeMap::new(64).unwrap();
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let d = crate::testutil::fib_dir(k, 5000);
            let (f, x, y) = cube.direction_to_texel(d);
            let back = cube.texel_direction(f, x, y);
            worst = worst.max((back - d).length());
        }
        assert!(worst < 1e-5, "max error {worst}");
    }

    #[test]
    fn border_ring_matches_the_neighbour_texel_across_every_edge() {
        // A cube whose texels are the direction through their own centres: the ring texel
        // beyond an edge must be the neighbour's edge texel, less than 1.5 texels away.
        let n = 8;
        let cube = CubeMap::from_fn(n, |d| d.normalize()).unwrap();
        let texel = 2.0 / n as f32;
        for face in Face::ALL {
            let p = &cube.levels[0][face.index()];
            for (i, j) in border_ring(n as usize, n as usize) {
                let v = Vec3::from(p.padded((i + 1) as usize, (j + 1) as usize));
                let virt = face
                    .direction((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32)
                    .normalize();
                assert!(
                    (v.normalize() - virt).length() < 1.5 * texel,
                    "{face:?} ring ({i}, {j})"
                );
            }
        }
    }

    #[test]
    fn lod_matches_finite_differences_and_texel_density() {
        let mut cube = CubeMap::new(256).unwrap();
        cube.build_mips();
        // One texel step at a face centre is a footprint of 1 texel: lod 0.
        let d = Vec3::new(0.0, 0.0, 1.0);
        let step = 2.0 / 256.0;
        let lod = cube.lod(d, Vec3::new(step, 0.0, 0.0), Vec3::new(0.0, step, 0.0));
        assert!(lod.abs() < 1e-4, "lod {lod}");
        let lod4 = cube.lod(d * 5.0, Vec3::new(16.0 * step * 5.0, 0.0, 0.0), Vec3::ZERO);
        assert!((lod4 - 4.0).abs() < 1e-4, "lod {lod4}");
        // Off-centre against a finite difference of the texel coordinates.
        let d = Vec3::new(0.3, -0.4, 0.9);
        let dd = Vec3::new(1e-3, 2e-3, -5e-4);
        let (_, x0, y0) = cube.direction_to_texel(d);
        let (_, x1, y1) = cube.direction_to_texel(d + dd);
        let fd = Vec2::new(x1 - x0, y1 - y0).length().log2();
        let an = cube.lod(d, dd, Vec3::ZERO);
        assert!((fd - an).abs() < 1e-2, "fd {fd} analytic {an}");
    }

    /// The largest change of `env` between consecutive samples 1e-4 rad apart along great
    /// circles that together cross all twelve cube edges, and along small circles round all
    /// eight corners.
    fn worst_step(env: &dyn Environment) -> f32 {
        let step = 1e-4f32;
        let mut worst = 0.0f32;
        let mut walk = |a: Vec3, b: Vec3, centre: Vec3, radius: f32| {
            let (a, b) = (a.normalize(), b.normalize());
            let n = (std::f32::consts::TAU / (step / radius.max(1e-6))) as usize;
            let mut prev = env.sample(centre + radius * a);
            for k in 1..=n {
                let t = k as f32 * step / radius;
                let v = env.sample(centre + radius * (a * t.cos() + b * t.sin()));
                worst = worst.max((v - prev).abs().max_element());
                prev = v;
            }
        };
        // Great circles through the cube's edge midpoints: the three axis-aligned circles
        // tilted by 30° cross all twelve edges between them.
        for (a, b) in [
            (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.5, 0.866)),
            (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.866, 0.0, 0.5)),
            (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.866, 0.0)),
            (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
            (Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
            (Vec3::new(0.0, 1.0, 1.0), Vec3::new(1.0, 0.0, 0.0)),
        ] {
            walk(a, b, Vec3::ZERO, 1.0);
        }
        // Small circles (radius 0.02 around the unit corner direction) round each corner.
        for sx in [-1.0f32, 1.0] {
            for sy in [-1.0f32, 1.0] {
                for sz in [-1.0f32, 1.0] {
                    let c = Vec3::new(sx, sy, sz).normalize();
                    let a = c.any_orthonormal_vector();
                    walk(a, c.cross(a), c, 0.02);
                }
            }
        }
        worst
    }

    #[test]
    fn bilinear_is_seamless_across_every_edge_and_corner() {
        // A coarse cube (16² faces) of a smooth field, where any seam is a visible step:
        // the field changes by at most 0.5·1e-4 per step, bilinear reconstruction by a few
        // times that; a seam jumps by up to the value difference between texels, ~0.03.
        let smooth = |d: Vec3| Vec3::splat(0.5) + 0.5 * d.normalize();
        let cube = CubeMap::from_fn(16, smooth).unwrap();
        let w = worst_step(&cube);
        assert!(w < 5e-4, "largest step {w}");
        // The same walk finds the seams of a cube whose rings merely clamp to the face.
        let mut broken = cube.clone();
        for f in 0..6 {
            broken.levels[0][f].fill_border(Border::Clamp);
        }
        let wb = worst_step(&broken);
        assert!(
            wb > 10.0 * w && wb > 5e-3,
            "clamped rings should show seams: {wb} vs {w}"
        );
        // Every mip level is seamless too.
        let mut mipped = CubeMap::from_fn(64, smooth).unwrap();
        mipped.build_mips();
        for lod in [1.0, 2.0, 2.5, 3.0] {
            let lvl = Lod(&mipped, lod);
            let w = worst_step(&lvl);
            assert!(w < 2e-3, "lod {lod}: largest step {w}");
        }
    }

    /// A cube map looked up at a fixed trilinear level of detail.
    struct Lod<'a>(&'a CubeMap, f32);
    impl Environment for Lod<'_> {
        fn sample(&self, dir: Vec3) -> Vec3 {
            self.0.sample_lod(dir, Filter::Trilinear, self.1)
        }
    }

    #[test]
    fn mip_levels_average_and_trilinear_blends_them() {
        let cube = CubeMap::from_fn(32, |d| Vec3::splat(0.5) + 0.5 * d.normalize()).unwrap();
        let mut m = cube.clone();
        m.build_mips();
        assert_eq!(m.levels(), 6);
        let d = Vec3::new(0.3, -0.2, 0.9);
        // Level 0 through every filter is the plain lookup.
        assert_eq!(m.sample_lod(d, Filter::Trilinear, 0.0), cube.sample(d));
        assert_eq!(m.sample_lod(d, Filter::Bilinear, -3.0), cube.sample(d));
        // Halfway between two levels is the mean of both.
        let (a, b) = (
            m.sample_lod(d, Filter::Trilinear, 2.0),
            m.sample_lod(d, Filter::Trilinear, 3.0),
        );
        let mid = m.sample_lod(d, Filter::Trilinear, 2.5);
        assert!((mid - (a + b) * 0.5).abs().max_element() < 1e-6);
        // Each 1x1 level-5 face is the mean of its level-0 face.
        for face in Face::ALL {
            let mean = m.levels[0][face.index()].mean();
            let top = Vec3::from(m.levels[5][face.index()].get(0, 0));
            assert!((mean - top).abs().max_element() < 1e-5, "{face:?}");
        }
        // Nearest picks a texel of the rounded level.
        let v = m.sample_lod(d, Filter::Nearest, 4.6);
        let (f, s, t) = cube_coords(d);
        let lvl = &m.levels[5][f.index()];
        assert_eq!(v, Vec3::from(lvl.nearest(s, t)));
    }
}
