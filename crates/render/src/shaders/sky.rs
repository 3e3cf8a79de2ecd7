//! The background: the environment seen along each pixel's view ray, drawn as a full-screen
//! triangle at the far plane (docs/bench-scenes.md, "The sky").

use envmap::lanes::Vec3x4;
use envmap::{Environment, Sampler};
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
    pub sampler: Sampler,
}

impl SkyShader<'_> {
    /// Whether every pixel of `block` is magnified, so that the filtered lookup of each is
    /// level 0's bilinear one ([`Environment::sample4`]), bit for bit: the ray `d` is linear
    /// over the block, so `|d| ≥ |d(centre)| − 3.5 (|∂x d| + |∂y d|)`, and a footprint side is
    /// at most `B·|∂d|/|d|` texels ([`Environment::texel_density_bound`]); at most 0.99 of a
    /// texel everywhere is magnification, with room for the rounding of the exact footprint.
    /// Nearest filtering reads the nearest texel, not a bilinear blend: never.
    #[inline]
    fn magnified(&self, block: &Block<'_, Vec3>) -> bool {
        if self.sampler.filter == envmap::Filter::Nearest {
            return false;
        }
        let Some(bound) = self.env.texel_density_bound() else {
            return false;
        };
        let (dx, dy) = (block.ddx.length(), block.ddy.length());
        let centre = block.origin + (block.ddx + block.ddy) * 3.5;
        let nearest = centre.length() - 3.5 * (dx + dy);
        nearest > 0.0 && bound * dx.max(dy) <= 0.99 * nearest
    }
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
        // lookup; its screen derivatives are the block's steps, the same at every pixel.
        let (dx, dy) = (block.ddx, block.ddy);
        let mipmapped = self.env.levels() > 1 && !self.magnified(block);
        let (ddx, ddy) = (Vec3x4::splat(dx), Vec3x4::splat(dy));
        for (r, row) in out.chunks_exact_mut(8).enumerate() {
            if (block.mask >> (8 * r)) as u8 == 0 {
                continue;
            }
            let start = block.origin + dy * r as f32;
            if !mipmapped {
                for (slot, c) in row.iter_mut().zip(self.env.sample_row8(start, dx)) {
                    *slot = c.extend(1.0);
                }
                continue;
            }
            for (h, half) in row.chunks_exact_mut(4).enumerate() {
                let d = Vec3x4::ramp(start + dx * (4 * h) as f32, dx);
                let c = self.env.sample4_grad(&d, &ddx, &ddy, self.sampler);
                for (slot, c) in half.iter_mut().zip(c) {
                    *slot = c.extend(1.0);
                }
            }
        }
        true
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Vec3>, out: &mut [Vec4; 4]) -> u8 {
        // All four at once (helpers too: cheaper than skipping them in SIMD lanes).
        let d = Vec3x4::from_array(quad.varyings());
        let c = if self.env.levels() > 1 {
            self.env
                .sample4_grad(&d, &d.quad_ddx(), &d.quad_ddy(), self.sampler)
        } else {
            self.env.sample4(&d)
        };
        for (slot, c) in out.iter_mut().zip(c) {
            *slot = c.extend(1.0);
        }
        quad.mask
    }
}
