//! The Whitted integrator (T. Whitted, "An improved illumination model for shaded display",
//! Communications of the ACM 23(6), 1980): at each hit, local Phong shading with shadow rays,
//! or a perfect reflection and refraction traced on recursively.
//!
//! Every formula is the rasterizer's, so that a comparison measures only what environment
//! mapping approximates:
//! - Phong exactly as docs/bench-scenes.md (the `render` crate's `PhongShader`), with `V` toward
//!   where the ray came from (the eye, or through planar mirrors the mirrored eye, which is
//!   what the stencil algorithm's mirrored world shades with).
//! - Chrome: `tint · L(R)`, `R = 2N(N·I) − I` (`scene::optics::reflect`).
//! - Glass: Schlick's Fresnel with `F0` from the index (`scene::optics::schlick`), the seed's
//!   refraction (`scene::optics::refract`), total internal reflection reflecting; the tint
//!   multiplies what is refracted in: `F · L(R) + (1 − F) · tint · L(T)` at the entry (the
//!   rasterizer's `tint · env(T) · (1 − F) + env(R) · F`), `F · L(R) + (1 − F) · L(T)` at the
//!   exit. Leaving the glass Schlick is evaluated with the cosine on the outside (the
//!   transmitted ray), where it is accurate. Per-channel indices split the path in three.
//! - Planar mirrors: `a · tint + (1 − a) · L(reflected)`, and `opaque_color` once the path
//!   has reflected off planar mirrors `mirror_depth` times (the stencil algorithm's cut).
//!
//! - Physically based surfaces (`scene::Pbr`): the one exception to following a single
//!   path — a Monte Carlo estimate of the reflected light with multiple importance sampling
//!   ([`crate::pbr`]).
//!
//! Depth: surface bounces (chrome, glass, pbr) count toward `max_depth`; a ray beyond it returns
//! the environment along its direction — so at depth 0 the tracer degrades exactly to
//! environment mapping (chrome shows `env(R)`, glass `env(T)` of the first refraction).
//! Planar-mirror bounces are limited by `mirror_depth` alone, as in the rasterizer.

use envmap::Environment;
use glam::Vec3;
use scene::{Glass, Material, Phong, optics};

use crate::envlight::EnvDistribution;
use crate::pbr::PbrSampling;
use crate::ray::Ray;
use crate::sampling::Rng;
use crate::world::{SceneHit, SurfaceHit, TraceScene};

/// Branches whose weight in the pixel (the product of the Fresnel, tint and mirror factors
/// along the path) falls below this return the environment along their direction instead of
/// being traced: about 1/1000 of the pixel, a quarter of an 8-bit step for values up to 1.
/// It prunes the binary tree of reflections inside glass (F ≈ 0.04 per bounce) after two
/// internal reflections, and changes no 8-bit pixel of a low-dynamic-range scene.
pub const MIN_WEIGHT: f32 = 1e-3;

/// How far a secondary ray starts off the surface, relative to the size of the coordinates:
/// enough to leave the triangle it starts on in f32, far less than any feature of a scene.
const OFFSET: f32 = 1e-4;

/// What one ray carries down the tree.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathState {
    /// Surface bounces so far (chrome, glass).
    pub depth: u32,
    /// Planar-mirror bounces so far.
    pub mirrors: u32,
    /// The colour channel this path is for, after a dispersive interface split it.
    pub channel: Option<usize>,
    /// The path's weight in the pixel.
    pub weight: f32,
    /// Whether this is the camera ray or its reflection in planar mirrors: those see
    /// `background_color` where the scene draws no background (the stencil algorithm's
    /// mirrored worlds have no sky then either); rays off chrome and glass always see the
    /// environment, as env mapping does.
    pub camera: bool,
}

impl PathState {
    /// The state of a camera ray.
    pub const CAMERA: PathState = PathState {
        depth: 0,
        mirrors: 0,
        channel: None,
        weight: 1.0,
        camera: true,
    };
}

/// Per-render settings of the integrator.
pub(crate) struct Integrator<'a> {
    pub scene: &'a TraceScene,
    pub env: &'a dyn Environment,
    pub max_depth: u32,
    pub mirror_depth: u32,
    pub shadows: bool,
    /// `Some(colour)` when the scene draws no background.
    pub background: Option<Vec3>,
    /// The environment's luminance distribution, built when the scene has physically based
    /// objects.
    pub env_light: Option<&'a EnvDistribution>,
    /// Which strategies physically based surfaces reach the environment by.
    pub pbr_sampling: PbrSampling,
}

