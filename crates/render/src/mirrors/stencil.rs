//! The stencil algorithm, "normal first, reflected area next" (the seed), per
//! the benchmark's mirror scenes (docs/bench-scenes.md, scenes d and e): the world without mirrors is already drawn; for each visible
//! mirror, mark its pixels in the stencil, clear their depth, draw the reflected world there,
//! recurse into the mirrors seen in it, and apply the tint to the reflection (which also
//! writes the mirror's depth and puts the stencil back).

use glam::Vec4;
use raster::{Blend, ColorMask, CompareFunc, DepthState, StencilOp, StencilState};

use super::{MirrorPasses, draw_mirror, mirror_state, reflected, stencil_equal};
use crate::RenderError;
use crate::world::{FrameContext, MirrorTransform, draw_world, lights};

/// The most reflected worlds one frame may draw. Every mirror facing the eye in a world
/// opens another world, so mirrors that see each other multiply: four walls of a mirror box
/// make 4·3^(d−1) worlds at depth d. Beyond this the frame is refused rather than left to run
/// for hours.
pub const MAX_REFLECTED_WORLDS: usize = 4096;

/// The most triangles one frame may draw over all its worlds (2^28): every reflected world
/// draws the whole scene again, so two facing mirrors at depth 255 over a million-triangle
/// mesh ask for half a billion triangles, minutes of work for one frame. Beyond this the
/// frame is refused, saying which product is too large, rather than left to run.
pub const MAX_TRIANGLES_PER_FRAME: u64 = 1 << 28;

/// The mirrors of world `world` that can show anything: all but `came_from` (the mirror this
/// world is seen through, which cannot see itself) that turn their reflecting side to the
/// eye. Mirrors are drawn with back faces culled, so one turned away marks no pixel and
/// everything recorded for it would draw nothing: skipping it changes no pixel.
fn seen_mirrors<'s>(
    ctx: &'s FrameContext<'_>,
    world: &MirrorTransform,
    came_from: Option<usize>,
) -> impl Iterator<Item = (usize, &'s scene::Mirror)> {
    // A plane (n, −n·p) in this world is plane · X⁻¹ as a row vector, as `reflected` has it.
    let to_here = world.reflection.inverse().transpose();
    let eye = ctx.view.eye.extend(1.0);
    ctx.scene
        .mirrors
        .iter()
        .enumerate()
        .filter(move |&(i, m)| came_from != Some(i) && (to_here * m.plane()).dot(eye) > 0.0)
}

/// How many worlds [`draw_stencil`] would draw into the world `world` at `level`, counting
/// each mirror drawn (reflected or opaque at the cut), or `None` once past `budget`.
pub(crate) fn count_worlds(
    ctx: &FrameContext<'_>,
    world: &MirrorTransform,
    level: u8,
    max_level: u8,
    came_from: Option<usize>,
    budget: usize,
) -> Option<usize> {
    let mut n = 0usize;
    for (i, m) in seen_mirrors(ctx, world, came_from) {
        n += 1;
        if level < max_level {
            let inner = reflected(world, m);
            n += count_worlds(
                ctx,
                &inner,
                level + 1,
                max_level,
                Some(i),
                budget - n.min(budget),
            )?;
        }
        if n > budget {
            return None;
        }
    }
    Some(n)
}

/// Records the mirrors of the real world, whose pixels have stencil 0, and recursively those
/// seen in them, up to `passes.max_depth`.
pub(crate) fn draw_stencil<'a>(
    frame: &mut raster::Frame<'a>,
    passes: &mut MirrorPasses<'a, '_, '_>,
) -> Result<(), RenderError> {
    draw_level(frame, passes, &MirrorTransform::IDENTITY, 0, None)
}

/// Records the mirrors of the world `world` whose pixels have stencil `level`, up to recursion
/// depth `passes.max_depth` (mirrors at the cut are drawn opaque); `came_from` is the mirror
/// `world` is seen through; see [`seen_mirrors`] for which are drawn.
fn draw_level<'a>(
    frame: &mut raster::Frame<'a>,
    passes: &mut MirrorPasses<'a, '_, '_>,
    world: &MirrorTransform,
    level: u8,
    came_from: Option<usize>,
) -> Result<(), RenderError> {
    let (ctx, meshes, max_level) = (passes.ctx, passes.meshes, passes.max_depth);
    let depth_less = DepthState::LESS;
    for (i, m) in seen_mirrors(ctx, world, came_from) {
        let mesh = &meshes[i];
        let name = &m.name;
        if level == max_level {
            // The recursion cut: an opaque mirror.
            let state = mirror_state(
                ctx,
                world,
                Some(stencil_equal(level)),
                depth_less,
                ColorMask::ALL,
            );
            draw_mirror(frame, ctx, mesh, world, &state, m.opaque_color.extend(1.0))?;
            passes.log.pass(frame, &format!("L{level}-{name}-opaque"));
            continue;
        }
        // 1. Mark the mirror's visible pixels: stencil level -> level + 1.
        let mark = mirror_state(
            ctx,
            world,
            Some(StencilState::new(
                CompareFunc::Equal,
                level,
                StencilOp::IncrClamp,
            )),
            DepthState {
                func: CompareFunc::Less,
                write: false,
            },
            ColorMask::NONE,
        );
        draw_mirror(frame, ctx, mesh, world, &mark, Vec4::ZERO)?;
        // The level reached, kept for the final stencil (the tint pass below takes it back).
        frame.note_stencil();
        passes
            .log
            .pass(frame, &format!("L{}-{name}-mark", level + 1));
        // 2. Clear the depth there.
        frame.clear_depth_where(1.0, stencil_equal(level + 1));
        passes
            .log
            .pass(frame, &format!("L{}-{name}-depth-clear", level + 1));
        // 3. The reflected world, only there, clipped to behind the mirror.
        let inner = reflected(world, m);
        let inner_lights = lights(ctx.scene, &inner);
        draw_world(
            frame,
            ctx,
            &inner_lights,
            &inner,
            Some(stencil_equal(level + 1)),
        )?;
        passes
            .log
            .pass(frame, &format!("L{}-{name}-reflected-world", level + 1));
        // 4. Mirrors seen in this mirror.
        draw_level(frame, passes, &inner, level + 1, Some(i))?;
        // 5. The tint over the reflection; writes the mirror's depth, stencil back to level.
        let (blend, color) = match m.tint_mode {
            scene::TintMode::Multiply => (Blend::MULTIPLY, m.tint.extend(1.0)),
            scene::TintMode::Blend => (Blend::TINT, m.tint.extend(m.tint_alpha)),
        };
        let tint = raster::DrawState {
            blend: Some(blend),
            ..mirror_state(
                ctx,
                world,
                Some(StencilState::new(
                    CompareFunc::Equal,
                    level + 1,
                    StencilOp::DecrClamp,
                )),
                DepthState {
                    func: CompareFunc::Always,
                    write: true,
                },
                ColorMask::ALL,
            )
        };
        draw_mirror(frame, ctx, mesh, world, &tint, color)?;
        passes
            .log
            .pass(frame, &format!("L{}-{name}-tint", level + 1));
    }
    Ok(())
}
