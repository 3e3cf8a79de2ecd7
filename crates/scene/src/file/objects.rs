//! `[[object]]`: mesh, transform, material and environment.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};

use super::reader::{Result, Table, Value};
use crate::camera::Camera;
use crate::environment::{ObjectEnvironment, SphereMapSource, SphereMapView};
use crate::error::ErrorKind;
use crate::material::{
    Checker, Glass, Interfaces, Ior, Material, MirrorMaterial, MirrorShading, Phong,
};
use crate::mesh::gltf::GltfPrimitive;
use crate::mesh::obj::Normals;
use crate::mesh::{Mesh, primitives};
use crate::object::{Object, trs};
use crate::optics;

/// Every key of a `mesh` table; which apply depends on the primitive ([`primitive_keys`]).
const MESH_KEYS: [&str; 17] = [
    "primitive",
    "file",
    "normals",
    "fit",
    "radius",
    "segments",
    "rings",
    "subdivisions",
    "size",
    "center",
    "u",
    "v",
    "major_radius",
    "minor_radius",
    "sides",
    "height",
    "caps",
];
/// Keys every mesh takes.
const COMMON_MESH_KEYS: [&str; 2] = ["normals", "fit"];

/// The primitives and their own keys.
const PRIMITIVES: [(&str, &[&str]); 9] = [
    ("uv-sphere", &["radius", "segments", "rings"]),
    ("icosphere", &["radius", "subdivisions"]),
    ("box", &["size"]),
    ("plane", &["size"]),
    ("quad", &["center", "u", "v"]),
    ("disc", &["radius", "segments"]),
    (
        "torus",
        &["major_radius", "minor_radius", "segments", "sides"],
    ),
    ("cylinder", &["radius", "height", "segments", "caps"]),
    ("teapot", &[]),
];

fn primitive_keys(name: &str) -> Vec<&'static str> {
    let own = PRIMITIVES
        .iter()
        .find(|(n, _)| *n == name)
        .map_or(&[][..], |(_, k)| *k);
    let mut keys = vec!["primitive"];
    keys.extend_from_slice(own);
    keys.extend_from_slice(&COMMON_MESH_KEYS);
    keys
}

/// Reads objects, sharing meshes between objects that ask for the same one.
pub(crate) struct Loader<'c> {
    camera: &'c Camera,
    meshes: HashMap<String, Arc<Mesh>>,
    gltf: HashMap<(PathBuf, String), GltfParts>,
}

/// A glTF file's primitives, each with its shared mesh.
type GltfParts = Arc<Vec<(GltfPrimitive, Arc<Mesh>)>>;

/// What a `mesh` table gives.
enum MeshSource {
    One(Arc<Mesh>),
    /// A glTF file: its primitives with their node transforms and materials.
    Gltf(GltfParts),
}

impl<'c> Loader<'c> {
    pub fn new(camera: &'c Camera) -> Self {
        Loader {
            camera,
            meshes: HashMap::new(),
            gltf: HashMap::new(),
        }
    }

