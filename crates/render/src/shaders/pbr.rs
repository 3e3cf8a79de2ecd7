//! glTF's metallic-roughness material, lit by the scene's lights and by the environment's
//! image-based lighting through the split-sum approximation (Karis 2013, "Real Shading in
//! Unreal Engine 4"), as Filament evaluates it (`evaluateIBL` in Filament's
//! `shading_lit.fs`/`light_indirect.fs`):
//!
//! - specular `Fr = (F0·A + B) · ec · prefiltered(R, lod)` with `R = reflect(−V, N)` turned
//!   toward `N` by `α²` (the lobe's dominant direction, as Filament does), the
//!   GGX-prefiltered chain read at `lod = roughness · (L − 1)` (the Khronos convention of
//!   `speculum ibl`, docs/ibl.md), `(A, B)` the DFG table at `(N·V, roughness)` and `ec` the
//!   multiple-scattering energy compensation `1 + F0 (1/(A + B) − 1)` (Fdez-Agüera 2019) when
//!   the material has it on;
//! - diffuse `Fd = c_diff · (1 − (F0·A + B)) · E(N)/π`, the irradiance from the order-2
//!   spherical harmonics of the environment (Ramamoorthi & Hanrahan 2001);
//! - every light through the BRDF of glTF 2.0 Appendix B ([`scene::PbrSample::brdf_cos`]),
//!   the specular part times `ec`;
//! - plus the emission.
//!
//! The chain is read where a GPU would read it, with one refinement: between levels 0 and 1
//! the unfiltered level 0 is replaced by the environment as the mirror material reads it,
//! filtered by the screen footprint (`textureGrad`), so a polished surface seen small does
//! not alias, and roughness 0 is the mirror material's lookup exactly.

use envmap::ibl::Ibl;
use envmap::ibl::dfg::{DfgRow, DfgTable, energy_compensation};
use envmap::ibl::sh::Sh9;
use envmap::lanes::Vec3x4;
use envmap::{CubeMap, Environment, Filter, Sampler};
use glam::{Mat3, Vec3, Vec3A, Vec4};
use raster::{ClipVertex, Fragment, Quad, Shader};
use scene::{Mesh, Pbr, PbrSample};

use super::{Lights, ModelUniforms, ViewUniforms};

/// An environment's image-based lighting as the shader reads it: the prefiltered chain as
/// one mipmapped cube map, the irradiance's SH, the DFG table, and the environment's
/// rotation and exposure.
pub struct ShaderIbl {
    /// The GGX-prefiltered chain, level `i` as mip level `i`.
    pub specular: CubeMap,
    /// `L − 1`: the level of roughness 1.
    pub max_lod: f32,
    /// The diffuse lighting `E/π` as order-2 SH.
    pub sh: Sh9,
    /// The split-sum table.
    pub dfg: DfgTable,
    /// World direction to the source's direction (the environment's rotation).
    pub source_from_world: Mat3,
    /// The environment's exposure scale `2^exposure`.
    pub scale: f32,
}

impl ShaderIbl {
    /// The shader's form of `ibl`, made from a source rotated by `source_from_world` and
    /// scaled by `scale` (the scene environment's rotation and exposure).
    pub fn new(ibl: &Ibl, source_from_world: Mat3, scale: f32) -> Self {
        ShaderIbl {
            specular: ibl.specular.to_cube(),
            max_lod: (ibl.specular.level_count() - 1) as f32,
            sh: ibl.sh,
            dfg: ibl.dfg.clone(),
            source_from_world,
            scale,
        }
    }
}

/// A `pbr` mesh (see the module documentation).
pub struct PbrShader<'a> {
    /// The mesh drawn.
    pub mesh: &'a Mesh,
    /// Its placement.
    pub model: ModelUniforms,
    /// The view.
    pub view: ViewUniforms,
    /// Lights in the coordinates of the world being drawn.
    pub lights: Lights,
    /// The material.
    pub material: &'a Pbr,
    /// The environment's lighting.
    pub ibl: &'a ShaderIbl,
    /// Maps directions of the world being drawn back to the environment's world (the
    /// transpose of the mirror transform).
    pub env_from_world: Mat3,
    /// The environment as the sky shows it (rotation and exposure applied): what a
    /// polished surface reflects.
    pub sky: &'a dyn Environment,
    /// Its filtering.
    pub sampler: Sampler,
    /// The DFG table at the material's roughness.
    pub dfg: DfgRow,
}

