//! glTF 2.0 (`.gltf` with external or `data:` buffers, and binary `.glb`), read with the `gltf`
//! crate (its JSON and accessors; images are decoded here): meshes, node transforms,
//! materials and their textures.
//!
//! Every triangle primitive of every mesh node of the default scene becomes one
//! [`GltfPrimitive`] with the node's world transform (parent × child, glTF column-major
//! matrices or TRS). A primitive without `NORMAL` gets flat normals, as the glTF 2.0
//! specification requires (§3.7.2.1); `TEXCOORD_0`, `TEXCOORD_1` and `TANGENT` are read, and
//! a primitive whose material has a normal texture but no `TANGENT` gets MikkTSpace tangents
//! (§3.7.2.1). Every metallic-roughness material becomes [`Material::Pbr`] with its factors
//! and textures (`KHR_materials_emissive_strength`, `KHR_materials_ior`,
//! `KHR_materials_transmission`, `KHR_materials_volume`, `KHR_texture_transform`; see the
//! `gltf_material` module). What is not supported (alpha modes other than opaque, other
//! material extensions) is reported, one line per material, in
//! [`GltfPrimitive::material_warnings`]; a texture that cannot be read is an error naming
//! the file, the material, the slot and the image.
//! Compressed meshes (`KHR_draco_mesh_compression`, `EXT_meshopt_compression`) are refused with
//! an error naming the extension.
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::Mesh;
use super::gltf_material::Materials;
use super::obj::Normals;
use crate::error::MeshError;
use crate::material::Material;

/// One triangle primitive of a glTF file, placed by its node.
#[derive(Clone, Debug)]
pub struct GltfPrimitive {
    /// `node name/mesh name#k` (names from the file, or their indices).
    pub name: String,
    /// The primitive's triangles in the node's local space, shared by every node that
    /// places the same glTF mesh (a mesh is decoded once however many nodes instance it).
    pub mesh: Arc<Mesh>,
    /// The node's world transform in the file's scene (column vectors, `p' = M p`).
    pub transform: Mat4,
    /// The primitive's material mapped to ours, or `None` when it has none (glTF's default
    /// material), so the scene file's choice applies.
    pub material: Option<Material>,
    /// What the material mapping left out of that material, one line each, naming it
    /// (`material "glass": alphaMode Blend drawn opaque ...`): to be shown where the
    /// material is used.
    pub material_warnings: Vec<String>,
    /// What was simplified in the mesh itself (unusable normals replaced), one line each.
    pub mesh_warnings: Vec<String>,
}

pub(super) fn err(message: impl Into<String>) -> MeshError {
    MeshError::Gltf {
        message: message.into(),
    }
}

/// Reads a `.gltf` or `.glb` file; external buffers resolve against its folder.
pub fn load(path: &Path, normals: Normals) -> Result<Vec<GltfPrimitive>, MeshError> {
    let bytes =
        super::read_file(path, super::MAX_MESH_FILE_BYTES).map_err(|source| MeshError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    read(&bytes, Some(path), path.parent(), normals)
}

/// The extensions read; a file that requires another is refused.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_texture_transform",
];

/// The most node instances a scene's hierarchy may place.
const MAX_NODE_INSTANCES: usize = 100_000;

/// Parses and validates a glTF document. The gltf crate's validation indexes a primitive's
/// `POSITION` accessor before checking that it exists (and panics on a bad index), so that
/// index is checked first, on the unvalidated document.
fn parse(bytes: &[u8]) -> Result<gltf::Gltf, MeshError> {
    // The gltf crate subtracts the 12-byte GLB header from the length the header states
    // without checking it (an overflow panic in debug builds; found by fuzzing).
    if let Some(stated) = bytes
        .strip_prefix(b"glTF")
        .and_then(|rest| rest.get(4..8))
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
        && stated < 12
    {
        return Err(err(format!(
            "the GLB header states a length of {stated} bytes, less than the 12-byte header \
             itself"
        )));
    }
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| err(e.to_string()))?;
    let json = raw.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= json.accessors.len() {
                    return Err(err(format!(
                        "meshes[{m}].primitives[{p}].attributes.{}: accessor {} does not exist \
                         (the file has {})",
                        match semantic {
                            gltf::json::validation::Checked::Valid(s) => s.to_string(),
                            gltf::json::validation::Checked::Invalid => "?".into(),
                        },
                        index.value(),
                        json.accessors.len()
                    )));
                }
            }
        }
    }
    let blob = raw.blob;
    let document =
        gltf::Document::from_json(raw.document.into_json()).map_err(|e| err(e.to_string()))?;
    Ok(gltf::Gltf { document, blob })
}

