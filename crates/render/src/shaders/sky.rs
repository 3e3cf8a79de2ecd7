//! The background: the environment seen along each pixel's view ray, drawn as a full-screen
//! triangle at the far plane (docs/bench-scenes.md, "The sky").

use envmap::lanes::Vec3x4;
use envmap::{Environment, Filter};
use glam::{Mat3, Mat4, Vec3, Vec4};
use raster::{Block, ClipVertex, Fragment, Quad, Shader};

use super::fullscreen_corner;

/// The sky: `env(transpose(mat3(X)) · d)` with `d` the ray from the eye through the pixel,
/// so a mirrored world sees the sky mirrored back (docs/bench-scenes.md).
pub struct SkyShader<'a> {
    /// Inverse of projection times view.
    pub inv_view_proj: Mat4,
    /// The eye.
    pub eye: Vec3,
    /// The environment.
    pub env: &'a dyn Environment,
    /// Maps directions of the world being drawn back to the environment's world.
    pub env_from_world: Mat3,
    /// How the environment is filtered (the level of detail comes from the pixel footprint).
    pub filter: Filter,
}

impl Shader for SkyShader<'_> {
    /// The (unnormalized) view ray, already mapped back to the environment's world.
    ///
    /// The far-plane point under a pixel is `p = inverse(PV)·(ndc, 1, 1)`, homogeneous and
    /// linear across the screen; the ray `p.xyz/p.w − eye` has the direction of
    /// `p.xyz − eye·p.w` (`p.w > 0`), which is linear too: interpolating it is exact, and the
    /// environment normalizes as its projection needs.
    type Varyings = Vec3;

    fn vertex(&self, i: u32) -> ClipVertex<Vec3> {
        let clip = fullscreen_corner(i, 1.0);
        let p = self.inv_view_proj * clip;
        ClipVertex {
            position: clip,
            varyings: self.env_from_world * (p.truncate() - self.eye * p.w),
        }
    }

    fn fragment(&self, f: &Fragment<Vec3>) -> Option<Vec4> {
        Some(self.env.sample(f.varyings).extend(1.0))
    }

    #[inline]
    fn fragment_block(&self, block: &Block<'_, Vec3>, out: &mut [Vec4; 64]) -> bool {
        // The ray is linear across the screen: step it along each row, four pixels per
        // lookup. With mip levels the quads' footprints are needed: shade by quads then.
        if self.env.levels() > 1 {
            return false;
        }
        let (dx, dy) = (block.ddx, block.ddy);
        for (r, row) in out.chunks_exact_mut(8).enumerate() {
            if (block.mask >> (8 * r)) as u8 == 0 {
                continue;
            }
            let start = block.origin + dy * r as f32;
            for (h, half) in row.chunks_exact_mut(4).enumerate() {
                let d0 = start + dx * (4 * h) as f32;
                let c = self.env.sample4(&Vec3x4::ramp(d0, dx));
                for (slot, c) in half.iter_mut().zip(c) {
                    *slot = c.extend(1.0);
                }
            }
        }
        true
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Vec3>, out: &mut [Vec4; 4]) -> u8 {
        let d = &quad.varyings;
        // Without mip levels the footprint changes nothing: skip computing it.
        if self.env.levels() > 1 {
            let ddx = d[1] - d[0];
            let ddy = d[2] - d[0];
            for (i, slot) in out.iter_mut().enumerate() {
                if quad.mask & (1 << i) != 0 {
                    *slot = self
                        .env
                        .sample_grad(d[i], ddx, ddy, self.filter)
                        .extend(1.0);
                }
            }
        } else {
            // All four at once (helpers too: cheaper than skipping them in SIMD lanes).
            let c = self.env.sample4(&Vec3x4::from_array(*d));
            for (slot, c) in out.iter_mut().zip(c) {
                *slot = c.extend(1.0);
            }
        }
        quad.mask
    }
}
