//! The physically based metallic-roughness material of glTF 2.0 and its BRDF.
//!
//! The BRDF is the one of the glTF 2.0 specification, Appendix B ("BRDF Implementation"):
//!
//! - specular `f_spec = F · D · V`, with the GGX distribution `D` (Walter et al. 2007), the
//!   height-correlated Smith visibility `V = G2 / (4 |n·l| |n·v|)` (Heitz 2014) and
//!   Schlick's Fresnel `F = F0 + (1 − F0)(1 − |v·h|)⁵`;
//! - diffuse `f_diff = (1 − F) · c_diff / π`, Lambertian;
//! - the metal/dielectric mix: `c_diff = lerp(base, 0, metallic)`,
//!   `F0 = lerp(f0_dielectric, base, metallic)` with `f0_dielectric = ((ior − 1)/(ior + 1))²`
//!   (0.04 at the default index 1.5, `KHR_materials_ior`);
//! - `α = roughness²` (perceptual roughness, as glTF stores it).
//!
//! Every renderer of speculum evaluates the same [`PbrSample::brdf`]: the rasterizer for its
//! lights and, through the split sum, for the environment; the ray tracer by Monte Carlo.
//! What differs between them is how the environment's integral is approximated, which is
//! what `speculum compare` measures.

use std::f32::consts::PI;

use glam::Vec3;

use crate::texture::TextureRef;

/// glTF's metallic-roughness material (with `KHR_materials_emissive_strength`,
/// `KHR_materials_ior`, `KHR_materials_transmission` and `KHR_materials_volume`). Factors
/// multiply the textures' values where a texture is given, as in glTF.
#[derive(Clone, Debug, PartialEq)]
pub struct Pbr {
    /// Base colour factor, linear RGB (1, 1, 1).
    pub base_color: Vec3,
    /// Metalness in [0, 1] (1: glTF's default; scene files default to 0).
    pub metallic: f32,
    /// Perceptual roughness in [0, 1] (`α = roughness²`).
    pub roughness: f32,
    /// Emitted radiance, linear RGB, the emissive strength already applied (0).
    pub emissive: Vec3,
    /// Index of refraction of the dielectric part (1.5), giving `F0`.
    pub ior: f32,
    /// How much of the occlusion texture applies: `1 + strength (ao − 1)` (1).
    pub occlusion_strength: f32,
    /// Scales the normal map's x and y (1).
    pub normal_scale: f32,
    /// `KHR_materials_transmission`: the fraction of the dielectric's diffuse part that is
    /// transmitted instead (0).
    pub transmission: f32,
    /// `KHR_materials_volume`: a thick, refracting body when set.
    pub volume: Option<Volume>,
    /// Apply the multiple-scattering energy compensation of Fdez-Agüera 2019 (Filament's
    /// `energyCompensation`) to the specular lobe (on).
    pub energy_compensation: bool,
    /// The textures.
    pub textures: PbrTextures,
}

impl Default for Pbr {
    fn default() -> Self {
        Pbr {
            base_color: Vec3::ONE,
            metallic: 0.0,
            roughness: 0.5,
            emissive: Vec3::ZERO,
            ior: 1.5,
            occlusion_strength: 1.0,
            normal_scale: 1.0,
            transmission: 0.0,
            volume: None,
            energy_compensation: true,
            textures: PbrTextures::default(),
        }
    }
}

/// `KHR_materials_volume`: the medium inside a transmissive material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Volume {
    /// Thickness of the volume beneath the surface, in object units (the glTF
    /// `thicknessFactor`).
    pub thickness: f32,
    /// Colour that white light turns into after `attenuation_distance` in the medium.
    pub attenuation_color: Vec3,
    /// The distance for that (infinite: no absorption).
    pub attenuation_distance: f32,
}

impl Volume {
    /// Beer–Lambert transmittance after `distance` in the medium:
    /// `attenuation_color^(distance / attenuation_distance)` (`KHR_materials_volume`).
    pub fn transmittance(&self, distance: f32) -> Vec3 {
        if !self.attenuation_distance.is_finite() || self.attenuation_distance <= 0.0 {
            return Vec3::ONE;
        }
        let t = distance.max(0.0) / self.attenuation_distance;
        self.attenuation_color.max(Vec3::ZERO).powf(t)
    }
}

