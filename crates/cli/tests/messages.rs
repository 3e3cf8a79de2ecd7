//! What the binary says about hostile or mistaken input: escape sequences and huge names come
//! out escaped and cut, and a path that names the wrong kind of thing says what it is and
//! what to give instead.

use crate::common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::{fails, ok, speculum};

fn scene_check(dir: &Path, toml: &str) -> std::process::Command {
    let path = dir.join("s.toml");
    std::fs::write(&path, toml).unwrap();
    let mut c = speculum();
    c.args(["scene", "check"]).arg(path).current_dir(dir);
    c
}

#[test]
fn escape_sequences_in_names_are_shown_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let named = "[[object]]\nname = \"a\\u001b[2Jb\\u0007\"\nmesh = { primitive = \"box\" }\n";
    let stdout = ok(scene_check(dir.path(), named));
    assert!(
        !stdout.contains('\u{1b}') && !stdout.contains('\u{7}'),
        "{stdout:?}"
    );
    assert!(
        stdout.contains("  a\\u{1b}[2Jb\\u{7}: 24 vertices"),
        "{stdout}"
    );

    let stderr = fails(scene_check(dir.path(), &format!("{named}colour = 1\n")));
    assert!(
        stderr.contains("unknown key `colour` in [[object]] #1 (\"a\\u{1b}[2Jb\\u{7}\")"),
        "{stderr}"
    );
    assert!(!stderr.contains('\u{1b}'), "{stderr:?}");

    // An escape in an unknown key, and in the excerpt of its line.
    let stderr = fails(scene_check(dir.path(), "[camera]\n\"k\\u001bx\" = 1\n"));
    assert!(stderr.contains("unknown key `k\\u{1b}x`"), "{stderr}");
    assert!(stderr.contains("2 | \"k\\u001bx\" = 1"), "{stderr}");
    assert!(!stderr.contains('\u{1b}'), "{stderr:?}");
}

#[test]
fn a_huge_unknown_key_is_cut_and_answered_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let key = "x".repeat(4_000_000);
    let start = Instant::now();
    let stderr = fails(scene_check(dir.path(), &format!("[camera]\n{key} = 1\n")));
    // The suggestion search once compared every character with every known key.
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert!(stderr.len() < 2000, "{} bytes of error", stderr.len());
    assert!(
        stderr.contains(&format!(
            "unknown key `{}… (3999920 more bytes)` in [camera]",
            "x".repeat(80)
        )),
        "{stderr}"
    );
}

#[cfg(unix)]
#[test]
fn a_mesh_or_map_that_is_not_a_file_says_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    let fifo = dir.path().join("fifo");
    common::mkfifo(&fifo);
    let cases = [
        ("folder", "/folder is a folder, not a mesh file"),
        ("fifo", "/fifo is a named pipe (fifo), not a mesh file"),
        (
            "/dev/zero",
            "/dev/zero is a character device, not a mesh file",
        ),
        ("/dev/urandom", "/dev/urandom is a character device"),
    ];
    for (file, says) in cases {
        let stderr = fails(scene_check(
            dir.path(),
            &format!("[[object]]\nmesh = {{ file = \"{file}\" }}\n"),
        ));
        assert!(
            stderr.contains("s.toml:2:17: key `file` in `mesh` of [[object]] #1: ")
                && stderr.contains(says),
            "{file}: {stderr}"
        );
        assert!(
            stderr.contains("name an .obj, .gltf or .glb file"),
            "{stderr}"
        );
    }

    let stderr = fails(scene_check(
        dir.path(),
        "[[object]]\nmesh = { primitive = \"box\" }\nmaterial = { type = \"mirror\", shading = \"sphere-map\" }\nenvironment = { kind = \"sphere-map\", file = \"folder\" }\n",
    ));
    assert!(
        stderr.contains("/folder is a folder, not a sphere-map image: name a .png"),
        "{stderr}"
    );

    let stderr = fails(scene_check(
        dir.path(),
        "[environment]\nfile = \"/dev/zero\"\n",
    ));
    assert!(
        stderr.contains(
            "s.toml:2:8: key `file` in [environment]: /dev/zero is a character device, not an environment map"
        ),
        "{stderr}"
    );

    let stderr = fails(scene_check(
        dir.path(),
        "[[object]]\nmesh = { file = \"/etc/passwd\" }\n",
    ));
    assert!(
        stderr.contains("/etc/passwd has no extension; name it .obj, .gltf or .glb"),
        "{stderr}"
    );
}

/// Six solid faces of `size` as PNGs in `dir`.
fn write_faces(dir: &Path, size: u32) {
    std::fs::create_dir_all(dir).unwrap();
    for stem in ["px", "nx", "py", "ny", "pz", "nz"] {
        image::RgbImage::from_pixel(size, size, image::Rgb([90, 120, 200]))
            .save(dir.join(format!("{stem}.png")))
            .unwrap();
    }
}

