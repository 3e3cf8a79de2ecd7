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
//! - diffuse `Fd = c_diff · (1 − (F0·A + B)) · E(N)/π`, the irradiance from the exact
//!   cosine-convolved cube of `speculum ibl` (its order-2 spherical harmonics ring on an HDRI
//!   of small bright lamps, Filament's choice; the cube does not);
//! - every light through the BRDF of glTF 2.0 Appendix B ([`scene::PbrSample::brdf_cos`]),
//!   the specular part times `ec`;
//! - plus the emission.
//!
//! The chain is read where a GPU would read it, with one refinement: between levels 0 and 1
//! the unfiltered level 0 is replaced by the environment as the mirror material reads it,
//! filtered by the screen footprint (`textureGrad`), so a polished surface seen small does
//! not alias, and roughness 0 is the mirror material's lookup exactly.

use envmap::ibl::Ibl;
use envmap::ibl::dfg::{DfgRow, DfgTable, energy_compensation4};
use envmap::lanes::Vec3x4;
use envmap::{CubeMap, Environment, Filter, Sampler};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
use raster::{ClipVertex, Fragment, Quad, Shader};
use scene::pbr_textured::PbrPoint;
use scene::texture::TexCoords4;
use scene::{Mesh, Pbr};

use super::{Lights, ModelUniforms, ViewUniforms};
use crate::probes::{LocalMap, Weights4, blend4, points_back4};
use crate::shadows::ShadowLookup;

/// An environment's image-based lighting as the shader reads it: the prefiltered chain as
/// one mipmapped cube map, the irradiance's SH, the DFG table, and the environment's
/// rotation and exposure.
pub struct ShaderIbl {
    /// The GGX-prefiltered chain, level `i` as mip level `i`.
    pub specular: CubeMap,
    /// `L − 1`: the level of roughness 1.
    pub max_lod: f32,
    /// The diffuse lighting `E/π`, the exact cosine convolution on a small cube (order-2
    /// SH ring on an HDRI with small bright lamps: 4× too bright on faces turned away from
    /// them, black on others).
    pub irradiance: CubeMap,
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
            irradiance: ibl.irradiance.clone(),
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
    /// The lights' shadow maps, when shadows are on: they scale the lights' direct terms
    /// only (the image-based lighting is the environment's, unshadowed).
    pub shadows: Option<ShadowLookup<'a>>,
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
    /// The DFG table at the material's roughness factor (for untextured materials).
    pub dfg: DfgRow,
    /// A quad's four material points when the material reads no texture (each
    /// `material.sample_at` of any coordinates): made once for the draw, and read in place,
    /// not copied for every quad.
    pub untextured: [PbrPoint; 4],
    /// −1 when the model matrix reflects (the tangent frame's handedness flips), else 1.
    pub handedness: f32,
    /// Reflection probes blended with the environment's lighting by their weights at each
    /// point: each one's prefiltered chain along the dominant direction corrected through
    /// its proxy, its irradiance along the normal (uncorrected: the cosine lobe is wide).
    pub probes: &'a [std::sync::Arc<LocalMap>],
    /// Maps points of the world being drawn back to the environment's world.
    pub env_from_world_point: Mat4,
}

/// One quad's texture coordinates and tangents, when the material has textures.
pub(crate) struct Textured {
    coords: TexCoords4,
    tangents: [Vec4; 4],
}

impl Textured {
    /// From the four pixels' varyings (uv sets in `xy`/`zw`, the world tangent): the
    /// coordinates and their fine derivatives along the quad's rows and columns.
    #[inline(always)]
    fn of(uv: [Vec4; 4], tangents: [Vec4; 4]) -> Self {
        let lanes = |f: fn(Vec4) -> f32| Vec4::from_array(uv.map(f));
        let ddx = |a: Vec4| {
            let d0 = a.y - a.x;
            let d1 = a.w - a.z;
            Vec4::new(d0, d0, d1, d1)
        };
        let ddy = |a: Vec4| {
            let d0 = a.z - a.x;
            let d1 = a.w - a.y;
            Vec4::new(d0, d1, d0, d1)
        };
        let (u0, v0, u1, v1) = (
            lanes(|t| t.x),
            lanes(|t| t.y),
            lanes(|t| t.z),
            lanes(|t| t.w),
        );
        Textured {
            coords: TexCoords4 {
                u: [u0, u1],
                v: [v0, v1],
                dudx: [ddx(u0), ddx(u1)],
                dvdx: [ddx(v0), ddx(v1)],
                dudy: [ddy(u0), ddy(u1)],
                dvdy: [ddy(v0), ddy(v1)],
            },
            tangents,
        }
    }
}

