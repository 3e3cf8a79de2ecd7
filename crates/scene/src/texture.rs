//! Material textures: 2D images a [`crate::Pbr`] material reads through texture
//! coordinates, with glTF's sampler (wrap and filter modes) and `KHR_texture_transform`.
//!
//! Sampling follows the OpenGL 4.6 core specification, §8.14 ("Texture Minification") and
//! §8.15 ("Texture Magnification"), for a 2D texture without bias or LOD clamps:
//!
//! - the scale factor `ρ = max(√((∂u/∂x)² + (∂v/∂x)²), √((∂u/∂y)² + (∂v/∂y)²))`, the
//!   derivatives in texels of level 0 (equation 8.6 with `w_t`, `h_t` applied), and the level
//!   of detail `λ = log₂ ρ` (8.5);
//! - magnification when `λ ≤ c`, where `c = 0.5` for a `LINEAR` magnification with a
//!   `NEAREST_MIPMAP_*` minification and `c = 0` otherwise (§8.15);
//! - `NEAREST`: texel `(wrap(⌊u⌋), wrap(⌊v⌋))`; `LINEAR`: the four texels around
//!   `(u − ½, v − ½)` weighted by its fractions (8.10);
//! - `*_MIPMAP_NEAREST`: level `d = ⌈λ + ½⌉ − 1` clamped to the chain (8.8);
//!   `*_MIPMAP_LINEAR`: levels `⌊λ⌋` and `⌊λ⌋ + 1` mixed by `frac(λ)` (8.9); the first
//!   word of the filter's name filters inside a level;
//! - wrap modes of Table 8.20: `REPEAT` `i mod size`, `CLAMP_TO_EDGE` `clamp(i, 0, size − 1)`,
//!   `MIRRORED_REPEAT` `(size − 1) − mirror((i mod 2·size) − size)` with
//!   `mirror(a) = a ≥ 0 ? a : −(1 + a)`.
//!
//! Rows: texel row 0 is `v = 0`, the top of the image as glTF stores it (glTF's uv origin is
//! the top-left corner, v down), so texel `(i, j)` covers `u ∈ [i/w, (i+1)/w)`,
//! `v ∈ [j/h, (j+1)/h)`. This is what a GL client gets by uploading the image's first row
//! first, as glTF viewers do.
//!
//! The mip chain is built when the minification filter uses one: level `k + 1` has GL's
//! sizes `max(1, n >> 1)`, each texel the box-filtered mean (in linear light) of the part
//! of level `k` it covers, so every level keeps the image's mean.

use std::sync::{Arc, LazyLock};

use glam::{Mat3, Vec2, Vec4};

/// How texture coordinates outside [0, 1] wrap (glTF `sampler.wrapS` / `wrapT`, the GL
/// names).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// `REPEAT` (10497, glTF's default).
    #[default]
    Repeat,
    /// `CLAMP_TO_EDGE` (33071).
    ClampToEdge,
    /// `MIRRORED_REPEAT` (33648).
    MirroredRepeat,
}

/// Magnification filter (glTF `sampler.magFilter`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MagFilter {
    /// `NEAREST` (9728).
    Nearest,
    /// `LINEAR` (9729, what viewers use when the file says nothing).
    #[default]
    Linear,
}

/// Minification filter (glTF `sampler.minFilter`): the GL modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MinFilter {
    /// `NEAREST`: level 0, nearest texel.
    Nearest,
    /// `LINEAR`: level 0, bilinear.
    Linear,
    /// `NEAREST_MIPMAP_NEAREST`.
    NearestMipmapNearest,
    /// `LINEAR_MIPMAP_NEAREST`.
    LinearMipmapNearest,
    /// `NEAREST_MIPMAP_LINEAR`.
    NearestMipmapLinear,
    /// `LINEAR_MIPMAP_LINEAR` (trilinear; what viewers use when the file says nothing).
    #[default]
    LinearMipmapLinear,
}

impl MinFilter {
    /// Whether it reads a mip chain.
    pub fn uses_mipmaps(self) -> bool {
        !matches!(self, MinFilter::Nearest | MinFilter::Linear)
    }

