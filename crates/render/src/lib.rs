//! The reflection techniques, built on the `raster` pipeline, the `envmap` samplers and the
//! `scene` description: lit surfaces, the skybox, env-mapped chrome and glass, and the
//! planar-mirror algorithms, with every pass's buffers inspectable.

mod cubemap;
mod environment;
mod error;
pub mod mirrors;
mod output;
mod renderer;
pub mod shaders;
mod world;

pub use cubemap::FACE_VIEWS;
pub use environment::SceneEnvironment;
pub use error::RenderError;
pub use output::{color_image, depth_image, stencil_color, stencil_image};
pub use renderer::{FrameOptions, Renderer};
pub use world::{FrameContext, MirrorTransform, ObjectEnv};