/// A ray leaving `p` along `dir`, nudged off the surface to the side `side` (a unit normal).
#[inline]
pub(crate) fn spawn(p: Vec3, side: Vec3, dir: Vec3) -> Ray {
    let eps = OFFSET * (1.0 + p.abs().max_element());
    Ray::new(p + side * eps, dir)
}

/// A reflected direction kept on the side `side` of the surface: a smooth normal can send it
/// below the triangle it was computed on (near silhouettes); it is then laid just above the
/// tangent plane instead of being traced into the object's inside.
#[inline]
pub(crate) fn keep_above(dir: Vec3, side: Vec3) -> Vec3 {
    let d = dir.dot(side);
    if d > 1e-4 {
        dir
    } else {
        (dir - (d - 1e-4) * side).normalize_or(side)
    }
}

/// One interface of a dielectric for one index: the Fresnel weight of the reflection and the
/// refracted direction (`None` on total internal reflection, where the weight is 1).
/// `n` is the unit normal on the incident side, `entering` whether the ray goes into the
/// glass (index `ior` inside, vacuum outside).
pub(crate) fn interface(
    dir: Vec3,
    n: Vec3,
    entering: bool,
    ior: f32,
    fresnel: bool,
) -> (f32, Option<Vec3>) {
    let ratio = if entering { 1.0 / ior } else { ior };
    match optics::refract(dir, n, ratio) {
        None => (1.0, None),
        Some(t) => {
            let t = t.normalize_or(dir);
            let f = if fresnel {
                // The cosine on the vacuum side: the incident ray's going in, the
                // transmitted ray's going out.
                let cos = if entering { -dir.dot(n) } else { -t.dot(n) };
                optics::schlick(cos, optics::schlick_f0(1.0, ior))
            } else {
                0.0
            };
            (f, Some(t))
        }
    }
}

