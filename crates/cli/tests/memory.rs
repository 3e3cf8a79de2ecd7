//! The memory budget (`--memory-limit`): jobs whose parts each fit their own bound but whose
//! sum does not are refused before they allocate, with the estimate and the limit; the same
//! jobs under a limit that fits go ahead. Every input is made here and small on disk.

use crate::common;

use std::path::Path;

use common::{fails, ok, speculum};

/// A scene of `n` distinct spheres (each a different mesh: no sharing) of about 33k
/// vertices, with `extra` appended to each object.
fn spheres(path: &Path, n: usize, extra: &str) {
    let mut s = String::from("[camera]\neye = [0, 0, 30]\n");
    for i in 0..n {
        s += &format!(
            "[[object]]\nname = \"s{i}\"\nmesh = {{ primitive = \"uv-sphere\", segments = 256, \
             rings = {} }}\ntranslate = [{}, {}, 0]\n{extra}\n",
            128 + i,
            i % 8,
            i / 8
        );
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn many_meshes_that_each_fit_are_refused_together_while_reading_the_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("spheres.toml");
    spheres(&scene, 40, "");
    let mut c = speculum();
    c.args(["--memory-limit", "32M", "scene", "check"])
        .arg(&scene);
    let err = fails(c);
    for needle in [
        "spheres.toml:",
        "key `primitive`",
        "meshes read before it",
        "32.00 MiB",
        "set with --memory-limit",
    ] {
        assert!(err.contains(needle), "{needle:?} missing from: {err}");
    }
    // The same scene under a limit it fits.
    let mut c = speculum();
    c.args(["--memory-limit", "64G", "scene", "check"])
        .arg(&scene);
    assert!(ok(c).contains(": ok"));
}

#[test]
fn a_trace_of_many_triangles_is_refused_with_its_parts() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("spheres.toml");
    spheres(&scene, 40, "");
    let out = tmp.path().join("t.png");
    let mut c = speculum();
    c.args(["--memory-limit", "256M", "trace", "--size", "64x36", "-o"])
        .arg(&out)
        .arg(&scene);
    let err = fails(c);
    assert!(err.contains("ray-tracing"), "{err}");
    assert!(err.contains("triangles in world space"), "{err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn dynamic_cube_maps_and_sphere_maps_are_added_up_before_rendering() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            "cubes",
            "material = { type = \"mirror\" }\nenvironment = { kind = \"dynamic\", size = 4096 }",
            "20 dynamic cube maps",
        ),
        (
            "spheremaps",
            "material = { type = \"mirror\", shading = \"sphere-map\" }\nenvironment = { kind = \
             \"sphere-map\", view = \"camera\", size = 4096 }",
            "20 sphere maps",
        ),
    ];
    for (name, extra, part) in cases {
        let heavy = tmp.path().join(format!("{name}.toml"));
        spheres(&heavy, 20, extra);
        let out = tmp.path().join(format!("{name}.png"));
        let mut c = speculum();
        c.args(["--memory-limit", "4G", "render", "--size", "64x36", "-o"])
            .arg(&out)
            .arg(&heavy);
        let err = fails(c);
        assert!(err.contains("rasterizing"), "{name}: {err}");
        assert!(err.contains(part), "{name}: {part:?} missing from {err}");
        assert!(err.contains("4.00 GiB"), "{name}: {err}");
        assert!(!out.exists(), "{name}: nothing written");
        // One such object at a small size fits the same limit.
        let light = tmp.path().join(format!("{name}-one.toml"));
        spheres(&light, 1, &extra.replace("4096", "64"));
        let mut c = speculum();
        c.args(["--memory-limit", "4G", "render", "--size", "64x36", "-o"])
            .arg(&out)
            .arg(&light);
        ok(c);
        assert!(out.exists(), "{name}: rendered under the limit");
    }
}

