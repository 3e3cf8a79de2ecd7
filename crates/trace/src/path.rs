//! Following one ray's principal path through the scene (reflect at mirrors and chrome,
//! refract through glass, stop at a lit surface), and the *census* built on it: for every
//! pixel, what the camera sees, and for every env-mapped object, what its reflection or
//! refraction really shows — the environment, another object, itself, a planar mirror.
//! Environment mapping can only ever show the first.

use glam::Vec3;
use scene::{Material, optics};

use crate::Tracer;
use crate::ray::Ray;
use crate::shade::{interface, keep_above, spawn};
use crate::world::SceneHit;

/// What a ray meets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Surface {
    /// Nothing: the environment at infinity.
    Environment,
    /// The object with this index in the scene.
    Object(usize),
    /// The planar mirror with this index in the scene.
    Mirror(usize),
}

/// What happened at a vertex of a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// Reflected (chrome, a planar mirror).
    Reflected,
    /// Refracted through a glass interface.
    Refracted,
    /// Totally internally reflected inside glass.
    TotalInternalReflection,
    /// Shaded by Phong: the path ends.
    Shaded,
    /// A planar mirror at the recursion cut, opaque: the path ends.
    Opaque,
}

/// A vertex of a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathVertex {
    /// What was hit.
    pub surface: Surface,
    /// Where.
    pub point: Vec3,
    /// Whether the ray arrived on the surface's front (outside) side.
    pub front: bool,
    /// The direction it arrived in.
    pub incoming: Vec3,
    /// The direction it left in (`None` where the path ends).
    pub outgoing: Option<Vec3>,
    /// What happened.
    pub event: Event,
}

/// A ray's principal path: the chain of vertices, and the direction it escaped in, if it did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Path {
    /// The vertices, in order.
    pub vertices: Vec<PathVertex>,
    /// The direction of the last ray when it left the scene to the environment.
    pub escaped: Option<Vec3>,
}

impl Tracer {
    /// Follows `ray` for at most `max_vertices` hits, taking at each glass interface the
    /// refracted branch (the reflected one on total internal reflection) and ignoring
    /// dispersion (the mean index); chrome and planar mirrors reflect (a planar mirror is
    /// opaque once `mirror_depth` planar reflections were made); lit surfaces end the path.
    pub fn path(&self, ray: &Ray, max_vertices: usize) -> Path {
        let mut path = Path::default();
        let mut ray = *ray;
        let mut mirrors = 0;
        let scene = self.scene();
        for _ in 0..max_vertices {
            let Some(hit) = scene.intersect(&ray) else {
                path.escaped = Some(ray.dir);
                return path;
            };
            let d = ray.dir;
            let (vertex, next) = match hit {
                SceneHit::Mirror { index, point, .. } => {
                    let m = &scene.mirrors[index];
                    let mut v = PathVertex {
                        surface: Surface::Mirror(index),
                        point,
                        front: true,
                        incoming: d,
                        outgoing: None,
                        event: Event::Opaque,
                    };
                    if mirrors >= self.settings().mirror_depth {
                        (v, None)
                    } else {
                        mirrors += 1;
                        let out = optics::reflect_incident(d, m.normal);
                        v.outgoing = Some(out);
                        v.event = Event::Reflected;
                        (v, Some(spawn(point, m.normal, out)))
                    }
                }
                SceneHit::Object(h) => {
                    let ng = if h.front {
                        h.geometric_normal
                    } else {
                        -h.geometric_normal
                    };
                    let mut v = PathVertex {
                        surface: Surface::Object(h.object),
                        point: h.point,
                        front: h.front,
                        incoming: d,
                        outgoing: None,
                        event: Event::Shaded,
                    };
                    match &scene.objects[h.object].material {
                        // A physically based surface integrates its reflection rather than
                        // following one path: it is where the path ends, as a lit one.
                        Material::Phong(_) | Material::Pbr(_) => (v, None),
                        Material::Mirror(_) => {
                            let out = keep_above(optics::reflect(h.shading_normal, -d), ng);
                            v.outgoing = Some(out);
                            v.event = Event::Reflected;
                            (v, Some(spawn(h.point, ng, out)))
                        }
                        Material::Glass(g) => {
                            let mut n = if h.front {
                                h.shading_normal
                            } else {
                                -h.shading_normal
                            };
                            if n.dot(d) >= 0.0 {
                                n = ng;
                            }
                            match interface(d, n, h.front, g.ior.mean(), false) {
                                (_, Some(t)) => {
                                    let t = keep_above(t, -ng);
                                    v.outgoing = Some(t);
                                    v.event = Event::Refracted;
                                    (v, Some(spawn(h.point, -ng, t)))
                                }
                                (_, None) => {
                                    let out = keep_above(optics::reflect_incident(d, n), ng);
                                    v.outgoing = Some(out);
                                    v.event = Event::TotalInternalReflection;
                                    (v, Some(spawn(h.point, ng, out)))
                                }
                            }
                        }
                    }
                }
            };
            path.vertices.push(vertex);
            match next {
                Some(r) => ray = r,
                None => return path,
            }
        }
        path
    }