impl PbrShader<'_> {
    /// Shades four points (a quad's pixels) from their world positions and unit normals in
    /// lanes, the reflection vector's screen derivatives coming from the lanes' differences
    /// (fine derivatives, as GLSL's); `textured` carries the quad's texture coordinates
    /// when the material reads textures.
    #[inline(always)]
    fn shade4(&self, p: &Vec3x4, n: &Vec3x4, textured: Option<&Textured>) -> [Vec3A; 4] {
        let ibl = self.ibl;
        let m = self.material;
        // The material at each pixel: its factors, or its textures at the quad's coordinates.
        let read;
        let (points, n) = match textured {
            None => (&self.untextured, *n),
            Some(t) => {
                read = m.sample_at4(&t.coords);
                let shading = m.shading_normal4(n.to_array(), t.tangents, &t.coords);
                (&read, Vec3x4::from_array(shading))
            }
        };
        let n = &n;
        let lanes_of = PointLanes {
            points,
            uniform: textured.is_none(),
        };
        let v = (Vec3x4::splat(self.view.eye) - *p).normalize_or(Vec3::ZERO);
        let nov = n.dot(v);
        let rough = lanes_of.scalar(|q| q.sample.roughness.clamp(0.0, 1.0));
        // R = reflect(−V, N) = 2 (N·V) N − V, turned toward N as the lobe widens: the
        // dominant direction of the GGX lobe, `mix(R, N, α²)` (Filament's
        // `getSpecularDominantDirection`, after Lagarde & de Rousiers 2014, "Moving
        // Frostbite to PBR", §4.9.3): at α = 1 the cosine-weighted lobe is centred on N,
        // not R, which the chain's N = V = R filtering cannot know.
        let alpha = rough * rough;
        let toward_n = alpha * alpha;
        let r = (n.scale(nov + nov) - v)
            .mix(Vec4::ONE - toward_n, *n, toward_n)
            .normalize_or(Vec3::Z);
        let to_source = ibl.source_from_world * self.env_from_world;
        let r_src = r.transform(&to_source);
        let local = (!self.probes.is_empty()).then(|| {
            let points = points_back4(&self.env_from_world_point, p);
            (points, Weights4::new(self.probes, &points))
        });
        let env_specular = || {
            let d = r.transform(&self.env_from_world);
            split_sum4(
                &ibl.specular,
                &r_src,
                ibl.scale,
                self.sky,
                &d,
                rough * ibl.max_lod,
                self.sampler,
            )
        };
        let prefiltered = match &local {
            None => env_specular(),
            Some((points, weights)) => blend4(
                self.probes,
                weights,
                points,
                &r.transform(&self.env_from_world),
                true,
                |map, d| probe_specular4(map, d, rough, self.sampler),
                |_| env_specular(),
            ),
        };
        let transmits = lanes_of.any(|q| q.transmission > 0.0);
        let transmitted = transmits.then(|| self.transmission4(&v, n, points));
        // Only the lights read the points one by one.
        let (pa, na, va) = if self.lights.is_empty() {
            ([Vec3::ZERO; 4], [Vec3::ZERO; 4], [Vec3::ZERO; 4])
        } else {
            (p.to_array(), n.to_array(), v.to_array())
        };
        // A metal has no diffuse part to light (nor anything transmitted).
        let diffuse_lit = lanes_of.any(|q| q.sample.diffuse_color() != Vec3::ZERO);
        let env_irradiance = || {
            let scale = Vec3A::splat(ibl.scale);
            ibl.irradiance
                .sample4(&n.transform(&to_source))
                .map(|c| c * scale)
        };
        let irradiance = match &local {
            _ if !diffuse_lit => [Vec3A::ZERO; 4],
            None => env_irradiance(),
            Some((points, weights)) => blend4(
                self.probes,
                weights,
                points,
                &n.transform(&self.env_from_world),
                false,
                |map, d| match &map.ibl {
                    Some(pibl) => pibl.irradiance.sample4(d),
                    None => map
                        .cube
                        .sample4_lod(d, Filter::Trilinear, Vec4::splat(99.0)),
                },
                |_| env_irradiance(),
            ),
        };
        // Each light's shadow at the four points, where it shines on them.
        let shadowed: Vec<Option<[f32; 4]>> = match &self.shadows {
            None => Vec::new(),
            Some(s) => (0..self.lights.len())
                .map(|index| {
                    s.casts(index).then(|| {
                        let mut lit = 0u8;
                        for (i, (p, n)) in pa.iter().zip(&na).enumerate() {
                            let (l, _) = self.lights[index].incident(*p);
                            if n.dot(l) > 0.0 {
                                lit |= 1 << i;
                            }
                        }
                        s.visibility4(index, p, na[0], lit)
                    })
                })
                .collect(),
        };
        // The split sum's weights in lanes (each the scalar formula's operations in the same
        // order, so the same values): `E = F0·A + B`, the energy compensation, the diffuse
        // part `c_diff (1 − E) E(N)/π`.
        let nov = nov.max(Vec4::splat(1e-4));
        let (a, b) = match textured {
            None => self.dfg.lookup4(nov),
            Some(_) => {
                let nova = nov.to_array();
                let dfg: [(f32, f32); 4] =
                    std::array::from_fn(|i| ibl.dfg.lookup(nova[i], points[i].sample.roughness));
                (
                    Vec4::from_array(dfg.map(|d| d.0)),
                    Vec4::from_array(dfg.map(|d| d.1)),
                )
            }
        };
        let lanes = |v: Vec4| Vec3x4 { x: v, y: v, z: v };
        let f0 = lanes_of.vector(|q| q.sample.f0());
        let e = f0.scale(a) + lanes(b);
        let ec = if m.energy_compensation {
            energy_compensation4(f0, a, b)
        } else {
            lanes(Vec4::ONE)
        };
        let diffuse_color = lanes_of.vector(|q| q.sample.diffuse_color());
        let mut diffuse = diffuse_color * (lanes(Vec4::ONE) - e) * Vec3x4::from_lanes(irradiance);
        if let Some(t) = &transmitted {
            // KHR_materials_transmission: that share of the dielectric's diffuse part is light
            // from behind instead, through the surface (its Fresnel 1 − E).
            let (e, d) = (e.to_array(), diffuse.to_array());
            diffuse = Vec3x4::from_array(std::array::from_fn(|i| {
                let q = &points[i];
                let through = (Vec3::ONE - e[i]) * (1.0 - q.sample.metallic) * Vec3::from(t[i]);
                d[i].lerp(through, q.transmission)
            }));
        }
        // Occlusion darkens the environment's light, not the lights' (glTF 2.0 §3.9.3).
        let occlusion = lanes_of.scalar(|q| q.occlusion);
        let emissive = lanes_of.vector(|q| q.emissive);
        let prefiltered = Vec3x4::from_lanes(prefiltered);
        let c = emissive + (e * ec * prefiltered + diffuse).scale(occlusion);
        if self.lights.is_empty() {
            return c.to_lanes();
        }
        let (c, ec) = (c.to_array(), ec.to_array());
        std::array::from_fn(|i| {
            let sample = &points[i].sample;
            let mut c = c[i];
            for (index, light) in self.lights.iter().enumerate() {
                let (l, lc) = light.incident(pa[i]);
                let (fd, fs) = sample.brdf_cos(na[i], va[i], l);
                let lc = match shadowed.get(index) {
                    Some(Some(v)) => lc * v[i],
                    _ => lc,
                };
                c += lc * (fd + fs * ec[i]);
            }
            Vec3A::from(c)
        })
    }
}

