//! One colour over a mesh: the mirror passes (marking, tint, the opaque mirror at the
//! recursion cut) and the depth-clearing full-screen triangle.

use glam::{Mat4, Vec3, Vec4};
use raster::{ClipVertex, Fragment, Shader};

use super::fullscreen_corner;

/// A flat-coloured triangle list: positions already in world space, transformed by
/// `view_proj`; or, with no positions, the full-screen triangle at the far plane.
pub struct FlatShader<'a> {
    /// World-space positions; empty for the full-screen triangle.
    pub positions: &'a [Vec3],
    /// Object (or mirror-world) to clip space.
    pub view_proj: Mat4,
    /// The colour (alpha used by blending).
    pub color: Vec4,
}

impl FlatShader<'_> {
    /// The full-screen triangle at depth 1.0 (the far plane).
    pub fn fullscreen(color: Vec4) -> FlatShader<'static> {
        FlatShader {
            positions: &[],
            view_proj: Mat4::IDENTITY,
            color,
        }
    }
}

impl Shader for FlatShader<'_> {
    type Varyings = ();

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<()> {
        let position = match self.positions.get(i as usize) {
            Some(p) => self.view_proj * p.extend(1.0),
            None => fullscreen_corner(i, 1.0),
        };
        ClipVertex {
            position,
            varyings: (),
        }
    }

    #[inline]
    fn fragment(&self, _: &Fragment<()>) -> Option<Vec4> {
        Some(self.color)
    }
}