    /// One `[[object]]`: usually one object, one per primitive for a glTF file.
    pub fn read_object(&mut self, t: &Table, index: usize) -> Result<Vec<Object>> {
        t.check_keys(&[
            "name",
            "mesh",
            "translate",
            "rotate",
            "scale",
            "matrix",
            "material",
            "environment",
        ])?;
        let name = t.opt("name", format!("object {}", index + 1), |v| {
            v.str().map(str::to_owned)
        })?;
        let mesh_value = t.require(
            "mesh",
            Some(
                "e.g. `mesh = { primitive = \"uv-sphere\" }` or `mesh = { file = \"model.obj\" }`",
            ),
        )?;
        let (source, fit) = self.read_mesh(&mesh_value)?;
        let transform = read_transform(t)?;
        let material = match t.get("material") {
            Some(v) => Some(read_material(&v)?),
            None => None,
        };
        let env_value = t.get("environment");
        let env = match &env_value {
            Some(v) => Some(read_object_environment(v, self.camera)?),
            None => None,
        };

        let mut out = Vec::new();
        match source {
            MeshSource::One(mesh) => {
                let fit = fit_matrix(fit, mesh.bounds());
                let material = material.unwrap_or_default();
                let environment =
                    check_environment(&material, env, env_value.as_ref(), self.camera)?;
                out.push(Object {
                    name,
                    mesh,
                    transform: transform * fit,
                    material,
                    environment,
                });
            }
            MeshSource::Gltf(prims) => {
                // Fit the whole file (all primitives as the file places them), not each part.
                let mut bounds: Option<crate::mesh::Aabb> = None;
                for (p, mesh) in prims.iter() {
                    let b = mesh.bounds().transformed(p.transform);
                    bounds = Some(match bounds {
                        Some(a) => crate::mesh::Aabb {
                            min: a.min.min(b.min),
                            max: a.max.max(b.max),
                        },
                        None => b,
                    });
                }
                let fit = bounds.map_or(Mat4::IDENTITY, |b| fit_matrix(fit, b));
                for (p, mesh) in prims.iter() {
                    let material = material
                        .clone()
                        .or_else(|| p.material.clone())
                        .unwrap_or_default();
                    let environment =
                        check_environment(&material, env.clone(), env_value.as_ref(), self.camera)?;
                    out.push(Object {
                        name: format!("{name}/{}", p.name),
                        mesh: mesh.clone(),
                        transform: transform * fit * p.transform,
                        material,
                        environment,
                    });
                }
            }
        }
        Ok(out)
    }

    /// A `mesh` table: the mesh (shared when already loaded) and its `fit`.
    fn read_mesh(&mut self, v: &Value) -> Result<(MeshSource, Option<f32>)> {
        let t = v.table()?;
        // List the keys of the mesh's kind when it is known, all mesh keys otherwise.
        let kind_keys: Vec<&str> = match (t.get("primitive"), t.get("file")) {
            (Some(p), None) => match p.str() {
                Ok(name) if PRIMITIVES.iter().any(|(n, _)| *n == name) => primitive_keys(name),
                _ => MESH_KEYS.to_vec(),
            },
            (None, Some(_)) => vec!["file", "normals", "fit"],
            _ => MESH_KEYS.to_vec(),
        };
        t.check_keys_listing(&MESH_KEYS, &kind_keys)?;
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
        match (t.get("primitive"), t.get("file")) {
            (Some(_), Some(f)) => Err(f.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: "`primitive` and `file` both give the mesh; keep one".to_owned(),
            })),
            (None, None) => Err(t.error(ErrorKind::MissingKey {
                key: "primitive".to_owned(),
                context: t.ctx.clone(),
                hint: Some(format!(
                    "give `primitive` (one of: {}) or `file` (.obj, .gltf, .glb)",
                    PRIMITIVES.map(|p| p.0).join(", ")
                )),
            })),
            (Some(p), None) => {
                let names: Vec<(&str, &str)> = PRIMITIVES.iter().map(|(n, _)| (*n, *n)).collect();
                let name = p.choice("primitive", &names)?;
                t.check_applicable(&primitive_keys(name), &format!("primitive \"{name}\""))?;
                let mesh = read_primitive(&t, name)?;
                let key = format!("{name}:{}:{normals:?}", mesh_params_key(&t));
                let mesh = self
                    .meshes
                    .entry(key)
                    .or_insert_with(|| Arc::new(with_normals(mesh, normals)))
                    .clone();
                Ok((MeshSource::One(mesh), fit))
            }
            (None, Some(f)) => {
                t.check_applicable(&["file", "normals", "fit"], "a mesh file")?;
                let path = t.doc.resolve(f.str()?);
                if !path.is_file() {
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
                        let mesh =
                            Arc::new(crate::mesh::obj::load(&path, normals).map_err(mesh_error)?);
                        self.meshes.insert(key, mesh.clone());
                        Ok((MeshSource::One(mesh), fit))
                    }
                    "gltf" | "glb" => {
                        let key = (path.clone(), format!("{normals:?}"));
                        if let Some(p) = self.gltf.get(&key) {
                            return Ok((MeshSource::Gltf(p.clone()), fit));
                        }
                        let prims = crate::mesh::gltf::load(&path, normals).map_err(mesh_error)?;
                        let prims: Vec<_> = prims
                            .into_iter()
                            .map(|p| {
                                let m = Arc::new(p.mesh.clone());
                                (p, m)
                            })
                            .collect();
                        let prims = Arc::new(prims);
                        self.gltf.insert(key, prims.clone());
                        Ok((MeshSource::Gltf(prims), fit))
                    }
                    _ => Err(f.error(ErrorKind::UnknownName {
                        key: "file".to_owned(),
                        context: t.ctx.clone(),
                        what: "mesh format".to_owned(),
                        value: format!(".{ext}"),
                        expected: vec![".obj".into(), ".gltf".into(), ".glb".into()],
                        suggestion: None,
                    })),
                }
            }
        }
    }
}