/// Reads glTF JSON or GLB bytes. `base_dir` resolves external buffer and image files
/// (`None`: only embedded buffers and images are allowed).
pub fn from_slice(
    bytes: &[u8],
    base_dir: Option<&Path>,
    normals: Normals,
) -> Result<Vec<GltfPrimitive>, MeshError> {
    read(bytes, None, base_dir, normals)
}

/// [`from_slice`], with the file's path (when there is one) for messages.
fn read(
    bytes: &[u8],
    file: Option<&Path>,
    base_dir: Option<&Path>,
    normals: Normals,
) -> Result<Vec<GltfPrimitive>, MeshError> {
    let gltf = parse(bytes)?;
    for ext in gltf.extensions_required() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            return Err(err(format!("required extension `{ext}` is not supported")));
        }
    }
    let buffers = read_buffers(&gltf, file, base_dir)?;
    let mut materials = Materials::new(&buffers, file, base_dir);

    let mut out = Vec::new();
    // Each glTF mesh decoded once, by index: four hundred nodes placing one 200k-vertex mesh
    // hold one copy of it, not four hundred.
    let mut decoded: HashMap<usize, Vec<DecodedPrimitive>> = HashMap::new();
    let mut instance =
        |mesh: &gltf::Mesh<'_>, node_name: &str, world: Mat4| -> Result<(), MeshError> {
            let prims = match decoded.entry(mesh.index()) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(decode_mesh(mesh, &buffers, normals, &mut materials)?)
                }
            };
            let mesh_name = mesh
                .name()
                .map_or_else(|| format!("mesh{}", mesh.index()), str::to_owned);
            for p in prims.iter() {
                let name = if node_name.is_empty() {
                    format!("{mesh_name}#{}", p.index)
                } else {
                    format!("{node_name}/{mesh_name}#{}", p.index)
                };
                out.push(GltfPrimitive {
                    name,
                    mesh: p.mesh.clone(),
                    transform: world,
                    material: p.material.clone(),
                    material_warnings: p.material_warnings.clone(),
                    mesh_warnings: p.mesh_warnings.clone(),
                });
            }
            Ok(())
        };
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    match scene {
        Some(scene) => {
            // The hierarchy is walked once to count its instances before any mesh is read:
            // a small file can place a mesh tens of thousands of times before the bound is
            // reached, and reading it each time took minutes (found by fuzzing).
            walk_nodes(&scene, |_, _, _| Ok(()))?;
            walk_nodes(&scene, |mesh, node_name, world| {
                instance(mesh, node_name, world)
            })?;
        }
        None => {
            // No scene: every mesh, unplaced.
            for mesh in gltf.meshes() {
                instance(&mesh, "", Mat4::IDENTITY)?;
            }
        }
    }
    if out.is_empty() {
        return Err(err("the file has no triangle meshes"));
    }
    if let Some(f) = file {
        // Warnings name the file they come from.
        for p in &mut out {
            for w in p.material_warnings.iter_mut().chain(&mut p.mesh_warnings) {
                *w = format!("{}: {w}", f.display());
            }
        }
    }
    Ok(out)
}