    /// Whether it filters bilinearly inside a level (the first word of its GL name).
    fn linear_in_level(self) -> bool {
        matches!(
            self,
            MinFilter::Linear | MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear
        )
    }
}

/// A texture's sampler state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TextureSampler {
    /// Wrap along u.
    pub wrap_s: Wrap,
    /// Wrap along v.
    pub wrap_t: Wrap,
    /// Magnification.
    pub mag: MagFilter,
    /// Minification.
    pub min: MinFilter,
}

impl TextureSampler {
    /// GL's `c` (§8.15): the level of detail at and below which the magnification filter
    /// applies. 0.5 for a `LINEAR` magnification with a `NEAREST_MIPMAP_*` minification (so
    /// that the switch between the two does not jump), 0 otherwise.
    pub fn mag_threshold(&self) -> f32 {
        match (self.mag, self.min) {
            (
                MagFilter::Linear,
                MinFilter::NearestMipmapNearest | MinFilter::NearestMipmapLinear,
            ) => 0.5,
            _ => 0.0,
        }
    }
}

/// `KHR_texture_transform`: `uv' = T(offset) R(rotation) S(scale) uv`. Its `texCoord`
/// override is applied when the file is read: it is [`TextureRef::tex_coord`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// Offset (0, 0).
    pub offset: Vec2,
    /// Rotation in radians, counter-clockwise in uv space (0).
    pub rotation: f32,
    /// Scale (1, 1).
    pub scale: Vec2,
}

impl Default for TextureTransform {
    fn default() -> Self {
        TextureTransform {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl TextureTransform {
    /// The 3x3 matrix: translation · rotation · scale, the rotation
    /// `u' = cos·u + sin·v, v' = −sin·u + cos·v`, counter-clockwise in glTF's uv space
    /// (v down). That is what glTF's implementations (Blender's, Babylon.js, three.js) and
    /// the `TextureTransformTest` sample model agree on; the GLSL listing of the extension
    /// has the transposed rotation (KhronosGroup/glTF issue #1563).
    pub fn matrix(&self) -> Mat3 {
        let [a, b, c, d, e, f] = self.coefficients();
        Mat3::from_cols_array(&[a, d, 0.0, b, e, 0.0, c, f, 1.0])
    }

    /// `[a, b, c, d, e, f]` with `u' = a·u + b·v + c`, `v' = d·u + e·v + f`.
    fn coefficients(&self) -> [f32; 6] {
        let (s, co) = self.rotation.sin_cos();
        let (sx, sy) = (self.scale.x, self.scale.y);
        [
            co * sx,
            s * sy,
            self.offset.x,
            -s * sx,
            co * sy,
            self.offset.y,
        ]
    }

    /// The transformed coordinates.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b, c, d, e, f] = self.coefficients();
        Vec2::new(a * uv.x + b * uv.y + c, d * uv.x + e * uv.y + f)
    }

    /// A derivative (or any difference of coordinates) transformed: the linear part only.
    pub fn apply_vector(&self, duv: Vec2) -> Vec2 {
        let [a, b, _, d, e, _] = self.coefficients();
        Vec2::new(a * duv.x + b * duv.y, d * duv.x + e * duv.y)
    }

    /// [`TextureTransform::apply`] on four points (`u`, `v` lanes), bit for bit the same.
    pub fn apply4(&self, u: Vec4, v: Vec4) -> (Vec4, Vec4) {
        let [a, b, c, d, e, f] = self.coefficients().map(Vec4::splat);
        (a * u + b * v + c, d * u + e * v + f)
    }

    /// [`TextureTransform::apply_vector`] on four vectors, bit for bit the same.
    pub fn apply_vector4(&self, du: Vec4, dv: Vec4) -> (Vec4, Vec4) {
        let [a, b, _, d, e, _] = self.coefficients().map(Vec4::splat);
        (a * du + b * dv, d * du + e * dv)
    }
}

/// The most texels a texture's level 0 may have: 2^28 (a 16384x16384 image, 4 GiB of
/// f32 RGBA; its mips add a third). Larger is refused before anything is allocated; the
/// job's memory limit (the `budget` crate) applies below that.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 28;

/// Why a texture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// A width or height of zero.
    #[error("{name}: the texture is {width}x{height} texels; it needs at least one")]
    Empty {
        /// The texture.
        name: String,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// Not as many texels (or bytes) as the size says.
    #[error("{name}: {width}x{height} texels need {expected} {what}, {found} given")]
    WrongLength {
        /// The texture.
        name: String,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// `texels` or `bytes`.
        what: &'static str,
        /// What the size needs.
        expected: u64,
        /// What was given.
        found: u64,
    },
    /// Over [`MAX_TEXTURE_TEXELS`].
    #[error(
        "{name}: {width}x{height} texels is more than the {MAX_TEXTURE_TEXELS} a texture may \
         have; make the image smaller"
    )]
    TooLarge {
        /// The texture.
        name: String,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// A texel that is NaN or infinite.
    #[error("{name}: texel {index} is not finite")]
    NotFinite {
        /// The texture.
        name: String,
        /// Its index, row-major.
        index: usize,
    },
    /// Over the job's memory limit.
    #[error(transparent)]
    OverBudget(#[from] budget::OverBudget),
}

/// One level of a mip chain below level 0.
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Texels, row-major.
    pub texels: Vec<Vec4>,
}

/// A decoded texture image: linear RGBA f32 (sRGB images are decoded to linear when
/// read), row 0 at the top (v = 0, glTF's convention), with its name for messages. Build it
/// with [`Texture::new`] or [`Texture::from_rgba8`], which check it and build the mip chain
/// its sampler needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// How messages name it (`"wood.png"`, `image #2 of model.glb`).
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Level-0 texels, row-major, `width * height` of them.
    pub texels: Vec<Vec4>,
    /// The sampler.
    pub sampler: TextureSampler,
    /// Levels 1, 2, … down to 1x1 (empty when the minification filter reads no mips).
    pub mips: Vec<MipLevel>,
}

