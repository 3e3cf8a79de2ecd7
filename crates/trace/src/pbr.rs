//! Physically based surfaces (`scene::Pbr`) by Monte Carlo: the reference the rasterizer's
//! split-sum image-based lighting is measured against (docs/trace.md, "Physically based
//! surfaces").
//!
//! At each hit the estimator adds, to the emission and the scene's lights (shadow rays
//! when shadows are on), one estimate of the light reflected from every other direction:
//! the environment and, where the sampled ray meets the scene, the other objects (the path
//! continues, up to the trace depth; beyond it the environment without occlusion). Two
//! strategies are drawn and combined by multiple importance sampling with Veach's power
//! heuristic (β = 2):
//! - the BSDF: a mixture of the GGX visible normals (Heitz 2018) for the specular lobe and
//!   the cosine lobe for the diffuse one, chosen by their estimated weights;
//! - the environment: a piecewise-constant distribution over its luminance
//!   ([`crate::envlight`]), with a shadow ray.
//!
//! The BRDF is glTF 2.0 Appendix B as `scene::PbrSample::brdf_cos` evaluates it. With
//! `energy_compensation` the specular lobe is scaled by Filament's `1 + F0 (1/E − 1)`
//! (Fdez-Agüera 2019), `E(μ, roughness)` the lobe's single-scattering albedo at `F = 1`
//! tabulated here ([`specular_albedo`]) by the tracer's own quadrature, not envmap's DFG
//! table: the material as defined, so that a comparison measures the split sum and the
//! prefiltering, not the compensation.
//!
//! Transmission (`KHR_materials_transmission`): a share `transmission` of the diffuse part
//! goes through instead, `(1 − F(n·v)) · c_diff · transmission` of the radiance behind,
//! along the straight ray (thin walls: a rough transmission is approximated by the straight
//! ray). With `KHR_materials_volume` the body refracts as glass does, in through the
//! surface by the index, out through its back faces with Fresnel (Schlick) and total
//! internal reflection, attenuated by `Volume::transmittance` over the distance inside.

use std::f32::consts::PI;
use std::sync::OnceLock;

use glam::{Vec2, Vec3};
use scene::pbr_textured::PbrPoint;
use scene::texture::TexCoords;
use scene::{Pbr, PbrSample, optics};

use crate::ray::Ray;
use crate::sampling::{Rng, g1_ggx, pdf_vndf_l, power_heuristic, sample_cosine, sample_vndf};
use crate::shade::{Integrator, PathState, interface, keep_above, spawn};
use crate::world::SurfaceHit;

/// Which strategies reach the environment from a physically based surface
/// ([`crate::TraceOptions::pbr_sampling`]). All three estimate the same image; they differ
/// in noise (the tests measure it). Whatever the choice, a BSDF-sampled ray that meets an
/// object carries its radiance, which no environment sample can.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PbrSampling {
    /// Both, combined by multiple importance sampling (the power heuristic).
    #[default]
    Mis,
    /// BSDF samples alone (the visible normals and the cosine lobe).
    Bsdf,
    /// Environment samples alone (the luminance distribution, with shadow rays).
    Environment,
}

/// Edge of the table of [`specular_albedo`]: `nov` and roughness at `i / (N − 1)`.
const ALBEDO_SIZE: usize = 32;
/// Visible-normal samples per table entry.
const ALBEDO_SAMPLES: u32 = 2048;

/// The single-scattering directional albedo at `F = 1` of the GGX specular lobe,
/// `E(μ) = ∫ D G2 / (4 (n·v)(n·l)) (n·l) dl`, for `μ = n·v` and perceptual `roughness`
/// (`α = roughness²`, floored as `PbrSample::alpha`), bilinear in a 32 × 32 table that the
/// tracer computes once by [`integrate_albedo`] (2048 samples per entry).
pub fn specular_albedo(nov: f32, roughness: f32) -> f32 {
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let n = ALBEDO_SIZE;
        (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                let mu = (i as f32 / (n - 1) as f32).max(1e-3);
                let r = j as f32 / (n - 1) as f32;
                integrate_albedo(mu, alpha_of(r), ALBEDO_SAMPLES)
            })
            .collect()
    });
    let n = ALBEDO_SIZE;
    let x = nov.clamp(0.0, 1.0) * (n - 1) as f32;
    let y = roughness.clamp(0.0, 1.0) * (n - 1) as f32;
    let (i, j) = ((x as usize).min(n - 2), (y as usize).min(n - 2));
    let (fx, fy) = (x - i as f32, y - j as f32);
    let at = |i: usize, j: usize| table[j * n + i];
    let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
    let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// `α` of a perceptual roughness, as the BRDF floors it (`scene::PbrSample::alpha`).