/// Calls `visit(mesh, node name, world transform)` for every mesh node of `scene`,
/// depth-first, leaving out nodes scaled to nothing and their children.
fn walk_nodes(
    scene: &gltf::Scene,
    mut visit: impl FnMut(&gltf::Mesh, &str, Mat4) -> Result<(), MeshError>,
) -> Result<(), MeshError> {
    // Depth-first with an explicit stack; glTF forbids cycles, but a bad file may have one,
    // so depth is bounded.
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    // A node listed as a child several times is instanced each time, so a small file can
    // describe exponentially many instances: bound the total as well.
    let mut visits = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 256 {
            return Err(err("node hierarchy deeper than 256 (a cycle?)"));
        }
        visits += 1;
        if visits > MAX_NODE_INSTANCES {
            return Err(err(format!(
                "the node hierarchy places more than {MAX_NODE_INSTANCES} node instances \
                 (nodes shared as children multiply)"
            )));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !check_transform(&node, local, world)? {
            // Scaled to nothing (glTF's way to hide a node): it and its children cover no
            // pixel, so they are left out.
            continue;
        }
        if let Some(mesh) = node.mesh() {
            let node_name = node
                .name()
                .map_or_else(|| format!("node{}", node.index()), str::to_owned);
            visit(&mesh, &node_name, world)?;
        }
        stack.extend(node.children().map(|c| (c, world, depth + 1)));
    }
    Ok(())
}

/// Refuses a node whose transform cannot place a mesh: not finite, or not invertible (a
/// matrix of zeros, a zero scale), which would flatten it and leave its normals undefined.
fn check_transform(node: &gltf::Node, local: Mat4, world: Mat4) -> Result<bool, MeshError> {
    if local.is_finite() && world.is_finite() {
        // A finite transform that is not invertible (a zero scale) hides the node: glTF
        // allows it, and it draws nothing.
        let invertible = |m: Mat4| {
            let det = m.determinant();
            det.is_finite() && det != 0.0 && m.inverse().is_finite()
        };
        return Ok(invertible(local) && invertible(world));
    }
    let name = node
        .name()
        .map_or_else(String::new, |n| format!(" (`{n}`)"));
    let form = match node.transform() {
        gltf::scene::Transform::Matrix { .. } => "matrix",
        gltf::scene::Transform::Decomposed { .. } => "translation / rotation / scale",
    };
    let what = if local.is_finite() {
        "combined with its parents' is not finite"
    } else {
        "is not finite"
    };
    Err(err(format!(
        "nodes[{}]{name}: its {form} {what}; give it finite numbers or remove the node",
        node.index()
    )))
}

/// Resolves an external buffer's URI inside `dir`, the glTF file's folder: a model's files
/// must lie in its folder or below it, so a URI that is absolute, has a scheme, or climbs
/// out with `..` (also percent-encoded, `%2e%2e`) is refused rather than read.
pub(super) fn resolve_uri(
    dir: &Path,
    uri: &str,
    what: &str,
    file: Option<&Path>,
) -> Result<std::path::PathBuf, MeshError> {
    use std::path::Component;
    let refuse = |why: &str| {
        let file = file.map_or_else(String::new, |f| format!("{}: ", f.display()));
        let folder = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        err(format!(
            "{file}{what} URI `{uri}` {why}; a model's files must lie in the folder of its \
             glTF file (`{}`) or below it: copy the file there and name it relatively",
            folder.display()
        ))
    };
    // RFC 3986 scheme: a letter, then letters, digits, `+`, `-` or `.`, then `:`.
    if let Some((scheme, _)) = uri.split_once(':')
        && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
        && scheme
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
    {
        return Err(refuse(&format!(
            "has the scheme `{scheme}:`, which is not read"
        )));
    }
    let decoded = percent_decode(uri);
    let relative = Path::new(&decoded);
    let mut depth = 0usize;
    for c in relative.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => {
                depth = depth
                    .checked_sub(1)
                    .ok_or_else(|| refuse("leads out of the model's folder"))?;
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(refuse("is an absolute path"));
            }
        }
    }
    if depth == 0 {
        return Err(refuse("names no file"));
    }
    Ok(dir.join(relative))
}