/// The sRGB EOTF (IEC 61966-2-1): code value in [0, 1] to linear light,
/// `c ≤ 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055)^2.4`.
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = f64::from(c);
    (if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }) as f32
}

/// [`srgb_to_linear`] of every 8-bit code `k / 255`.
static SRGB_TABLE: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|k| srgb_to_linear(k as f32 / 255.0)));

/// Which texels a lookup in one level reads and how it weighs them.
#[derive(Clone, Copy, Debug)]
struct Footprint {
    /// Columns `i0`, `i1` and rows `j0`, `j1` (wrapped); nearest uses `i0`, `j0` only.
    i: [usize; 2],
    j: [usize; 2],
    /// The fractions `α`, `β` (GL 8.10); 0 for nearest.
    a: f32,
    b: f32,
}

/// How a lookup uses the chain at one level of detail.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Choice {
    /// One level, nearest or bilinear.
    One { level: usize, linear: bool },
    /// Two levels mixed: `(1 − f) τ(d1) + f τ(d2)` (GL 8.9).
    Two {
        d1: usize,
        d2: usize,
        f: f32,
        linear: bool,
    },
}

/// GL's wrap of an integer texel coordinate (Table 8.20).
#[inline]
fn wrap(i: i64, size: u32, mode: Wrap) -> usize {
    let n = i64::from(size);
    let k = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n) - n;
            let mirror = if m >= 0 { m } else { -(1 + m) };
            (n - 1) - mirror
        }
    };
    k as usize
}

/// Coordinates the lookups take: finite and within ±2^24 (beyond that an f32 has no
/// fractional part, so nothing changes; NaN and infinities become 0), so texel coordinates
/// stay finite and fit an i64.
#[inline]
fn sanitize(x: f32) -> f32 {
    if x.is_finite() {
        x.clamp(-16_777_216.0, 16_777_216.0)
    } else {
        0.0
    }
}

