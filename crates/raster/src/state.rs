//! Fixed-function state of a draw: depth and stencil tests, blending, masks, culling,
//! viewport, scissor and clip planes. Mirrors the OpenGL state of the same names.

use glam::{Vec4, Vec4Swizzles};

/// A comparison `incoming OP stored`, as used by the depth and stencil tests.
///
/// For depth, `Less` passes when the fragment's depth is less than the stored depth. For
/// stencil, the comparison is `(reference & read_mask) OP (stored & read_mask)`, as in
/// OpenGL's `glStencilFunc`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CompareFunc {
    /// Never passes.
    Never,
    /// Passes if incoming < stored.
    Less,
    /// Passes if incoming == stored.
    Equal,
    /// Passes if incoming <= stored.
    LessEqual,
    /// Passes if incoming > stored.
    Greater,
    /// Passes if incoming != stored.
    NotEqual,
    /// Passes if incoming >= stored.
    GreaterEqual,
    /// Always passes.
    Always,
}

impl CompareFunc {
    /// All eight functions, in OpenGL's order.
    pub const ALL: [CompareFunc; 8] = [
        CompareFunc::Never,
        CompareFunc::Less,
        CompareFunc::Equal,
        CompareFunc::LessEqual,
        CompareFunc::Greater,
        CompareFunc::NotEqual,
        CompareFunc::GreaterEqual,
        CompareFunc::Always,
    ];

    /// Evaluates `incoming OP stored`.
    #[inline(always)]
    pub fn test<T: PartialOrd>(self, incoming: T, stored: T) -> bool {
        match self {
            CompareFunc::Never => false,
            CompareFunc::Less => incoming < stored,
            CompareFunc::Equal => incoming == stored,
            CompareFunc::LessEqual => incoming <= stored,
            CompareFunc::Greater => incoming > stored,
            CompareFunc::NotEqual => incoming != stored,
            CompareFunc::GreaterEqual => incoming >= stored,
            CompareFunc::Always => true,
        }
    }
}

/// The depth test and depth writes.
///
/// OpenGL's "depth test disabled" is `func: Always, write: false`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthState {
    /// The comparison of the fragment's depth against the stored depth.
    pub func: CompareFunc,
    /// Whether a fragment that passes both tests writes its depth.
    pub write: bool,
}

impl DepthState {
    /// `Less` with writes: the usual z-buffer.
    pub const LESS: DepthState = DepthState {
        func: CompareFunc::Less,
        write: true,
    };
    /// No test and no writes.
    pub const DISABLED: DepthState = DepthState {
        func: CompareFunc::Always,
        write: false,
    };
}

impl Default for DepthState {
    fn default() -> Self {
        DepthState::LESS
    }
}

/// What to do to a stencil value (OpenGL `glStencilOp`). Results are masked by the write mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StencilOp {
    /// Keep the stored value.
    Keep,
    /// Set it to 0.
    Zero,
    /// Set it to the reference value.
    Replace,
    /// Add 1, saturating at 255.
    IncrClamp,
    /// Subtract 1, saturating at 0.
    DecrClamp,
    /// Flip every bit.
    Invert,
    /// Add 1, 255 wraps to 0.
    IncrWrap,
    /// Subtract 1, 0 wraps to 255.
    DecrWrap,
}

impl StencilOp {
    /// The new value for `stored`, before the write mask is applied.
    #[inline(always)]
    pub fn apply(self, stored: u8, reference: u8) -> u8 {
        match self {
            StencilOp::Keep => stored,
            StencilOp::Zero => 0,
            StencilOp::Replace => reference,
            StencilOp::IncrClamp => stored.saturating_add(1),
            StencilOp::DecrClamp => stored.saturating_sub(1),
            StencilOp::Invert => !stored,
            StencilOp::IncrWrap => stored.wrapping_add(1),
            StencilOp::DecrWrap => stored.wrapping_sub(1),
        }
    }
}

/// The stencil test and its updates (one state for front and back faces).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StencilState {
    /// Compares `reference & read_mask` with `stored & read_mask`.
    pub func: CompareFunc,
    /// The reference value.
    pub reference: u8,
    /// Bits taking part in the comparison.
    pub read_mask: u8,
    /// Bits the operations may change.
    pub write_mask: u8,
    /// Applied when the stencil test fails.
    pub fail: StencilOp,
    /// Applied when the stencil test passes and the depth test fails.
    pub depth_fail: StencilOp,
    /// Applied when both tests pass.
    pub pass: StencilOp,
}

