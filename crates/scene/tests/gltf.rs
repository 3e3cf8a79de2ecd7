//! glTF 2.0: files built here (JSON with a base64 buffer, JSON with a .bin file, and GLB)
//! load with their node transforms, and their materials map to `Material::Pbr` with their
//! factors, including KHR_materials_ior, KHR_materials_transmission and
//! KHR_materials_volume, and what is not supported is reported. Broken files are errors,
//! never panics. (Textures: tests/gltf_textures.rs.)

use crate::support;

use glam::{Mat4, Quat, Vec3};
use scene::mesh::gltf::{self, GltfPrimitive};
use scene::mesh::obj::Normals;
use scene::mesh::primitives;
use scene::{ErrorKind, Material, MeshError, Pbr};
use support::gltf_writer::base64;

/// The primitive's material, which must be `Material::Pbr`.
fn pbr(m: &Option<Material>) -> &Pbr {
    match m {
        Some(Material::Pbr(p)) => p,
        m => panic!("a glTF material maps to pbr: {m:?}"),
    }
}

/// The unit box as a glTF buffer: positions, normals, u16 indices.
fn box_buffer() -> (Vec<u8>, usize, usize) {
    let m = primitives::unit_box();
    let mut buf = Vec::new();
    for p in &m.positions {
        for c in p.to_array() {
            buf.extend(c.to_le_bytes());
        }
    }
    for n in &m.normals {
        for c in n.to_array() {
            buf.extend(c.to_le_bytes());
        }
    }
    for t in &m.triangles {
        for &i in t {
            buf.extend((i as u16).to_le_bytes());
        }
    }
    (buf, m.vertex_count(), m.triangle_count() * 3)
}