/// The mesh table's parameters as written, to share identical primitives.
fn mesh_params_key(t: &Table) -> String {
    t.keys()
        .iter()
        .map(|(k, _)| {
            format!(
                "{k}={}",
                t.doc
                    .src
                    .get(t.get(k).map(|v| v.span()).unwrap_or(0..0))
                    .unwrap_or("")
            )
        })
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
fn fit_matrix(fit: Option<f32>, bounds: crate::mesh::Aabb) -> Mat4 {
    match fit {
        Some(s) => {
            let extent = bounds.size().max_element();
            let k = if extent > 0.0 { s / extent } else { 1.0 };
            Mat4::from_scale(Vec3::splat(k)) * Mat4::from_translation(-bounds.center())
        }
        None => Mat4::IDENTITY,
    }
}

/// The most vertices a built-in primitive may have (a 2048 x 2048 grid): far beyond any
/// smooth-looking sphere, well below what exhausts memory.
const MAX_PRIMITIVE_VERTICES: u64 = 1 << 22;

fn read_primitive(t: &Table, name: &str) -> Result<Mesh> {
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
            let (seg, rings) = (segments(64)?, t.opt("rings", 32, |v| v.u32_in(2, 65536))?);
            grid(seg, rings, ["segments", "rings"])?;
            primitives::uv_sphere(radius(1.0)?, seg, rings)
        }
        "icosphere" => {
            primitives::icosphere(radius(1.0)?, t.opt("subdivisions", 3, |v| v.u32_in(0, 8))?)
        }
        "box" => primitives::cuboid(t.opt("size", Vec3::ONE, |v| positive_vec3(v))?),
        "plane" => {
            let s = t.opt("size", glam::Vec2::ONE, |v| {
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
            let (seg, sides) = (segments(48)?, t.opt("sides", 24, |v| v.u32_in(3, 65536))?);
            grid(seg, sides, ["segments", "sides"])?;
            primitives::torus(
                t.opt("major_radius", 1.0, |v| v.positive())?,
                t.opt("minor_radius", 0.25, |v| v.positive())?,
                seg,
                sides,
            )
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

/// `translate` / `rotate` / `scale` (T · R · S), or `matrix`.
fn read_transform(t: &Table) -> Result<Mat4> {
    if let Some(m) = t.get("matrix") {
        for k in ["translate", "rotate", "scale"] {
            if let Some(span) = t.key_span(k) {
                return Err(t.doc.error(
                    &span,
                    ErrorKind::Conflict {
                        context: t.ctx.clone(),
                        message: format!(
                            "`{k}` and `matrix` both place the object; use one or the other"
                        ),
                    },
                ));
            }
        }
        let expected = "4 rows of 4 numbers [[...], [...], [...], [...]] (row-major, as written)";
        let rows = m.array(expected)?;
        if rows.len() != 4 {
            return Err(m.wrong(expected));
        }
        let mut r = [[0.0f32; 4]; 4];
        for (out, row) in r.iter_mut().zip(&rows) {
            *out = row.numbers::<4>(expected)?;
        }
        if r[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(
                rows[3].invalid("the last row must be [0, 0, 0, 1]: an object transform is affine")
            );
        }
        // Written row by row, as matrices are printed (bench/SCENES.md); glam stores columns.
        let matrix = Mat4::from_cols_array_2d(&r).transpose();
        if matrix.determinant().abs() < 1e-12 {
            return Err(m.invalid("the matrix is singular (determinant 0): it flattens the object"));
        }
        return Ok(matrix);
    }
    let translate = t.opt("translate", Vec3::ZERO, |v| v.vec3())?;
    let rotation = t.opt("rotate", Mat3::IDENTITY, super::read_rotation)?;
    let scale = t.opt("scale", Vec3::ONE, |v| {
        let s = if v.is_array() {
            v.vec3()?
        } else {
            Vec3::splat(v.f32()?)
        };
        if s.min_element().abs() == 0.0 || s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
            return Err(v.out_of_range(
                format!("[{}, {}, {}]", s.x, s.y, s.z),
                "a scale of 0 flattens the object; every factor must be nonzero",
            ));
        }
        Ok(s)
    })?;
    Ok(trs(translate, rotation, scale))
}

const MATERIAL_KEYS: [&str; 11] = [
    "type",
    "color",
    "ambient",
    "specular",
    "shininess",
    "checker",
    "tint",
    "shading",
    "ior",
    "fresnel",
    "interfaces",
];

const PHONG_KEYS: [&str; 6] = [
    "type",
    "color",
    "ambient",
    "specular",
    "shininess",
    "checker",
];
const MIRROR_KEYS: [&str; 3] = ["type", "tint", "shading"];
const GLASS_KEYS: [&str; 5] = ["type", "ior", "tint", "fresnel", "interfaces"];

fn read_material(v: &Value) -> Result<Material> {
    let t = v.table()?;
    let kind_keys: &[&str] = match t.get("type").as_ref().map(|k| k.str()) {
        None => &PHONG_KEYS,
        Some(Ok("phong")) => &PHONG_KEYS,
        Some(Ok("mirror")) => &MIRROR_KEYS,
        Some(Ok("glass")) => &GLASS_KEYS,
        _ => &MATERIAL_KEYS,
    };
    t.check_keys_listing(&MATERIAL_KEYS, kind_keys)?;
    let kind = t.opt("type", "phong", |v| {
        v.choice(
            "material type",
            &[("phong", "phong"), ("mirror", "mirror"), ("glass", "glass")],
        )
    })?;
    let owner = format!("material type \"{kind}\"");
    match kind {
        "phong" => {
            t.check_applicable(
                &[
                    "type",
                    "color",
                    "ambient",
                    "specular",
                    "shininess",
                    "checker",
                ],
                &owner,
            )?;
            let d = Phong::default();
            let checker = match t.get("checker") {
                Some(c) => {
                    let ct = c.table()?;
                    ct.check_keys(&["size", "color_a", "color_b", "space"])?;
                    if let Some(s) = ct.get("space") {
                        s.choice("checker space", &[("object-xz", ())])?;
                    }
                    let dc = Checker::default();
                    Some(Checker {
                        size: ct.opt("size", dc.size, |v| v.positive())?,
                        color_a: ct.opt("color_a", dc.color_a, |v| v.color())?,
                        color_b: ct.opt("color_b", dc.color_b, |v| v.color())?,
                    })
                }
                None => None,
            };
            Ok(Material::Phong(Phong {
                color: t.opt("color", d.color, |v| v.color())?,
                ambient: t.opt("ambient", d.ambient, |v| v.non_negative())?,
                specular: t.opt("specular", d.specular, |v| v.non_negative())?,
                shininess: t.opt("shininess", d.shininess, |v| v.non_negative())?,
                checker,
            }))
        }
        "mirror" => {
            t.check_applicable(&MIRROR_KEYS, &owner)?;
            let d = MirrorMaterial::default();
            Ok(Material::Mirror(MirrorMaterial {
                tint: t.opt("tint", d.tint, |v| v.color())?,
                shading: t.opt("shading", d.shading, |v| {
                    v.choice(
                        "shading",
                        &[
                            ("reflect", MirrorShading::Reflect),
                            ("sphere-map", MirrorShading::SphereMap),
                        ],
                    )
                })?,
            }))
        }
        _ => {
            t.check_applicable(&GLASS_KEYS, &owner)?;
            let d = Glass::default();
            Ok(Material::Glass(Glass {
                ior: t.opt("ior", d.ior, read_ior)?,
                tint: t.opt("tint", d.tint, |v| v.color())?,
                fresnel: t.opt("fresnel", d.fresnel, |v| v.bool())?,
                interfaces: t.opt("interfaces", d.interfaces, |v| {
                    v.choice(
                        "interfaces",
                        &[
                            ("single", Interfaces::Single),
                            ("double", Interfaces::Double),
                        ],
                    )
                })?,
            }))
        }
    }
}

/// `ior = 1.5`, `ior = "diamond"` or `ior = [r, g, b]`.
fn read_ior(v: &Value) -> Result<Ior> {
    let at_least_one =
        "an index of refraction is at least 1 (vacuum); the surrounding medium is vacuum";
    if v.is_str() {
        let names: Vec<(&str, f32)> = optics::IOR_TABLE.to_vec();
        return v
            .choice("index of refraction name", &names)
            .map(Ior::Scalar);
    }
    if v.is_array() {
        let [r, g, b] = v.numbers::<3>("[red, green, blue] indices")?;
        if r.min(g).min(b) < 1.0 {
            return Err(v.out_of_range(format!("[{r}, {g}, {b}]"), at_least_one));
        }
        return Ok(Ior::Rgb(Vec3::new(r, g, b)));
    }
    match v.v.get_ref() {
        toml::de::DeValue::Integer(_) | toml::de::DeValue::Float(_) => {
            Ok(Ior::Scalar(v.f32_where(|n| n >= 1.0, at_least_one)?))
        }
        _ => Err(v.wrong("a number (1.5), a name (\"diamond\") or [red, green, blue] indices")),
    }
}

const ENV_KINDS: [(&str, &str); 3] = [
    ("scene", "scene"),
    ("dynamic", "dynamic"),
    ("sphere-map", "sphere-map"),
];

/// `environment = "scene" | "dynamic" | "sphere-map"` or a table with `kind`.
fn read_object_environment(v: &Value, camera: &Camera) -> Result<ObjectEnvironment> {
    let fixed_camera = || SphereMapView::Fixed {
        eye: camera.eye,
        target: camera.target,
        up: camera.up,
    };
    if v.is_str() {
        return Ok(match v.choice("environment kind", &ENV_KINDS)? {
            "scene" => ObjectEnvironment::Scene,
            "dynamic" => ObjectEnvironment::DynamicCube {
                size: 256,
                refresh: true,
            },
            _ => ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: fixed_camera(),
                size: 512,
                quantize: None,
            }),
        });
    }
    if !v.is_table() {
        return Err(v.wrong("\"scene\", \"dynamic\", \"sphere-map\", or a table with `kind`"));
    }
    let t = v.table()?;
    t.check_keys(&["kind", "size", "refresh", "file", "view", "quantize"])?;
    let kind = t
        .require("kind", Some("\"scene\", \"dynamic\" or \"sphere-map\""))?
        .choice("environment kind", &ENV_KINDS)?;
    let owner = format!("environment kind \"{kind}\"");
    match kind {
        "scene" => {
            t.check_applicable(&["kind"], &owner)?;
            Ok(ObjectEnvironment::Scene)
        }
        "dynamic" => {
            t.check_applicable(&["kind", "size", "refresh"], &owner)?;
            Ok(ObjectEnvironment::DynamicCube {
                size: t.opt("size", 256, |v| v.u32_in(1, 4096))?,
                refresh: t.opt("refresh", true, |v| v.bool())?,
            })
        }
        _ => {
            if let Some(f) = t.get("file") {
                t.check_applicable(&["kind", "file"], "a sphere map from a file")?;
                let path = t.doc.resolve(f.str()?);
                if !path.is_file() {
                    return Err(f.error(ErrorKind::EnvironmentFileMissing {
                        key: "file".to_owned(),
                        context: t.ctx.clone(),
                        path,
                    }));
                }
                return Ok(ObjectEnvironment::SphereMap(SphereMapSource::File { path }));
            }
            t.check_applicable(&["kind", "view", "size", "quantize"], "a baked sphere map")?;
            let view = match t.get("view") {
                None => fixed_camera(),
                Some(vv) if vv.is_str() => {
                    match vv.choice("sphere-map view", &[("camera", true), ("per-view", false)])? {
                        true => fixed_camera(),
                        false => SphereMapView::PerView,
                    }
                }
                Some(vv) => {
                    let vt = vv.table()?;
                    vt.check_keys(&["eye", "target", "up"])?;
                    let eye = vt.require("eye", None)?.vec3()?;
                    let target = vt.opt("target", Vec3::ZERO, |v| v.vec3())?;
                    let up = vt.opt("up", Vec3::Y, |v| v.direction())?;
                    if (target - eye).length() <= 1e-6
                        || (target - eye).normalize().cross(up).length() < 1e-6
                    {
                        return Err(vv.invalid("the view needs an eye away from the target and an up across the view direction"));
                    }
                    SphereMapView::Fixed { eye, target, up }
                }
            };
            Ok(ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view,
                size: t.opt("size", 512, |v| v.u32_in(1, 4096))?,
                quantize: t.opt("quantize", None, |v| v.u32_in(1, 16).map(Some))?,
            }))
        }
    }
}

