//! Env-mapped chrome and glass: the environment looked up along the reflection vector
//! `R = 2N(N·I) − I` or the refraction vector `t = r·i + (w − k)·n` (the seed's formulas, see
//! `scene::optics`), computed per pixel (correct) or per vertex and interpolated (the
//! lecture's "Linear" artefact).

use envmap::lanes::Vec3x4;
use envmap::{Environment, Sampler, sphere_direction, sphere_uv};
use glam::{Mat3, Mat4, Vec3, Vec3A, Vec4};
use raster::{ClipVertex, Fragment, Quad, Shader};
use scene::{Mesh, optics};

use super::{ModelUniforms, ViewUniforms};
use crate::probes::{LocalMap, Weights4, blend4, points_back4};

/// What an env-mapped surface does with light.
#[derive(Clone, Copy, Debug)]
pub enum Optics {
    /// Chrome: `tint · env(R)`.
    Reflect {
        /// Multiplies the reflection.
        tint: Vec3,
    },
    /// Glass: `tint · ((1 − F) env(T) + F env(R))`, refracting each colour channel by its
    /// own index when they differ (dispersion). Total internal reflection looks up `R`.
    Refract {
        /// Multiplies the refracted part.
        tint: Vec3,
        /// Index of refraction per channel (the medium outside is vacuum, index 1).
        ior: Vec3,
        /// Whether the channels differ, so three refraction vectors are needed.
        dispersive: bool,
        /// Mix in the reflection by Schlick's Fresnel; without it, `F = 0`.
        fresnel: bool,
        /// For the two-interface model: the bounding sphere `(centre, radius)` the ray leaves
        /// through, refracting again on the way out. `None`: the seed's single interface.
        exit: Option<(Vec3, f32)>,
    },
}

/// How lookup coordinates travel from vertex to pixel in per-vertex mode.
#[derive(Clone, Copy, Debug)]
pub enum Coordinates {
    /// Directions, interpolated and renormalized (cube maps and the other projections).
    Direction,
    /// Sphere-map texture coordinates `(u, v)` of the map whose world-to-eye rotation is
    /// given, interpolated linearly: the seed's wrong texels.
    SphereUv(Mat3),
}

/// An env-mapped mesh; draw it through [`PerPixel`] or [`PerVertex`].
pub struct EnvMappedShader<'a> {
    /// The mesh drawn.
    pub mesh: &'a Mesh,
    /// Its placement.
    pub model: ModelUniforms,
    /// The view.
    pub view: ViewUniforms,
    /// The environment it reflects.
    pub env: &'a dyn Environment,
    /// Maps directions of the world being drawn back to the environment's world.
    pub env_from_world: Mat3,
    /// Chrome or glass.
    pub optics: Optics,
    /// What is interpolated in per-vertex mode.
    pub coordinates: Coordinates,
    /// Texture filtering.
    pub sampler: Sampler,
    /// Local cube maps (reflection probes, a parallax-corrected dynamic cube map) blended
    /// with `env` by their weights at each point; empty: `env` alone.
    pub probes: &'a [std::sync::Arc<LocalMap>],
    /// Maps points of the world being drawn back to the environment's world (the inverse
    /// of the mirror transform), where the probes are.
    pub env_from_world_point: Mat4,
}

/// The lookup directions of one shading point: reflection, refraction per channel, and the
/// Fresnel weight of the reflection.
#[derive(Clone, Copy, Debug)]
struct Lookup {
    r: Vec3,
    t: [Vec3; 3],
    f: f32,
}

/// [`Lookup`] for the four pixels of a quad, in SIMD lanes, as the environment takes them.
#[derive(Clone, Copy, Debug)]
struct Lookup4 {
    r: Vec3x4,
    t: [Vec3x4; 3],
    f: Vec4,
}

impl Lookup4 {
    /// Four lookups into lanes.
    #[inline(always)]
    fn from_lookups(l: [Lookup; 4]) -> Self {
        Lookup4 {
            r: Vec3x4::from_array(l.map(|l| l.r)),
            t: std::array::from_fn(|k| Vec3x4::from_array(l.map(|l| l.t[k]))),
            f: Vec4::from_array(l.map(|l| l.f)),
        }
    }
}