/// A glTF document: a parent node translated by (1, 2, 3) with two children — a cube scaled
/// by 2 and turned 90° about z (glass: transmission + ior 2.0) and a cube by matrix with four
/// primitives (plain transmission, metal, rough dielectric, no material) — and `buffer_uri`
/// as the buffer (`None`: the GLB binary chunk).
fn document(buffer_uri: Option<&str>, byte_length: usize, nv: usize, ni: usize) -> String {
    let uri = buffer_uri
        .map(|u| format!(r#""uri": "{u}","#))
        .unwrap_or_default();
    let q = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let prim =
        |m: &str| format!(r#"{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2{m}}}"#);
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior"],
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [
    {{"name": "parent", "translation": [1, 2, 3], "children": [1, 2]}},
    {{"name": "glass", "mesh": 0, "scale": [2, 2, 2], "rotation": [{}, {}, {}, {}]}},
    {{"name": "mixed", "mesh": 1, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,-5,0,1]}}
  ],
  "meshes": [
    {{"name": "cube", "primitives": [{}]}},
    {{"name": "parts", "primitives": [{}, {}, {}, {}]}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"baseColorFactor": [0.9, 1.0, 1.0, 1.0], "metallicFactor": 0.0}},
     "extensions": {{"KHR_materials_transmission": {{"transmissionFactor": 1.0}}, "KHR_materials_ior": {{"ior": 2.0}},
                     "KHR_materials_volume": {{"thicknessFactor": 1.0}}}}}},
    {{"extensions": {{"KHR_materials_transmission": {{"transmissionFactor": 0.5}}}},
     "pbrMetallicRoughness": {{"metallicFactor": 0.0}}}},
    {{"pbrMetallicRoughness": {{"baseColorFactor": [1.0, 0.8, 0.3, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.1}}}},
    {{"pbrMetallicRoughness": {{"baseColorFactor": [0.2, 0.4, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}}}}
  ],
  "buffers": [{{{uri} "byteLength": {byte_length}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": {pv}}},
    {{"buffer": 0, "byteOffset": {pv}, "byteLength": {pv}}},
    {{"buffer": 0, "byteOffset": {iv}, "byteLength": {il}}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": {nv}, "type": "VEC3", "min": [-0.5,-0.5,-0.5], "max": [0.5,0.5,0.5]}},
    {{"bufferView": 1, "componentType": 5126, "count": {nv}, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5123, "count": {ni}, "type": "SCALAR"}}
  ]
}}"#,
        q.x,
        q.y,
        q.z,
        q.w,
        prim(r#", "material": 0"#),
        prim(r#", "material": 1"#),
        prim(r#", "material": 2"#),
        prim(r#", "material": 3"#),
        prim(""),
        pv = 12 * nv,
        iv = 24 * nv,
        il = 2 * ni,
    )
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(b);
    out
}

fn check_document(prims: &[GltfPrimitive]) {
    assert_eq!(prims.len(), 5);
    let by_name = |n: &str| {
        prims.iter().find(|p| p.name == n).unwrap_or_else(|| {
            panic!(
                "no {n} in {:?}",
                prims.iter().map(|p| &p.name).collect::<Vec<_>>()
            )
        })
    };
    for p in prims {
        assert_eq!((p.mesh.vertex_count(), p.mesh.triangle_count()), (24, 12));
        p.mesh.validate().expect("valid");
    }
    // World transform = parent (translate 1, 2, 3) × child (T R S): (0.5, 0, 0) → scale 2 →
    // (1, 0, 0) → 90° about z → (0, 1, 0) → + (1, 2, 3) = (1, 3, 3).
    let glass = by_name("glass/cube#0");
    let p = glass.transform.transform_point3(Vec3::new(0.5, 0.0, 0.0));
    assert!((p - Vec3::new(1.0, 3.0, 3.0)).length() < 1e-5, "{p}");
    let g = pbr(&glass.material);
    assert_eq!(g.ior, 2.0, "KHR_materials_ior");
    assert_eq!(g.base_color, Vec3::new(0.9, 1.0, 1.0));
    assert_eq!((g.metallic, g.transmission), (0.0, 1.0));
    assert_eq!(
        g.volume.map(|v| v.thickness),
        Some(1.0),
        "KHR_materials_volume"
    );
    // The matrix node: translation (0, −5, 0) under the parent.
    let plain = by_name("mixed/parts#0");
    assert_eq!(
        plain.transform,
        Mat4::from_translation(Vec3::new(1.0, -3.0, 3.0))
    );
    // Without KHR_materials_volume transmission is thin-walled.
    let thin = pbr(&plain.material);
    assert_eq!((thin.transmission, thin.volume), (0.5, None));
    assert_eq!(thin.ior, 1.5, "glTF's default index");
    let metal = pbr(&by_name("mixed/parts#1").material);
    assert_eq!(metal.base_color, Vec3::new(1.0, 0.8, 0.3));
    assert_eq!((metal.metallic, metal.roughness), (1.0, 0.1));
    let rough = pbr(&by_name("mixed/parts#2").material);
    assert_eq!(rough.base_color, Vec3::new(0.2, 0.4, 0.6));
    assert_eq!((rough.metallic, rough.roughness), (0.0, 0.5));
    assert!(!rough.textures.any());
    assert!(prims.iter().all(|p| p.material_warnings.is_empty()));
    assert_eq!(
        by_name("mixed/parts#3").material,
        None,
        "no material: the scene decides"
    );
}

#[test]
fn gltf_with_a_data_uri_buffer() {
    let (buf, nv, ni) = box_buffer();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&buf));
    let json = document(Some(&uri), buf.len(), nv, ni);
    let prims =
        gltf::from_slice(json.as_bytes(), None, Normals::Auto).unwrap_or_else(|e| panic!("{e}"));
    check_document(&prims);
}

#[test]
fn glb_with_a_binary_chunk() {
    let (buf, nv, ni) = box_buffer();
    let json = document(None, buf.len(), nv, ni);
    let bytes = glb(&json, &buf);
    let prims = gltf::from_slice(&bytes, None, Normals::Auto).unwrap_or_else(|e| panic!("{e}"));
    check_document(&prims);
}

#[test]
fn gltf_in_a_scene_with_an_external_buffer() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (buf, nv, ni) = box_buffer();
    std::fs::create_dir(dir.path().join("models")).expect("mkdir");
    std::fs::write(dir.path().join("models/cube data.bin"), &buf).expect("write bin");
    std::fs::write(
        dir.path().join("models/cubes.gltf"),
        document(Some("cube%20data.bin"), buf.len(), nv, ni),
    )
    .expect("write gltf");
    let scene_text = r#"
[[object]]
name = "set"
mesh = { file = "models/cubes.gltf" }
translate = [10, 0, 0]

[[object]]
name = "override"
mesh = { file = "models/cubes.gltf" }
material = { type = "phong", color = [1, 0, 0] }
"#;
    std::fs::write(dir.path().join("scene.toml"), scene_text).expect("write scene");
    let s = scene::load(dir.path().join("scene.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.objects.len(), 10, "five primitives, twice");
    let glass = s
        .objects
        .iter()
        .find(|o| o.name == "set/glass/cube#0")
        .expect("named set/glass/cube#0");
    // The object's transform applies over the file's: (1, 3, 3) + (10, 0, 0).
    let p = glass.transform.transform_point3(Vec3::new(0.5, 0.0, 0.0));
    assert!((p - Vec3::new(11.0, 3.0, 3.0)).length() < 1e-5, "{p}");
    assert!(matches!(&glass.material, Material::Pbr(p) if p.transmission == 1.0));
    // Without a glTF material the default Phong; with `material` given, it overrides all.
    let bare = s
        .objects
        .iter()
        .find(|o| o.name == "set/mixed/parts#3")
        .expect("bare part");
    assert_eq!(bare.material, Material::default());
    assert!(
        s.objects
            .iter()
            .filter(|o| o.name.starts_with("override/"))
            .all(|o| matches!(&o.material, Material::Phong(p) if p.color == Vec3::X))
    );
    // The file is read once: both objects share its meshes.
    let a = s
        .objects
        .iter()
        .find(|o| o.name == "set/glass/cube#0")
        .expect("a");
    let b = s
        .objects
        .iter()
        .find(|o| o.name == "override/glass/cube#0")
        .expect("b");
    assert!(std::sync::Arc::ptr_eq(&a.mesh, &b.mesh));
}

#[test]
fn broken_gltf_is_an_error_not_a_panic() {
    let (buf, nv, ni) = box_buffer();
    let good_uri = format!("data:application/octet-stream;base64,{}", base64(&buf));
    let good = document(Some(&good_uri), buf.len(), nv, ni);
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("not JSON", b"{ this is not json".to_vec()),
        ("empty", Vec::new()),
        (
            // Found by fuzzing: the gltf crate subtracted the header from this unchecked.
            "GLB header stating 4 bytes",
            [&b"glTF\x02\0\0\0\x04\0\0\0"[..], &[0u8; 40]].concat(),
        ),
        (
            "truncated GLB",
            glb(&document(None, buf.len(), nv, ni), &buf)[..40].to_vec(),
        ),
        (
            "buffer shorter than declared",
            document(
                Some(&format!(
                    "data:application/octet-stream;base64,{}",
                    base64(&buf[..100])
                )),
                buf.len(),
                nv,
                ni,
            )
            .into_bytes(),
        ),
        (
            "bad base64",
            document(
                Some("data:application/octet-stream;base64,@@@@"),
                buf.len(),
                nv,
                ni,
            )
            .into_bytes(),
        ),
        (
            "missing external buffer",
            document(Some("nowhere.bin"), buf.len(), nv, ni).into_bytes(),
        ),
        (
            "positions as VEC2",
            good.replacen(r#""type": "VEC3", "min""#, r#""type": "VEC2", "min""#, 1)
                .into_bytes(),
        ),
        (
            "draco required",
            good.replacen(
                r#""extensionsUsed""#,
                r#""extensionsRequired": ["KHR_draco_mesh_compression"], "extensionsUsed""#,
                1,
            )
            .into_bytes(),
        ),
        (
            "index beyond the vertices",
            good.replacen(
                &format!(r#""count": {nv}, "type": "VEC3", "min""#),
                r#""count": 3, "type": "VEC3", "min""#,
                1,
            )
            .into_bytes(),
        ),
    ];
    for (what, bytes) in cases {
        let r = gltf::from_slice(
            &bytes,
            Some(std::path::Path::new("/nonexistent")),
            Normals::Auto,
        );
        match r {
            Ok(p) => panic!("{what}: loaded {} primitives", p.len()),
            Err(e) => assert!(
                matches!(
                    e,
                    MeshError::Gltf { .. }
                        | MeshError::Io { .. }
                        | MeshError::IndexOutOfRange { .. }
                ),
                "{what}: {e:?}"
            ),
        }
    }
    // In a scene, the error names the file key and its line.
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("bad.glb"), b"glTF junk").expect("write");
    std::fs::write(
        dir.path().join("s.toml"),
        "[[object]]\nmesh = { file = \"bad.glb\" }\n",
    )
    .expect("write");
    let e = scene::load(dir.path().join("s.toml")).expect_err("a broken GLB");
    assert!(
        matches!(e.kind(), ErrorKind::Mesh { key, source: MeshError::Gltf { .. }, .. } if key == "file"),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (Some(2), Some(17)));
}

/// One triangle's buffer, 52 bytes: three positions (view 0), one u32 sparse index (view 1)
/// and one sparse position (view 2).
fn triangle_bytes() -> Vec<u8> {
    let mut buf = Vec::new();
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        buf.extend(c.to_le_bytes());
    }
    buf.extend(0u32.to_le_bytes());
    for c in [0.5f32, 0.5, 0.0] {
        buf.extend(c.to_le_bytes());
    }
    buf
}

/// A glTF of [`triangle_bytes`]: `accessor` is accessor 0 (POSITION), `node` the fields of
/// the mesh node besides `"mesh": 0`, `uri` the buffer (`None`: a data URI).
fn triangle(accessor: &str, node: &str, uri: Option<&str>) -> String {
    let uri = uri.map_or_else(
        || {
            format!(
                "data:application/octet-stream;base64,{}",
                base64(&triangle_bytes())
            )
        },
        str::to_owned,
    );
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0{node}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
  "buffers": [{{"uri": "{uri}", "byteLength": 52}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 36}},
                  {{"buffer": 0, "byteOffset": 36, "byteLength": 4}},
                  {{"buffer": 0, "byteOffset": 40, "byteLength": 12}}],
  "accessors": [{accessor}]}}"#
    )
}