/// The textures a [`Pbr`] material may have (glTF's names).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PbrTextures {
    /// `baseColorTexture` (sRGB; RGB multiplies [`Pbr::base_color`]).
    pub base_color: Option<TextureRef>,
    /// `metallicRoughnessTexture` (linear; G roughness, B metallic).
    pub metallic_roughness: Option<TextureRef>,
    /// `normalTexture` (linear, tangent space, `2c − 1`).
    pub normal: Option<TextureRef>,
    /// `occlusionTexture` (linear, R).
    pub occlusion: Option<TextureRef>,
    /// `emissiveTexture` (sRGB).
    pub emissive: Option<TextureRef>,
    /// `transmissionTexture` (linear, R).
    pub transmission: Option<TextureRef>,
}

impl PbrTextures {
    /// Whether any texture is set.
    pub fn any(&self) -> bool {
        self.iter().next().is_some()
    }

    /// Every texture set, with glTF's name for its slot.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &TextureRef)> {
        [
            ("baseColorTexture", &self.base_color),
            ("metallicRoughnessTexture", &self.metallic_roughness),
            ("normalTexture", &self.normal),
            ("occlusionTexture", &self.occlusion),
            ("emissiveTexture", &self.emissive),
            ("transmissionTexture", &self.transmission),
        ]
        .into_iter()
        .filter_map(|(name, t)| t.as_ref().map(|t| (name, t)))
    }
}

/// The inputs of the BRDF at one point, after textures: what [`PbrSample::brdf`] and the
/// image-based lighting take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrSample {
    /// Base colour, linear RGB.
    pub base_color: Vec3,
    /// Metalness.
    pub metallic: f32,
    /// Perceptual roughness.
    pub roughness: f32,
    /// Index of refraction of the dielectric part.
    pub ior: f32,
}

impl PbrSample {
    /// The factors of `m` alone (no texture).
    pub fn of(m: &Pbr) -> Self {
        PbrSample {
            base_color: m.base_color,
            metallic: m.metallic,
            roughness: m.roughness,
            ior: m.ior,
        }
    }

    /// The dielectric's `F0 = ((ior − 1)/(ior + 1))²` (`KHR_materials_ior`).
    #[inline]
    pub fn f0_dielectric(&self) -> f32 {
        let r = (self.ior - 1.0) / (self.ior + 1.0);
        r * r
    }

    /// `F0 = lerp(f0_dielectric, base, metallic)`.
    #[inline]
    pub fn f0(&self) -> Vec3 {
        Vec3::splat(self.f0_dielectric()).lerp(self.base_color, self.metallic)
    }

    /// The diffuse colour `c_diff = lerp(base, 0, metallic)`.
    #[inline]
    pub fn diffuse_color(&self) -> Vec3 {
        self.base_color * (1.0 - self.metallic)
    }

    /// GGX `α = roughness²`, floored so that a roughness of 0 stays a (very sharp) lobe
    /// for point lights rather than a division by zero.
    #[inline]
    pub fn alpha(&self) -> f32 {
        (self.roughness * self.roughness).max(MIN_ALPHA)
    }

    /// The BRDF times `n·l` for unit normal `n`, unit `v` toward the eye and unit `l`
    /// toward the light (zero when either is below the surface): glTF 2.0 Appendix B,
    /// split into its diffuse and specular parts `(f_diff · n·l, f_spec · n·l)`.
    #[inline]
    pub fn brdf_cos(&self, n: Vec3, v: Vec3, l: Vec3) -> (Vec3, Vec3) {
        let nol = n.dot(l);
        let nov = n.dot(v);
        if nol <= 0.0 || nov <= 0.0 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let h = (v + l).normalize_or_zero();
        let noh = n.dot(h).clamp(0.0, 1.0);
        let voh = v.dot(h).clamp(0.0, 1.0);
        let alpha = self.alpha();
        let f = fresnel_schlick(self.f0(), voh);
        let d = d_ggx(noh, alpha);
        let vis = v_smith(nov, nol, alpha);
        let spec = f * (d * vis * nol);
        let diff = (Vec3::ONE - f) * self.diffuse_color() * (nol / PI);
        (diff, spec)
    }

