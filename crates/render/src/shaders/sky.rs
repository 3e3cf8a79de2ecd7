//! The background: the environment seen along each pixel's view ray, drawn as a full-screen
//! triangle at the far plane (bench/SCENES.md, "The sky").

use envmap::{Environment, Filter};
use glam::{Mat3, Mat4, Vec3, Vec4};
use raster::{ClipVertex, Fragment, Quad, Shader};

use super::fullscreen_corner;

/// The sky: `env(transpose(mat3(X)) · d)` with `d` the unit ray from the eye through the
/// pixel, so a mirrored world sees the sky mirrored back (bench/SCENES.md).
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

impl SkyShader<'_> {
    #[inline(always)]
    fn direction(&self, p: Vec4) -> Vec3 {
        (p.truncate() / p.w - self.eye).normalize_or_zero()
    }
}

impl Shader for SkyShader<'_> {
    /// The far-plane point under the pixel, homogeneous (linear across the triangle: w = 1).
    type Varyings = Vec4;

    fn vertex(&self, i: u32) -> ClipVertex<Vec4> {
        let clip = fullscreen_corner(i, 1.0);
        ClipVertex {
            position: clip,
            varyings: self.inv_view_proj * clip,
        }
    }

    fn fragment(&self, f: &Fragment<Vec4>) -> Option<Vec4> {
        let d = self.direction(f.varyings);
        Some(self.env.sample(self.env_from_world * d).extend(1.0))
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Vec4>, out: &mut [Vec4; 4]) -> u8 {
        // Directions at all four pixels (helpers too), so their differences give the
        // footprint for the mip level.
        let d: [Vec3; 4] =
            std::array::from_fn(|i| self.env_from_world * self.direction(quad.varyings[i]));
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
        quad.mask
    }
}