fn alpha_of(roughness: f32) -> f32 {
    (roughness * roughness).max(scene::pbr::MIN_ALPHA)
}

/// `E(μ)` of [`specular_albedo`] by `samples` stratified visible-normal samples (Heitz
/// 2018): each reflection `l` above the surface contributes `f (n·l) / pdf(l) =
/// G2(v, l) / G1(v)`, the height-correlated `G2 = 4 V (n·v)(n·l)` of Appendix B.
pub fn integrate_albedo(nov: f32, alpha: f32, samples: u32) -> f32 {
    let n = Vec3::Z;
    let v = Vec3::new((1.0 - nov * nov).max(0.0).sqrt(), 0.0, nov);
    let g1 = g1_ggx(nov, alpha);
    let mut sum = 0.0f64;
    for k in 0..samples {
        // Hammersley points: k/N and the base-2 radical inverse of k.
        let u1 = (k as f32 + 0.5) / samples as f32;
        let u2 = (k.reverse_bits() as f64 / 4_294_967_296.0) as f32;
        let h = sample_vndf(n, v, alpha, u1, u2);
        let l = 2.0 * v.dot(h) * h - v;
        if l.z > 0.0 {
            let g2 = 4.0 * scene::pbr::v_smith(nov, l.z, alpha) * nov * l.z;
            sum += (g2 / g1) as f64;
        }
    }
    (sum / samples as f64) as f32
}

/// Where a hit reads its textures: both uv sets, at their finest level (a ray has no
/// screen footprint: the pixel's samples average instead).
fn coords_at(hit: &SurfaceHit) -> TexCoords {
    let uv = hit.uv.unwrap_or(Vec2::ZERO);
    TexCoords {
        uv: [uv, hit.uv1.unwrap_or(uv)],
        ..TexCoords::default()
    }
}

/// The material at a hit, its textures read at [`coords_at`]. Occlusion is left out: the
/// tracer finds what occludes.
fn material_at(m: &Pbr, tc: &TexCoords) -> PbrPoint {
    if !m.textures.any() {
        return m.sample_at(&TexCoords::default());
    }
    m.sample_at(tc)
}

/// The interpolated normal at a hit, bent by the material's normal map where it has one
/// and the mesh has tangents (the rasterizer's [`Pbr::shading_normal`], at the finest
/// level).
fn mapped_normal(m: &Pbr, hit: &SurfaceHit, tc: &TexCoords) -> Vec3 {
    match hit.tangent {
        Some(t) if m.textures.normal.is_some() => m.shading_normal(hit.shading_normal, t, tc),
        _ => hit.shading_normal,
    }
}

/// The lobes at one shading point, for evaluation and sampling.
struct Lobes {
    mat: PbrSample,
    alpha: f32,
    /// The specular lobe's factor: the energy compensation, or 1.
    comp: Vec3,
    /// The share of the diffuse part that is transmitted instead.
    transmission: f32,
    /// The probability of sampling the specular lobe (else the cosine lobe).
    p_spec: f32,
}

impl Lobes {
    fn new(m: &Pbr, mat: PbrSample, transmission: f32, nov: f32) -> Lobes {
        let f0 = mat.f0();
        let comp = if m.energy_compensation {
            let e = specular_albedo(nov, mat.roughness).max(1e-3);
            Vec3::ONE + f0 * (1.0 / e - 1.0)
        } else {
            Vec3::ONE
        };
        let transmission = transmission.clamp(0.0, 1.0);
        let f = scene::pbr::fresnel_schlick(f0, nov);
        let ws = (f * comp).element_sum();
        let wd = ((Vec3::ONE - f) * mat.diffuse_color()).element_sum() * (1.0 - transmission);
        // A floor keeps sharp reflections on a mostly diffuse dielectric sampled often.
        let p_spec = if wd > 0.0 {
            (ws / (ws + wd)).clamp(0.2, 1.0)
        } else {
            1.0
        };
        Lobes {
            alpha: mat.alpha(),
            mat,
            comp,
            transmission,
            p_spec,
        }
    }

    /// `f(v, l) · n·l`.
    fn eval(&self, n: Vec3, v: Vec3, l: Vec3) -> Vec3 {
        let (d, s) = self.mat.brdf_cos(n, v, l);
        d * (1.0 - self.transmission) + s * self.comp
    }

    /// The mixture's density of `l`.
    fn pdf(&self, n: Vec3, v: Vec3, l: Vec3) -> f32 {
        let spec = if self.p_spec > 0.0 {
            pdf_vndf_l(n, v, l, self.alpha)
        } else {
            0.0
        };
        let diff = n.dot(l).max(0.0) / PI;
        self.p_spec * spec + (1.0 - self.p_spec) * diff
    }

