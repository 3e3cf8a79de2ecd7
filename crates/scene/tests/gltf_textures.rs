//! glTF textures, read back from files written here (tests/support/gltf_writer.rs): a
//! checker baseColor in a file of the model's folder, a roughness/metal ramp in a `data:` URI
//! and a known normal map in a buffer view. The material's slots, samplers, transforms and
//! texel values are what was written (sRGB decoded where glTF says), shared textures are
//! decoded once, tangents are made for the normal map, and a missing image, a broken PNG
//! and a path out of the folder are errors naming the file, the material and the slot.

use crate::support;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};
use scene::mesh::gltf;
use scene::mesh::obj::Normals;
use scene::texture::{MagFilter, MinFilter, Wrap, srgb_to_linear};
use scene::{Material, MeshError, Pbr};
use support::gltf_writer::{Gltf, Vertices, png};

/// The checker: 8x8 texels, cells of 2x2, bytes 40 and 220 (R), G = 10·i, B = 10·j, A 255.
fn checker() -> Vec<u8> {
    let mut out = Vec::new();
    for j in 0..8u8 {
        for i in 0..8u8 {
            let on = (i / 2 + j / 2) % 2 == 0;
            out.extend([if on { 220 } else { 40 }, 10 * i, 10 * j, 255]);
        }
    }
    out
}

/// 16x2: G (roughness) rises with i, B (metal) falls, R (occlusion) 255 − 8i.
fn ramp() -> Vec<u8> {
    let mut out = Vec::new();
    for _ in 0..2 {
        for i in 0..16u8 {
            out.extend([255 - 8 * i, 16 * i, 255 - 16 * i, 255]);
        }
    }
    out
}

/// 4x4 normals: (128 + 20 i, 128 − 20 j, 230).
fn normals() -> Vec<u8> {
    let mut out = Vec::new();
    for j in 0..4u8 {
        for i in 0..4u8 {
            out.extend([128 + 20 * i, 128 - 20 * j, 230, 255]);
        }
    }
    out
}

/// Writes the model into `dir` (the baseColor image at `checker_uri`, holding
/// `checker_bytes` at `checker_file` when given) and returns the .gltf path.
fn write_model(dir: &Path, checker_uri: &str, checker_file: Option<(&str, Vec<u8>)>) -> PathBuf {
    let mut g = Gltf::default();
    for e in [
        "KHR_texture_transform",
        "KHR_materials_emissive_strength",
        "KHR_materials_ior",
        "KHR_materials_transmission",
        "KHR_materials_volume",
    ] {
        g.uses(e);
    }
    let quad = scene::mesh::primitives::quad(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
    let uvs = quad.uvs.clone().unwrap();
    let uvs1: Vec<Vec2> = uvs.iter().map(|u| *u * 2.0).collect();
    let img_checker = g.image_uri(checker_uri);
    let img_ramp = g.image_data_uri(&png(16, 2, &ramp()), "image/png");
    let img_normal = g.image_in_buffer(&png(4, 4, &normals()), "image/png");
    // Sampler 0: nearest, clamp along s, mirrored along t. Sampler 1: linear, no mips.
    let s0 = g.sampler(r#""magFilter": 9728, "minFilter": 9984, "wrapS": 33071, "wrapT": 33648"#);
    let s1 = g.sampler(r#""magFilter": 9729, "minFilter": 9729"#);
    let t_checker = g.texture(img_checker, Some(s0));
    let t_ramp = g.texture(img_ramp, Some(s1));
    let t_normal = g.texture(img_normal, None);
    let tiles = g.material(&format!(
        r#"{{"name": "tiles",
      "pbrMetallicRoughness": {{"baseColorFactor": [0.5, 1, 1, 1], "metallicFactor": 0.75,
        "roughnessFactor": 0.5,
        "baseColorTexture": {{"index": {t_checker}, "extensions": {{"KHR_texture_transform":
          {{"offset": [0.5, 0], "rotation": 0.3, "scale": [2, 3], "texCoord": 1}}}}}},
        "metallicRoughnessTexture": {{"index": {t_ramp}}}}},
      "normalTexture": {{"index": {t_normal}, "scale": 0.8}},
      "occlusionTexture": {{"index": {t_ramp}, "strength": 0.5}},
      "emissiveTexture": {{"index": {t_checker}}},
      "emissiveFactor": [1, 0.5, 0.25],
      "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 4}},
        "KHR_materials_ior": {{"ior": 1.7}},
        "KHR_materials_transmission": {{"transmissionFactor": 0.3,
          "transmissionTexture": {{"index": {t_ramp}}}}},
        "KHR_materials_volume": {{"thicknessFactor": 0.2, "attenuationDistance": 2,
          "attenuationColor": [1, 0.5, 0.5]}}}}}}"#
    ));
    let shared = g.material(&format!(
        r#"{{"name": "shared", "alphaMode": "BLEND",
      "pbrMetallicRoughness": {{"baseColorTexture": {{"index": {t_checker}}}}}}}"#
    ));
    let v = Vertices {
        positions: &quad.positions,
        normals: Some(&quad.normals),
        uvs: Some(&uvs),
        uvs1: Some(&uvs1),
        tangents: None,
        triangles: &quad.triangles,
    };
    g.mesh("panel", &v, Some(tiles));
    g.mesh("other", &v, Some(shared));
    std::fs::create_dir_all(dir.join("tex")).unwrap();
    std::fs::write(dir.join("model.bin"), g.bin()).unwrap();
    if let Some((file, bytes)) = checker_file {
        std::fs::write(dir.join(file), bytes).unwrap();
    }
    let path = dir.join("model.gltf");
    std::fs::write(&path, g.json(Some("model.bin"))).unwrap();
    path
}

