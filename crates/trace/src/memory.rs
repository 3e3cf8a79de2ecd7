//! What ray-tracing a scene takes in memory, estimated before anything large is allocated:
//! the scene's own part ([`scene::memory::estimate`]: meshes, environment maps), every
//! placed triangle in world space with its tree, and the image. A job checks the sum against
//! its limit ([`budget::Estimate::check`]).

use budget::Estimate;
use scene::Scene;

use crate::{TraceError, TraceScene};

/// What tracing `scene` into a `width` x `height` image takes.
pub fn estimate(scene: &Scene, width: u32, height: u32) -> Result<Estimate, TraceError> {
    let mut e = scene::memory::estimate(scene)?;
    // Every instance is placed in world space: a mesh shared by many objects counts each time.
    let triangles = scene.triangle_count() as u64;
    e.add(
        format!("{triangles} triangles in world space and their tree"),
        triangles.saturating_mul(TraceScene::bytes_per_triangle()),
    );
    // Physically based objects sample the environment by its luminance distribution.
    if scene
        .objects
        .iter()
        .any(|o| matches!(o.material, scene::Material::Pbr(_)))
    {
        e.add(
            "the environment's luminance distribution",
            crate::envlight::BYTES,
        );
    }
    // The traced radiance (RGB f32) and the image written from it.
    e.add(
        format!("the {width}x{height} image"),
        u64::from(width) * u64::from(height) * 2 * 12,
    );
    Ok(e)
}

/// Refuses to trace `scene` at `width` x `height` when [`estimate`] exceeds the memory limit.
pub fn check(scene: &Scene, width: u32, height: u32) -> Result<(), TraceError> {
    let e = estimate(scene, width, height)?;
    let name = scene.display_name();
    e.check(&format!("ray-tracing {name} at {width}x{height}"))
        .map_err(TraceError::from)
}