#[inline]
fn sanitize4(x: Vec4) -> Vec4 {
    Vec4::select(x.is_finite_mask(), x, Vec4::ZERO)
        .clamp(Vec4::splat(-16_777_216.0), Vec4::splat(16_777_216.0))
}

impl Texture {
    /// A texture of `width` x `height` linear RGBA texels (row 0 at v = 0), with the mip
    /// chain its sampler's minification filter reads. Refuses an empty image, a texel count
    /// that does not match, non-finite texels, more than [`MAX_TEXTURE_TEXELS`], or more
    /// than the job's memory limit.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        texels: Vec<Vec4>,
        sampler: TextureSampler,
    ) -> Result<Texture, TextureError> {
        let name = name.into();
        Self::check_size(&name, width, height, texels.len() as u64, "texels")?;
        if let Some(index) = texels.iter().position(|t| !t.is_finite()) {
            return Err(TextureError::NotFinite { name, index });
        }
        let mut t = Texture {
            name,
            width,
            height,
            texels,
            sampler,
            mips: Vec::new(),
        };
        if sampler.min.uses_mipmaps() {
            t.mips = t.build_mips();
        }
        Ok(t)
    }

    /// A texture from 8-bit RGBA bytes (`4 · width · height`, row 0 at v = 0): the colour
    /// channels decoded with the exact sRGB EOTF when `srgb` (glTF's `baseColorTexture` and
    /// `emissiveTexture`), else `k / 255`; alpha is always linear, `k / 255`.
    pub fn from_rgba8(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba: &[u8],
        srgb: bool,
        sampler: TextureSampler,
    ) -> Result<Texture, TextureError> {
        let name = name.into();
        Self::check_size(&name, width, height, rgba.len() as u64 / 4, "bytes")?;
        if !rgba.len().is_multiple_of(4) {
            return Err(TextureError::WrongLength {
                name,
                width,
                height,
                what: "bytes",
                expected: 4 * u64::from(width) * u64::from(height),
                found: rgba.len() as u64,
            });
        }
        let table = &*SRGB_TABLE;
        let colour = |k: u8| {
            if srgb {
                table[k as usize]
            } else {
                k as f32 / 255.0
            }
        };
        let texels = rgba
            .as_chunks::<4>()
            .0
            .iter()
            .map(|&[r, g, b, a]| Vec4::new(colour(r), colour(g), colour(b), a as f32 / 255.0))
            .collect();
        Self::new(name, width, height, texels, sampler)
    }

    fn check_size(
        name: &str,
        width: u32,
        height: u32,
        found: u64,
        what: &'static str,
    ) -> Result<(), TextureError> {
        if width == 0 || height == 0 {
            return Err(TextureError::Empty {
                name: name.to_owned(),
                width,
                height,
            });
        }
        let n = u64::from(width) * u64::from(height);
        if n > MAX_TEXTURE_TEXELS {
            return Err(TextureError::TooLarge {
                name: name.to_owned(),
                width,
                height,
            });
        }
        if found != n {
            let per = if what == "bytes" { 4 } else { 1 };
            return Err(TextureError::WrongLength {
                name: name.to_owned(),
                width,
                height,
                what,
                expected: n * per,
                found: found * per,
            });
        }
        // Level 0 and a third more for the mips, 16 bytes a texel.
        budget::check(
            &format!("{name}: a texture of {width}x{height} texels"),
            n * 16 * 4 / 3,
        )?;
        Ok(())
    }

    /// The bytes its texels take, mips included (what the memory estimate counts).
    pub fn heap_bytes(&self) -> u64 {
        let n = self.texels.len() + self.mips.iter().map(|m| m.texels.len()).sum::<usize>();
        (n * std::mem::size_of::<Vec4>()) as u64
    }

    /// The number of levels: 1 + the mips.
    pub fn level_count(&self) -> usize {
        1 + self.mips.len()
    }

    /// Level `d`'s width, height and texels (`d` clamped to the chain).
    pub fn level(&self, d: usize) -> (u32, u32, &[Vec4]) {
        match d.checked_sub(1).and_then(|k| self.mips.get(k)) {
            Some(m) => (m.width, m.height, &m.texels),
            None if d == 0 || self.mips.is_empty() => (self.width, self.height, &self.texels),
            None => self.level(self.mips.len()),
        }
    }

    /// The chain below level 0: each level GL's `max(1, n >> 1)` on both axes, each texel
    /// the area-weighted mean of the texels of the level above that its rectangle covers
    /// (a box filter; for even sizes the mean of 2x2 texels).
    fn build_mips(&self) -> Vec<MipLevel> {
        let mut out: Vec<MipLevel> = Vec::new();
        let (mut w, mut h) = (self.width, self.height);
        while w > 1 || h > 1 {
            let (nw, nh) = ((w >> 1).max(1), (h >> 1).max(1));
            let src: &[Vec4] = out.last().map_or(&self.texels, |m| &m.texels);
            let rows = box_rows(src, w, h, nw);
            let texels = box_columns(&rows, nw, h, nh);
            out.push(MipLevel {
                width: nw,
                height: nh,
                texels,
            });
            (w, h) = (nw, nh);
        }
        out
    }

    /// GL's level of detail `λ = log₂ ρ` for uv derivatives along screen x and y (§8.14,
    /// equations 8.5 and 8.6): `ρ` the longer of the two footprint vectors in level-0
    /// texels. `−∞` for zero derivatives (magnification).
    pub fn lod(&self, duv_dx: Vec2, duv_dy: Vec2) -> f32 {
        let (w, h) = (self.width as f32, self.height as f32);
        let (ax, bx) = (duv_dx.x * w, duv_dx.y * h);
        let (ay, by) = (duv_dy.x * w, duv_dy.y * h);
        let rx = ax * ax + bx * bx;
        let ry = ay * ay + by * by;
        rho_to_lod(rx, ry)
    }

    /// [`Texture::lod`] of four pixels (the lanes), bit for bit the same.
    pub fn lod4(&self, dudx: Vec4, dvdx: Vec4, dudy: Vec4, dvdy: Vec4) -> Vec4 {
        let (w, h) = (
            Vec4::splat(self.width as f32),
            Vec4::splat(self.height as f32),
        );
        let (ax, bx) = (dudx * w, dvdx * h);
        let (ay, by) = (dudy * w, dvdy * h);
        let rx = (ax * ax + bx * bx).to_array();
        let ry = (ay * ay + by * by).to_array();
        Vec4::from_array(std::array::from_fn(|k| rho_to_lod(rx[k], ry[k])))
    }

    /// Which levels a lookup at level of detail `lambda` reads (GL §8.14.3, §8.15).
    fn choose(&self, lambda: f32) -> Choice {
        let s = self.sampler;
        // NaN derivatives magnify rather than read an undefined level.
        if lambda.is_nan() || lambda <= s.mag_threshold() {
            return Choice::One {
                level: 0,
                linear: s.mag == MagFilter::Linear,
            };
        }
        let linear = s.min.linear_in_level();
        let q = self.mips.len();
        match s.min {
            MinFilter::Nearest | MinFilter::Linear => Choice::One { level: 0, linear },
            MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest => {
                // d = ⌈λ + ½⌉ − 1 for ½ < λ ≤ q + ½, 0 below, q above (8.8).
                let level = if lambda <= 0.5 {
                    0
                } else if lambda <= q as f32 + 0.5 {
                    ((lambda + 0.5).ceil() - 1.0) as usize
                } else {
                    q
                };
                Choice::One {
                    level: level.min(q),
                    linear,
                }
            }
            MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear => {
                if lambda >= q as f32 {
                    return Choice::One { level: q, linear };
                }
                // λ > c ≥ 0 here, so ⌊λ⌋ ≥ 0.
                let fl = lambda.floor();
                let d1 = fl as usize;
                Choice::Two {
                    d1,
                    d2: d1 + 1,
                    f: lambda - fl,
                    linear,
                }
            }
        }
    }

    /// The texels one level's lookup at `(u, v)` reads (GL 8.10), from the texel
    /// coordinates `x = u · w`, `xl = u · w − ½` (and the same in v).
    #[inline]
    fn footprint(&self, level: usize, linear: bool, xy: [f32; 2], xyl: [f32; 2]) -> Footprint {
        let (w, h, _) = self.level(level);
        let s = self.sampler;
        if linear {
            let (fx, fy) = (xyl[0].floor(), xyl[1].floor());
            let (i0, j0) = (fx as i64, fy as i64);
            Footprint {
                i: [wrap(i0, w, s.wrap_s), wrap(i0 + 1, w, s.wrap_s)],
                j: [wrap(j0, h, s.wrap_t), wrap(j0 + 1, h, s.wrap_t)],
                a: xyl[0] - fx,
                b: xyl[1] - fy,
            }
        } else {
            let (i, j) = (
                wrap(xy[0].floor() as i64, w, s.wrap_s),
                wrap(xy[1].floor() as i64, h, s.wrap_t),
            );
            Footprint {
                i: [i, i],
                j: [j, j],
                a: 0.0,
                b: 0.0,
            }
        }
    }

    /// The filtered value of a footprint in `level`.
    #[inline]
    fn filter(&self, level: usize, linear: bool, f: Footprint) -> Vec4 {
        let (w, _, texels) = self.level(level);
        let w = w as usize;
        // `wrap` keeps every index inside the level, so these reads are in bounds.
        let at = |i: usize, j: usize| texels.get(j * w + i).copied().unwrap_or(Vec4::ZERO);
        if !linear {
            return at(f.i[0], f.j[0]);
        }
        let (a, b) = (f.a, f.b);
        at(f.i[0], f.j[0]) * ((1.0 - a) * (1.0 - b))
            + at(f.i[1], f.j[0]) * (a * (1.0 - b))
            + at(f.i[0], f.j[1]) * ((1.0 - a) * b)
            + at(f.i[1], f.j[1]) * (a * b)
    }

    /// Texel coordinates of `uv` in `level`: `(x, y)` and `(x − ½, y − ½)`.
    #[inline]
    fn coords(&self, level: usize, u: f32, v: f32) -> ([f32; 2], [f32; 2]) {
        let (w, h, _) = self.level(level);
        let (x, y) = (u * w as f32, v * h as f32);
        ([x, y], [x - 0.5, y - 0.5])
    }

    /// One level's lookup.
    #[inline]
    fn in_level(&self, level: usize, linear: bool, u: f32, v: f32) -> Vec4 {
        let (xy, xyl) = self.coords(level, u, v);
        self.filter(level, linear, self.footprint(level, linear, xy, xyl))
    }

    /// The texture at `uv` with the magnification filter on level 0 (what a lookup without
    /// derivatives gets).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let linear = self.sampler.mag == MagFilter::Linear;
        self.in_level(0, linear, sanitize(uv.x), sanitize(uv.y))
    }

    /// The texture at `uv` at level of detail `lambda` (GL's filters and level selection).
    pub fn sample_lod(&self, uv: Vec2, lambda: f32) -> Vec4 {
        let (u, v) = (sanitize(uv.x), sanitize(uv.y));
        match self.choose(lambda) {
            Choice::One { level, linear } => self.in_level(level, linear, u, v),
            Choice::Two { d1, d2, f, linear } => {
                self.in_level(d1, linear, u, v) * (1.0 - f) + self.in_level(d2, linear, u, v) * f
            }
        }
    }

    /// The texture at `uv` with the level of detail of the uv derivatives along screen x
    /// and y ([`Texture::lod`]).
    pub fn sample_grad(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2) -> Vec4 {
        self.sample_lod(uv, self.lod(duv_dx, duv_dy))
    }

    /// [`Texture::sample_grad`] for four pixels (a 2x2 quad, or any four): lane `k` of each
    /// argument is pixel `k`. The level of detail and the texel addresses are computed in
    /// SIMD lanes, the texel reads one by one; each result is bit for bit the scalar one.
    #[allow(clippy::too_many_arguments)]
    pub fn sample4_grad(
        &self,
        u: Vec4,
        v: Vec4,
        dudx: Vec4,
        dvdx: Vec4,
        dudy: Vec4,
        dvdy: Vec4,
    ) -> [Vec4; 4] {
        let (u, v) = (sanitize4(u), sanitize4(v));
        let lambda = self.lod4(dudx, dvdx, dudy, dvdy).to_array();
        let choice: [Choice; 4] = std::array::from_fn(|k| self.choose(lambda[k]));
        // The first (or only) level of each lane, then the second where there is one.
        let first = choice.map(|c| match c {
            Choice::One { level, .. } => level,
            Choice::Two { d1, .. } => d1,
        });
        let second = choice.map(|c| match c {
            Choice::One { level, .. } => level,
            Choice::Two { d2, .. } => d2,
        });
        let addr = |levels: [usize; 4]| {
            let w = Vec4::from_array(levels.map(|d| self.level(d).0 as f32));
            let h = Vec4::from_array(levels.map(|d| self.level(d).1 as f32));
            let (x, y) = (u * w, v * h);
            let half = Vec4::splat(0.5);
            (
                x.to_array(),
                y.to_array(),
                (x - half).to_array(),
                (y - half).to_array(),
            )
        };
        let (x1, y1, xl1, yl1) = addr(first);
        let (x2, y2, xl2, yl2) = addr(second);
        std::array::from_fn(|k| match choice[k] {
            Choice::One { level, linear } => {
                let f = self.footprint(level, linear, [x1[k], y1[k]], [xl1[k], yl1[k]]);
                self.filter(level, linear, f)
            }
            Choice::Two { d1, d2, f, linear } => {
                let f1 = self.footprint(d1, linear, [x1[k], y1[k]], [xl1[k], yl1[k]]);
                let f2 = self.footprint(d2, linear, [x2[k], y2[k]], [xl2[k], yl2[k]]);
                self.filter(d1, linear, f1) * (1.0 - f) + self.filter(d2, linear, f2) * f
            }
        })
    }
}

