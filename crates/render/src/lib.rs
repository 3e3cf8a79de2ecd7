//! The reflection techniques, built on the `raster` pipeline, the `envmap` samplers and the
//! `scene` description: lit surfaces, the skybox, env-mapped chrome and glass, and the
//! planar-mirror algorithms, shadow maps, with every pass's buffers inspectable.

mod cubemap;
mod error;
pub mod memory;
pub mod mirrors;
mod output;
pub mod probes;
mod renderer;
pub mod shaders;
pub mod shadows;
mod world;

pub use cubemap::FACE_VIEWS;
pub use error::RenderError;
pub use output::{color_image, depth_image, shadow_depth_image, stencil_color, stencil_image};
pub use renderer::{
    FrameOptions, MAX_DEFAULT_CUBE_SIZE, Renderer, default_cube_size, held_projection,
};
pub use scene::EnvProjection;
/// The scene's environment, loaded (it lives in the scene crate, which the ray tracer shares).
pub use scene::SceneEnvironment;
pub use world::{FrameContext, MirrorTransform, ObjectEnv};