impl Integrator<'_> {
    /// The radiance arriving along `ray` (linear RGB). `rng` is the pixel sample's stream
    /// (only physically based surfaces draw from it); `rays` counts the rays cast.
    pub fn radiance(&self, ray: &Ray, s: PathState, rng: &mut Rng, rays: &mut u64) -> Vec3 {
        if s.depth > self.max_depth || s.weight < MIN_WEIGHT {
            return self.env.sample(ray.dir);
        }
        *rays += 1;
        match self.scene.intersect(ray) {
            None => match self.background {
                Some(c) if s.camera => c,
                _ => self.env.sample(ray.dir),
            },
            Some(hit) => self.shade(ray, hit, s, rng, rays),
        }
    }

    /// The radiance leaving the surface `ray` met at `hit` back along the ray.
    pub(crate) fn shade(
        &self,
        ray: &Ray,
        hit: SceneHit,
        s: PathState,
        rng: &mut Rng,
        rays: &mut u64,
    ) -> Vec3 {
        match hit {
            SceneHit::Mirror { index, point, .. } => {
                let m = &self.scene.mirrors[index];
                if s.mirrors >= self.mirror_depth {
                    return m.opaque_color;
                }
                let dir = optics::reflect_incident(ray.dir, m.normal);
                // `camera` carries through: the stencil algorithm draws the mirrored world as
                // the camera sees it, with no sky where the scene draws no background.
                let next = PathState {
                    mirrors: s.mirrors + 1,
                    weight: s.weight * m.weight.max_element(),
                    ..s
                };
                let reflected = self.radiance(&spawn(point, m.normal, dir), next, rng, rays);
                m.weight * reflected + m.offset
            }
            SceneHit::Object(hit) => match &self.scene.objects[hit.object].material {
                Material::Phong(p) => self.phong(ray, &hit, p, rays),
                Material::Mirror(m) => {
                    let side = if hit.front {
                        hit.geometric_normal
                    } else {
                        -hit.geometric_normal
                    };
                    let dir = keep_above(optics::reflect(hit.shading_normal, -ray.dir), side);
                    let next = PathState {
                        depth: s.depth + 1,
                        weight: s.weight * m.tint.max_element(),
                        camera: false,
                        ..s
                    };
                    m.tint * self.radiance(&spawn(hit.point, side, dir), next, rng, rays)
                }
                Material::Glass(g) => self.glass(ray, &hit, g, s, rng, rays),
                Material::Pbr(m) => self.pbr(ray, &hit, m, s, rng, rays),
            },
        }
    }

    /// Phong shading at a hit, as docs/bench-scenes.md, with shadow rays when enabled.
    fn phong(&self, ray: &Ray, hit: &SurfaceHit, m: &Phong, rays: &mut u64) -> Vec3 {
        let p = hit.point;
        let n = hit.shading_normal;
        let v = -ray.dir;
        let obj = &self.scene.objects[hit.object];
        let kd = m.diffuse_at(obj.world_to_object.transform_point3(p));
        let side = if hit.front {
            hit.geometric_normal
        } else {
            -hit.geometric_normal
        };
        let mut diffuse = Vec3::splat(m.ambient);
        let mut specular = Vec3::ZERO;
        for light in &self.scene.lights {
            let (l, c) = light.incident(p);
            let ndl = n.dot(l);
            if ndl <= 0.0 {
                continue;
            }
            if self.shadows {
                let shadow = spawn(p, side, l).with_range(0.0, light.distance(p));
                *rays += 1;
                if self.scene.occluded(&shadow) {
                    continue;
                }
            }
            diffuse += c * ndl;
            // reflect(−L, N) = 2(N·L)N − L
            let r = 2.0 * ndl * n - l;
            specular += c * m.specular_lobe(r.dot(v));
        }
        kd * diffuse + m.specular * specular
    }

    /// Glass: both interfaces, Fresnel, total internal reflection, dispersion.
    fn glass(
        &self,
        ray: &Ray,
        hit: &SurfaceHit,
        g: &Glass,
        s: PathState,
        rng: &mut Rng,
        rays: &mut u64,
    ) -> Vec3 {
        let d = ray.dir;
        let entering = hit.front;
        // Normals on the incident side.
        let ng = if entering {
            hit.geometric_normal
        } else {
            -hit.geometric_normal
        };
        let mut n = if entering {
            hit.shading_normal
        } else {
            -hit.shading_normal
        };
        if n.dot(d) >= 0.0 {
            n = ng;
        }
        let tint = if entering { g.tint } else { Vec3::ONE };
        let next = PathState {
            depth: s.depth + 1,
            camera: false,
            ..s
        };
        let reflect_dir = keep_above(optics::reflect_incident(d, n), ng);
        let reflected = |weight: f32, channel: Option<usize>, rng: &mut Rng, rays: &mut u64| {
            let st = PathState {
                weight,
                channel,
                ..next
            };
            self.radiance(&spawn(hit.point, ng, reflect_dir), st, rng, rays)
        };
        let refracted =
            |t: Vec3, weight: f32, channel: Option<usize>, rng: &mut Rng, rays: &mut u64| {
                // A refracted ray on the wrong side (grazing, smooth normal) is laid just
                // inside the surface.
                let t = keep_above(t, -ng);
                let st = PathState {
                    weight,
                    channel,
                    ..next
                };
                self.radiance(&spawn(hit.point, -ng, t), st, rng, rays)
            };
        let ior = g.ior.rgb();
        if g.ior.is_dispersive() && s.channel.is_none() {
            // Each channel refracts by its own index: three paths, channel k of path k.
            let parts: [(f32, Option<Vec3>); 3] =
                std::array::from_fn(|k| interface(d, n, entering, ior[k], g.fresnel));
            let f = Vec3::new(parts[0].0, parts[1].0, parts[2].0);
            let r = if f.max_element() > 0.0 {
                reflected(s.weight * f.max_element(), None, rng, rays)
            } else {
                Vec3::ZERO
            };
            let mut out = Vec3::ZERO;
            for (k, &(fk, t)) in parts.iter().enumerate() {
                let transmitted = match t {
                    Some(t) => {
                        let w = s.weight * (1.0 - fk) * tint[k];
                        refracted(t, w, Some(k), rng, rays)[k]
                    }
                    None => 0.0,
                };
                out[k] = fk * r[k] + (1.0 - fk) * tint[k] * transmitted;
            }
            return out;
        }
        let index = s.channel.map_or(g.ior.mean(), |k| ior[k]);
        match interface(d, n, entering, index, g.fresnel) {
            (_, None) => reflected(s.weight, s.channel, rng, rays),
            (f, Some(t)) => {
                let r = if f > 0.0 {
                    reflected(s.weight * f, s.channel, rng, rays)
                } else {
                    Vec3::ZERO
                };
                let w = s.weight * (1.0 - f) * tint.max_element();
                let tr = refracted(t, w, s.channel, rng, rays);
                f * r + (1.0 - f) * tint * tr
            }
        }
    }
}