impl StencilState {
    /// A stencil test `func` against `reference`, all bits, the given pass operation and
    /// `Keep` otherwise: the shape of every stencil state in the mirror algorithms.
    pub fn new(func: CompareFunc, reference: u8, pass: StencilOp) -> Self {
        StencilState {
            func,
            reference,
            read_mask: 0xFF,
            write_mask: 0xFF,
            fail: StencilOp::Keep,
            depth_fail: StencilOp::Keep,
            pass,
        }
    }

    /// Whether a stencil value passes the test.
    #[inline(always)]
    pub fn test(&self, stored: u8) -> bool {
        self.func
            .test(self.reference & self.read_mask, stored & self.read_mask)
    }

    /// `stored` updated by `op` under the write mask.
    #[inline(always)]
    pub fn update(&self, op: StencilOp, stored: u8) -> u8 {
        let new = op.apply(stored, self.reference);
        (stored & !self.write_mask) | (new & self.write_mask)
    }
}

/// A blend factor (OpenGL `glBlendFunc`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlendFactor {
    /// 0.
    Zero,
    /// 1.
    One,
    /// The source colour, per channel.
    SrcColor,
    /// 1 − the source colour.
    OneMinusSrcColor,
    /// The source alpha.
    SrcAlpha,
    /// 1 − the source alpha.
    OneMinusSrcAlpha,
    /// The destination colour.
    DstColor,
    /// 1 − the destination colour.
    OneMinusDstColor,
    /// The destination alpha.
    DstAlpha,
    /// 1 − the destination alpha.
    OneMinusDstAlpha,
}

impl BlendFactor {
    #[inline(always)]
    fn weight(self, src: Vec4, dst: Vec4) -> Vec4 {
        match self {
            BlendFactor::Zero => Vec4::ZERO,
            BlendFactor::One => Vec4::ONE,
            BlendFactor::SrcColor => src,
            BlendFactor::OneMinusSrcColor => Vec4::ONE - src,
            BlendFactor::SrcAlpha => Vec4::splat(src.w),
            BlendFactor::OneMinusSrcAlpha => Vec4::splat(1.0 - src.w),
            BlendFactor::DstColor => dst,
            BlendFactor::OneMinusDstColor => Vec4::ONE - dst,
            BlendFactor::DstAlpha => Vec4::splat(dst.w),
            BlendFactor::OneMinusDstAlpha => Vec4::splat(1.0 - dst.w),
        }
    }
}

/// Blending `out = src * src_factor + dst * dst_factor`, with separate factors for the colour
/// channels and for alpha (OpenGL `glBlendFuncSeparate`, equation `FUNC_ADD`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Blend {
    /// Factor on the source (the fragment) for red, green, blue.
    pub src_color: BlendFactor,
    /// Factor on the destination (the framebuffer) for red, green, blue.
    pub dst_color: BlendFactor,
    /// Factor on the source alpha.
    pub src_alpha: BlendFactor,
    /// Factor on the destination alpha.
    pub dst_alpha: BlendFactor,
}

impl Blend {
    /// Porter-Duff "over" for non-premultiplied colour: `src·a + dst·(1 − a)`.
    pub const ALPHA_OVER: Blend = Blend {
        src_color: BlendFactor::SrcAlpha,
        dst_color: BlendFactor::OneMinusSrcAlpha,
        src_alpha: BlendFactor::One,
        dst_alpha: BlendFactor::OneMinusSrcAlpha,
    };
    /// `src·a + dst·(1 − a)` on colour, destination alpha kept: a tint laid over a picture.
    pub const TINT: Blend = Blend {
        src_color: BlendFactor::SrcAlpha,
        dst_color: BlendFactor::OneMinusSrcAlpha,
        src_alpha: BlendFactor::Zero,
        dst_alpha: BlendFactor::One,
    };
    /// `src ⊙ dst` on colour, destination alpha kept: a filter over a picture, e.g. a
    /// tinted mirror's reflectance (`glBlendFunc(ZERO, SRC_COLOR)`).
    pub const MULTIPLY: Blend = Blend {
        src_color: BlendFactor::Zero,
        dst_color: BlendFactor::SrcColor,
        src_alpha: BlendFactor::Zero,
        dst_alpha: BlendFactor::One,
    };
    /// `src + dst`: accumulation, e.g. to count how often a pixel is covered.
    pub const ADD: Blend = Blend {
        src_color: BlendFactor::One,
        dst_color: BlendFactor::One,
        src_alpha: BlendFactor::One,
        dst_alpha: BlendFactor::One,
    };

    /// The blended colour.
    #[inline(always)]
    pub fn apply(&self, src: Vec4, dst: Vec4) -> Vec4 {
        let sc = self.src_color.weight(src, dst);
        let dc = self.dst_color.weight(src, dst);
        let sa = self.src_alpha.weight(src, dst);
        let da = self.dst_alpha.weight(src, dst);
        let rgb = src.xyz() * sc.xyz() + dst.xyz() * dc.xyz();
        rgb.extend(src.w * sa.w + dst.w * da.w)
    }
}