#[test]
fn bakes_larger_than_the_limit_are_refused_before_they_render() {
    let tmp = tempfile::tempdir().unwrap();
    // `speculum bake`: a 4096² cube (2 GiB with its mips) under 1 GiB.
    let out = tmp.path().join("cube.hdr");
    let mut c = speculum();
    c.args([
        "--memory-limit",
        "1G",
        "bake",
        "--at",
        "0,0,0",
        "--face-size",
        "4096",
        "-o",
    ])
    .arg(&out);
    let err = fails(c);
    assert!(err.contains("the 4096x4096 cube map"), "{err}");
    assert!(err.contains("1.00 GiB"), "{err}");
    assert!(!out.exists());
    // A scene's environment baked into 8192² faces (6 GiB) under 4 GiB.
    let scene = tmp.path().join("bake.toml");
    std::fs::write(
        &scene,
        "[environment]
procedural = \"sky\"
bake = { layout = \"cube\", size = 8192 }
",
    )
    .unwrap();
    let mut c = speculum();
    c.args(["--memory-limit", "4G", "render", "--size", "64x36", "-o"])
        .arg(tmp.path().join("r.png"))
        .arg(&scene);
    let err = fails(c);
    assert!(err.contains("the environment's bake"), "{err}");
}

/// A PNG whose header claims `w` x `h` pixels and whose pixel data is an empty zlib stream:
/// 65 bytes.
fn png_header_only(path: &Path, w: u32, h: u32) {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc32(&body).to_be_bytes());
        out
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    // zlib's encoding of nothing: the header is complete, the pixels are missing.
    png.extend(chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    png.extend(chunk(b"IEND", &[]));
    std::fs::write(path, png).unwrap();
}

#[test]
fn an_image_is_checked_from_its_header_before_it_is_decoded() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("huge.png");
    png_header_only(&png, 16384, 8192);
    let out = tmp.path().join("out.exr");
    let mut c = speculum();
    c.args(["--memory-limit", "1G", "convert"])
        .arg(&png)
        .arg(&out);
    let err = fails(c);
    assert!(err.contains("huge.png"), "{err}");
    assert!(err.contains("1.00 GiB"), "{err}");
    // The same header under a limit it fits gets as far as the (missing) pixels.
    let mut c = speculum();
    c.args(["--memory-limit", "64G", "convert"])
        .arg(&png)
        .arg(&out);
    let err = fails(c);
    assert!(!err.contains("memory"), "{err}");
    assert!(!out.exists());

    // As a scene's environment: refused by the render's estimate, naming the map.
    let scene = tmp.path().join("env.toml");
    std::fs::write(&scene, "[environment]\nfile = \"huge.png\"\n").unwrap();
    let mut c = speculum();
    c.args(["--memory-limit", "1G", "render", "--size", "64x36", "-o"])
        .arg(tmp.path().join("r.png"))
        .arg(&scene);
    let err = fails(c);
    assert!(err.contains("the environment map"), "{err}");
    assert!(err.contains("huge.png"), "{err}");
}

#[test]
fn the_limit_reads_sizes_as_people_write_them_and_refuses_others() {
    let mut c = speculum();
    c.args(["--memory-limit", "12X", "scene", "--print-default"]);
    let out = c.output().unwrap();
    assert_eq!(out.status.code(), Some(2), "a usage error");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`12X` is not a size"), "{err}");
    // Every subcommand takes it.
    for sub in [
        "render", "trace", "compare", "bake", "convert", "bench", "view", "diff", "scene",
    ] {
        let mut c = speculum();
        c.args([sub, "--help"]);
        assert!(ok(c).contains("--memory-limit <SIZE>"), "{sub}");
    }
}

#[test]
fn estimating_reads_no_pipe_as_an_image() {
    // Reading a header from a named pipe would wait for a writer that never comes: the
    // estimate passes over what is not a regular file, and the loader refuses it.
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("fifo.png");
    common::mkfifo(&fifo);
    let scene = tmp.path().join("env.toml");
    std::fs::write(&scene, "[environment]\nfile = \"fifo.png\"\n").unwrap();
    let runs: [&[&str]; 2] = [
        &["convert", "fifo.png", "out.png"],
        &["render", "--size", "16x9", "-o", "r.png", "env.toml"],
    ];
    for args in runs {
        let mut c = speculum();
        c.current_dir(tmp.path())
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped());
        let mut child = c.spawn().unwrap();
        // A run that waits on the pipe never ends: it is killed and the test fails.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if std::time::Instant::now() > deadline {
                child.kill().unwrap();
                panic!("{args:?} waited on the pipe");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("fifo.png"), "{args:?}: {err}");
    }
}