/// `λ = log₂ √max(ρx², ρy²)` (GL 8.5, 8.6).
#[inline]
fn rho_to_lod(rx2: f32, ry2: f32) -> f32 {
    rx2.max(ry2).sqrt().log2()
}

/// The weights by which output texel `o` of `n_out` covers the input texels of a row of
/// `n_in`: its interval `[o · n_in / n_out, (o + 1) · n_in / n_out)` overlapped with each
/// texel, divided by the interval's length. `(first texel, weights)`.
fn box_weights(o: u32, n_in: u32, n_out: u32) -> (usize, Vec<f32>) {
    let scale = f64::from(n_in) / f64::from(n_out);
    let (lo, hi) = (f64::from(o) * scale, f64::from(o + 1) * scale);
    let first = lo.floor() as u32;
    let last = (hi.ceil() as u32).min(n_in);
    let weights = (first..last)
        .map(|k| {
            let overlap = hi.min(f64::from(k + 1)) - lo.max(f64::from(k));
            (overlap / scale) as f32
        })
        .collect();
    (first as usize, weights)
}

/// Box-filters each row of a `w` x `h` image to `nw` texels.
fn box_rows(src: &[Vec4], w: u32, h: u32, nw: u32) -> Vec<Vec4> {
    let weights: Vec<(usize, Vec<f32>)> = (0..nw).map(|o| box_weights(o, w, nw)).collect();
    let mut out = Vec::with_capacity(nw as usize * h as usize);
    for row in src.chunks_exact(w as usize) {
        for (first, ws) in &weights {
            let mut acc = Vec4::ZERO;
            for (t, &wt) in row.iter().skip(*first).zip(ws) {
                acc += *t * wt;
            }
            out.push(acc);
        }
    }
    out
}