fn read_buffers(
    gltf: &gltf::Gltf,
    file: Option<&Path>,
    base_dir: Option<&Path>,
) -> Result<Vec<Vec<u8>>, MeshError> {
    let mut buffers = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| err("buffer refers to the GLB binary chunk, which is missing"))?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (header, payload) = rest
                        .split_once(',')
                        .ok_or_else(|| err("malformed data: URI"))?;
                    if !header.ends_with(";base64") {
                        return Err(err("data: URI buffers must be base64"));
                    }
                    decode_base64(payload).ok_or_else(|| err("invalid base64 in data: URI"))?
                } else {
                    let dir = base_dir.ok_or_else(|| {
                        err(format!(
                            "external buffer `{uri}` without a folder to resolve it"
                        ))
                    })?;
                    let what = format!("buffers[{}]", buffer.index());
                    let path = resolve_uri(dir, uri, &what, file)?;
                    super::read_file(&path, super::MAX_MESH_FILE_BYTES)
                        .map_err(|source| MeshError::Io { path, source })?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(err(format!(
                "buffer {} has {} bytes, the file declares {}",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Checks an accessor before the `gltf` reader sees it: the reader assumes the declared type
/// (and debug-asserts it), so a file that lies must be refused here, not panic there.
fn check_accessor(
    accessor: &gltf::Accessor,
    what: &str,
    dims: Dimensions,
    types: &[DataType],
) -> Result<(), MeshError> {
    if accessor.dimensions() != dims || !types.contains(&accessor.data_type()) {
        return Err(err(format!(
            "{what} accessor {} is {:?} {:?}, expected {dims:?} of {types:?}",
            accessor.index(),
            accessor.dimensions(),
            accessor.data_type()
        )));
    }
    if accessor.count() == 0 {
        return Err(err(format!(
            "{what} accessor {} is empty",
            accessor.index()
        )));
    }
    if accessor.sparse().is_none() && accessor.view().is_none() {
        return Err(err(format!(
            "{what} accessor {} has no data",
            accessor.index()
        )));
    }
    if accessor.data_type() != DataType::F32 && what != "indices" && !accessor.normalized() {
        return Err(err(format!(
            "{what} accessor {} is an unnormalized integer type",
            accessor.index()
        )));
    }
    check_accessor_bounds(accessor, what)
}

/// The most elements of an accessor without a buffer view (a sparse one: zeros but for its
/// substitutions), whose count no data in the file bounds: as many as a built-in primitive
/// may have vertices.
const MAX_VIEWLESS_COUNT: u64 = 1 << 22;

/// Checks that an accessor's count is what the file can hold, before anything is allocated
/// for it: its elements must lie inside its buffer view, and the view inside its buffer (the
/// `gltf` reader computes these ends unchecked, so a huge count wraps around to a few
/// elements), sparse indices and values inside theirs; without a view, the count is bounded by
/// [`MAX_VIEWLESS_COUNT`].
fn check_accessor_bounds(accessor: &gltf::Accessor, what: &str) -> Result<(), MeshError> {
    let here = |why: String| err(format!("{what} accessor {}: {why}", accessor.index()));
    let count = accessor.count() as u64;
    let elem = accessor.size() as u64;
    match accessor.view() {
        Some(view) => fits_view(&view, accessor.offset(), count, elem).map_err(here)?,
        None if count > MAX_VIEWLESS_COUNT => {
            return Err(here(format!(
                "count {count} without a bufferView is more than the {MAX_VIEWLESS_COUNT} \
                 elements supported (nothing in the file holds them)"
            )));
        }
        None => {}
    }
    // The reader counts a sparse accessor's elements in a u32, and our indices are u32.
    if count > u64::from(u32::MAX) {
        return Err(here(format!(
            "count {count} is more than the {} elements supported",
            u32::MAX
        )));
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count() as u64;
        if n == 0 || n > count {
            return Err(here(format!(
                "sparse count {n} must be 1..={count} (the accessor's count)"
            )));
        }
        let indices = sparse.indices();
        fits_view(
            &indices.view(),
            indices.offset(),
            n,
            indices.index_type().size() as u64,
        )
        .map_err(|why| here(format!("sparse indices: {why}")))?;
        let values = sparse.values();
        fits_view(&values.view(), values.offset(), n, elem)
            .map_err(|why| here(format!("sparse values: {why}")))?;
    }
    Ok(())
}

/// Whether `count >= 1` elements of `elem` bytes from `offset` fit in `view` (at its stride),
/// and the view in its buffer, counted in u64 with checks so that nothing wraps.
fn fits_view(
    view: &gltf::buffer::View,
    offset: usize,
    count: u64,
    elem: u64,
) -> Result<(), String> {
    let buffer_len = view.buffer().length() as u64;
    let view_end = (view.offset() as u64).checked_add(view.length() as u64);
    if view_end.is_none_or(|end| end > buffer_len) {
        return Err(format!(
            "bufferViews[{}] (offset {}, length {}) does not fit in its buffer of {buffer_len} \
             bytes",
            view.index(),
            view.offset(),
            view.length()
        ));
    }
    let stride = view.stride().map_or(elem, |s| s as u64);
    let need = (count.saturating_sub(1))
        .checked_mul(stride)
        .and_then(|n| n.checked_add(offset as u64))
        .and_then(|n| n.checked_add(elem));
    if need.is_none_or(|n| n > view.length() as u64) {
        return Err(format!(
            "{count} elements of {elem} bytes (stride {stride}, from offset {offset}) do not fit \
             in the {} bytes of bufferViews[{}]",
            view.length(),
            view.index()
        ));
    }
    Ok(())
}

/// One triangle primitive of a glTF mesh, decoded once and placed by every node of the mesh.
struct DecodedPrimitive {
    /// Its index in the mesh.
    index: usize,
    mesh: Arc<Mesh>,
    material: Option<Material>,
    material_warnings: Vec<String>,
    mesh_warnings: Vec<String>,
}

/// Decodes the triangle primitives of a glTF mesh (points and lines are left out).
fn decode_mesh(
    mesh: &gltf::Mesh<'_>,
    buffers: &[Vec<u8>],
    normals: Normals,
    materials: &mut Materials<'_>,
) -> Result<Vec<DecodedPrimitive>, MeshError> {
    let mesh_name = mesh
        .name()
        .map_or_else(|| format!("mesh{}", mesh.index()), str::to_owned);
    let mut out = Vec::new();
    for primitive in mesh.primitives() {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            continue; // points and lines have no surface to render
        }
        let get = |b: gltf::Buffer| buffers.get(b.index()).map(Vec::as_slice);
        let reader = primitive.reader(get);

        let pos_acc = primitive
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| err(format!("{mesh_name}: a primitive has no POSITION")))?;
        check_accessor(&pos_acc, "POSITION", Dimensions::Vec3, &[DataType::F32])?;
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| err(format!("{mesh_name}: POSITION data out of its buffer")))?
            .map(Vec3::from)
            .collect();

        let file_normals: Option<Vec<Vec3>> = match primitive.get(&gltf::Semantic::Normals) {
            Some(acc) => {
                check_accessor(&acc, "NORMAL", Dimensions::Vec3, &[DataType::F32])?;
                Some(
                    reader
                        .read_normals()
                        .ok_or_else(|| err(format!("{mesh_name}: NORMAL data out of its buffer")))?
                        .map(Vec3::from)
                        .collect(),
                )
            }
            None => None,
        };
        let read_uvs = |set: u32| -> Result<Option<Vec<Vec2>>, MeshError> {
            let Some(acc) = primitive.get(&gltf::Semantic::TexCoords(set)) else {
                return Ok(None);
            };
            let what = format!("TEXCOORD_{set}");
            check_accessor(
                &acc,
                &what,
                Dimensions::Vec2,
                &[DataType::F32, DataType::U8, DataType::U16],
            )?;
            Ok(Some(
                reader
                    .read_tex_coords(set)
                    .ok_or_else(|| err(format!("{mesh_name}: {what} data out of its buffer")))?
                    .into_f32()
                    .map(Vec2::from)
                    .collect(),
            ))
        };
        let uvs = read_uvs(0)?;
        let uvs1 = read_uvs(1)?;
        let file_tangents: Option<Vec<Vec4>> = match primitive.get(&gltf::Semantic::Tangents) {
            Some(acc) => {
                check_accessor(&acc, "TANGENT", Dimensions::Vec4, &[DataType::F32])?;
                Some(
                    reader
                        .read_tangents()
                        .ok_or_else(|| err(format!("{mesh_name}: TANGENT data out of its buffer")))?
                        .map(Vec4::from)
                        .collect(),
                )
            }
            None => None,
        };
        let indices: Vec<u32> = match primitive.indices() {
            Some(acc) => {
                check_accessor(
                    &acc,
                    "indices",
                    Dimensions::Scalar,
                    &[DataType::U8, DataType::U16, DataType::U32],
                )?;
                reader
                    .read_indices()
                    .ok_or_else(|| err(format!("{mesh_name}: index data out of its buffer")))?
                    .into_u32()
                    .collect()
            }
            None => (0..positions.len() as u32).collect(),
        };
        let triangles = assemble(mode, &indices);

        let given = file_normals.is_some();
        let usable_normals = file_normals.filter(|n| {
            n.len() == positions.len() && n.iter().all(|v| v.is_finite() && v.length() > 0.0)
        });
        let mut mesh_warnings = Vec::new();
        if normals == Normals::Auto && given && usable_normals.is_none() {
            mesh_warnings.push(format!(
                "mesh {mesh_name}#{}: NORMAL holds zero or non-finite vectors; flat normals used \
                 instead",
                primitive.index()
            ));
        }
        let from_file = usable_normals.is_some();
        let mut m = match (normals, usable_normals) {
            (Normals::Auto, Some(n)) => Mesh::new(
                positions,
                n.into_iter().map(Vec3::normalize).collect(),
                uvs,
                triangles,
            )?,
            _ => Mesh::with_smooth_normals(positions, uvs, triangles)?,
        };
        // glTF 2.0 §3.7.2.1: "When normals are not specified, client implementations MUST
        // calculate flat normals."
        let flattened = normals == Normals::Flat || (normals == Normals::Auto && !from_file);
        if flattened {
            m.flatten();
        }
        let (material, material_warnings) = match primitive.material().index() {
            Some(_) => {
                let (mat, notes) = materials.map(&primitive.material())?;
                (Some(mat), notes)
            }
            None => (None, Vec::new()),
        };
        let prim_label = format!("mesh {mesh_name}#{}", primitive.index());
        m.uvs1 = uvs1.filter(|u| u.len() == m.positions.len());
        if let Some(Material::Pbr(p)) = &material {
            // A texture of a set the mesh lacks reads uv (0, 0) everywhere: say so.
            for (slot, t) in p.textures.iter() {
                let has = if t.tex_coord == 1 {
                    m.uvs1.is_some()
                } else {
                    m.uvs.is_some()
                };
                if !has {
                    mesh_warnings.push(format!(
                        "{prim_label}: its material's {slot} reads TEXCOORD_{}, which the mesh                          lacks (the texture's corner texel applies everywhere)",
                        t.tex_coord
                    ));
                }
            }
        }
        let normal_set = match &material {
            Some(Material::Pbr(p)) => p.textures.normal.as_ref().map(|t| t.tex_coord),
            _ => None,
        };
        let tangents_given = file_tangents.is_some();
        // The file's tangents when usable: one per vertex, finite, non-zero; normalized,
        // the handedness ±1 (glTF: "W component is a sign value (-1 or +1)").
        let usable_tangents = file_tangents
            .filter(|t| {
                t.len() == m.positions.len()
                    && t.iter()
                        .all(|v| v.is_finite() && v.truncate().length() > 0.0)
            })
            .map(|t| {
                t.into_iter()
                    .map(|v| {
                        v.truncate()
                            .normalize()
                            .extend(if v.w < 0.0 { -1.0 } else { 1.0 })
                    })
                    .collect::<Vec<Vec4>>()
            });
        if tangents_given && usable_tangents.is_none() {
            mesh_warnings.push(format!(
                "{prim_label}: TANGENT holds zero or non-finite vectors; {}",
                if normal_set.is_some() {
                    "MikkTSpace tangents used instead"
                } else {
                    "ignored"
                }
            ));
        }
        if !flattened && let Some(t) = usable_tangents {
            m.tangents = Some(t);
            m.validate()?;
        } else if let Some(set) = normal_set {
            let have = if set == 1 {
                m.uvs1.is_some()
            } else {
                m.uvs.is_some()
            };
            if have {
                m.generate_tangents_for(set)?;
            }
        }
        out.push(DecodedPrimitive {
            index: primitive.index(),
            mesh: Arc::new(m),
            material,
            material_warnings,
            mesh_warnings,
        });
    }
    Ok(out)
}

/// Triangles from a triangle list, strip or fan (glTF 2.0 spec, section 3.7.2.1).
fn assemble(mode: Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => idx
            .windows(3)
            .enumerate()
            .filter_map(|(i, w)| match *w {
                // Every other triangle swaps two corners to keep the winding consistent.
                [a, b, c] if i % 2 == 0 => Some([a, b, c]),
                [a, b, c] => Some([b, a, c]),
                _ => None,
            })
            .collect(),
        Mode::TriangleFan => match idx {
            [first, rest @ ..] => rest
                .windows(2)
                .filter_map(|w| match *w {
                    [b, c] => Some([*first, b, c]),
                    _ => None,
                })
                .collect(),
            [] => Vec::new(),
        },
        _ => idx.as_chunks::<3>().0.to_vec(),
    }
}