fn pbr(p: &gltf::GltfPrimitive) -> &Pbr {
    match &p.material {
        Some(Material::Pbr(m)) => m,
        m => panic!("{}: {m:?}", p.name),
    }
}

#[test]
fn textures_read_back_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_model(
        dir.path(),
        "tex/checker.png",
        Some(("tex/checker.png", png(8, 8, &checker()))),
    );
    let prims = gltf::load(&path, Normals::Auto).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(prims.len(), 2);
    let panel = prims.iter().find(|p| p.name.starts_with("panel")).unwrap();
    let other = prims.iter().find(|p| p.name.starts_with("other")).unwrap();
    let m = pbr(panel);
    // Factors.
    assert_eq!(m.base_color, Vec3::new(0.5, 1.0, 1.0));
    assert_eq!((m.metallic, m.roughness), (0.75, 0.5));
    assert_eq!(m.emissive, Vec3::new(4.0, 2.0, 1.0), "emissive × strength");
    assert_eq!(m.ior, 1.7);
    assert_eq!(m.transmission, 0.3);
    assert_eq!((m.normal_scale, m.occlusion_strength), (0.8, 0.5));
    let vol = m.volume.expect("KHR_materials_volume");
    assert_eq!(vol.thickness, 0.2);
    assert_eq!(vol.attenuation_distance, 2.0);
    assert_eq!(vol.attenuation_color, Vec3::new(1.0, 0.5, 0.5));

    // baseColor: sampler 0, KHR_texture_transform with its texCoord override, sRGB texels.
    let base = m.textures.base_color.as_ref().expect("baseColorTexture");
    let s = base.texture.sampler;
    assert_eq!(
        (s.wrap_s, s.wrap_t),
        (Wrap::ClampToEdge, Wrap::MirroredRepeat)
    );
    assert_eq!(
        (s.mag, s.min),
        (MagFilter::Nearest, MinFilter::NearestMipmapNearest)
    );
    assert_eq!(base.tex_coord, 1, "texCoord from the transform");
    let tr = base.transform.expect("transform");
    assert_eq!(tr.offset, Vec2::new(0.5, 0.0));
    assert_eq!(tr.rotation, 0.3);
    assert_eq!(tr.scale, Vec2::new(2.0, 3.0));
    let (w, h) = (base.texture.width, base.texture.height);
    assert_eq!((w, h), (8, 8));
    assert_eq!(base.texture.level_count(), 4, "8 → 4 → 2 → 1");
    for (t, c) in base.texture.texels.iter().zip(checker().chunks(4)) {
        for k in 0..3 {
            assert_eq!(t[k], srgb_to_linear(c[k] as f32 / 255.0));
        }
        assert_eq!(t.w, 1.0);
    }
    // Row 0 of the image is v = 0: texel (3, 0) at uv (3.5/8, 0.5/8), under nearest.
    let at = base.texture.sample(Vec2::new(3.5 / 8.0, 0.5 / 8.0));
    assert_eq!(at.y, srgb_to_linear(30.0 / 255.0));
    assert_eq!(at.z, 0.0);
    // The transform picks TEXCOORD_1 and applies T·R·S.
    let uv = base.uv(Vec2::new(0.1, 0.2), Vec2::new(0.3, 0.4));
    assert!((uv - tr.apply(Vec2::new(0.3, 0.4))).length() < 1e-7);

    // metallicRoughness: linear, sampler 1 (no mips), glTF's default for unset wraps.
    let mr = m
        .textures
        .metallic_roughness
        .as_ref()
        .expect("metallicRoughness");
    assert_eq!(mr.texture.sampler.min, MinFilter::Linear);
    assert_eq!(mr.texture.sampler.wrap_s, Wrap::Repeat);
    assert!(mr.texture.mips.is_empty());
    assert_eq!(mr.tex_coord, 0);
    assert_eq!(mr.transform, None);
    for (t, c) in mr.texture.texels.iter().zip(ramp().chunks(4)) {
        assert_eq!(t.to_array(), [0, 1, 2, 3].map(|k| c[k] as f32 / 255.0));
    }
    // Occlusion and transmission name the same texture, linear too: one Texture.
    let occ = m.textures.occlusion.as_ref().unwrap();
    let trn = m.textures.transmission.as_ref().unwrap();
    assert!(Arc::ptr_eq(&occ.texture, &mr.texture));
    assert!(Arc::ptr_eq(&trn.texture, &mr.texture));
    // Emissive names the checker, sRGB: the baseColor's Texture. So does the other
    // material's baseColor.
    let em = m.textures.emissive.as_ref().unwrap();
    assert!(Arc::ptr_eq(&em.texture, &base.texture));
    let other_base = pbr(other).textures.base_color.as_ref().unwrap();
    assert!(Arc::ptr_eq(&other_base.texture, &base.texture));
    assert_eq!(other_base.tex_coord, 0);
    assert_eq!(other_base.transform, None);

    // The normal map from the buffer view: linear, the default sampler (trilinear, repeat).
    let n = m.textures.normal.as_ref().expect("normalTexture");
    assert_eq!(n.texture.sampler.min, MinFilter::LinearMipmapLinear);
    assert_eq!(n.texture.sampler.mag, MagFilter::Linear);
    for (t, c) in n.texture.texels.iter().zip(normals().chunks(4)) {
        assert_eq!(t.to_array(), [0, 1, 2, 3].map(|k| c[k] as f32 / 255.0));
    }
    // No TANGENT in the file and a normal texture: MikkTSpace tangents, dP/du = +x here.
    let tangents = panel.mesh.tangents.as_ref().expect("tangents generated");
    for t in tangents {
        assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
        // v rises along +y here, so the image's up (−v) is −y = −(n × t).
        assert_eq!(t.w, -1.0, "dP/dv = +y = n × t");
    }
    assert!(
        other.mesh.tangents.is_none(),
        "no normal texture, no tangents"
    );
    assert_eq!(panel.mesh.uvs1.as_ref().unwrap()[2], Vec2::new(2.0, 2.0));

    // What is not supported is reported, naming the material.
    assert!(
        panel.material_warnings.is_empty(),
        "{:?}",
        panel.material_warnings
    );
    assert_eq!(
        other.material_warnings.len(),
        1,
        "{:?}",
        other.material_warnings
    );
    let w = &other.material_warnings[0];
    assert!(
        w.contains("material \"shared\": alphaMode Blend drawn opaque"),
        "{w}"
    );
    assert!(w.starts_with(&path.display().to_string()), "{w}");
}