/// Checks that a material and an object environment fit together; sphere-map shading without
/// an environment gets a sphere map baked for the scene camera.
fn check_environment(
    material: &Material,
    env: Option<ObjectEnvironment>,
    value: Option<&Value>,
    camera: &Camera,
) -> Result<ObjectEnvironment> {
    let sphere_shading =
        matches!(material, Material::Mirror(m) if m.shading == MirrorShading::SphereMap);
    let bad = |message: &str| -> super::reader::Result<ObjectEnvironment> {
        Err(value
            .expect("an environment was given")
            .incompatible(message))
    };
    match env {
        None | Some(ObjectEnvironment::Scene) if sphere_shading => {
            Ok(ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: SphereMapView::Fixed {
                    eye: camera.eye,
                    target: camera.target,
                    up: camera.up,
                },
                size: 512,
                quantize: None,
            }))
        }
        None => Ok(ObjectEnvironment::Scene),
        Some(e) => match (material, &e) {
            (_, ObjectEnvironment::Scene) => Ok(e),
            (Material::Phong(_), _) => bad(
                "a Phong material reflects no environment; remove `environment` or use a mirror or glass material",
            ),
            (Material::Mirror(_), ObjectEnvironment::SphereMap(_)) if !sphere_shading => {
                bad("a sphere map needs `shading = \"sphere-map\"` in the mirror material")
            }
            (Material::Mirror(_), ObjectEnvironment::DynamicCube { .. }) if sphere_shading => bad(
                "`shading = \"sphere-map\"` looks up a sphere map, not a dynamic cube map; use kind = \"sphere-map\"",
            ),
            (Material::Glass(_), ObjectEnvironment::SphereMap(_)) => {
                bad("glass refracts through a cube map; use kind = \"scene\" or \"dynamic\"")
            }
            _ => Ok(e),
        },
    }
}
