//! `mesh` of `[[object]]`: a built-in primitive or a mesh file (OBJ, glTF), its normals and
//! `fit`. Meshes asked for twice are loaded once.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::reader::{Result, Table, Value};
use crate::error::ErrorKind;
use crate::mesh::gltf::GltfPrimitive;
use crate::mesh::obj::Normals;
use crate::mesh::{Aabb, Mesh, primitives};

/// The built-in primitives, by name.
const PRIMITIVES: [&str; 9] = [
    "uv-sphere",
    "icosphere",
    "box",
    "plane",
    "quad",
    "disc",
    "torus",
    "cylinder",
    "teapot",
];

/// The most vertices a built-in primitive may have (a 2048 x 2048 grid): far beyond any
/// smooth-looking sphere, well below what exhausts memory.
const MAX_PRIMITIVE_VERTICES: u64 = 1 << 22;

/// A glTF file's primitives (each with its shared mesh).
pub(super) type GltfParts = Arc<Vec<GltfPrimitive>>;

/// What a `mesh` table gives.
pub(super) enum MeshSource {
    One(Arc<Mesh>),
    /// A glTF file: its primitives with their node transforms and materials.
    Gltf(GltfParts),
}

/// The meshes loaded so far, shared between objects that ask for the same one.
#[derive(Default)]
pub(super) struct MeshCache {
    meshes: HashMap<String, Arc<Mesh>>,
    gltf: HashMap<(PathBuf, String), GltfParts>,
    /// The distinct meshes loaded so far and their bytes, for the memory budget.
    loaded: usize,
    loaded_bytes: u64,
}

/// What reading a mesh file may take beyond its bytes, per byte of the file: OBJ text and
/// glTF buffers both decode to at most a few times their size (an OBJ face line `f 1 2 3` of
/// 8 bytes is a 12-byte triangle; tobj's arrays are held beside ours while they are moved).
const MESH_FILE_EXPANSION: u64 = 8;

impl MeshCache {
    /// Admits `bytes` more of meshes for the key `v`, refusing it when the meshes read so far
    /// and it exceed the memory limit: forty meshes that each fit their own bound may not
    /// fit together.
    fn admit(&mut self, v: &Value, what: &str, bytes: u64) -> Result<()> {
        let mut estimate = budget::Estimate::new();
        estimate
            .add(
                format!("the {} meshes read before it", self.loaded),
                self.loaded_bytes,
            )
            .add(what, bytes);
        estimate
            .check("reading the scene's meshes")
            .map_err(|e| v.invalid(e.to_string()))
    }

    /// Counts a mesh admitted by [`MeshCache::admit`] as loaded.
    fn loaded(&mut self, meshes: usize, bytes: u64) {
        self.loaded += meshes;
        self.loaded_bytes = self.loaded_bytes.saturating_add(bytes);
    }