#[test]
fn two_files_of_one_face_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let faces = dir.path().join("faces");
    write_faces(&faces, 8);
    image::RgbImage::from_pixel(4, 4, image::Rgb([0, 0, 0]))
        .save(faces.join("px.jpg"))
        .unwrap();
    let mut c = speculum();
    c.arg("convert")
        .arg(&faces)
        .arg(dir.path().join("out.png"))
        .arg("--quiet");
    let stderr = fails(c);
    assert!(
        stderr.contains("2 files for the +X face (px.jpg, px.png); keep one"),
        "{stderr}"
    );
}

#[test]
fn faces_onto_a_file_says_to_name_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let faces = dir.path().join("faces");
    write_faces(&faces, 8);
    let target = dir.path().join("taken");
    std::fs::write(&target, b"keep me").unwrap();
    let mut c = speculum();
    c.arg("convert")
        .arg(&faces)
        .arg(&target)
        .args(["--to", "faces", "--quiet"]);
    let stderr = fails(c);
    assert!(
        stderr.contains(
            "exists and is not a folder; the faces layout writes six files into a folder"
        ),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
}

/// An environment map that exists but does not decode is reported where the scene names
/// it: the scene file, line and key, the excerpt with a caret, the map file and the reason.
#[test]
fn a_broken_environment_map_is_reported_at_its_scene_line() {
    let dir = tempfile::tempdir().unwrap();
    // A Radiance header promising 4×2 pixels and no pixel data.
    std::fs::write(
        dir.path().join("bad.hdr"),
        "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n",
    )
    .unwrap();
    let scenes = [
        (
            "[camera]\neye = [0, 1, 4]\n\n[environment]\nfile = \"bad.hdr\"\n",
            "s.toml:5:8: key `file` in [environment]: ",
            "5 | file = \"bad.hdr\"\n  |        ^",
        ),
        (
            "[[object]]\nmesh = { primitive = \"box\" }\n\
             material = { type = \"mirror\", shading = \"sphere-map\" }\n\
             environment = { kind = \"sphere-map\", file = \"bad.hdr\" }\n",
            "s.toml:4:45: key `file` in `environment` of [[object]] #1: ",
            "4 | environment = { kind = \"sphere-map\", file = \"bad.hdr\" }\n  | ",
        ),
    ];
    for (toml, at, excerpt) in scenes {
        std::fs::write(dir.path().join("s.toml"), toml).unwrap();
        for args in [
            &["scene", "check", "s.toml"][..],
            &["render", "s.toml", "--size", "8x4", "-o", "out.png"],
            &["trace", "s.toml", "--size", "8x4", "-q", "-o", "out.png"],
        ] {
            if args[0] == "trace" && toml.contains("sphere-map") {
                continue; // the tracer reflects the world exactly, not a sphere map
            }
            let mut c = speculum();
            c.args(args).current_dir(dir.path());
            let stderr = fails(c);
            assert!(stderr.contains(at), "{args:?}: {stderr}");
            assert!(
                stderr.contains("bad.hdr: cannot decode"),
                "{args:?}: {stderr}"
            );
            assert!(stderr.contains(excerpt), "{args:?}: {stderr}");
            assert_eq!(
                stderr.matches("s.toml").count(),
                1,
                "the scene is named once: {stderr}"
            );
            assert!(!dir.path().join("out.png").exists());
        }
    }
}

#[test]
fn gltf_materials_not_fully_supported_get_one_warning_line_each() {
    // One triangle (its buffer a .bin file) in two primitives: a blended material, and one
    // with an extension that is not read. The file is used by two objects, the second
    // overriding its materials: each line comes once, and only for materials that are
    // drawn. (Traced: both renderers read the scene the same way.)
    let dir = tempfile::tempdir().unwrap();
    let mut bin = Vec::new();
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend(c.to_le_bytes());
    }
    std::fs::write(dir.path().join("tri.bin"), bin).unwrap();
    std::fs::write(
        dir.path().join("tri.gltf"),
        r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0},
                             {"attributes": {"POSITION": 0}, "material": 1}]}],
  "materials": [
    {"name": "brushed", "alphaMode": "BLEND", "pbrMetallicRoughness": {"metallicFactor": 1.0, "roughnessFactor": 0.7}},
    {"name": "painted", "pbrMetallicRoughness": {"metallicFactor": 0.0}, "extensions": {"KHR_materials_sheen": {}}}],
  "buffers": [{"uri": "tri.bin", "byteLength": 36}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}]}"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("s.toml"),
        r#"[camera]
eye = [0.3, 0.3, 2]
target = [0.3, 0.3, 0]
[[object]]
mesh = { file = "tri.gltf" }
[[object]]
mesh = { file = "tri.gltf" }
material = { type = "phong" }
"#,
    )
    .unwrap();
    let mut c = speculum();
    c.args(["trace", "s.toml", "-o", "out.png", "--size", "16x16"])
        .current_dir(dir.path());
    let out = c.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(
        lines,
        [
            "warning: ./tri.gltf: material \"brushed\": alphaMode Blend drawn opaque (alpha is not read)",
            "warning: ./tri.gltf: material \"painted\": extension KHR_materials_sheen not supported (ignored)",
        ],
        "{stderr}"
    );
}
