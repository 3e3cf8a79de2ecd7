//! Material textures: 2D images a [`crate::Pbr`] material reads through texture
//! coordinates, with glTF's sampler (wrap and filter modes) and `KHR_texture_transform`.

use std::sync::Arc;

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

/// `KHR_texture_transform`: `uv' = T(offset) R(rotation) S(scale) uv`, optionally with its
/// own texture coordinate set.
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
    /// The 3x3 matrix of the extension's specification: translation · rotation · scale, the
    /// rotation matrix being `[cos, sin; −sin, cos]` as the extension writes it.
    pub fn matrix(&self) -> Mat3 {
        let (s, c) = self.rotation.sin_cos();
        let t = Mat3::from_cols_array(&[
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            self.offset.x,
            self.offset.y,
            1.0,
        ]);
        let r = Mat3::from_cols_array(&[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]);
        let sc = Mat3::from_diagonal(self.scale.extend(1.0));
        t * r * sc
    }

    /// The transformed coordinates.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        self.matrix().transform_point2(uv)
    }
}

/// A decoded texture image: linear RGBA f32 (sRGB images are decoded to linear when
/// read), row 0 at the top (v = 0, glTF's convention), with its name for messages.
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
}

/// A material's use of a texture: which image, which coordinate set, which transform.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// The image (shared by every material that uses it).
    pub texture: Arc<Texture>,
    /// The texture coordinate set (`TEXCOORD_n`): 0 or 1.
    pub tex_coord: u32,
    /// `KHR_texture_transform`, when present.
    pub transform: Option<TextureTransform>,
}
