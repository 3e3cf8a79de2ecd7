//! A software rasterization pipeline that behaves like a GPU's: vertex stage, clipping in
//! homogeneous space (near, far and up to eight user planes), triangle setup on a fixed-point
//! grid with the top-left fill rule, tile binning, 2x2-quad rasterization with
//! perspective-correct varyings and derivatives, early depth/stencil rejection, fragment
//! shading, and depth/stencil/colour writes under masks and blending.
//!
//! The depth (f32) and stencil (u8) buffers are plain data in [`Framebuffer`], so the
//! algorithms built on them (mirrors, above all) can be inspected pass by pass.
//!
//! Work is split into 64x64 tiles executed in parallel with rayon; within a tile, commands
//! run in submission order, so an image is bit-identical whatever the thread count. Each
//! worker runs a tile in its own copy, which stays in the core's cache, and streams it back
//! to the framebuffer once; a frame that begins with a clear never reads the old contents.
//!
//! Conventions: clip space is glam's right-handed perspective with depth in `[0, 1]`; pixel
//! centres are at `+0.5`; image row 0 is the top (NDC y = +1).

mod clip;
mod error;
mod frame;
mod framebuffer;
mod rasterize;
mod setup;
mod shader;
mod state;

pub use error::RasterError;
pub use frame::{Frame, FrameStats, MAX_BIN_ENTRIES, MAX_PENDING_BYTES, draw_bytes};
pub use framebuffer::{Framebuffer, MAX_PIXELS, MAX_SIDE, TILE, check_size, framebuffer_bytes};
pub use samples::SampleCount;
pub use shader::{Block, ClipVertex, Fragment, Quad, QuadWeights, Shader, Varyings, vec3_at};
pub use state::{
    Blend, BlendFactor, ClipPlane, ColorMask, CompareFunc, CullMode, DepthState, DrawState,
    MAX_CLIP_PLANES, Rect, StencilOp, StencilState, Viewport, Winding,
};