    /// For every pixel centre, what the camera sees first; and for every env-mapped object
    /// (chrome or glass), what its pixels' reflected (chrome) or transmitted (glass, after
    /// leaving it) rays meet first.
    pub fn census(&self, camera: &scene::Camera, width: u32, height: u32) -> Census {
        use rayon::prelude::*;
        let rays = crate::camera::CameraRays::new(camera, width, height);
        let scene = self.scene();
        let n_obj = scene.objects.len();
        let slots = 1 + n_obj + scene.mirrors.len();
        let rows: Vec<(Vec<Surface>, Vec<u32>)> = (0..height)
            .into_par_iter()
            .map(|y| {
                let mut primary = Vec::with_capacity(width as usize);
                let mut seen = vec![0u32; n_obj * slots];
                for x in 0..width {
                    let path = self.path(&rays.pixel_center(x, y), 64);
                    let first = path.vertices.first();
                    primary.push(first.map_or(Surface::Environment, |v| v.surface));
                    let Some(&PathVertex {
                        surface: Surface::Object(o),
                        ..
                    }) = first
                    else {
                        continue;
                    };
                    let material = &scene.objects[o].material;
                    if let Some(s) = seen_through(&path, o, material) {
                        seen[o * slots + slot(s, n_obj)] += 1;
                    }
                }
                (primary, seen)
            })
            .collect();
        let mut primary = Vec::with_capacity(width as usize * height as usize);
        let mut seen = vec![0u32; n_obj * slots];
        for (p, s) in rows {
            primary.extend(p);
            for (a, b) in seen.iter_mut().zip(s) {
                *a += b;
            }
        }
        Census {
            width,
            height,
            primary,
            seen,
            objects: n_obj,
            mirrors: scene.mirrors.len(),
        }
    }
}

/// What an env-mapped object's path shows after leaving it; `None` for lit objects and
/// paths that never come out.
fn seen_through(path: &Path, o: usize, material: &Material) -> Option<Surface> {
    let after = &path.vertices[1..];
    match material {
        Material::Phong(_) | Material::Pbr(_) => None,
        Material::Mirror(_) => Some(after.first().map_or(Surface::Environment, |v| v.surface)),
        Material::Glass(_) => {
            let mut inside = true;
            for v in after {
                if !inside {
                    return Some(v.surface);
                }
                if v.surface != Surface::Object(o) {
                    // Another object inside (or touching) the glass.
                    return Some(v.surface);
                }
                if v.event == Event::Refracted && !v.front {
                    inside = false;
                }
            }
            (!inside && path.escaped.is_some()).then_some(Surface::Environment)
        }
    }
}

fn slot(s: Surface, n_obj: usize) -> usize {
    match s {
        Surface::Environment => 0,
        Surface::Object(i) => 1 + i,
        Surface::Mirror(j) => 1 + n_obj + j,
    }
}

/// What the camera sees at each pixel centre, and what each env-mapped object's reflections
/// and refractions contain ([`Tracer::census`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Census {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The first surface under each pixel centre, row-major.
    pub primary: Vec<Surface>,
    seen: Vec<u32>,
    objects: usize,
    mirrors: usize,
}

impl Census {
    /// Which pixels show `surface` first (row-major): a mask for per-object metrics.
    pub fn mask(&self, surface: Surface) -> Vec<bool> {
        self.primary.iter().map(|&s| s == surface).collect()
    }

    /// How many pixels show `surface` first.
    pub fn pixels(&self, surface: Surface) -> usize {
        self.primary.iter().filter(|&&s| s == surface).count()
    }

    /// What the pixels of env-mapped `object` show in their reflection (chrome) or through
    /// them (glass), with pixel counts, most first; empty for lit objects.
    pub fn seen_by(&self, object: usize) -> Vec<(Surface, u32)> {
        if object >= self.objects {
            return Vec::new();
        }
        let slots = 1 + self.objects + self.mirrors;
        let row = &self.seen[object * slots..(object + 1) * slots];
        let mut out: Vec<(Surface, u32)> = row
            .iter()
            .enumerate()
            .filter(|&(_, &n)| n > 0)
            .map(|(k, &n)| {
                let s = if k == 0 {
                    Surface::Environment
                } else if k <= self.objects {
                    Surface::Object(k - 1)
                } else {
                    Surface::Mirror(k - 1 - self.objects)
                };
                (s, n)
            })
            .collect();
        out.sort_by_key(|s| std::cmp::Reverse(s.1));
        out
    }
}