/// A quad's four material points read into lanes: an untextured material's four points are
/// one point, so each value is one broadcast (the same lanes as the four copies would make).
struct PointLanes<'a> {
    points: &'a [PbrPoint; 4],
    uniform: bool,
}

impl PointLanes<'_> {
    /// `f` of each point in lanes: `splat` of the one value, or `gather` of the four.
    #[inline(always)]
    fn lanes<T, L>(
        &self,
        f: impl Fn(&PbrPoint) -> T,
        splat: impl Fn(T) -> L,
        gather: impl Fn([T; 4]) -> L,
    ) -> L {
        if self.uniform {
            splat(f(&self.points[0]))
        } else {
            gather(self.points.each_ref().map(f))
        }
    }

    #[inline(always)]
    fn vector(&self, f: impl Fn(&PbrPoint) -> Vec3) -> Vec3x4 {
        self.lanes(f, Vec3x4::splat, Vec3x4::from_array)
    }

    #[inline(always)]
    fn scalar(&self, f: impl Fn(&PbrPoint) -> f32) -> Vec4 {
        self.lanes(f, Vec4::splat, Vec4::from_array)
    }

    #[inline(always)]
    fn any(&self, f: impl Fn(&PbrPoint) -> bool) -> bool {
        if self.uniform {
            f(&self.points[0])
        } else {
            self.points.iter().any(f)
        }
    }
}