const GOOD_POSITIONS: &str = r#"{"bufferView": 0, "componentType": 5126, "count": 3,
  "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}"#;

/// A POSITION accessor with `count` and, after it, `rest` (a view or a sparse block).
fn positions(count: u64, rest: &str) -> String {
    format!(
        r#"{{"componentType": 5126, "count": {count}, "type": "VEC3",
  "min": [0, 0, 0], "max": [1, 1, 0]{rest}}}"#
    )
}

fn gltf_error(json: &str) -> String {
    match gltf::from_slice(json.as_bytes(), None, Normals::Auto) {
        Ok(p) => panic!("loaded {} primitives from {json}", p.len()),
        Err(MeshError::Gltf { message }) => message,
        Err(e) => panic!("{e:?}"),
    }
}

#[test]
fn accessor_counts_are_bounded_by_what_the_file_holds() {
    let prims = gltf::from_slice(
        triangle(GOOD_POSITIONS, "", None).as_bytes(),
        None,
        Normals::Auto,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(prims[0].mesh.vertex_count(), 3);

    let sparse = r#", "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5125},
  "values": {"bufferView": 2}}"#;
    // Sparse without a view: nothing in the file holds the zeros, so the count is capped
    // (5e9 allocated 60 GB before). Just over the cap keeps a regression cheap.
    for count in [(1u64 << 22) + 1, 5_000_000_000] {
        let m = gltf_error(&triangle(&positions(count, sparse), "", None));
        assert_eq!(
            m,
            format!(
                "POSITION accessor 0: count {count} without a bufferView is more than the \
                 4194304 elements supported (nothing in the file holds them)"
            )
        );
    }
    // With a view, a count near 2^62 wrapped the reader's end offset to a few vertices.
    let big = (1u64 << 62) + 3;
    let m = gltf_error(&triangle(&positions(big, r#", "bufferView": 0"#), "", None));
    assert_eq!(
        m,
        format!(
            "POSITION accessor 0: {big} elements of 12 bytes (stride 12, from offset 0) do not \
             fit in the 36 bytes of bufferViews[0]"
        )
    );
    let m = gltf_error(&triangle(&positions(4, r#", "bufferView": 0"#), "", None));
    assert!(m.contains("4 elements of 12 bytes"), "{m}");
    // Sparse counts: zero, more than the accessor, more than their views hold.
    for (n, want) in [
        (0, "sparse count 0 must be 1..=3"),
        (4, "sparse count 4 must be 1..=3"),
        (2, "sparse indices: 2 elements of 4 bytes"),
    ] {
        let s = sparse.replace(r#""count": 1"#, &format!(r#""count": {n}"#));
        let m = gltf_error(&triangle(
            &positions(3, &format!(r#", "bufferView": 0{s}"#)),
            "",
            None,
        ));
        assert!(m.contains(want), "{n}: {m}");
    }
    // A view that does not fit its buffer.
    let json = triangle(GOOD_POSITIONS, "", None).replace(
        r#""byteOffset": 40, "byteLength": 12"#,
        r#""byteOffset": 18446744073709551000, "byteLength": 12"#,
    );
    let m = gltf_error(&json.replace(r#""bufferView": 0,"#, r#""bufferView": 2,"#));
    assert!(
        m.contains("bufferViews[2] (offset 18446744073709551000, length 12) does not fit in its buffer of 52 bytes"),
        "{m}"
    );
}

#[test]
fn node_transforms_that_are_not_finite_are_refused_and_zero_scale_hides() {
    let m = gltf_error(&triangle(
        GOOD_POSITIONS,
        r#", "matrix": [1e39,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]"#,
        None,
    ));
    assert!(m.starts_with("nodes[0]: its matrix is not finite"), "{m}");
    assert!(
        m.ends_with("give it finite numbers or remove the node"),
        "{m}"
    );
    // A zero matrix or a zero scale is glTF's way to hide a node: it is left out, not drawn
    // as a degenerate mesh (here the file's only node, so nothing is left to draw).
    for node in [
        r#", "name": "flat", "matrix": [0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0]"#,
        r#", "scale": [1, 0, 1]"#,
    ] {
        let loaded = gltf::from_slice(
            triangle(GOOD_POSITIONS, node, None).as_bytes(),
            None,
            Normals::Auto,
        );
        let e = loaded.err().unwrap_or_else(|| panic!("{node}: loaded"));
        assert!(
            e.to_string().ends_with("the file has no triangle meshes"),
            "{node}: {e}"
        );
    }
    // An ordinary matrix still loads, placed by it.
    let prims = gltf::from_slice(
        triangle(
            GOOD_POSITIONS,
            r#", "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 1,0,0,1]"#,
            None,
        )
        .as_bytes(),
        None,
        Normals::Auto,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        prims[0].transform.transform_point3(Vec3::X),
        Vec3::new(3.0, 0.0, 0.0)
    );
}

#[test]
fn buffer_uris_resolve_inside_the_model_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("sub")).expect("mkdir");
    let buf = triangle_bytes();
    std::fs::write(dir.path().join("outside.bin"), &buf).expect("write");
    std::fs::write(models.join("inside.bin"), &buf).expect("write");
    let load = |uri: &str| {
        let file = models.join("m.gltf");
        std::fs::write(&file, triangle(GOOD_POSITIONS, "", Some(uri))).expect("write gltf");
        gltf::load(&file, Normals::Auto)
    };
    for uri in [
        "inside.bin",
        "sub/../inside.bin",
        "./inside.bin",
        "in%73ide.bin",
    ] {
        let prims = load(uri).unwrap_or_else(|e| panic!("{uri}: {e}"));
        assert_eq!(prims[0].mesh.vertex_count(), 3, "{uri}");
    }
    let absolute = dir.path().join("outside.bin").display().to_string();
    for (uri, why) in [
        ("../outside.bin", "leads out of the model's folder"),
        ("%2e%2e/outside.bin", "leads out of the model's folder"),
        ("sub/../../outside.bin", "leads out of the model's folder"),
        (absolute.as_str(), "is an absolute path"),
        ("%2Ftmp%2Fx.bin", "is an absolute path"),
        (
            "file:///etc/passwd",
            "has the scheme `file:`, which is not read",
        ),
    ] {
        let m = match load(uri) {
            Ok(_) => panic!("{uri}: read"),
            Err(MeshError::Gltf { message }) => message,
            Err(e) => panic!("{uri}: {e:?}"),
        };
        assert_eq!(
            m,
            format!(
                "{}: buffers[0] URI `{uri}` {why}; a model's files must lie in the folder of \
                 its glTF file (`{}`) or below it: copy the file there and name it relatively",
                models.join("m.gltf").display(),
                models.display()
            )
        );
    }
}

/// A square pyramid (base y = 0 from −1 to 1, apex (0, 1, 0)) without NORMAL, 96 bytes:
/// five positions (view 0) and eighteen u16 indices (view 1), counter-clockwise seen from
/// outside. One primitive per entry of `materials` (each `"material": k`), or one without
/// a material when it is empty; `textures` are the document's texture and image arrays.
fn pyramid(materials: &[&str], textures: &str) -> String {
    let mut buf = Vec::new();
    for p in [
        [-1.0f32, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
        [0.0, 1.0, 0.0],
    ] {
        for c in p {
            buf.extend(c.to_le_bytes());
        }
    }
    for i in [3u16, 2, 4, 2, 1, 4, 1, 0, 4, 0, 3, 4, 0, 1, 2, 0, 2, 3] {
        buf.extend(i.to_le_bytes());
    }
    let prims: Vec<String> = if materials.is_empty() {
        vec![r#"{"attributes": {"POSITION": 0}, "indices": 1}"#.to_owned()]
    } else {
        (0..materials.len())
            .map(|k| {
                format!(r#"{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": {k}}}"#)
            })
            .collect()
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior"],
  "nodes": [{{"mesh": 0}}],
  "meshes": [{{"name": "pyramid", "primitives": [{}]}}],
  "materials": [{}]{textures},
  "buffers": [{{"uri": "data:application/octet-stream;base64,{}", "byteLength": 96}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 60}}, {{"buffer": 0, "byteOffset": 60, "byteLength": 36}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3",
                  "min": [-1, 0, -1], "max": [1, 1, 1]}},
                {{"bufferView": 1, "componentType": 5123, "count": 18, "type": "SCALAR"}}]}}"#,
        prims.join(", "),
        materials.join(", "),
        base64(&buf)
    )
}

#[test]
fn a_mesh_without_normals_gets_flat_normals_as_the_spec_requires() {
    // glTF 2.0 §3.7.2.1: "When normals are not specified, client implementations MUST
    // calculate flat normals." Every corner of every triangle carries that triangle's face
    // normal, computed here from its corners; the four sides and the base differ.
    let prims = gltf::from_slice(pyramid(&[], "").as_bytes(), None, Normals::Auto).unwrap();
    let m = &prims[0].mesh;
    assert_eq!(m.triangles.len(), 6);
    let mut faces: Vec<Vec3> = Vec::new();
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let n = (b - a).cross(c - a).normalize();
        for i in t {
            let vn = m.normals[*i as usize];
            assert!(
                (vn - n).length() < 1e-5,
                "corner normal {vn}, face normal {n}"
            );
        }
        if !faces.iter().any(|f| (*f - n).length() < 1e-5) {
            faces.push(n);
        }
    }
    assert_eq!(faces.len(), 5, "four sides and a base: {faces:?}");
    // The side facing +z leans toward +y by 45°.
    let front = Vec3::new(0.0, 1.0, 1.0).normalize();
    assert!(faces.iter().any(|f| (*f - front).length() < 1e-5));
    // Asked for, smooth normals are still smooth: the apex is shared by four sides.
    let smooth = gltf::from_slice(pyramid(&[], "").as_bytes(), None, Normals::Smooth).unwrap();
    let s = &smooth[0].mesh;
    let apex = s.positions.iter().position(|p| p.y == 1.0).unwrap();
    assert!(
        (s.normals[apex] - Vec3::Y).length() < 1e-5,
        "{}",
        s.normals[apex]
    );
}

#[test]
fn materials_map_to_pbr_and_what_is_not_supported_is_reported() {
    let materials = [
        r#"{"name": "thin", "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_ior": {"ior": 1.5}}}"#,
        r#"{"name": "solid", "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_volume": {"thicknessFactor": 0.5, "attenuationDistance": 3,
              "attenuationColor": [0.5, 0.8, 1]}, "KHR_materials_ior": {"ior": 1.33}}}"#,
        r#"{"name": "rough metal", "pbrMetallicRoughness": {"metallicFactor": 1.0, "roughnessFactor": 0.7}}"#,
        r#"{"name": "cutout", "alphaMode": "MASK", "emissiveFactor": [1, 2, 3],
            "extensions": {"KHR_materials_sheen": {}, "KHR_materials_clearcoat": {},
              "KHR_materials_emissive_strength": {"emissiveStrength": 2}}}"#,
    ];
    let prims = gltf::from_slice(pyramid(&materials, "").as_bytes(), None, Normals::Auto).unwrap();
    assert_eq!(prims.len(), 4);
    let thin = pbr(&prims[0].material);
    assert_eq!((thin.transmission, thin.volume, thin.ior), (1.0, None, 1.5));
    let solid = pbr(&prims[1].material);
    let v = solid.volume.expect("a volume");
    assert_eq!((v.thickness, v.attenuation_distance), (0.5, 3.0));
    assert_eq!(v.attenuation_color, Vec3::new(0.5, 0.8, 1.0));
    assert_eq!(solid.ior, 1.33);
    let metal = pbr(&prims[2].material);
    assert_eq!((metal.metallic, metal.roughness), (1.0, 0.7));
    // glTF's defaults: metallic 1, roughness 1, white.
    let cutout = pbr(&prims[3].material);
    assert_eq!((cutout.metallic, cutout.roughness), (1.0, 1.0));
    assert_eq!(cutout.base_color, Vec3::ONE);
    assert_eq!(
        cutout.emissive,
        Vec3::new(2.0, 4.0, 6.0),
        "× emissiveStrength"
    );
    // Only what is not supported is reported, one line each, naming the material.
    for p in &prims[..3] {
        assert!(p.material_warnings.is_empty(), "{:?}", p.material_warnings);
    }
    assert_eq!(
        prims[3].material_warnings,
        [
            "material \"cutout\": alphaMode Mask drawn opaque (alpha is not read)",
            "material \"cutout\": extensions KHR_materials_clearcoat, KHR_materials_sheen not \
             supported (ignored)"
        ]
    );
    assert!(prims.iter().all(|p| p.mesh_warnings.is_empty()));
    // A texture whose image cannot be read is an error naming the material and the slot.
    let textured =
        [r#"{"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}"#];
    let textures = r#", "textures": [{"source": 0}], "images": [{"uri": "missing.png"}]"#;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let e = gltf::from_slice(
        pyramid(&textured, textures).as_bytes(),
        Some(dir),
        Normals::Auto,
    )
    .expect_err("the image is missing");
    let m = e.to_string();
    assert!(
        m.contains("material \"textured\", baseColorTexture, images[0] `missing.png`: cannot read"),
        "{m}"
    );
    // Without a folder, an external image cannot be resolved: also an error, not a panic.
    let e = gltf::from_slice(pyramid(&textured, textures).as_bytes(), None, Normals::Auto)
        .expect_err("no folder");
    assert!(e.to_string().contains("baseColorTexture"), "{e}");
}

#[test]
fn a_mesh_placed_by_many_nodes_is_decoded_once() {
    // 400 nodes placing one mesh (a file of many instances): one decoded mesh, shared.
    let (buf, nv, ni) = box_buffer();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&buf));
    let nodes: Vec<String> = (0..400)
        .map(|i| format!(r#"{{"mesh": 0, "translation": [{}, 0, 0]}}"#, 3 * i))
        .collect();
    let node_list: Vec<String> = (0..400).map(|i| i.to_string()).collect();
    let doc = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [{}]}}],
  "nodes": [{}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "buffers": [{{"uri": "{uri}", "byteLength": {}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": {}}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": {}}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": {nv}, "type": "VEC3",
      "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
    {{"bufferView": 1, "componentType": 5123, "count": {ni}, "type": "SCALAR"}}
  ]
}}"#,
        node_list.join(", "),
        nodes.join(", "),
        buf.len(),
        nv * 12,
        nv * 24,
        ni * 2,
    );
    let prims = gltf::from_slice(doc.as_bytes(), None, Normals::Auto).expect("loads");
    assert_eq!(prims.len(), 400);
    assert!(
        prims
            .iter()
            .all(|p| std::sync::Arc::ptr_eq(&p.mesh, &prims[0].mesh)),
        "every instance shares the one decoded mesh"
    );
    // Each instance keeps its own placement.
    let xs: Vec<f32> = prims.iter().map(|p| p.transform.w_axis.x).collect();
    let mut sorted = xs.clone();
    sorted.sort_by(f32::total_cmp);
    sorted.dedup();
    assert_eq!(sorted.len(), 400, "400 distinct placements");
}

