//! A [`Pbr`] material's textures applied at a point: the BRDF inputs ([`PbrPoint`]) and the
//! normal-mapped shading normal, one point at a time or four in lanes (bit for bit the
//! same), for the rasterizer's shader and the tracer alike.
//!
//! glTF 2.0 §3.9: every texture multiplies its factor — base colour (RGB of
//! `baseColorTexture`), roughness (G) and metalness (B) of `metallicRoughnessTexture`,
//! emission (`emissiveTexture`), transmission (R of `transmissionTexture`); occlusion is
//! `1 + strength · (R − 1)`; the normal texture is `n = normalize((2c − 1) · (scale, scale,
//! 1))` in the tangent frame `(t, b = w · (n × t), n)`.

use glam::{Vec3, Vec4};

use crate::pbr::{Pbr, PbrSample};
use crate::texture::{TexCoords, TexCoords4, TextureRef};

/// What a [`Pbr`] material is at one point, its textures applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrPoint {
    /// The BRDF's inputs (base colour, metalness, roughness, index).
    pub sample: PbrSample,
    /// Emitted radiance (factor × strength × texture).
    pub emissive: Vec3,
    /// Ambient occlusion, `1 + strength · (ao − 1)` (1 without a texture).
    pub occlusion: f32,
    /// `KHR_materials_transmission`'s fraction.
    pub transmission: f32,
}

impl Pbr {
    /// The material at a point of texture coordinates `tc` (see [`TextureRef::sample`]).
    pub fn sample_at(&self, tc: &TexCoords) -> PbrPoint {
        let look = |t: &Option<TextureRef>| t.as_ref().map(|t| t.sample(tc));
        self.combine(
            look(&self.textures.base_color),
            look(&self.textures.metallic_roughness),
            look(&self.textures.occlusion),
            look(&self.textures.emissive),
            look(&self.textures.transmission),
        )
    }

    /// [`Pbr::sample_at`] of four pixels, each bit for bit the one-pixel result.
    pub fn sample_at4(&self, tc: &TexCoords4) -> [PbrPoint; 4] {
        let look = |t: &Option<TextureRef>| t.as_ref().map(|t| t.sample4(tc));
        let (b, mr, o, e, t) = (
            look(&self.textures.base_color),
            look(&self.textures.metallic_roughness),
            look(&self.textures.occlusion),
            look(&self.textures.emissive),
            look(&self.textures.transmission),
        );
        std::array::from_fn(|k| {
            let at = |x: &Option<[Vec4; 4]>| x.map(|x| x[k]);
            self.combine(at(&b), at(&mr), at(&o), at(&e), at(&t))
        })
    }

    /// The factors times the texels that were read (glTF 2.0 §3.9).
    fn combine(
        &self,
        base: Option<Vec4>,
        mr: Option<Vec4>,
        occlusion: Option<Vec4>,
        emissive: Option<Vec4>,
        transmission: Option<Vec4>,
    ) -> PbrPoint {
        let mut sample = PbrSample::of(self);
        if let Some(c) = base {
            sample.base_color *= c.truncate();
        }
        if let Some(c) = mr {
            sample.roughness *= c.y;
            sample.metallic *= c.z;
        }
        PbrPoint {
            sample,
            emissive: emissive.map_or(self.emissive, |c| self.emissive * c.truncate()),
            occlusion: occlusion.map_or(1.0, |c| 1.0 + self.occlusion_strength * (c.x - 1.0)),
            transmission: transmission.map_or(self.transmission, |c| self.transmission * c.x),
        }
    }

    /// The shading normal: `n` (unit, the interpolated normal) perturbed by the normal
    /// texture in the frame of `tangent` (xyz along u, w the handedness, as
    /// [`crate::Mesh::tangents`]); `n` itself without a normal texture or a usable
    /// tangent.
    pub fn shading_normal(&self, n: Vec3, tangent: Vec4, tc: &TexCoords) -> Vec3 {
        match &self.textures.normal {
            Some(t) => perturb(n, tangent, t.sample(tc), self.normal_scale),
            None => n,
        }
    }

    /// [`Pbr::shading_normal`] of four pixels, each bit for bit the one-pixel result.
    pub fn shading_normal4(&self, n: [Vec3; 4], tangent: [Vec4; 4], tc: &TexCoords4) -> [Vec3; 4] {
        match &self.textures.normal {
            Some(t) => {
                let c = t.sample4(tc);
                std::array::from_fn(|k| perturb(n[k], tangent[k], c[k], self.normal_scale))
            }
            None => n,
        }
    }
}

/// The normal texel `c` (coded, [0, 1]) in the frame `(t, w · (n × t), n)`, `t`
/// orthogonalized against `n` (Gram–Schmidt: the interpolated tangent is not quite
/// perpendicular to the interpolated normal).
fn perturb(n: Vec3, tangent: Vec4, c: Vec4, scale: f32) -> Vec3 {
    let t = tangent.truncate();
    let t = t - n * n.dot(t);
    let Some(t) = t.try_normalize() else {
        return n;
    };
    let b = n.cross(t) * if tangent.w < 0.0 { -1.0 } else { 1.0 };
    let m = Vec3::new(
        (2.0 * c.x - 1.0) * scale,
        (2.0 * c.y - 1.0) * scale,
        2.0 * c.z - 1.0,
    );
    (t * m.x + b * m.y + n * m.z).try_normalize().unwrap_or(n)
}