    /// A direction from the mixture (three numbers drawn whatever the branch), `None`
    /// when the reflection about the sampled normal goes below the surface.
    fn sample(&self, n: Vec3, v: Vec3, rng: &mut Rng) -> Option<Vec3> {
        let (u0, u1, u2) = (rng.next_f32(), rng.next_f32(), rng.next_f32());
        if u0 < self.p_spec {
            let h = sample_vndf(n, v, self.alpha, u1, u2);
            let l = 2.0 * v.dot(h) * h - v;
            (l.dot(n) > 0.0).then(|| l.normalize_or(n))
        } else {
            Some(sample_cosine(n, u1, u2))
        }
    }
}

impl Integrator<'_> {
    /// The radiance leaving a physically based surface toward where `ray` came from.
    pub(crate) fn pbr(
        &self,
        ray: &Ray,
        hit: &SurfaceHit,
        m: &Pbr,
        s: PathState,
        rng: &mut Rng,
        rays: &mut u64,
    ) -> Vec3 {
        if !hit.front
            && let Some(volume) = &m.volume
        {
            return self.volume_exit(ray, hit, m, volume, s, rng, rays);
        }
        let d = ray.dir;
        let v = -d;
        let p = hit.point;
        // The side the ray arrived on: a two-sided (transmissive) surface seen from behind
        // is a thin wall shaded from that side.
        let tc = coords_at(hit);
        let mapped = mapped_normal(m, hit, &tc);
        let (ng, sn) = if hit.front {
            (hit.geometric_normal, mapped)
        } else {
            (-hit.geometric_normal, -mapped)
        };
        // A smooth normal turned away from the viewer (near silhouettes) gives way to the
        // face's.
        let n = if sn.dot(v) > 0.0 { sn } else { ng };
        let point = material_at(m, &tc);
        let mut out = point.emissive;
        let nov = n.dot(v);
        if nov <= 0.0 {
            return out;
        }
        let mat = point.sample;
        let lobes = Lobes::new(m, mat, point.transmission, nov);

        for light in &self.scene.lights {
            let (l, c) = light.incident(p);
            if n.dot(l) <= 0.0 || ng.dot(l) <= 0.0 {
                continue;
            }
            if self.shadows {
                let shadow = spawn(p, ng, l).with_range(0.0, light.distance(p));
                *rays += 1;
                if self.scene.occluded(&shadow) {
                    continue;
                }
            }
            out += c * lobes.eval(n, v, l);
        }

        let next = PathState {
            depth: s.depth + 1,
            camera: false,
            ..s
        };
        // Past the trace depth the sampled rays see the environment, unoccluded.
        let beyond = next.depth > self.max_depth;
        let sampling = if self.env_light.is_some() {
            self.pbr_sampling
        } else {
            PbrSampling::Bsdf
        };

        // The environment's sample.
        if let (Some(dist), PbrSampling::Mis | PbrSampling::Environment) =
            (self.env_light, sampling)
        {
            let (l, pdf_e) = dist.sample(rng.next_f32(), rng.next_f32());
            if pdf_e > 0.0 && ng.dot(l) > 0.0 {
                let f = lobes.eval(n, v, l);
                if f.max_element() > 0.0 {
                    let visible = beyond || {
                        *rays += 1;
                        !self.scene.occluded(&spawn(p, ng, l))
                    };
                    if visible {
                        let w = match sampling {
                            PbrSampling::Mis => power_heuristic(pdf_e, lobes.pdf(n, v, l)),
                            _ => 1.0,
                        };
                        out += f * self.env.sample(l) * (w / pdf_e);
                    }
                }
            }
        }

        // The BSDF's sample: drawn by every strategy, for the objects it may meet.
        if let Some(l) = lobes.sample(n, v, rng)
            && ng.dot(l) > 0.0
        {
            let pdf_b = lobes.pdf(n, v, l);
            let f = lobes.eval(n, v, l);
            if pdf_b > 0.0 && f.max_element() > 0.0 {
                let throughput = f / pdf_b;
                let r = spawn(p, ng, l);
                let met = if beyond {
                    None
                } else {
                    *rays += 1;
                    self.scene.intersect(&r)
                };
                match met {
                    None => {
                        let w = match (sampling, self.env_light) {
                            (PbrSampling::Mis, Some(dist)) => power_heuristic(pdf_b, dist.pdf(l)),
                            (PbrSampling::Environment, _) => 0.0,
                            _ => 1.0,
                        };
                        if w > 0.0 {
                            out += throughput * self.env.sample(l) * w;
                        }
                    }
                    Some(h) => {
                        let st = PathState {
                            weight: s.weight * throughput.max_element(),
                            ..next
                        };
                        out += throughput * self.shade(&r, h, st, rng, rays);
                    }
                }
            }
        }

        // The transmitted part, along the straight (thin) or refracted (volume) ray.
        if lobes.transmission > 0.0 {
            let f = scene::pbr::fresnel_schlick(mat.f0(), nov);
            let wt = (Vec3::ONE - f) * mat.diffuse_color() * lobes.transmission;
            if wt.max_element() > 0.0 {
                let dir = match (&m.volume, hit.front) {
                    (Some(_), true) => {
                        optics::refract(d, n, 1.0 / mat.ior.max(1.0)).map(|t| t.normalize_or(d))
                    }
                    _ => Some(d),
                };
                if let Some(t) = dir {
                    let t = keep_above(t, -ng);
                    let st = PathState {
                        weight: s.weight * wt.max_element(),
                        ..next
                    };
                    out += wt * self.radiance(&spawn(p, -ng, t), st, rng, rays);
                }
            }
        }
        out
    }

    /// A ray inside a volume meeting its body's surface from within: attenuated over the
    /// distance it travelled inside, then out by the index with Schlick's Fresnel (the
    /// cosine on the outside, as glass), or reflected back in (and totally, beyond the
    /// critical angle).
    #[allow(clippy::too_many_arguments)]
    fn volume_exit(
        &self,
        ray: &Ray,
        hit: &SurfaceHit,
        m: &Pbr,
        volume: &scene::Volume,
        s: PathState,
        rng: &mut Rng,
        rays: &mut u64,
    ) -> Vec3 {
        let d = ray.dir;
        let att = volume.transmittance(hit.t);
        let tc = coords_at(hit);
        let ng = -hit.geometric_normal;
        let mut n = -mapped_normal(m, hit, &tc);
        if n.dot(d) >= 0.0 {
            n = ng;
        }
        let next = PathState {
            depth: s.depth + 1,
            camera: false,
            weight: s.weight * att.max_element(),
            ..s
        };
        let reflect = keep_above(optics::reflect_incident(d, n), ng);
        let ior = material_at(m, &tc).sample.ior.max(1.0);
        let inner = match interface(d, n, false, ior, true) {
            (_, None) => self.radiance(&spawn(hit.point, ng, reflect), next, rng, rays),
            (f, Some(t)) => {
                let r = if f > 0.0 {
                    let st = PathState {
                        weight: next.weight * f,
                        ..next
                    };
                    self.radiance(&spawn(hit.point, ng, reflect), st, rng, rays)
                } else {
                    Vec3::ZERO
                };
                let st = PathState {
                    weight: next.weight * (1.0 - f),
                    ..next
                };
                let out = self.radiance(&spawn(hit.point, -ng, keep_above(t, -ng)), st, rng, rays);
                f * r + (1.0 - f) * out
            }
        };
        att * inner
    }
}

