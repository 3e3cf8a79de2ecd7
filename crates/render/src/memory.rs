//! What rasterizing a scene takes in memory, estimated before anything large is allocated:
//! the scene's own part ([`scene::memory::estimate`]: meshes, environment maps) and the
//! renderer's — the framebuffer, the triangles of the draws, resampled projections, sphere
//! maps made per view, dynamic cube maps and the lights' shadow maps. A job checks the sum against its limit
//! ([`budget::Estimate::check`]) and is refused with it, instead of running out of memory.

use budget::Estimate;
use raster::MAX_PENDING_BYTES;
use scene::memory::{cube_map_bytes, map_with_mips_bytes, sphere_map_bytes};
use scene::{ObjectEnvironment, Scene, SphereMapSource, SphereMapView};

use crate::{FrameOptions, RenderError};

use raster::{SampleCount, framebuffer_bytes};

/// One draw of a mesh, with the largest varyings of our shaders (the per-vertex lookup's).
fn draw_bytes(vertices: usize, triangles: usize) -> u64 {
    raster::draw_bytes::<crate::shaders::VertexLookup>(vertices as u64, triangles as u64)
}

/// The scene environment's shape as its file's header tells it, before it is loaded: taken
/// to be a map in another projection than a cube (an over-estimate by at most the map),
/// whose resolution a cube of faces `⌈√(2·pixels)/π⌉` keeps (exact for a panorama).
fn shape(scene: &Scene) -> Option<scene::MapShape> {
    let baked = scene.environment.bake.is_some();
    let pixels = match &scene.environment.source {
        scene::EnvironmentSource::File { path, .. } => envmap::io::envmap_pixels(path).ok()?,
        scene::EnvironmentSource::Builtin(_) => 1 << 20,
        _ if baked => 0,
        _ => return None,
    };
    Some(scene::MapShape {
        projection: envmap::Projection::Equirect,
        gl_cube: false,
        baked,
        cube_equivalent: ((2.0 * pixels as f64).sqrt() / std::f64::consts::PI).ceil() as u32,
    })
}

/// What rendering `scene` into `frames_alive` framebuffers of `width` x `height` (with
/// `options`) takes: the scene's part and the renderer's.
pub fn estimate(
    scene: &Scene,
    width: u32,
    height: u32,
    options: &FrameOptions,
) -> Result<Estimate, RenderError> {
    let mut e = scene::memory::estimate(scene)?;
    e.add(
        format!(
            "the {width}x{height} framebuffer ({} samples per pixel) and its image",
            options.samples(&scene.settings).count()
        ),
        // The image written from it: RGB f32.
        framebuffer_bytes(width, height, options.samples(&scene.settings))
            + u64::from(width) * u64::from(height) * 12,
    );
    // Draws are set up whole, and set-up triangles are held until the frame runs them (at
    // most MAX_PENDING_BYTES of them beside the draw being set up).
    let draws: Vec<(usize, u64)> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            (
                i,
                draw_bytes(o.mesh.vertex_count(), o.mesh.triangle_count()),
            )
        })
        .collect();
    if let Some(&(i, largest)) = draws.iter().max_by_key(|d| d.1) {
        e.add(
            format!(
                "setting up the draw of \"{}\" ({} triangles)",
                scene.objects[i].name,
                scene.objects[i].mesh.triangle_count()
            ),
            largest,
        );
        let held: u64 = draws.iter().map(|d| d.1).sum::<u64>() - largest;
        e.add(
            "the triangles held between draws",
            held.min(MAX_PENDING_BYTES),
        );
    }
    if options.shadows(&scene.settings) {
        let bytes = crate::shadows::ShadowMaps::estimate_bytes(scene);
        if bytes > 0 {
            e.add(
                "the lights' shadow maps and the framebuffer they are drawn in",
                bytes,
            );
        }
    }
    if let Some((p, size)) = crate::held_projection(&scene.settings, options, shape(scene)) {
        let size = envmap::equivalent_size(size, p);
        e.add(
            format!("the environment resampled into {p}"),
            map_with_mips_bytes(envmap::texel_count(p, size)),
        );
    }
    let (mut per_view, mut cubes) = ((0usize, 0u64), (0usize, 0u64));
    let mut largest_cube = 0;
    for o in &scene.objects {
        if !o.material.uses_environment() {
            continue;
        }
        match &o.environment {
            ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: SphereMapView::PerView,
                size,
                ..
            }) => {
                per_view.0 += 1;
                per_view.1 += sphere_map_bytes(*size);
            }
            ObjectEnvironment::DynamicCube { size, .. } => {
                cubes.0 += 1;
                cubes.1 += cube_map_bytes(*size);
                largest_cube = largest_cube.max(*size);
            }
            _ => {}
        }
    }
    e.add(
        format!("{} sphere maps made per view", per_view.0),
        per_view.1,
    );
    e.add(format!("{} dynamic cube maps", cubes.0), cubes.1);
    // Each probe with users: its capture with mips, and its prefiltered chain and
    // irradiance when a pbr material reads it (bounded by a second cube of its size).
    let mut probes = (0usize, 0u64);
    for (k, p) in scene.probes.iter().enumerate() {
        let users = scene.hidden_from_probe(k);
        if users.is_empty() {
            continue;
        }
        probes.0 += 1;
        probes.1 += cube_map_bytes(p.size);
        if users
            .iter()
            .any(|&i| matches!(scene.objects[i].material, scene::Material::Pbr(_)))
        {
            probes.1 += 2 * cube_map_bytes(p.ibl.size);
        }
        largest_cube = largest_cube.max(p.size);
    }
    e.add(format!("{} reflection probes", probes.0), probes.1);
    if largest_cube > 0 {
        // A cube is rendered into one framebuffer of its face size, face after face.
        e.add(
            format!("the {largest_cube}x{largest_cube} framebuffer of a cube-map capture"),
            framebuffer_bytes(largest_cube, largest_cube, SampleCount::X1),
        );
    }
    Ok(e)
}

/// Refuses to rasterize `scene` at `width` x `height` when [`estimate`] (and `extra`, what
/// the job adds: a bake's cube map, say) exceeds the memory limit.
pub fn check(
    scene: &Scene,
    width: u32,
    height: u32,
    options: &FrameOptions,
    extra: Estimate,
) -> Result<(), RenderError> {
    let mut e = estimate(scene, width, height, options)?;
    e.extend(extra);
    let name = scene.display_name();
    e.check(&format!("rasterizing {name} at {width}x{height}"))?;
    Ok(())
}