/// How a material is named in warnings: `"its name"`, or `#index`.
pub(super) fn material_label(m: &gltf::Material) -> String {
    match (m.name(), m.index()) {
        (Some(n), _) => format!("\"{}\"", crate::error::printable(n)),
        (None, Some(i)) => format!("#{i}"),
        (None, None) => "(default)".to_owned(),
    }
}

/// Standard base64 (RFC 4648, section 4) with optional padding; `None` on any other byte.
pub(super) fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let bytes = s.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        if chunk.len() == 1 {
            return None;
        }
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        out.push((acc >> 16) as u8);
        if chunk.len() > 2 {
            out.push((acc >> 8) as u8);
        }
        if chunk.len() > 3 {
            out.push(acc as u8);
        }
    }
    Some(out)
}

/// Undoes `%XX` escapes in a relative URI (`my%20model.bin`).
fn percent_decode(uri: &str) -> String {
    let mut b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let hex = |c: u8| (c as char).to_digit(16);
    while let [c, rest @ ..] = b {
        if let [b'%', hi, lo, after @ ..] = b
            && let (Some(hi), Some(lo)) = (hex(*hi), hex(*lo))
        {
            out.push((hi * 16 + lo) as u8);
            b = after;
            continue;
        }
        out.push(*c);
        b = rest;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_known_vectors() {
        // RFC 4648 section 10 test vectors.
        for (plain, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(
                decode_base64(enc).as_deref(),
                Some(plain.as_bytes()),
                "{enc}"
            );
        }
        assert_eq!(decode_base64("Zm9v!"), None);
        assert_eq!(decode_base64("Z"), None);
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("my%20model.bin"), "my model.bin");
        assert_eq!(percent_decode("plain.bin"), "plain.bin");
        assert_eq!(percent_decode("bad%2"), "bad%2");
        assert_eq!(percent_decode("%2e%2E/x"), "../x");
        assert_eq!(percent_decode("%zz%"), "%zz%");
    }

    #[test]
    fn strips_and_fans_become_triangles_in_the_specs_order() {
        // glTF 2.0, 3.7.2.1: strip triangle i is (i, i+1, i+2), every other one flipped to
        // keep the winding; fan triangle i is (0, i+1, i+2).
        let idx = [10, 11, 12, 13, 14];
        assert_eq!(
            assemble(Mode::TriangleStrip, &idx),
            vec![[10, 11, 12], [12, 11, 13], [12, 13, 14]]
        );
        assert_eq!(
            assemble(Mode::TriangleFan, &idx),
            vec![[10, 11, 12], [10, 12, 13], [10, 13, 14]]
        );
        assert_eq!(
            assemble(Mode::Triangles, &[0, 1, 2, 3, 4, 5, 6]),
            vec![[0, 1, 2], [3, 4, 5]]
        );
        for mode in [Mode::Triangles, Mode::TriangleStrip, Mode::TriangleFan] {
            assert!(assemble(mode, &[]).is_empty());
            assert!(assemble(mode, &[1, 2]).is_empty());
        }
    }
}