    /// A `mesh` table: the mesh (shared when already loaded) and its `fit`.
    pub fn read(&mut self, v: &Value) -> Result<(MeshSource, Option<f32>)> {
        let t = v.table()?;
        // Each branch takes only its own key, so the other is named by neither's key list.
        match (t.peek("primitive"), t.peek("file")) {
            (Some(_), Some(f)) => Err(f.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: "`primitive` and `file` both give the mesh; keep one".to_owned(),
            })),
            (None, None) => Err({
                // Both are listed when a misspelling of `primitive` is reported.
                t.has("file");
                t.missing(
                    "primitive",
                    Some(&format!(
                        "give `primitive` (one of: {}) or `file` (.obj, .gltf, .glb)",
                        PRIMITIVES.join(", ")
                    )),
                )
            }),
            (Some(_), None) => self.read_primitive(&t),
            (None, Some(_)) => self.read_file(&t),
        }
    }

    fn read_primitive(&mut self, t: &Table) -> Result<(MeshSource, Option<f32>)> {
        let names = PRIMITIVES.map(|n| (n, n));
        let name = t
            .get("primitive")
            .expect("present")
            .choice("primitive", &names)?;
        let mesh = build_primitive(t, name)?;
        let (normals, fit) = read_normals_and_fit(t)?;
        t.finish_kind(&format!("primitive \"{name}\""))?;
        let key = format!("{name}:{}:{normals:?}", params_key(t));
        if let Some(m) = self.meshes.get(&key) {
            return Ok((MeshSource::One(m.clone()), fit));
        }
        // Built before it is counted: a primitive is bounded on its own
        // (MAX_PRIMITIVE_VERTICES, a few hundred MB at most).
        let mesh = Arc::new(with_normals(mesh, normals));
        let v = t.get("primitive").expect("present");
        self.admit(&v, &format!("the primitive \"{name}\""), mesh.heap_bytes())?;
        self.loaded(1, mesh.heap_bytes());
        self.meshes.insert(key, mesh.clone());
        Ok((MeshSource::One(mesh), fit))
    }

    fn read_file(&mut self, t: &Table) -> Result<(MeshSource, Option<f32>)> {
        let f = t.get("file").expect("present");
        let path = t.doc.resolve(f.str()?);
        let (normals, fit) = read_normals_and_fit(t)?;
        t.finish_kind("a mesh file")?;
        f.require_file(
            &path,
            "a mesh file: name an .obj, .gltf or .glb file",
            false,
        )?;
        if !path.exists() {
            return Err(f.error(ErrorKind::MeshFileMissing {
                key: "file".to_owned(),
                context: t.ctx.clone(),
                path,
            }));
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        // The file's size bounds what it decodes to: checked before it is read, and what it
        // decoded to is counted after.
        let file_bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
        let file_estimate = file_bytes.saturating_mul(MESH_FILE_EXPANSION);
        let mesh_error = |source| {
            f.error(ErrorKind::Mesh {
                key: "file".to_owned(),
                context: t.ctx.clone(),
                source,
            })
        };
        match ext.as_str() {
            "obj" => {
                let key = format!("file:{}:{normals:?}", path.display());
                if let Some(m) = self.meshes.get(&key) {
                    return Ok((MeshSource::One(m.clone()), fit));
                }
                self.admit(&f, &format!("reading {}", path.display()), file_estimate)?;
                let mesh = Arc::new(crate::mesh::obj::load(&path, normals).map_err(mesh_error)?);
                self.loaded(1, mesh.heap_bytes());
                self.meshes.insert(key, mesh.clone());
                Ok((MeshSource::One(mesh), fit))
            }
            "gltf" | "glb" => {
                let key = (path.clone(), format!("{normals:?}"));
                if let Some(p) = self.gltf.get(&key) {
                    return Ok((MeshSource::Gltf(p.clone()), fit));
                }
                self.admit(&f, &format!("reading {}", path.display()), file_estimate)?;
                let prims = Arc::new(crate::mesh::gltf::load(&path, normals).map_err(mesh_error)?);
                // Primitives that share a decoded mesh count it once.
                let mut seen = std::collections::HashSet::new();
                let distinct: Vec<&Arc<Mesh>> = prims
                    .iter()
                    .map(|p| &p.mesh)
                    .filter(|m| seen.insert(Arc::as_ptr(m)))
                    .collect();
                let bytes = distinct.iter().map(|m| m.heap_bytes()).sum();
                self.admit(&f, &format!("the meshes of {}", path.display()), bytes)?;
                self.loaded(distinct.len(), bytes);
                self.gltf.insert(key, prims.clone());
                Ok((MeshSource::Gltf(prims), fit))
            }
            _ => Err(f.error(ErrorKind::UnknownMeshFormat {
                key: "file".to_owned(),
                context: t.ctx.clone(),
                path,
                extension: ext,
            })),
        }
    }
}

/// The keys every mesh takes: `normals` and `fit`.
fn read_normals_and_fit(t: &Table) -> Result<(Normals, Option<f32>)> {
    let normals = t.opt("normals", Normals::Auto, |v| {
        v.choice(
            "normals",
            &[
                ("auto", Normals::Auto),
                ("smooth", Normals::Smooth),
                ("flat", Normals::Flat),
            ],
        )
    })?;
    let fit = t.opt("fit", None, |v| v.positive().map(Some))?;
    Ok((normals, fit))
}

/// The mesh table's parameters as written, to share identical primitives.
fn params_key(t: &Table) -> String {
    t.keys()
        .iter()
        .map(|(k, _)| format!("{k}={}", t.written(k)))
        .collect::<Vec<_>>()
        .join(";")
}

fn with_normals(mut mesh: Mesh, normals: Normals) -> Mesh {
    match normals {
        Normals::Auto => {}
        Normals::Smooth => {
            mesh.normals = crate::mesh::normals::smooth(&mesh.positions, &mesh.triangles)
        }
        Normals::Flat => mesh.flatten(),
    }
    mesh
}

