//! A scene as the tracer sees it: every object's triangles in world space in one BVH, with
//! their interpolated-normal data and materials, the planar mirrors as convex polygons, and
//! the lights.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use scene::{Light, Material, Scene};

use crate::bvh::Bvh;
use crate::intersect::{ConvexPolygon, ray_triangle};
use crate::ray::Ray;

/// A triangle ready for Möller–Trumbore: a corner and the two edges from it.
#[derive(Clone, Copy, Debug)]
struct TriGeom {
    a: Vec3,
    e1: Vec3,
    e2: Vec3,
}

/// What shading needs of a triangle: its world-space vertex normals, its two sets of
/// texture coordinates when the mesh has them (`xy` the first, `zw` the second, which is
/// the first where the mesh has no second, as the rasterizer reads it), its world-space
/// tangents when the mesh has them, and its object.
#[derive(Clone, Copy, Debug)]
struct TriAttr {
    normals: [Vec3; 3],
    uvs: Option<[Vec4; 3]>,
    tangents: Option<[Vec4; 3]>,
    object: u32,
}

/// An object of the scene, as the tracer shades it.
#[derive(Clone, Debug)]
pub struct TraceObject {
    /// Its name.
    pub name: String,
    /// Its material.
    pub material: Material,
    /// World to object space (for the checker, which is defined on object-space x, z).
    pub world_to_object: Mat4,
    /// Whether rays hit its back faces: glass and transmissive physically based surfaces
    /// (whose far side a ray through them must meet) only. Lit and chrome surfaces are
    /// one-sided, as the rasterizer draws them with back-face culling, so open meshes (a
    /// plane seen from below, the teapot's open bottom) look the same in both.
    pub two_sided: bool,
    /// Triangles traced (after dropping non-finite and zero-area ones).
    pub triangles: usize,
}

/// A planar mirror, as the tracer reflects off it.
#[derive(Clone, Debug)]
pub struct TraceMirror {
    /// Its name.
    pub name: String,
    /// The polygon.
    pub polygon: ConvexPolygon,
    /// Unit normal on the reflecting side.
    pub normal: Vec3,
    /// What it shows of a reflection `L` is `weight ⊙ L + offset` (the scene's tint rule,
    /// `scene::Mirror::shown`: `tint ⊙ L`, or the lecture's `a·tint + (1 − a)·L`).
    pub weight: Vec3,
    /// See `weight`.
    pub offset: Vec3,
    /// Colour at the recursion cut.
    pub opaque_color: Vec3,
}

/// Where a ray first meets the scene.
#[derive(Clone, Copy, Debug)]
pub enum SceneHit {
    /// An object's triangle.
    Object(SurfaceHit),
    /// The reflecting side of a planar mirror.
    Mirror {
        /// Which mirror.
        index: usize,
        /// Distance along the ray.
        t: f32,
        /// The point hit.
        point: Vec3,
    },
}

/// A hit on an object's triangle.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Distance along the ray.
    pub t: f32,
    /// The point hit.
    pub point: Vec3,
    /// The geometric (face) normal, unit, on the triangle's front side (outside).
    pub geometric_normal: Vec3,
    /// The interpolated vertex normal, unit (the rasterizer's shading normal).
    pub shading_normal: Vec3,
    /// Whether the ray arrived on the front side.
    pub front: bool,
    /// The texture coordinates interpolated barycentrically from the vertices' (`None`
    /// when the mesh has none).
    pub uv: Option<Vec2>,
    /// The second set (`TEXCOORD_1`), interpolated the same way; the first where the mesh
    /// has no second.
    pub uv1: Option<Vec2>,
    /// The world-space tangent interpolated from the vertices' (`w` the handedness, already
    /// flipped where the object's transform mirrors), `None` when the mesh has none.
    pub tangent: Option<Vec4>,
    /// The object.
    pub object: usize,
}

/// The traced form of a scene.
#[derive(Clone, Debug)]
pub struct TraceScene {
    bvh: Bvh,
    tris: Vec<TriGeom>,
    attrs: Vec<TriAttr>,
    /// The objects, in the scene's order.
    pub objects: Vec<TraceObject>,
    /// The planar mirrors, in the scene's order.
    pub mirrors: Vec<TraceMirror>,
    /// The lights.
    pub lights: Vec<Light>,
    /// Triangles dropped because a corner was not finite or the triangle had no area after
    /// the object's transform.
    pub dropped: usize,
}