fn load_error(path: &Path) -> String {
    match gltf::load(path, Normals::Auto) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(MeshError::Gltf { message }) => message,
        Err(e) => panic!("{e:?}"),
    }
}

#[test]
fn texture_errors_name_the_file_material_slot_and_image() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    // Missing file.
    let path = write_model(&models, "tex/nothere.png", None);
    let m = load_error(&path);
    // (Either material may be read first: both name the image.)
    assert!(
        m.starts_with(&format!("{}: material \"", path.display())),
        "{m}"
    );
    assert!(
        m.contains("\", baseColorTexture, images[0] `tex/nothere.png`: "),
        "{m}"
    );
    assert!(m.contains("cannot read"), "{m}");
    assert!(m.contains("nothere.png"), "{m}");
    // A broken PNG (the signature, then junk).
    let mut junk = b"\x89PNG\r\n\x1a\n".to_vec();
    junk.extend([7u8; 40]);
    let path = write_model(&models, "tex/broken.png", Some(("tex/broken.png", junk)));
    let m = load_error(&path);
    assert!(
        m.starts_with(&format!("{}: material \"", path.display())),
        "{m}"
    );
    assert!(
        m.contains("\", baseColorTexture, images[0] `tex/broken.png`: cannot decode"),
        "{m}"
    );
    // Not an image at all.
    let path = write_model(
        &models,
        "tex/text.png",
        Some(("tex/text.png", b"hello, world".to_vec())),
    );
    let m = load_error(&path);
    assert!(m.contains("baseColorTexture"), "{m}");
    assert!(m.contains("neither PNG nor JPEG"), "{m}");
    // A path out of the model's folder, though the file exists there.
    std::fs::write(dir.path().join("outside.png"), png(8, 8, &checker())).unwrap();
    let path = write_model(&models, "../outside.png", None);
    let m = load_error(&path);
    assert!(
        m.starts_with(&format!("{}: material \"", path.display())),
        "{m}"
    );
    assert!(
        m.contains("\", baseColorTexture, images[0] `../outside.png`: "),
        "{m}"
    );
    assert!(m.contains("leads out of the model's folder"), "{m}");
    // And in a scene, the error is the mesh key's.
    std::fs::write(
        dir.path().join("s.toml"),
        "[[object]]\nmesh = { file = \"models/model.gltf\" }\n",
    )
    .unwrap();
    let e = scene::load(dir.path().join("s.toml")).expect_err("the texture is outside");
    assert!(
        e.to_string().contains("leads out of the model's folder"),
        "{e}"
    );
}