/// The prefiltered radiance of a split sum at chain level `lod`, `scale` applied: the chain
/// along `chain_dir`, and below level 1 the unfiltered map `sharp` along `sharp_dir`. Level 0
/// of the chain is the unfiltered map, which a minified polished surface would alias in:
/// there the lookup is the map as the sky and the mirror material read it, filtered by the
/// footprint (`textureGrad`), and blended linearly toward level 1 as `lod` goes from 0 to 1,
/// as trilinear filtering between the two levels would. So roughness 0 is the mirror
/// material's lookup exactly.
#[inline(always)]
fn split_sum4(
    chain: &CubeMap,
    chain_dir: &Vec3x4,
    scale: f32,
    sharp: &dyn Environment,
    sharp_dir: &Vec3x4,
    lod: Vec4,
    sampler: Sampler,
) -> [Vec3A; 4] {
    let scale = Vec3A::splat(scale);
    let filtered = chain
        .sample4_lod(chain_dir, Filter::Trilinear, lod.max(Vec4::ONE))
        .map(|c| c * scale);
    if lod.cmpge(Vec4::ONE).all() {
        return filtered;
    }
    let d = sharp_dir;
    let sharp = if sharp.levels() > 1 {
        sharp.sample4_grad(d, &d.quad_ddx(), &d.quad_ddy(), sampler)
    } else {
        sharp.sample4(d)
    };
    let t = lod.to_array();
    std::array::from_fn(|i| {
        if t[i] >= 1.0 {
            filtered[i]
        } else if t[i] <= 0.0 {
            sharp[i]
        } else {
            sharp[i] + (filtered[i] - sharp[i]) * t[i]
        }
    })
}

/// A probe's split-sum specular along the corrected directions `d` at roughness `rough`:
/// its chain, and its capture itself below level 1 ([`split_sum4`]). A probe without a chain
/// (none is made unless a `pbr` material uses it) reads its capture's mip levels instead.
#[inline(always)]
fn probe_specular4(map: &LocalMap, d: &Vec3x4, rough: Vec4, sampler: Sampler) -> [Vec3A; 4] {
    match &map.ibl {
        Some(ibl) => split_sum4(
            &ibl.specular,
            d,
            1.0,
            &map.cube,
            d,
            rough * ibl.max_lod,
            sampler,
        ),
        None => {
            let top = (map.cube.levels() - 1) as f32;
            map.cube.sample4_lod(d, Filter::Trilinear, rough * top)
        }
    }
}

