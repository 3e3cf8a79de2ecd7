//! Planar mirrors, the lecture's two ways: the stencil algorithm ("normal first, reflected
//! area next", several mirrors, mirrors seen in mirrors up to a depth) and the z-buffer-only
//! "reflected first" algorithm with its known failures.
//!
//! A mirror's reflected world is the world drawn with the reflection matrix
//! `M = T(p) R(n) S(1,1,−1) R(n)^−1 T(−p) = [I − 2nnᵀ | 2(p·n)n]` (the seed, "Reflecting
//! Objects"), front faces flipped (det M = −1), and a user clip plane at the mirror so that
//! nothing behind it is reflected. Both algorithms take a `MirrorPasses`.

mod reflect_first;
mod stencil;

use glam::{Mat4, Vec4};
use raster::{ColorMask, CompareFunc, DepthState, DrawState, Frame, Framebuffer, StencilState};
use scene::Mirror;

use crate::RenderError;
use crate::shaders::FlatShader;
use crate::world::{FrameContext, MirrorTransform, front_face, mesh_state};

pub(crate) use reflect_first::draw_reflect_first;
pub use stencil::{MAX_REFLECTED_WORLDS, MAX_TRIANGLES_PER_FRAME};
pub(crate) use stencil::{count_worlds, draw_stencil};

/// What both mirror algorithms draw with: the frame's shared state, the mirrors' meshes (by
/// index of `ctx.scene.mirrors`), the recursion depth and the pass log.
pub(crate) struct MirrorPasses<'a, 'l, 'p> {
    /// What every pass of the frame shares.
    pub ctx: &'a FrameContext<'a>,
    /// Each mirror's polygon as a triangle fan.
    pub meshes: &'a [scene::Mesh],
    /// Reflections of reflections drawn (the stencil algorithm; reflect-first draws one).
    pub max_depth: u8,
    /// Receives the framebuffer after each pass.
    pub log: &'l mut PassLog<'p>,
}

/// What is told about each pass: its name and the framebuffer after it.
pub type PassSink<'a> = &'a mut dyn FnMut(&str, &Framebuffer);

/// Receives the framebuffer after each pass, when the passes are being recorded.
pub struct PassLog<'a> {
    sink: Option<PassSink<'a>>,
    count: usize,
}

impl<'a> PassLog<'a> {
    /// Passes are not recorded.
    pub fn none() -> Self {
        PassLog {
            sink: None,
            count: 0,
        }
    }

    /// Each pass is handed to `sink` with its name (numbered in order).
    pub fn new(sink: PassSink<'a>) -> Self {
        PassLog {
            sink: Some(sink),
            count: 0,
        }
    }

    /// Whether passes are being recorded.
    pub(crate) fn is_recording(&self) -> bool {
        self.sink.is_some()
    }

    /// Hands over a finished framebuffer (a face of a capture) as pass `NN-name`, when
    /// recording.
    pub(crate) fn image(&mut self, fb: &Framebuffer, name: &str) {
        if let Some(sink) = self.sink.as_mut() {
            self.count += 1;
            sink(&format!("{:02}-{}", self.count, safe_name(name)), fb);
        }
    }

    /// Ends a pass: when recording, executes what the frame holds and hands it over, named
    /// `NN-name` with anything but letters, digits and `-` turned into `-` (file-name safe).
    pub(crate) fn pass(&mut self, frame: &mut Frame<'_>, name: &str) {
        if let Some(sink) = self.sink.as_mut() {
            frame.flush();
            self.count += 1;
            sink(
                &format!("{:02}-{}", self.count, safe_name(name)),
                frame.framebuffer(),
            );
        }
    }
}

/// A pass name with anything but letters, digits and `-` turned into `-` (file-name safe).
fn safe_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// The mirror transform of the world seen in mirror `m` from the world `world`: `X · M_m`, clipped
/// to what lies behind `m` as it appears in `world`'s world.
pub(crate) fn reflected(world: &MirrorTransform, m: &Mirror) -> MirrorTransform {
    // The mirror's plane (n, −n·p) in the current world: plane · X⁻¹ as a row vector.
    let plane_here = world.reflection.inverse().transpose() * m.plane();
    MirrorTransform {
        reflection: world.reflection * m.reflection_matrix(),
        // Keep points behind the mirror (the reflected world lies there).
        clip: Some(-plane_here),
    }
}

/// Records a draw of a mirror (its `mesh`) as it appears in world `world`, flat-coloured, with `state`.
pub(crate) fn draw_mirror<'a>(
    frame: &mut Frame<'a>,
    ctx: &'a FrameContext<'a>,
    mesh: &'a scene::Mesh,
    world: &MirrorTransform,
    state: &DrawState,
    color: Vec4,
) -> Result<(), RenderError> {
    let shader = FlatShader {
        positions: &mesh.positions,
        view_proj: ctx.view.view_proj * world.reflection,
        color,
    };
    frame.draw(state, shader, mesh.positions.len() as u32, &mesh.triangles)?;
    Ok(())
}

/// Front faces of mirrors in world `world`, the depth test `Less`: the base of every mirror pass.
pub(crate) fn mirror_state(
    ctx: &FrameContext<'_>,
    world: &MirrorTransform,
    stencil: Option<StencilState>,
    depth: DepthState,
    color_mask: ColorMask,
) -> DrawState {
    DrawState {
        depth,
        color_mask,
        // Mirrors are drawn in their own world's coordinates: no clip plane (their world's
        // clip is what produced them).
        clip_planes: Vec::new(),
        // The mirror's polygon is drawn with the world's transform as its model matrix.
        front_face: front_face(world.reflection),
        ..mesh_state(ctx, world, stencil)
    }
}

/// `stencil == value`, nothing changed.
pub(crate) fn stencil_equal(value: u8) -> StencilState {
    StencilState::new(CompareFunc::Equal, value, raster::StencilOp::Keep)
}

/// The reflection matrix of a mirror in the seed's form, `T(p) R(n) S(1,1,−1) R(n)^−1 T(−p)`:
/// `R(n)` rotates the mirror's local z axis onto its normal (any rotation doing so works, the
/// scale is symmetric about that axis). The scene crate computes the Householder form
/// `[I − 2nnᵀ | 2(p·n)n]`; tests check the two agree.
pub fn seed_reflection_matrix(p: glam::Vec3, n: glam::Vec3) -> Mat4 {
    let n = n.normalize();
    let r = Mat4::from_quat(glam::Quat::from_rotation_arc(glam::Vec3::Z, n));
    Mat4::from_translation(p)
        * r
        * Mat4::from_scale(glam::Vec3::new(1.0, 1.0, -1.0))
        * r.inverse()
        * Mat4::from_translation(-p)
}
