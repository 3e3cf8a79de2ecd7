//! The z-buffer-only algorithm, "rendering reflected first" (the seed), exactly as the lecture
//! gives it, failures included: (1) the reflected scene, depth test on; (2) colour writes off,
//! the mirror polygon, so the depth buffer holds the mirror's surface; (3) colour on, the real
//! scene without the mirror. Nothing confines pass 1 to the mirror, so reflected geometry that
//! no real surface later covers stays visible outside it ("unless there is a wall"), and a
//! mirror cannot be seen in another mirror.

use glam::Vec4;
use raster::{ColorMask, DepthState};

use super::{MirrorPasses, draw_mirror, mirror_state, reflected};
use crate::RenderError;
use crate::world::{MirrorTransform, draw_world, lights};

/// Records the three passes for every mirror of the scene (pass 1 for all mirrors, then pass
/// 2 for all, then the real world). The depth is always one: a mirror cannot be seen in
/// another.
pub(crate) fn draw_reflect_first<'a>(
    frame: &mut raster::Frame<'a>,
    passes: &mut MirrorPasses<'a, '_, '_>,
) -> Result<(), RenderError> {
    let (ctx, meshes) = (passes.ctx, passes.meshes);
    let log = &mut *passes.log;
    let real = MirrorTransform::IDENTITY;
    for m in &ctx.scene.mirrors {
        let inner = reflected(&real, m);
        let inner_lights = lights(ctx.scene, &inner);
        draw_world(frame, ctx, &inner_lights, &inner, None)?;
        log.pass(frame, &format!("{}-reflected-world", m.name));
    }
    for (m, mesh) in ctx.scene.mirrors.iter().zip(meshes) {
        let state = mirror_state(ctx, &real, None, DepthState::LESS, ColorMask::NONE);
        draw_mirror(frame, ctx, mesh, &real, &state, Vec4::ZERO)?;
        log.pass(frame, &format!("{}-mirror-depth", m.name));
    }
    let world_lights = lights(ctx.scene, &real);
    draw_world(frame, ctx, &world_lights, &real, None)?;
    log.pass(frame, "real-world");
    Ok(())
}