impl TraceScene {
    /// Transforms every object's triangles to world space and builds the BVH over them.
    ///
    /// Objects whose transform is not finite or invertible are traced as empty (no panic on
    /// bad input); so are triangles with a non-finite corner or zero area. A transform that
    /// mirrors (negative determinant) reverses the winding, so the outside stays the front
    /// (what `scene::Mesh::transform` does).
    pub fn new(scene: &Scene) -> TraceScene {
        let mut tris = Vec::with_capacity(scene.triangle_count());
        let mut attrs = Vec::with_capacity(scene.triangle_count());
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut dropped = 0;
        for (index, object) in scene.objects.iter().enumerate() {
            let m = object.transform;
            let det = Mat3::from_mat4(m).determinant();
            let usable = m.is_finite() && det != 0.0 && det.is_finite();
            let normal_matrix = object.normal_matrix();
            let before = tris.len();
            if usable {
                let mesh = &*object.mesh;
                for t in &mesh.triangles {
                    let mut idx = t.map(|i| i as usize);
                    if det < 0.0 {
                        idx.swap(1, 2);
                    }
                    let p = idx.map(|i| m.transform_point3(mesh.positions[i]));
                    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
                    let face = e1.cross(e2);
                    let area2 = face.length_squared();
                    if !p.iter().all(|v| v.is_finite()) || area2.is_nan() || area2 <= 0.0 {
                        dropped += 1;
                        continue;
                    }
                    let face = face.normalize();
                    let normals = idx.map(|i| (normal_matrix * mesh.normals[i]).normalize_or(face));
                    tris.push(TriGeom { a: p[0], e1, e2 });
                    let uvs = mesh.uvs.as_ref().map(|uv| {
                        idx.map(|i| {
                            let uv1 = mesh.uvs1.as_ref().map_or(uv[i], |u| u[i]);
                            Vec4::new(uv[i].x, uv[i].y, uv1.x, uv1.y)
                        })
                    });
                    // The tangent follows the surface (the model matrix, not the normals'),
                    // and a mirroring transform flips the frame's handedness, as in the
                    // rasterizer's physically based shader.
                    let tangents = mesh.tangents.as_ref().map(|tan| {
                        idx.map(|i| {
                            let t = tan[i];
                            (Mat3::from_mat4(m) * t.truncate()).extend(t.w * det.signum())
                        })
                    });
                    attrs.push(TriAttr {
                        normals,
                        uvs,
                        tangents,
                        object: index as u32,
                    });
                }
            } else {
                dropped += object.mesh.triangle_count();
            }
            objects.push(TraceObject {
                name: object.name.clone(),
                material: object.material.clone(),
                world_to_object: if usable { m.inverse() } else { Mat4::IDENTITY },
                two_sided: match &object.material {
                    Material::Glass(_) => true,
                    Material::Pbr(p) => p.transmission > 0.0,
                    _ => false,
                },
                triangles: tris.len() - before,
            });
        }
        let boxes: Vec<(Vec3, Vec3)> = tris
            .iter()
            .map(|t| {
                let (b, c) = (t.a + t.e1, t.a + t.e2);
                (t.a.min(b).min(c), t.a.max(b).max(c))
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let tris = bvh.order().iter().map(|&i| tris[i as usize]).collect();
        let attrs = bvh.order().iter().map(|&i| attrs[i as usize]).collect();
        let mirrors = scene
            .mirrors
            .iter()
            .map(|m| TraceMirror {
                name: m.name.clone(),
                polygon: ConvexPolygon::new(&m.polygon, m.normal),
                normal: m.normal,
                weight: m.tint_weight(),
                offset: m.tint_offset(),
                opaque_color: m.opaque_color,
            })
            .collect();
        TraceScene {
            bvh,
            tris,
            attrs,
            objects,
            mirrors,
            lights: scene.lights.clone(),
            dropped,
        }
    }

    /// What building the traced scene takes per triangle at its peak, for memory estimates
    /// made before it is built: the world-space triangles and their attributes twice (built,
    /// then reordered along the tree), their boxes, the tree's build records, about two
    /// nodes per triangle and its order.
    pub fn bytes_per_triangle() -> u64 {
        use std::mem::size_of;
        (2 * (size_of::<TriGeom>() + size_of::<TriAttr>())
            + size_of::<(Vec3, Vec3)>()
            + crate::bvh::BUILD_BYTES_PER_PRIMITIVE) as u64
    }

    /// The number of triangles traced.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The BVH's statistics.
    pub fn bvh_stats(&self) -> crate::bvh::BvhStats {
        self.bvh.stats()
    }

    /// The nearest object triangle along the ray (back faces of one-sided objects skipped).
    ///
    /// Coincident surfaces (within a relative 1e-5 of the distance) are resolved in favour
    /// of opaque ones over two-sided ones (glass, transmissive pbr): a glass box standing on a floor shares its bottom face with
    /// the floor, and a ray going down inside the glass must then see the floor, not leave
    /// through the bottom into the space under the floor (a speckle of the environment's
    /// ground wherever rounding picked the glass).
    pub fn intersect_objects(&self, ray: &Ray) -> Option<SurfaceHit> {
        let mut best: Option<(usize, f32, f32, bool)> = None;
        let objects = &self.objects;
        let glass = |k: usize| objects[self.attrs[k].object as usize].two_sided;
        self.bvh
            .closest(ray, |k, t_max| {
                let g = &self.tris[k];
                let tie = crate::bvh::TIE * (1.0 + t_max.min(1e30));
                let r = Ray {
                    t_max: t_max + tie,
                    ..*ray
                };
                let h = ray_triangle(&r, g.a, g.e1, g.e2)?;
                if !h.front && !glass(k) {
                    return None;
                }
                let accept = match best {
                    None => h.t <= t_max,
                    Some(_) if h.t < t_max - tie => true,
                    // A tie: only an opaque surface replaces a glass one.
                    Some((b, ..)) => glass(b) && !glass(k),
                };
                if !accept {
                    return None;
                }
                best = Some((k, h.u, h.v, h.front));
                Some(h.t)
            })
            .and_then(|t| {
                let (k, u, v, front) = best?;
                let g = &self.tris[k];
                let a = &self.attrs[k];
                let face = g.e1.cross(g.e2).normalize_or(Vec3::Y);
                let n = a.normals[0] * (1.0 - u - v) + a.normals[1] * u + a.normals[2] * v;
                let uvs = a
                    .uvs
                    .map(|uv| uv[0] * (1.0 - u - v) + uv[1] * u + uv[2] * v);
                let tangent = a
                    .tangents
                    .map(|t| t[0] * (1.0 - u - v) + t[1] * u + t[2] * v);
                Some(SurfaceHit {
                    t,
                    point: ray.at(t),
                    geometric_normal: face,
                    shading_normal: n.normalize_or(face),
                    front,
                    uv: uvs.map(|uv| uv.truncate().truncate()),
                    uv1: uvs.map(|uv| Vec2::new(uv.z, uv.w)),
                    tangent,
                    object: a.object as usize,
                })
            })
    }

    /// The nearest surface along the ray: an object, or the reflecting side of a mirror (a
    /// mirror seen from behind is not there, as the rasterizer culls its back face).
    pub fn intersect(&self, ray: &Ray) -> Option<SceneHit> {
        let object = self.intersect_objects(ray);
        let mut t_max = object.map_or(ray.t_max, |h| h.t);
        let mut mirror = None;
        for (index, m) in self.mirrors.iter().enumerate() {
            let r = Ray { t_max, ..*ray };
            if let Some(h) = m.polygon.intersect(&r).filter(|h| h.front) {
                t_max = h.t;
                mirror = Some((index, h.t));
            }
        }
        match mirror {
            Some((index, t)) => Some(SceneHit::Mirror {
                index,
                t,
                point: ray.at(t),
            }),
            None => object.map(SceneHit::Object),
        }
    }

    /// Whether anything (any object, from either side, or any mirror) lies on the ray within
    /// its range: the shadow test. Glass blocks too (no caustics in a Whitted tracer).
    pub fn occluded(&self, ray: &Ray) -> bool {
        if self
            .mirrors
            .iter()
            .any(|m| m.polygon.intersect(ray).is_some())
        {
            return true;
        }
        self.bvh.any(ray, |k| {
            let g = &self.tris[k];
            ray_triangle(ray, g.a, g.e1, g.e2).is_some()
        })
    }
}