impl PbrShader<'_> {
    /// Shades four points (a quad's pixels) from their world positions and unit normals in
    /// lanes, the reflection vector's screen derivatives coming from the lanes' differences
    /// (fine derivatives, as GLSL's).
    #[inline(always)]
    fn shade4(&self, p: &Vec3x4, n: &Vec3x4) -> [Vec3A; 4] {
        let ibl = self.ibl;
        let m = self.material;
        let v = (Vec3x4::splat(self.view.eye) - *p).normalize_or(Vec3::ZERO);
        let nov = n.dot(v);
        // R = reflect(−V, N) = 2 (N·V) N − V, turned toward N as the lobe widens: the
        // dominant direction of the GGX lobe, `mix(R, N, α²)` (Filament's
        // `getSpecularDominantDirection`, after Lagarde & de Rousiers 2014, "Moving
        // Frostbite to PBR", §4.9.3): at α = 1 the cosine-weighted lobe is centred on N,
        // not R, which the chain's N = V = R filtering cannot know.
        let alpha = {
            let r = self.material.roughness.clamp(0.0, 1.0);
            r * r
        };
        let r = (n.scale(nov + nov) - v)
            .mix(
                Vec4::splat(1.0 - alpha * alpha),
                *n,
                Vec4::splat(alpha * alpha),
            )
            .normalize_or(Vec3::Z);
        let to_source = ibl.source_from_world * self.env_from_world;
        let r_src = r.transform(&to_source);
        let sample = PbrSample::of(m);
        let rough_lod = sample.roughness.clamp(0.0, 1.0) * ibl.max_lod;
        let prefiltered = self.specular4(&r, &r_src, rough_lod);
        let transmitted = (m.transmission > 0.0).then(|| self.transmission4(&v, n, &sample));
        let (pa, na, va, nova) = (p.to_array(), n.to_array(), v.to_array(), nov.to_array());
        let f0 = sample.f0();
        let c_diff = sample.diffuse_color();
        // A metal has no diffuse part to light (nor anything transmitted).
        let irradiance = if c_diff != Vec3::ZERO {
            ibl.sh
                .eval4(&n.transform(&to_source))
                .to_array()
                .map(|e| e.max(Vec3::ZERO))
        } else {
            [Vec3::ZERO; 4]
        };
        std::array::from_fn(|i| {
            let (n, v) = (na[i], va[i]);
            let nov = nova[i].max(1e-4);
            let (a, b) = self.dfg.lookup(nov);
            let e = f0 * a + Vec3::splat(b);
            let ec = if m.energy_compensation {
                energy_compensation(f0, a, b)
            } else {
                Vec3::ONE
            };
            let mut diffuse = c_diff * (Vec3::ONE - e) * irradiance[i];
            if let Some(t) = &transmitted {
                // KHR_materials_transmission: that share of the dielectric's diffuse part is
                // light from behind instead, through the surface (its Fresnel 1 − E).
                let through = (Vec3::ONE - e) * (1.0 - sample.metallic) * Vec3::from(t[i]);
                diffuse = diffuse.lerp(through, m.transmission);
            }
            let mut c = m.emissive + (e * ec * Vec3::from(prefiltered[i]) + diffuse) * ibl.scale;
            for light in self.lights.iter() {
                let (l, lc) = light.incident(pa[i]);
                let (fd, fs) = sample.brdf_cos(n, v, l);
                c += lc * (fd + fs * ec);
            }
            Vec3A::from(c)
        })
    }
}