#[test]
fn file_tangents_are_used_and_broken_ones_replaced() {
    // A quad with TANGENT = (0, 1, 0, -1) in the file and a normal texture: kept as given.
    let dir = tempfile::tempdir().unwrap();
    let quad = scene::mesh::primitives::quad(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
    let uvs = quad.uvs.clone().unwrap();
    let build = |tangents: &[glam::Vec4]| {
        let mut g = Gltf::default();
        let img = g.image_data_uri(&png(4, 4, &normals()), "image/png");
        let t = g.texture(img, None);
        let m = g.material(&format!(
            r#"{{"name": "bumpy", "normalTexture": {{"index": {t}}}}}"#
        ));
        g.mesh(
            "q",
            &Vertices {
                positions: &quad.positions,
                normals: Some(&quad.normals),
                uvs: Some(&uvs),
                uvs1: None,
                tangents: Some(tangents),
                triangles: &quad.triangles,
            },
            Some(m),
        );
        g.json(None)
    };
    let given = vec![glam::Vec4::new(0.0, 2.0, 0.0, -1.0); 4];
    let prims = gltf::from_slice(build(&given).as_bytes(), Some(dir.path()), Normals::Auto)
        .unwrap_or_else(|e| panic!("{e}"));
    let t = prims[0].mesh.tangents.as_ref().unwrap();
    assert!(
        t.iter().all(|t| *t == glam::Vec4::new(0.0, 1.0, 0.0, -1.0)),
        "{t:?}"
    );
    // Zero tangents: replaced by MikkTSpace's, with a warning.
    let zero = vec![glam::Vec4::ZERO; 4];
    let prims = gltf::from_slice(build(&zero).as_bytes(), Some(dir.path()), Normals::Auto)
        .unwrap_or_else(|e| panic!("{e}"));
    let t = prims[0].mesh.tangents.as_ref().unwrap();
    assert!(
        t.iter().all(|t| (t.truncate() - Vec3::X).length() < 1e-5),
        "{t:?}"
    );
    assert!(
        prims[0].mesh_warnings[0].contains("MikkTSpace tangents used instead"),
        "{:?}",
        prims[0].mesh_warnings
    );
}