/// Whether the scene has a physically based object (the tracer then builds the
/// environment's distribution).
pub(crate) fn any_pbr(scene: &crate::TraceScene) -> bool {
    scene
        .objects
        .iter()
        .any(|o| matches!(o.material, scene::Material::Pbr(_)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table agrees with a brute-force midpoint quadrature of the BRDF over the
    /// hemisphere (independent of the visible-normal sampling) to 2e-3 at grid points.
    #[test]
    fn albedo_table_matches_quadrature() {
        for &(mu, r) in &[(1.0f32, 0.3f32), (0.5, 0.5), (0.2, 1.0), (0.8, 0.3)] {
            let alpha = alpha_of(r);
            let v = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let (nt, np) = (600, 600);
            let mut sum = 0.0f64;
            for i in 0..nt {
                let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                    let l = Vec3::new(
                        (th.sin() * ph.cos()) as f32,
                        (th.sin() * ph.sin()) as f32,
                        th.cos() as f32,
                    );
                    let h = (v + l).normalize();
                    let f =
                        scene::pbr::d_ggx(h.z, alpha) * scene::pbr::v_smith(mu, l.z, alpha) * l.z;
                    sum += f as f64
                        * th.sin()
                        * (std::f64::consts::FRAC_PI_2 / nt as f64)
                        * (std::f64::consts::TAU / np as f64);
                }
            }
            let table = specular_albedo(mu, r);
            assert!(
                (table as f64 - sum).abs() < 2e-3,
                "μ {mu} roughness {r}: table {table}, quadrature {sum}"
            );
        }
    }
}
