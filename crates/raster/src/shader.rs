//! The programmable stages: a vertex stage that returns a clip-space position and varyings,
//! and a fragment stage that receives perspective-correct varyings with their screen-space
//! derivatives and returns a colour or discards.

use glam::{Vec2, Vec3, Vec4};

/// Values a vertex stage hands to the fragment stage, interpolated across a triangle.
///
/// Implemented for `f32`, glam's `Vec2`/`Vec3`/`Vec4`, arrays `[f32; N]` and tuples of up to
/// four varyings, so a shader can use e.g. `(Vec3, Vec3)` for a position and a normal.
pub trait Varyings: Copy + Send + Sync + 'static {
    /// All zeros.
    fn zero() -> Self;
    /// `self + d1·b1 + d2·b2`: the barycentric combination the rasterizer evaluates per pixel.
    fn combine(self, d1: Self, b1: f32, d2: Self, b2: f32) -> Self;
    /// `self − other`.
    fn sub(self, other: Self) -> Self;
    /// `self + (other − self)·t`: used by the clipper.
    fn lerp(self, other: Self, t: f32) -> Self;
}

impl Varyings for f32 {
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn combine(self, d1: Self, b1: f32, d2: Self, b2: f32) -> Self {
        self + d1 * b1 + d2 * b2
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        self - other
    }
    #[inline(always)]
    fn lerp(self, other: Self, t: f32) -> Self {
        self + (other - self) * t
    }
}

macro_rules! impl_varyings_glam {
    ($($t:ty),*) => {$(
        impl Varyings for $t {
            #[inline(always)]
            fn zero() -> Self {
                <$t>::ZERO
            }
            #[inline(always)]
            fn combine(self, d1: Self, b1: f32, d2: Self, b2: f32) -> Self {
                self + d1 * b1 + d2 * b2
            }
            #[inline(always)]
            fn sub(self, other: Self) -> Self {
                self - other
            }
            #[inline(always)]
            fn lerp(self, other: Self, t: f32) -> Self {
                self + (other - self) * t
            }
        }
    )*};
}
impl_varyings_glam!(Vec2, Vec3, Vec4);

impl<const N: usize> Varyings for [f32; N] {
    #[inline(always)]
    fn zero() -> Self {
        [0.0; N]
    }
    #[inline(always)]
    fn combine(self, d1: Self, b1: f32, d2: Self, b2: f32) -> Self {
        std::array::from_fn(|i| self[i] + d1[i] * b1 + d2[i] * b2)
    }
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        std::array::from_fn(|i| self[i] - other[i])
    }
    #[inline(always)]
    fn lerp(self, other: Self, t: f32) -> Self {
        std::array::from_fn(|i| self[i] + (other[i] - self[i]) * t)
    }
}

impl Varyings for () {
    #[inline(always)]
    fn zero() -> Self {}
    #[inline(always)]
    fn combine(self, _: Self, _: f32, _: Self, _: f32) -> Self {}
    #[inline(always)]
    fn sub(self, _: Self) -> Self {}
    #[inline(always)]
    fn lerp(self, _: Self, _: f32) -> Self {}
}

macro_rules! impl_varyings_tuple {
    ($($name:ident $idx:tt),+) => {
        impl<$($name: Varyings),+> Varyings for ($($name,)+) {
            #[inline(always)]
            fn zero() -> Self {
                ($($name::zero(),)+)
            }
            #[inline(always)]
            fn combine(self, d1: Self, b1: f32, d2: Self, b2: f32) -> Self {
                ($(self.$idx.combine(d1.$idx, b1, d2.$idx, b2),)+)
            }
            #[inline(always)]
            fn sub(self, other: Self) -> Self {
                ($(self.$idx.sub(other.$idx),)+)
            }
            #[inline(always)]
            fn lerp(self, other: Self, t: f32) -> Self {
                ($(self.$idx.lerp(other.$idx, t),)+)
            }
        }
    };
}
impl_varyings_tuple!(A 0);
impl_varyings_tuple!(A 0, B 1);
impl_varyings_tuple!(A 0, B 1, C 2);
impl_varyings_tuple!(A 0, B 1, C 2, D 3);