/// `fit = s`: scale uniformly so the largest extent of `bounds` is `s`, centred on the origin.
pub(super) fn fit_matrix(fit: Option<f32>, bounds: Aabb) -> Mat4 {
    match fit {
        Some(s) => {
            let extent = bounds.size().max_element();
            let k = if extent > 0.0 { s / extent } else { 1.0 };
            Mat4::from_scale(Vec3::splat(k)) * Mat4::from_translation(-bounds.center())
        }
        None => Mat4::IDENTITY,
    }
}

/// The primitive `name` with the parameters of its table `t`.
fn build_primitive(t: &Table, name: &str) -> Result<Mesh> {
    let radius = |default: f32| t.opt("radius", default, |v| v.positive());
    let segments = |default: u32| t.opt("segments", default, |v| v.u32_in(3, 65536));
    // Each count alone is bounded; their product is the vertex count, bounded too.
    let grid = |a: u32, b: u32, keys: [&str; 2]| -> Result<()> {
        let vertices = (u64::from(a) + 1) * (u64::from(b) + 1);
        if vertices > MAX_PRIMITIVE_VERTICES {
            // One of the two was given (their defaults are small): point at it.
            let v = match keys.iter().find_map(|k| t.get(k)) {
                Some(v) => v,
                None => t.require(keys[0], None)?,
            };
            return Err(v.invalid(format!(
                "{a} {} x {b} {} makes {vertices} vertices; at most {MAX_PRIMITIVE_VERTICES} \
                 are allowed",
                keys[0], keys[1]
            )));
        }
        Ok(())
    };
    Ok(match name {
        "uv-sphere" => {
            let r = radius(1.0)?;
            let (seg, rings) = (segments(64)?, t.opt("rings", 32, |v| v.u32_in(2, 65536))?);
            grid(seg, rings, ["segments", "rings"])?;
            primitives::uv_sphere(r, seg, rings)
        }
        "icosphere" => {
            primitives::icosphere(radius(1.0)?, t.opt("subdivisions", 3, |v| v.u32_in(0, 8))?)
        }
        "box" => primitives::cuboid(t.opt("size", Vec3::ONE, positive_vec3)?),
        "plane" => {
            let s = t.opt("size", Vec2::ONE, |v| {
                let s = v.vec2()?;
                if s.min_element() <= 0.0 {
                    return Err(v.out_of_range(
                        format!("[{}, {}]", s.x, s.y),
                        "both sizes must be greater than 0",
                    ));
                }
                Ok(s)
            })?;
            match primitives::plane(s.x, s.y) {
                Some(p) => p,
                // Only a size given so small that its area underflows.
                None => {
                    return Err(t
                        .require("size", None)?
                        .invalid("the plane is too small to have a normal"));
                }
            }
        }
        "quad" => {
            let c = t.opt("center", Vec3::ZERO, |v| v.vec3())?;
            let u = t.require("u", Some("half the first edge, [x, y, z]"))?;
            let v = t.require("v", Some("half the second edge, [x, y, z]"))?;
            let (uu, vv) = (u.vec3()?, v.vec3()?);
            primitives::quad(c, uu, vv).ok_or_else(|| {
                v.invalid("u and v are parallel (or zero), so the quad has no area")
            })?
        }
        "disc" => primitives::disc(radius(1.0)?, segments(64)?),
        "torus" => {
            let major = t.opt("major_radius", 1.0, |v| v.positive())?;
            let minor = t.opt("minor_radius", 0.25, |v| v.positive())?;
            let (seg, sides) = (segments(48)?, t.opt("sides", 24, |v| v.u32_in(3, 65536))?);
            grid(seg, sides, ["segments", "sides"])?;
            primitives::torus(major, minor, seg, sides)
        }
        "cylinder" => primitives::cylinder(
            radius(1.0)?,
            t.opt("height", 2.0, |v| v.positive())?,
            segments(48)?,
            t.opt("caps", true, |v| v.bool())?,
        ),
        _ => primitives::teapot(),
    })
}

fn positive_vec3(v: &Value) -> Result<Vec3> {
    let s = v.vec3()?;
    if s.min_element() <= 0.0 {
        return Err(v.out_of_range(
            format!("[{}, {}, {}]", s.x, s.y, s.z),
            "every size must be greater than 0",
        ));
    }
    Ok(s)
}