impl EnvMappedShader<'_> {
    /// [`EnvMappedShader::lookup`] for the four pixels of a quad at once, in SIMD lanes: the
    /// same formulas, for chrome and single-interface glass (two-interface glass goes
    /// pixel by pixel).
    #[inline(always)]
    fn lookup4(&self, p: Vec3x4, n: Vec3x4) -> Lookup4 {
        let exit = matches!(self.optics, Optics::Refract { exit: Some(_), .. });
        if exit {
            let (p, n) = (p.to_array(), n.to_array());
            return Lookup4::from_lookups(std::array::from_fn(|i| self.lookup(p[i], n[i])));
        }
        let n = n.normalize_or(Vec3::Y);
        let to_eye = (Vec3x4::splat(self.view.eye) - p).normalize_or(Vec3::Z);
        let ndi = n.dot(to_eye);
        // R = 2N(N·I) − I
        let r = n.mix(ndi * 2.0, to_eye, Vec4::NEG_ONE);
        let identity = self.env_from_world == Mat3::IDENTITY;
        let back = |v: Vec3x4| {
            if identity {
                v
            } else {
                v.transform(&self.env_from_world)
            }
        };
        let r4 = back(r);
        match self.optics {
            Optics::Reflect { .. } => Lookup4 {
                r: r4,
                t: [r4; 3],
                f: Vec4::ONE,
            },
            Optics::Refract {
                ior,
                dispersive,
                fresnel,
                ..
            } => {
                // Face the normal toward the eye (GLSL's `faceforward`), as `lookup` does.
                let away = ndi.cmplt(Vec4::ZERO);
                let n = Vec3x4::select(away, n.scale(Vec4::NEG_ONE), n);
                let cos = ndi.abs();
                // The seed: i = −I, r = 1/η, w = −(i·n)r = (I·n)r, k = sqrt(1 + (w − r)(w + r)),
                // t = r·i + (w − k)·n; a negative radicand is total internal reflection.
                let channel = |eta: f32| {
                    let rr = Vec4::splat(1.0 / eta);
                    let w = cos * rr;
                    let radicand = Vec4::ONE + (w - rr) * (w + rr);
                    let k = radicand.max(Vec4::ZERO).sqrt();
                    let t = to_eye.mix(-rr, n, w - k);
                    back(Vec3x4::select(radicand.cmplt(Vec4::ZERO), r, t))
                };
                let t = if dispersive {
                    [channel(ior.x), channel(ior.y), channel(ior.z)]
                } else {
                    [channel(ior.y); 3]
                };
                let f = if fresnel {
                    // Schlick: F0 + (1 − F0)(1 − cos θ)^5.
                    let f0 = optics::schlick_f0(1.0, ior.y);
                    let m = Vec4::ONE - cos.min(Vec4::ONE);
                    let m2 = m * m;
                    Vec4::splat(f0) + (1.0 - f0) * m2 * m2 * m
                } else {
                    Vec4::ZERO
                };
                Lookup4 { r: r4, t, f }
            }
        }
    }

    /// Lookup directions at world point `p` with (unnormalized) normal `n`, in the
    /// environment's world.
    #[inline(always)]
    fn lookup(&self, p: Vec3, n: Vec3) -> Lookup {
        let n = n.normalize_or(Vec3::Y);
        let to_eye = (self.view.eye - p).normalize_or(Vec3::Z);
        let r = optics::reflect(n, to_eye);
        let back = self.env_from_world;
        match self.optics {
            Optics::Reflect { .. } => Lookup {
                r: back * r,
                t: [Vec3::ZERO; 3],
                f: 1.0,
            },
            Optics::Refract {
                ior,
                dispersive,
                fresnel,
                exit,
                ..
            } => {
                let incident = -to_eye;
                // The seed's formula assumes the normal faces the incident ray; near the
                // silhouette an interpolated normal can face away (GLSL's `faceforward`).
                let n = if n.dot(to_eye) < 0.0 { -n } else { n };
                let channel = |eta: f32| -> Vec3 {
                    match optics::refract(incident, n, 1.0 / eta) {
                        Some(t) => match exit {
                            Some((c, radius)) => exit_sphere(p, t, c, radius, eta).unwrap_or(r),
                            None => t,
                        },
                        None => r,
                    }
                };
                let t = if dispersive {
                    [channel(ior.x), channel(ior.y), channel(ior.z)]
                } else {
                    let t = channel(ior.y);
                    [t; 3]
                };
                let f = if fresnel {
                    optics::schlick(n.dot(to_eye), optics::schlick_f0(1.0, ior.y))
                } else {
                    0.0
                };
                Lookup {
                    r: back * r,
                    t: t.map(|t| back * t),
                    f,
                }
            }
        }
    }

    fn to_coords(&self, d: Vec3) -> Vec3 {
        match self.coordinates {
            Coordinates::Direction => d,
            Coordinates::SphereUv(view) => {
                let (u, v) = sphere_uv(view * d);
                Vec3::new(u, v, 0.0)
            }
        }
    }

    fn direction_of(&self, c: Vec3) -> Vec3 {
        match self.coordinates {
            Coordinates::Direction => c,
            Coordinates::SphereUv(view) => view.transpose() * sphere_direction(c.x, c.y),
        }
    }
}