/// What the vertex stage returns for one vertex.
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex<V> {
    /// Homogeneous clip-space position (glam's right-handed projection: visible depth is
    /// `0 <= z <= w`).
    pub position: Vec4,
    /// Values interpolated to the fragments.
    pub varyings: V,
}

/// One fragment as the fragment stage sees it.
#[derive(Clone, Copy, Debug)]
pub struct Fragment<V> {
    /// Perspective-correct varyings at the pixel centre.
    pub varyings: V,
    /// Change of the varyings one pixel to the right (within the pixel's 2x2 quad).
    pub ddx: V,
    /// Change of the varyings one pixel down (within the pixel's 2x2 quad).
    pub ddy: V,
    /// Pixel column.
    pub x: u32,
    /// Pixel row (0 is the top).
    pub y: u32,
    /// The fragment's depth (NDC z).
    pub depth: f32,
    /// Whether the triangle is front-facing.
    pub front_facing: bool,
}

/// A 2x2 block of fragments, shaded together as GPUs do, so derivatives exist.
///
/// Pixels are in the order top-left, top-right, bottom-left, bottom-right. Pixels outside the
/// triangle (helpers) are shaded too: [`Quad::varyings`] extrapolates theirs, for the
/// derivatives.
#[derive(Clone, Copy, Debug)]
pub struct Quad<V> {
    /// Bit `i` set: pixel `i` must be shaded.
    pub mask: u8,
    /// Column of the top-left pixel (even).
    pub x: u32,
    /// Row of the top-left pixel (even).
    pub y: u32,
    /// Depth at each pixel.
    pub depth: [f32; 4],
    /// Whether the triangle is front-facing.
    pub front_facing: bool,
    /// The varyings' interpolation: [`Quad::varyings`] evaluates it per pixel, a shader that
    /// works in SIMD lanes a component at a time.
    pub weights: QuadWeights<V>,
}

/// The interpolation behind a [`Quad`]'s varyings: pixel `i` has
/// `base.combine(d1, w1[i], d2, w2[i])` ([`Quad::varyings`]), so a shader may evaluate it a
/// component at a time, the four pixels in the lanes of one register, with the same
/// operations in the same order: the same values.
#[derive(Clone, Copy, Debug)]
pub struct QuadWeights<V> {
    /// The varyings at the triangle's first vertex.
    pub base: V,
    /// Second vertex minus first.
    pub d1: V,
    /// Third vertex minus first.
    pub d2: V,
    /// Weight of `d1` at each pixel (perspective-correct barycentric).
    pub w1: Vec4,
    /// Weight of `d2` at each pixel.
    pub w2: Vec4,
}

impl<V: Varyings> Quad<V> {
    /// The varyings at each pixel centre (helpers included). Computed on each call, from
    /// [`Quad::weights`]: a shader that reads only the weights pays nothing for them.
    #[inline(always)]
    pub fn varyings(&self) -> [V; 4] {
        let w = &self.weights;
        let (w1, w2) = (w.w1.to_array(), w.w2.to_array());
        std::array::from_fn(|i| w.base.combine(w.d1, w1[i], w.d2, w2[i]))
    }

    /// The fragment of pixel `i` from the quad's `varyings` ([`Quad::varyings`]), with fine
    /// derivatives: the horizontal difference within its row of the quad and the vertical
    /// difference within its column.
    #[inline(always)]
    pub fn fragment(&self, varyings: &[V; 4], i: usize) -> Fragment<V> {
        let v = varyings;
        let row = i & 2;
        let col = i & 1;
        Fragment {
            varyings: v[i],
            ddx: v[row + 1].sub(v[row]),
            ddy: v[col + 2].sub(v[col]),
            x: self.x + col as u32,
            y: self.y + (row >> 1) as u32,
            depth: self.depth[i],
            front_facing: self.front_facing,
        }
    }
}