/// Box-filters each column of a `w` x `h` image to `nh` texels.
fn box_columns(src: &[Vec4], w: u32, h: u32, nh: u32) -> Vec<Vec4> {
    let w = w as usize;
    let mut out = vec![Vec4::ZERO; w * nh as usize];
    for (o, dst) in out.chunks_exact_mut(w).enumerate() {
        let (first, ws) = box_weights(o as u32, h, nh);
        for (row, &wt) in src.chunks_exact(w).skip(first).zip(&ws) {
            for (d, t) in dst.iter_mut().zip(row) {
                *d += *t * wt;
            }
        }
    }
    out
}

/// The texture coordinates of a point (both sets) and their derivatives along screen x and
/// y: what a texture lookup of a material takes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoords {
    /// `TEXCOORD_0`, `TEXCOORD_1` (zero where the mesh has none).
    pub uv: [Vec2; 2],
    /// `∂uv/∂x` of each set.
    pub duv_dx: [Vec2; 2],
    /// `∂uv/∂y` of each set.
    pub duv_dy: [Vec2; 2],
}

/// [`TexCoords`] of four pixels, each component in lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoords4 {
    /// `u`, `v` of each set.
    pub u: [Vec4; 2],
    /// `v` of each set.
    pub v: [Vec4; 2],
    /// `∂u/∂x` of each set.
    pub dudx: [Vec4; 2],
    /// `∂v/∂x` of each set.
    pub dvdx: [Vec4; 2],
    /// `∂u/∂y` of each set.
    pub dudy: [Vec4; 2],
    /// `∂v/∂y` of each set.
    pub dvdy: [Vec4; 2],
}