/// The direction a ray travelling along `i` inside a medium of index `eta` takes at a surface
/// with normal `n` (facing the ray, `i·n < 0`) into vacuum: refracted by the seed's formula
/// with `r = eta / 1`, or, past the critical angle (total internal reflection), reflected.
pub fn exit_direction(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    optics::refract(i, n, eta).unwrap_or_else(|| optics::reflect_incident(i, n))
}

/// The ray leaving a sphere of index `eta` (in vacuum): from `p` along the internal direction
/// `t`, to the far side of the sphere, refracted out (reflected inside on total internal
/// reflection, and that direction used).
fn exit_sphere(p: Vec3, t: Vec3, c: Vec3, radius: f32, eta: f32) -> Option<Vec3> {
    let t = t.normalize();
    let oc = p - c;
    let b = oc.dot(t);
    let disc = b * b - (oc.length_squared() - radius * radius);
    if disc < 0.0 {
        return None;
    }
    let s = -b + disc.sqrt();
    let q = p + t * s.max(0.0);
    let n_out = (q - c) / radius;
    Some(exit_direction(t, -n_out, eta))
}

/// Per-vertex lookup data: reflection, refraction per channel, Fresnel weight, and the
/// world position (where local maps are weighed and their proxies entered).
pub(crate) type VertexLookup = ((Vec3, Vec3), (Vec3, Vec3), (Vec3, f32));

impl EnvMappedShader<'_> {
    /// Shades a quad from the lookup directions at its four pixels (helpers too): their
    /// differences along the quad's rows and columns are the footprints the mip levels are
    /// chosen from (GLSL's fine derivatives), and every lookup of a kind is one call with
    /// the four directions in the lanes they were computed in.
    ///
    /// With local maps, each lookup is the blend of theirs along the directions corrected
    /// through their proxies from the quad's points `p` (in the world being drawn) and of
    /// the environment's, by their weights at those points.
    #[inline(always)]
    fn shade_quad(&self, l: &Lookup4, p: &Vec3x4, mask: u8, out: &mut [Vec4; 4]) -> u8 {
        let env = self.env;
        // Without mip levels the footprint changes nothing: skip computing it.
        let mipmapped = env.levels() > 1;
        let sampler = self.sampler;
        let plain = |env: &dyn Environment, d: &Vec3x4| {
            if mipmapped || env.levels() > 1 {
                env.sample4_grad(d, &d.quad_ddx(), &d.quad_ddy(), sampler)
            } else {
                env.sample4(d)
            }
        };
        let local = (!self.probes.is_empty()).then(|| {
            let points = points_back4(&self.env_from_world_point, p);
            (points, Weights4::new(self.probes, &points))
        });
        let look = |d: &Vec3x4| match &local {
            None => plain(env, d),
            Some((points, weights)) => blend4(
                self.probes,
                weights,
                points,
                d,
                true,
                |map, d| plain(&*map.cube, d),
                |d| plain(env, d),
            ),
        };
        let colors: [Vec3A; 4] = match self.optics {
            Optics::Reflect { tint } => {
                let tint = Vec3A::from(tint);
                look(&l.r).map(|c| tint * c)
            }
            Optics::Refract {
                tint, dispersive, ..
            } => {
                let t = if dispersive {
                    let (r, g, b) = (look(&l.t[0]), look(&l.t[1]), look(&l.t[2]));
                    std::array::from_fn(|i| Vec3A::new(r[i].x, g[i].y, b[i].z))
                } else {
                    look(&l.t[1])
                };
                let tint = Vec3A::from(tint);
                let f = l.f.to_array();
                if l.f.cmpgt(Vec4::ZERO).any() {
                    let r = look(&l.r);
                    std::array::from_fn(|i| {
                        let fi = Vec3A::splat(f[i]);
                        (tint * t[i]).mul_add(Vec3A::ONE - fi, r[i] * fi)
                    })
                } else {
                    t.map(|t| tint * t)
                }
            }
        };
        for (slot, c) in out.iter_mut().zip(colors) {
            *slot = c.extend(1.0);
        }
        mask
    }

    #[inline(always)]
    fn clip_position(&self, i: u32) -> (Vec3, Vec3, Vec4) {
        let p = self.mesh.positions[i as usize];
        let world = self.model.model.transform_point3(p);
        let normal = self.model.normal * self.mesh.normals[i as usize];
        (world, normal, self.view.view_proj * world.extend(1.0))
    }
}

