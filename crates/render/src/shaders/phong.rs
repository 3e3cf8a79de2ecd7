//! Per-pixel Phong lighting in world space, as docs/bench-scenes.md defines it.

use glam::{Vec3, Vec4};
use raster::{ClipVertex, Fragment, Shader};
use scene::{Mesh, Phong};

use super::{Lights, ModelUniforms, ViewUniforms};

/// Phong-lit mesh: `kd (ambient + Σ c max(N·L, 0)) + ks Σ c max(R·V, 0)^n`, with
/// `R = reflect(−L, N)` and no specular where `N·L <= 0` (docs/bench-scenes.md, "Phong").
pub struct PhongShader<'a> {
    /// The mesh drawn.
    pub mesh: &'a Mesh,
    /// Its placement.
    pub model: ModelUniforms,
    /// The view.
    pub view: ViewUniforms,
    /// Lights in the coordinates of the world being drawn.
    pub lights: Lights,
    /// The material.
    pub material: &'a Phong,
}

impl Shader for PhongShader<'_> {
    /// World position, world normal, object-space position (for the checker).
    type Varyings = (Vec3, Vec3, Vec3);

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<Self::Varyings> {
        let p = self.mesh.positions[i as usize];
        let n = self.mesh.normals[i as usize];
        let world = self.model.model.transform_point3(p);
        ClipVertex {
            position: self.view.view_proj * world.extend(1.0),
            varyings: (world, self.model.normal * n, p),
        }
    }

    #[inline]
    fn fragment(&self, f: &Fragment<Self::Varyings>) -> Option<Vec4> {
        let (p, n, object) = f.varyings;
        let n = n.normalize_or_zero();
        let v = (self.view.eye - p).normalize_or_zero();
        let m = self.material;
        let kd = m.diffuse_at(object);
        let mut diffuse = Vec3::splat(m.ambient);
        let mut specular = Vec3::ZERO;
        for light in self.lights.iter() {
            let (l, c) = light.incident(p);
            let ndl = n.dot(l);
            if ndl > 0.0 {
                diffuse += c * ndl;
                // reflect(−L, N) = −L + 2(N·L)N
                let r = 2.0 * ndl * n - l;
                specular += c * m.specular_lobe(r.dot(v));
            }
        }
        Some((kd * diffuse + m.specular * specular).extend(1.0))
    }
}