impl PbrShader<'_> {
    /// The prefiltered radiance along the reflection vectors `r` (world) / `r_src` (the
    /// source's frame) at chain level `lod`, exposure applied. Level 0 of the chain is the
    /// unfiltered map, which a minified polished surface would alias in: there the lookup
    /// is the environment as the sky and the mirror material read it, filtered by the
    /// footprint (`textureGrad`), and blended linearly toward level 1 as `lod` goes from 0
    /// to 1, as trilinear filtering between the two levels would. So roughness 0 is the
    /// mirror material's lookup exactly.
    #[inline(always)]
    fn specular4(&self, r: &Vec3x4, r_src: &Vec3x4, lod: f32) -> [Vec3A; 4] {
        let ibl = self.ibl;
        let scale = Vec3A::splat(ibl.scale);
        if lod >= 1.0 {
            return ibl
                .specular
                .sample4_lod(r_src, Filter::Trilinear, Vec4::splat(lod))
                .map(|c| c * scale);
        }
        let d = r.transform(&self.env_from_world);
        let sharp = if self.sky.levels() > 1 {
            self.sky
                .sample4_grad(&d, &d.quad_ddx(), &d.quad_ddy(), self.sampler)
        } else {
            self.sky.sample4(&d)
        };
        if lod <= 0.0 {
            return sharp;
        }
        let blurred = ibl
            .specular
            .sample4_lod(r_src, Filter::Trilinear, Vec4::ONE);
        let t = Vec3A::splat(lod);
        std::array::from_fn(|i| sharp[i] + (blurred[i] * scale - sharp[i]) * t)
    }

    /// What a transmissive surface lets through from behind, before its Fresnel weight:
    /// the environment along `−V` for a thin surface (`KHR_materials_transmission` alone:
    /// no refraction), or along the ray refracted into the body
    /// (`refract(−V, N, 1/ior)`, the lecture's single interface, as the glass material) and
    /// attenuated over the volume's thickness (`KHR_materials_volume`, Beer–Lambert); tinted
    /// by the base colour and blurred by the roughness scaled as the glTF Sample Viewer
    /// does (`roughness · clamp(2 ior − 2, 0, 1)`), read from the specular chain.
    #[inline(never)]
    fn transmission4(&self, v: &Vec3x4, n: &Vec3x4, sample: &PbrSample) -> [Vec3A; 4] {
        let ibl = self.ibl;
        let m = self.material;
        let to_source = ibl.source_from_world * self.env_from_world;
        let (va, na) = (v.to_array(), n.to_array());
        let dirs: [Vec3; 4] = std::array::from_fn(|i| match &m.volume {
            None => -va[i],
            Some(_) => scene::optics::refract(-va[i], na[i], 1.0 / sample.ior)
                .unwrap_or(-va[i])
                .normalize_or_zero(),
        });
        let d = Vec3x4::from_array(dirs).transform(&to_source);
        let rough = sample.roughness * (2.0 * sample.ior - 2.0).clamp(0.0, 1.0);
        let lod = Vec4::splat(rough.clamp(0.0, 1.0) * ibl.max_lod);
        let seen = ibl.specular.sample4_lod(&d, Filter::Trilinear, lod);
        let tint = sample.base_color
            * m.volume
                .as_ref()
                .map_or(Vec3::ONE, |vol| vol.transmittance(vol.thickness));
        let tint = Vec3A::from(tint);
        seen.map(|c| c * tint)
    }
}

impl Shader for PbrShader<'_> {
    /// World position and world normal.
    type Varyings = (Vec3, Vec3);

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<Self::Varyings> {
        let p = self.mesh.positions[i as usize];
        let n = self.mesh.normals[i as usize];
        let world = self.model.model.transform_point3(p);
        ClipVertex {
            position: self.view.view_proj * world.extend(1.0),
            varyings: (world, self.model.normal * n),
        }
    }

    /// One pixel: the quad of it and its neighbours one derivative away, shaded as the
    /// rasterizer's quads are, lane 0 kept.
    fn fragment(&self, f: &Fragment<Self::Varyings>) -> Option<Vec4> {
        let (p, n) = f.varyings;
        let (dp, dn) = (f.ddx, f.ddy);
        let ps = Vec3x4::from_array([p, p + dp.0, p + dn.0, p + dp.0 + dn.0]);
        let ns = Vec3x4::from_array([n, n + dp.1, n + dn.1, n + dp.1 + dn.1]);
        Some(self.shade4(&ps, &ns.normalize_or(Vec3::ZERO))[0].extend(1.0))
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        let w = &quad.weights;
        let p = Vec3x4::interpolate(w.base.0, w.d1.0, w.w1, w.d2.0, w.w2);
        let n = Vec3x4::interpolate(w.base.1, w.d1.1, w.w1, w.d2.1, w.w2).normalize_or(Vec3::ZERO);
        let c = self.shade4(&p, &n);
        for (slot, c) in out.iter_mut().zip(c) {
            *slot = c.extend(1.0);
        }
        quad.mask
    }
}
