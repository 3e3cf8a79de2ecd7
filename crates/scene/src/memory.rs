//! What a scene takes in memory before any renderer adds its own buffers: its meshes and
//! material textures (read already) and the environment maps it names (from their headers, before they are loaded).
//! The rasterizer and the ray tracer each add what they allocate on top
//! (`render::memory`, `trace::memory`) and check the sum against the job's limit
//! ([`budget::Estimate::check`]).

use std::collections::HashSet;
use std::sync::Arc;

use budget::Estimate;

use crate::scene_environment::EnvironmentError;
use crate::{
    BakeLayout, EnvironmentSource, ObjectEnvironment, Scene, SphereMapSource, SphereMapView,
};

/// Bytes of one texel of a map we build (f32 RGB padded to 16 bytes), with a third more for
/// its mip levels.
const TEXEL_WITH_MIPS: u64 = 16 * 4 / 3;

/// The scene's meshes (each shared mesh once) and its environment maps: the scene
/// environment (file, or bake), and the objects' sphere maps (files and fixed bakes; maps
/// made per view are the renderer's to count). A map whose header cannot be read is an
/// error at the scene key that names it.
pub fn estimate(scene: &Scene) -> Result<Estimate, EnvironmentError> {
    let mut e = Estimate::new();
    let mut seen = HashSet::new();
    let (mut count, mut bytes) = (0usize, 0u64);
    for o in &scene.objects {
        if seen.insert(Arc::as_ptr(&o.mesh)) {
            count += 1;
            bytes += o.mesh.heap_bytes();
        }
    }
    e.add(format!("{count} meshes"), bytes);
    // Material textures (decoded with their mips when the scene was read), each shared
    // texture once.
    let mut textures = HashSet::new();
    let (mut tcount, mut tbytes) = (0usize, 0u64);
    for o in &scene.objects {
        if let crate::Material::Pbr(p) = &o.material {
            for (_, t) in p.textures.iter() {
                if textures.insert(Arc::as_ptr(&t.texture)) {
                    tcount += 1;
                    tbytes += t.texture.heap_bytes();
                }
            }
        }
    }
    if tcount > 0 {
        e.add(format!("{tcount} material textures"), tbytes);
    }
    match &scene.environment.source {
        EnvironmentSource::File { path, origin, .. } => {
            let pixels = envmap::io::envmap_pixels(path)
                .map_err(|e| EnvironmentError::at(origin.as_ref(), e))?;
            e.add(
                format!("the environment map {}", path.display()),
                envmap::io::map_bytes(pixels),
            );
        }
        // The built-in maps are compiled in and small (a few MB decoded); procedural ones
        // are functions.
        EnvironmentSource::Builtin(_)
        | EnvironmentSource::Procedural(_)
        | EnvironmentSource::Color(_) => {}
    }
    if let Some(bake) = &scene.environment.bake {
        let s = u64::from(bake.size);
        let texels = match bake.layout {
            BakeLayout::Cube => 6 * s * s,
            BakeLayout::Equirect => 2 * s * s,
        };
        e.add("the environment's bake", texels * 16);
    }
    let (mut maps, mut map_bytes) = (0usize, 0u64);
    for o in &scene.objects {
        match &o.environment {
            ObjectEnvironment::SphereMap(SphereMapSource::File { path, origin }) => {
                maps += 1;
                let pixels = envmap::io::envmap_pixels(path)
                    .map_err(|e| EnvironmentError::at(origin.as_ref(), e))?;
                map_bytes += envmap::io::map_bytes(pixels);
            }
            ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: SphereMapView::Fixed { .. },
                size,
                ..
            }) => {
                maps += 1;
                map_bytes += sphere_map_bytes(*size);
            }
            _ => {}
        }
    }
    e.add(format!("{maps} sphere maps"), map_bytes);
    Ok(e)
}

/// A map of `texels` texels with its mip levels.
pub fn map_with_mips_bytes(texels: u64) -> u64 {
    texels.saturating_mul(TEXEL_WITH_MIPS)
}

/// A sphere map of `size`² texels with its mip levels.
pub fn sphere_map_bytes(size: u32) -> u64 {
    map_with_mips_bytes(u64::from(size) * u64::from(size))
}

/// A cube map of six `size`² faces with their mip levels.
pub fn cube_map_bytes(size: u32) -> u64 {
    map_with_mips_bytes(6 * u64::from(size) * u64::from(size))
}