/// A material's use of a texture: which image, which coordinate set, which transform.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// The image (shared by every material that uses it).
    pub texture: Arc<Texture>,
    /// The texture coordinate set (`TEXCOORD_n`): 0 or 1, `KHR_texture_transform`'s
    /// `texCoord` override already applied.
    pub tex_coord: u32,
    /// `KHR_texture_transform`, when present.
    pub transform: Option<TextureTransform>,
}

impl TextureRef {
    /// The coordinates this texture is read at: the set it names, transformed.
    pub fn uv(&self, uv0: Vec2, uv1: Vec2) -> Vec2 {
        let uv = if self.tex_coord == 1 { uv1 } else { uv0 };
        self.transform.map_or(uv, |t| t.apply(uv))
    }

    /// A derivative of its set's coordinates transformed (the linear part of the transform).
    pub fn duv(&self, duv: Vec2) -> Vec2 {
        self.transform.map_or(duv, |t| t.apply_vector(duv))
    }

    /// [`TextureRef::uv`] on four points (lanes), bit for bit the same.
    pub fn uv4(&self, u0: Vec4, v0: Vec4, u1: Vec4, v1: Vec4) -> (Vec4, Vec4) {
        let (u, v) = if self.tex_coord == 1 {
            (u1, v1)
        } else {
            (u0, v0)
        };
        self.transform.map_or((u, v), |t| t.apply4(u, v))
    }