    /// [`PbrSample::brdf_cos`] summed: `f(v, l) · n·l`.
    #[inline]
    pub fn brdf(&self, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
        let (d, s) = self.brdf_cos(n, v, l);
        d + s
    }
}

/// The smallest GGX `α` the point-light BRDF uses (a roughness of about 0.045): below it
/// the highlight of a point light is narrower than a pixel and `D` overflows. Filament
/// clamps the same way (`MIN_ROUGHNESS`).
pub const MIN_ALPHA: f32 = 0.002;

/// Schlick's Fresnel `F0 + (1 − F0)(1 − cos)⁵` (glTF 2.0 Appendix B).
#[inline]
pub fn fresnel_schlick(f0: Vec3, cos: f32) -> Vec3 {
    let k = (1.0 - cos).clamp(0.0, 1.0);
    let k2 = k * k;
    f0 + (Vec3::ONE - f0) * (k2 * k2 * k)
}

/// The GGX distribution and the height-correlated Smith visibility of glTF 2.0 Appendix B,
/// defined once, where the environment's filtering defines them.
pub use envmap::ibl::ggx::{d_ggx, v_smith};

#[cfg(test)]
mod tests {
    use super::*;

    /// The f32 visibility agrees with the f64 one the exact references use.
    #[test]
    fn v_agrees_with_its_f64_form() {
        for &alpha in &[0.01f32, 0.1, 0.5, 1.0] {
            for k in 0..=20 {
                let c2 = ((k as f32 / 20.0) * 0.9 + 0.05) as f64;
                let v = v_smith(c2 as f32, 0.7, alpha);
                let w = envmap::ibl::ggx::v_smith_correlated(c2, 0.7, alpha as f64) as f32;
                assert!(
                    (v - w).abs() <= 1e-5 * w.max(1.0),
                    "V {c2} {alpha}: {v} vs {w}"
                );
            }
        }
    }

    /// A white Lambertian (roughness 1, no specular F0) reflects at most what it receives:
    /// the BRDF times cos integrates over the hemisphere to at most 1 (energy conservation,
    /// checked by quadrature).
    #[test]
    fn brdf_conserves_energy() {
        for &(metallic, roughness) in &[(0.0f32, 1.0f32), (1.0, 0.3), (1.0, 1.0), (0.0, 0.2)] {
            let s = PbrSample {
                base_color: Vec3::ONE,
                metallic,
                roughness,
                ior: 1.5,
            };
            let n = Vec3::Z;
            let v = Vec3::new(0.6, 0.0, 0.8);
            let (nt, np) = (256, 512);
            let mut sum = Vec3::ZERO;
            for i in 0..nt {
                let theta = (i as f32 + 0.5) / nt as f32 * PI / 2.0;
                for j in 0..np {
                    let phi = (j as f32 + 0.5) / np as f32 * 2.0 * PI;
                    let l = Vec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    );
                    let dw = theta.sin() * (PI / 2.0 / nt as f32) * (2.0 * PI / np as f32);
                    sum += s.brdf(n, v, l) * dw;
                }
            }
            assert!(sum.max_element() <= 1.01, "{metallic} {roughness}: {sum}");
            // And it is not nothing: even the roughest white metal keeps its single-scattering
            // albedo (about 0.4 at N·V = 0.8 for roughness 1).
            assert!(sum.min_element() >= 0.3, "{metallic} {roughness}: {sum}");
        }
    }

    #[test]
    fn f0_from_ior_and_metal_mix() {
        let mut s = PbrSample::of(&Pbr::default());
        assert!((s.f0_dielectric() - 0.04).abs() < 1e-7);
        s.base_color = Vec3::new(1.0, 0.5, 0.25);
        s.metallic = 1.0;
        assert_eq!(s.f0(), s.base_color);
        assert_eq!(s.diffuse_color(), Vec3::ZERO);
    }

    #[test]
    fn volume_attenuates_by_beer_lambert() {
        let v = Volume {
            thickness: 1.0,
            attenuation_color: Vec3::new(0.5, 1.0, 0.25),
            attenuation_distance: 2.0,
        };
        let t = v.transmittance(4.0);
        assert!((t - Vec3::new(0.25, 1.0, 0.0625)).abs().max_element() < 1e-6);
    }
}