impl PbrShader<'_> {
    /// What a transmissive surface lets through from behind, before its Fresnel weight:
    /// the environment along `−V` for a thin surface (`KHR_materials_transmission` alone:
    /// no refraction), or along the ray refracted into the body
    /// (`refract(−V, N, 1/ior)`, the lecture's single interface, as the glass material) and
    /// attenuated over the volume's thickness (`KHR_materials_volume`, Beer–Lambert); tinted
    /// by the base colour and blurred by the roughness scaled as the glTF Sample Viewer
    /// does (`roughness · clamp(2 ior − 2, 0, 1)`), read from the specular chain.
    #[inline(never)]
    fn transmission4(&self, v: &Vec3x4, n: &Vec3x4, points: &[PbrPoint; 4]) -> [Vec3A; 4] {
        let ibl = self.ibl;
        let m = self.material;
        let to_source = ibl.source_from_world * self.env_from_world;
        let (va, na) = (v.to_array(), n.to_array());
        let dirs: [Vec3; 4] = std::array::from_fn(|i| match &m.volume {
            None => -va[i],
            Some(_) => scene::optics::refract(-va[i], na[i], 1.0 / points[i].sample.ior)
                .unwrap_or(-va[i])
                .normalize_or_zero(),
        });
        let d = Vec3x4::from_array(dirs).transform(&to_source);
        let lod = Vec4::from_array(points.map(|q| {
            let rough = q.sample.roughness * (2.0 * q.sample.ior - 2.0).clamp(0.0, 1.0);
            rough.clamp(0.0, 1.0) * ibl.max_lod
        }));
        let seen = ibl.specular.sample4_lod(&d, Filter::Trilinear, lod);
        let absorbed = m
            .volume
            .as_ref()
            .map_or(Vec3::ONE, |vol| vol.transmittance(vol.thickness));
        std::array::from_fn(|i| seen[i] * Vec3A::from(points[i].sample.base_color * absorbed))
    }
}

impl Shader for PbrShader<'_> {
    /// World position, world normal, the two uv sets (`xy`, `zw`) and the world tangent
    /// (`w` the handedness).
    type Varyings = (Vec3, Vec3, Vec4, Vec4);

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<Self::Varyings> {
        let k = i as usize;
        let mesh = self.mesh;
        let p = mesh.positions[k];
        let n = mesh.normals[k];
        let world = self.model.model.transform_point3(p);
        let uv0 = mesh.uvs.as_ref().map_or(Vec2::ZERO, |u| u[k]);
        let uv1 = mesh.uvs1.as_ref().map_or(uv0, |u| u[k]);
        let tangent = mesh.tangents.as_ref().map_or(Vec4::ZERO, |t| {
            let t = t[k];
            // The tangent follows the surface (the model matrix, not the normals'); a
            // reflection in the model (a mirror's world) flips the frame's handedness.
            let dir = glam::Mat3::from_mat4(self.model.model) * t.truncate();
            dir.extend(t.w * self.handedness)
        });
        ClipVertex {
            position: self.view.view_proj * world.extend(1.0),
            varyings: (
                world,
                self.model.normal * n,
                Vec4::new(uv0.x, uv0.y, uv1.x, uv1.y),
                tangent,
            ),
        }
    }

    /// One pixel: the quad of it and its neighbours one derivative away, shaded as the
    /// rasterizer's quads are, lane 0 kept.
    fn fragment(&self, f: &Fragment<Self::Varyings>) -> Option<Vec4> {
        let (p, n, uv, t) = f.varyings;
        let (dx, dy) = (f.ddx, f.ddy);
        let ps = Vec3x4::from_array([p, p + dx.0, p + dy.0, p + dx.0 + dy.0]);
        let ns = Vec3x4::from_array([n, n + dx.1, n + dy.1, n + dx.1 + dy.1]);
        let textured = self.material.textures.any().then(|| {
            Textured::of(
                [uv, uv + dx.2, uv + dy.2, uv + dx.2 + dy.2],
                [t, t + dx.3, t + dy.3, t + dx.3 + dy.3],
            )
        });
        Some(self.shade4(&ps, &ns.normalize_or(Vec3::ZERO), textured.as_ref())[0].extend(1.0))
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        let w = &quad.weights;
        let p = Vec3x4::interpolate(w.base.0, w.d1.0, w.w1, w.d2.0, w.w2);
        let n = Vec3x4::interpolate(w.base.1, w.d1.1, w.w1, w.d2.1, w.w2).normalize_or(Vec3::ZERO);
        let textured = self.material.textures.any().then(|| {
            let v = quad.varyings();
            Textured::of(v.map(|v| v.2), v.map(|v| v.3))
        });
        let c = self.shade4(&p, &n, textured.as_ref());
        for (slot, c) in out.iter_mut().zip(c) {
            *slot = c.extend(1.0);
        }
        quad.mask
    }
}