    /// [`TextureRef::duv`] on four vectors (lanes), bit for bit the same.
    pub fn duv4(&self, du: Vec4, dv: Vec4) -> (Vec4, Vec4) {
        self.transform.map_or((du, dv), |t| t.apply_vector4(du, dv))
    }

    fn set(&self) -> usize {
        usize::from(self.tex_coord == 1)
    }

    /// The texture at a point: its set picked, transformed with its derivatives, filtered
    /// with the level of detail of those ([`Texture::sample_grad`]).
    pub fn sample(&self, tc: &TexCoords) -> Vec4 {
        let s = self.set();
        let uv = self.uv(tc.uv[0], tc.uv[1]);
        self.texture
            .sample_grad(uv, self.duv(tc.duv_dx[s]), self.duv(tc.duv_dy[s]))
    }

    /// [`TextureRef::sample`] of four pixels, bit for bit the same per lane.
    pub fn sample4(&self, tc: &TexCoords4) -> [Vec4; 4] {
        let s = self.set();
        let (u, v) = self.uv4(tc.u[0], tc.v[0], tc.u[1], tc.v[1]);
        let (dudx, dvdx) = self.duv4(tc.dudx[s], tc.dvdx[s]);
        let (dudy, dvdy) = self.duv4(tc.dudy[s], tc.dvdy[s]);
        self.texture.sample4_grad(u, v, dudx, dvdx, dudy, dvdy)
    }
}