#[test]
fn a_mesh_shared_by_several_nodes_is_placed_once_per_instance() {
    // Each mesh is read once and copied per instance (so a hierarchy placing it 50 000
    // times fails fast at the instance bound instead of reading it each time): the copies
    // carry their node's name and transform. Node 0 has children 1 and 2, each the mesh
    // with its own translation, and node 1 holds node 2 again: three instances.
    let json = triangle(GOOD_POSITIONS, "", None).replace(
        r#""scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],"#,
        r#""scenes": [{"nodes": [0]}],
  "nodes": [{"children": [1, 2]},
            {"name": "a", "mesh": 0, "translation": [1, 0, 0], "children": [2]},
            {"name": "b", "mesh": 0, "translation": [0, 2, 0]}],"#,
    );
    let prims = gltf::from_slice(json.as_bytes(), None, Normals::Auto)
        .unwrap_or_else(|e| panic!("{e}\n{json}"));
    let mut placed: Vec<(String, [f32; 3])> = prims
        .iter()
        .map(|p| (p.name.clone(), p.transform.w_axis.truncate().to_array()))
        .collect();
    placed.sort_by(|x, y| x.partial_cmp(y).unwrap());
    assert_eq!(
        placed,
        [
            ("a/mesh0#0".to_string(), [1.0, 0.0, 0.0]),
            ("b/mesh0#0".to_string(), [0.0, 2.0, 0.0]),
            ("b/mesh0#0".to_string(), [1.0, 2.0, 0.0]),
        ]
    );
    assert!(prims.iter().all(|p| p.mesh == prims[0].mesh));
}