/// Which colour channels a draw writes (OpenGL `glColorMask`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColorMask {
    /// Red.
    pub r: bool,
    /// Green.
    pub g: bool,
    /// Blue.
    pub b: bool,
    /// Alpha.
    pub a: bool,
}

impl ColorMask {
    /// Every channel written.
    pub const ALL: ColorMask = ColorMask {
        r: true,
        g: true,
        b: true,
        a: true,
    };
    /// No colour written: depth and stencil only.
    pub const NONE: ColorMask = ColorMask {
        r: false,
        g: false,
        b: false,
        a: false,
    };

    /// Whether any channel is written.
    pub fn any(self) -> bool {
        self.r || self.g || self.b || self.a
    }
}

impl Default for ColorMask {
    fn default() -> Self {
        ColorMask::ALL
    }
}

/// Which faces are discarded before rasterization.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CullMode {
    /// Draw both.
    #[default]
    None,
    /// Discard back faces.
    Back,
    /// Discard front faces.
    Front,
}

/// The winding, as seen on screen with y up (normalized device coordinates), that makes a
/// triangle front-facing (OpenGL `glFrontFace`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Winding {
    /// Counter-clockwise: OpenGL's default.
    #[default]
    CounterClockwise,
    /// Clockwise: what a mirror's reflected world needs, since a reflection flips winding.
    Clockwise,
}

/// A rectangle of pixels, `x` to the right and `y` down from the top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Rect {
    /// The rectangle with the given corner and size.
    pub fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        Rect {
            x,
            y,
            width,
            height,
        }
    }

    /// The rectangle as half-open bounds `(x0, y0, x1, y1)`.
    pub(crate) fn bounds(self) -> (u32, u32, u32, u32) {
        (
            self.x,
            self.y,
            self.x.saturating_add(self.width),
            self.y.saturating_add(self.height),
        )
    }
}

/// The mapping from normalized device coordinates to pixels. NDC x = −1 is the left edge
/// `x`, NDC y = +1 is the top edge `y` (image row 0 is the top); depth is NDC z unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// Left edge in pixels.
    pub x: f32,
    /// Top edge in pixels.
    pub y: f32,
    /// Width in pixels.
    pub width: f32,
    /// Height in pixels.
    pub height: f32,
}

/// The maximum number of user clip planes in one draw.
pub const MAX_CLIP_PLANES: usize = 8;

/// A plane in clip space: points with `plane · position >= 0` are kept.
///
/// A plane given in world space as `(n, d)` (kept where `n·x + d >= 0`) becomes
/// `inverse(view_proj)ᵀ · (n, d)` in clip space; [`ClipPlane::from_world`] does this.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipPlane(pub Vec4);

impl ClipPlane {
    /// A world-space plane `(n, d)` (kept where `n·x + d >= 0`) expressed in the clip space
    /// of `view_proj`.
    pub fn from_world(plane: Vec4, view_proj: glam::Mat4) -> Self {
        ClipPlane(view_proj.inverse().transpose() * plane)
    }
}

/// Everything about a draw that is not the shader: the fixed-function state.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawState {
    /// Depth test and writes.
    pub depth: DepthState,
    /// Stencil test and updates; `None` disables the test (and every update).
    pub stencil: Option<StencilState>,
    /// Blending; `None` replaces the stored colour.
    pub blend: Option<Blend>,
    /// Colour channels written.
    pub color_mask: ColorMask,
    /// Faces discarded.
    pub cull: CullMode,
    /// The winding of front faces.
    pub front_face: Winding,
    /// Pixels mapped from NDC; `None` is the whole framebuffer.
    pub viewport: Option<Viewport>,
    /// Pixels outside are never touched; `None` is the whole framebuffer.
    pub scissor: Option<Rect>,
    /// User clip planes in clip space, at most [`MAX_CLIP_PLANES`].
    pub clip_planes: Vec<ClipPlane>,
    /// Clip against the near (z = 0) and far (z = w) planes. When false (OpenGL's depth
    /// clamp, without the clamp) depth is stored as computed, outside [0, 1] too, which the
    /// lecture's z-buffer example needs.
    pub depth_clip: bool,
}

impl Default for DrawState {
    fn default() -> Self {
        DrawState {
            depth: DepthState::LESS,
            stencil: None,
            blend: None,
            color_mask: ColorMask::ALL,
            cull: CullMode::None,
            front_face: Winding::CounterClockwise,
            viewport: None,
            scissor: None,
            clip_planes: Vec::new(),
            depth_clip: true,
        }
    }
}
