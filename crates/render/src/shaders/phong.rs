//! Per-pixel Phong lighting in world space, as docs/bench-scenes.md defines it.

use envmap::lanes::Vec3x4;
use glam::{Vec3, Vec4};
use raster::{ClipVertex, Fragment, Quad, Shader};
use scene::{Mesh, Phong};

use super::{Lights, ModelUniforms, ViewUniforms};
use crate::shadows::ShadowLookup;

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
    /// The framebuffer's samples per pixel: a checker is evaluated at each sample's
    /// position and averaged.
    pub samples: raster::SampleCount,
    /// The lights' shadow maps, when shadows are on: each light's colour is scaled by how
    /// much of it reaches the point (diffuse and specular alike, as a shadow ray cuts both).
    pub shadows: Option<ShadowLookup<'a>>,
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
        for (index, light) in self.lights.iter().enumerate() {
            let (l, c) = light.incident(p);
            let ndl = n.dot(l);
            if ndl > 0.0 {
                let c = match &self.shadows {
                    Some(s) if s.casts(index) => c * s.visibility(index, p, f.ddx.0, f.ddy.0, n),
                    _ => c,
                };
                diffuse += c * ndl;
                // reflect(−L, N) = −L + 2(N·L)N
                let r = 2.0 * ndl * n - l;
                specular += c * m.specular_lobe(r.dot(v));
            }
        }
        Some((kd * diffuse + m.specular * specular).extend(1.0))
    }

    /// [`PhongShader::fragment`] for a quad, in SIMD lanes: the varyings interpolated
    /// straight into lanes and every light's terms computed for the four pixels at once.
    #[inline]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        let w = &quad.weights;
        let p = Vec3x4::interpolate(w.base.0, w.d1.0, w.w1, w.d2.0, w.w2);
        let n = Vec3x4::interpolate(w.base.1, w.d1.1, w.w1, w.d2.1, w.w2).normalize_or(Vec3::ZERO);
        let v = (Vec3x4::splat(self.view.eye) - p).normalize_or(Vec3::ZERO);
        let m = self.material;
        let kd = match &m.checker {
            None => Vec3x4::splat(m.color),
            Some(c) => {
                let o = Vec3x4::interpolate(w.base.2, w.d1.2, w.w1, w.d2.2, w.w2);
                let n = self.samples.count() as usize;
                if n == 1 {
                    c.color_at4(&o)
                } else {
                    // Multisampled, the checker's cells are seen at each sample, as the
                    // coverage is: sample-rate shading of the pattern alone (GL's
                    // ARB_sample_shading would shade everything per sample), its colour at
                    // each sample position (moved along the quad's derivatives of the
                    // object-space point), averaged. Lighting stays once per pixel.
                    let [o0, o1, o2, _] = o.to_array();
                    let (ddx, ddy) = (o1 - o0, o2 - o0);
                    let mut sum = Vec3x4::splat(Vec3::ZERO);
                    for k in 0..n {
                        let (sx, sy) = self.samples.position(k);
                        let at =
                            o + Vec3x4::splat(ddx * (sx - 0.5)) + Vec3x4::splat(ddy * (sy - 0.5));
                        sum = sum + c.color_at4(&at);
                    }
                    let n = Vec4::splat(n as f32);
                    Vec3x4 {
                        x: sum.x / n,
                        y: sum.y / n,
                        z: sum.z / n,
                    }
                }
            }
        };
        let mut diffuse = Vec3x4::splat(Vec3::splat(m.ambient));
        let mut specular = Vec3x4::splat(Vec3::ZERO);
        for (index, light) in self.lights.iter().enumerate() {
            let (l, c) = light.incident4(&p);
            let ndl = n.dot(l);
            let lit = ndl.cmpgt(Vec4::ZERO);
            if !lit.any() {
                continue;
            }
            let c = match &self.shadows {
                Some(s) if s.casts(index) => c.scale(shadow4(s, index, &p, &n, lit, quad.mask)),
                _ => c,
            };
            diffuse = Vec3x4::select(lit, diffuse.mix(Vec4::ONE, c, ndl), diffuse);
            // reflect(−L, N) = −L + 2(N·L)N
            let r = n.scale(2.0 * ndl) - l;
            let lobe = m.specular_lobe4(r.dot(v));
            specular = Vec3x4::select(lit, specular.mix(Vec4::ONE, c, lobe), specular);
        }
        // `kd · diffuse + ks · specular` per lane, each channel's operations in
        // the order `Vec3` arithmetic does them, then out with alpha 1.
        let ks = m.specular;
        let color = Vec3x4 {
            x: kd.x * diffuse.x + Vec4::splat(ks) * specular.x,
            y: kd.y * diffuse.y + Vec4::splat(ks) * specular.y,
            z: kd.z * diffuse.z + Vec4::splat(ks) * specular.z,
        };
        *out = color.to_vec4s(Vec4::ONE);
        quad.mask
    }
}

/// How much of light `index` reaches the four points `p` of a quad (one triangle: its
/// edges are the lanes' differences), looked up where `lit` and `mask` say it matters.
#[inline]
pub(crate) fn shadow4(
    s: &ShadowLookup<'_>,
    index: usize,
    p: &Vec3x4,
    n: &Vec3x4,
    lit: glam::BVec4A,
    mask: u8,
) -> Vec4 {
    let lit = lit.bitmask() as u8 & mask;
    Vec4::from_array(s.visibility4(index, p, n.to_array()[0], lit))
}