/// An 8x8 block of pixels of a triangle whose varyings are linear in screen space (all three
/// vertices at the same `w`: full-screen passes, the sky), offered to
/// [`Shader::fragment_block`] so a shader can shade it in one go.
#[derive(Clone, Copy, Debug)]
pub struct Block<'a, V> {
    /// Varyings at the centre of the block's top-left pixel.
    pub origin: V,
    /// Change of the varyings one pixel to the right.
    pub ddx: V,
    /// Change of the varyings one pixel down.
    pub ddy: V,
    /// Bit `8·row + column` set: that pixel must be shaded.
    pub mask: u64,
    /// Column of the top-left pixel (a multiple of 8).
    pub x: u32,
    /// Row of the top-left pixel (a multiple of 8).
    pub y: u32,
    /// Depth of each pixel, row-major.
    pub depth: &'a [f32; 64],
    /// Whether the triangle is front-facing.
    pub front_facing: bool,
}

/// A shader program: the vertex stage pulls its own vertex data by index, the fragment stage
/// colours pixels.
pub trait Shader: Sync {
    /// What is interpolated from vertices to fragments.
    type Varyings: Varyings;

    /// Whether [`Shader::fragment`] may return `None` (discard). When false, the depth and
    /// stencil tests run before shading (early rejection), so hidden pixels cost nothing, and
    /// every shaded pixel is written: such a shader must not return `None` (what it would
    /// write then is unspecified).
    const MAY_DISCARD: bool = false;

    /// The vertex stage: clip-space position and varyings of vertex `index`.
    fn vertex(&self, index: u32) -> ClipVertex<Self::Varyings>;

    /// The fragment stage: the colour (linear RGBA) of a fragment, or `None` to discard it.
    fn fragment(&self, fragment: &Fragment<Self::Varyings>) -> Option<Vec4>;

    /// Shades the pixels of `block.mask` of an affine triangle into `out` (row-major) and
    /// returns true, or returns false to have the block shaded quad by quad (the default).
    /// Only offered to shaders that cannot discard; every pixel of the mask is then written.
    #[inline(always)]
    fn fragment_block(&self, block: &Block<'_, Self::Varyings>, out: &mut [Vec4; 64]) -> bool {
        let _ = (block, out);
        false
    }

    /// Shades the pixels of `quad.mask` into `out`, returning the mask of pixels kept (not
    /// discarded). The default calls [`Shader::fragment`] per pixel; a shader may override it
    /// to share work across the quad.
    #[inline(always)]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        let mut kept = 0;
        let varyings = quad.varyings();
        for (i, slot) in out.iter_mut().enumerate() {
            if quad.mask & (1 << i) != 0
                && let Some(color) = self.fragment(&quad.fragment(&varyings, i))
            {
                *slot = color;
                kept |= 1 << i;
            }
        }
        kept
    }
}

/// Extracts a `Vec3` from varyings laid out as arrays, for shaders that use `[f32; N]`.
#[inline(always)]
pub fn vec3_at<const N: usize>(v: &[f32; N], offset: usize) -> Vec3 {
    Vec3::new(v[offset], v[offset + 1], v[offset + 2])
}

/// A borrowed shader is a shader, so a caller can keep its own (e.g. to read counters).
impl<S: Shader + ?Sized> Shader for &S {
    type Varyings = S::Varyings;
    const MAY_DISCARD: bool = S::MAY_DISCARD;

    #[inline(always)]
    fn vertex(&self, index: u32) -> ClipVertex<Self::Varyings> {
        (**self).vertex(index)
    }

    #[inline(always)]
    fn fragment(&self, fragment: &Fragment<Self::Varyings>) -> Option<Vec4> {
        (**self).fragment(fragment)
    }

    #[inline(always)]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        (**self).fragment_quad(quad, out)
    }

    #[inline(always)]
    fn fragment_block(&self, block: &Block<'_, Self::Varyings>, out: &mut [Vec4; 64]) -> bool {
        (**self).fragment_block(block, out)
    }
}