/// [`EnvMappedShader`] computing its lookup per pixel, from the interpolated position and
/// normal: correct.
pub struct PerPixel<'a>(pub EnvMappedShader<'a>);

impl Shader for PerPixel<'_> {
    /// World position and normal.
    type Varyings = (Vec3, Vec3);

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<Self::Varyings> {
        let (world, normal, position) = self.0.clip_position(i);
        ClipVertex {
            position,
            varyings: (world, normal),
        }
    }

    fn fragment(&self, f: &Fragment<Self::Varyings>) -> Option<Vec4> {
        let mut out = [Vec4::ZERO; 4];
        let (p, n) = f.varyings;
        let l = self.0.lookup(p, n);
        // The quad of this pixel and its neighbours one derivative away, as the
        // rasterizer's quads are shaded, so the footprint is the same.
        let (dx, dy) = (f.ddx.0, f.ddy.0);
        let ps = Vec3x4::from_array([p, p + dx, p + dy, p + dx + dy]);
        self.0
            .shade_quad(&Lookup4::from_lookups([l; 4]), &ps, 1, &mut out);
        Some(out[0])
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        // Position and normal interpolated straight into lanes.
        let w = &quad.weights;
        let p = Vec3x4::interpolate(w.base.0, w.d1.0, w.w1, w.d2.0, w.w2);
        let n = Vec3x4::interpolate(w.base.1, w.d1.1, w.w1, w.d2.1, w.w2);
        let l = self.0.lookup4(p, n);
        self.0.shade_quad(&l, &p, quad.mask, out)
    }
}

/// [`EnvMappedShader`] computing its lookup at the vertices and interpolating the
/// coordinates: the lecture's "Linear" image, wrong where the mapping is non-linear.
pub struct PerVertex<'a>(pub EnvMappedShader<'a>);

impl Shader for PerVertex<'_> {
    /// The lookup coordinates.
    type Varyings = VertexLookup;

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<Self::Varyings> {
        let s = &self.0;
        let (world, normal, position) = s.clip_position(i);
        let l = s.lookup(world, normal);
        ClipVertex {
            position,
            varyings: (
                (s.to_coords(l.r), s.to_coords(l.t[0])),
                (s.to_coords(l.t[1]), s.to_coords(l.t[2])),
                (world, l.f),
            ),
        }
    }

    fn fragment(&self, f: &Fragment<Self::Varyings>) -> Option<Vec4> {
        let mut out = [Vec4::ZERO; 4];
        let l = self.lookup_at(&f.varyings);
        let p = Vec3x4::splat(f.varyings.2.0);
        self.0
            .shade_quad(&Lookup4::from_lookups([l; 4]), &p, 1, &mut out);
        Some(out[0])
    }

    #[inline]
    fn fragment_quad(&self, quad: &Quad<Self::Varyings>, out: &mut [Vec4; 4]) -> u8 {
        let v = &quad.varyings();
        let l = Lookup4::from_lookups(std::array::from_fn(|i| self.lookup_at(&v[i])));
        let p = Vec3x4::from_array(v.map(|v| v.2.0));
        self.0.shade_quad(&l, &p, quad.mask, out)
    }
}

impl PerVertex<'_> {
    #[inline(always)]
    fn lookup_at(&self, v: &VertexLookup) -> Lookup {
        let s = &self.0;
        let ((r, t0), (t1, t2), (_, f)) = *v;
        Lookup {
            r: s.direction_of(r),
            t: [s.direction_of(t0), s.direction_of(t1), s.direction_of(t2)],
            f,
        }
    }
}
