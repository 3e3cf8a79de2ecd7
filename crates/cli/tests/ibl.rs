//! `speculum ibl`: the files it writes, read back through the libraries, `convert` reading
//! its KTX2 output, and its refusals.

use crate::common;

use std::path::Path;

use common::{fails, ok, speculum};
use envmap::io::{SaveOptions, load_envmap, write_envmap};
use envmap::procedural::DirectionColor;
use envmap::{ConvertOptions, Environment, Layout};
use glam::Vec3;

/// A small `0.5 + 0.5 d` panorama at `path`.
fn panorama(path: &Path) {
    write_envmap(
        &DirectionColor,
        path,
        Layout::Equirect,
        64,
        &ConvertOptions::bilinear(),
        &SaveOptions::default(),
    )
    .unwrap();
}

#[test]
fn ktx2_output_is_the_chain_and_convert_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("dirs.exr");
    panorama(&src);
    let out = dir.path().join("ibl");
    let mut c = speculum();
    c.args(["ibl"]).arg(&src).arg("-o").arg(&out);
    c.args(["--face-size", "16", "--samples", "64", "--dfg-size", "8"]);
    let text = ok(c);
    assert!(text.contains("l=0 m=+0"), "the SH are printed: {text}");
    let ktx = envmap::io::ktx2::read_ktx2_cube(&out.join("specular.ktx2")).unwrap();
    assert_eq!(ktx.levels.len(), 5, "16, 8, 4, 2, 1");
    assert!(ktx.value(envmap::ibl::ROUGHNESS_KEY).is_some());
    // Level 0 is the source: 0.5 + 0.5 d at its texel centres (half floats).
    let d = Vec3::new(0.3, 0.5, -0.8).normalize();
    let got = ktx.levels[0].sample(d);
    assert!(
        (got - (Vec3::splat(0.5) + 0.5 * d)).abs().max_element() < 0.02,
        "{got}"
    );
    // `convert` reads the KTX2 file's level 0 as a cube map.
    let back = dir.path().join("back.exr");
    let mut c = speculum();
    c.args(["convert", "-q"])
        .arg(out.join("specular.ktx2"))
        .arg(&back)
        .args(["--to", "hcross"]);
    ok(c);
    let loaded = load_envmap(&back, None, None).unwrap();
    assert_eq!(loaded.map.size(), 16);
    let json = std::fs::read_to_string(out.join("sh.json")).unwrap();
    assert!(json.contains("\"coefficients\""), "{json}");
    for f in ["irradiance.ktx2", "dfg.exr", "dfg.png", "ibl.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The 16-bit PNG holds the EXR's table, rounded to 16 bits (a byte-order slip once made
    // it noise).
    let exr = image::open(out.join("dfg.exr")).unwrap().to_rgb32f();
    let png = image::open(out.join("dfg.png")).unwrap().to_rgb16();
    assert_eq!(exr.dimensions(), (8, 8));
    for (e, p) in exr.pixels().zip(png.pixels()) {
        for c in 0..3 {
            let want = (e.0[c].clamp(0.0, 1.0) * 65535.0).round() as u16;
            assert!(want.abs_diff(p.0[c]) <= 1, "png {:?} exr {:?}", p.0, e.0);
        }
    }
    // Row 0 is the smoothest roughness: there F0·A + B is Schlick's, A + B = 1.
    let a_plus_b = exr.get_pixel(3, 0).0[0] + exr.get_pixel(3, 0).0[1];
    assert!((a_plus_b - 1.0).abs() < 0.01, "{a_plus_b}");
}

#[test]
fn exr_output_writes_one_image_per_level_in_the_layout() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("dirs.exr");
    panorama(&src);
    let out = dir.path().join("ibl");
    let mut c = speculum();
    c.args(["ibl", "-q"]).arg(&src).arg("-o").arg(&out);
    c.args([
        "--face-size",
        "8",
        "--samples",
        "16",
        "--format",
        "exr",
        "--layout",
        "equirect",
    ]);
    c.args(["--dfg-size", "4", "--levels", "3"]);
    ok(c);
    for l in 0..3 {
        let m = load_envmap(&out.join(format!("specular_{l}.exr")), None, None).unwrap();
        assert_eq!(m.layout, Layout::Equirect);
        assert_eq!(m.map.dimensions(), (32 >> l, 16 >> l));
    }
    assert!(!out.join("specular_3.exr").exists());
}

#[test]
fn bad_requests_are_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("dirs.exr");
    panorama(&src);
    let mut c = speculum();
    c.args(["ibl"])
        .arg(&src)
        .arg("-o")
        .arg(dir.path().join("o"));
    c.args(["--face-size", "16", "--levels", "9"]);
    let e = fails(c);
    assert!(e.contains("at most 5 levels"), "{e}");
    let mut c = speculum();
    c.args(["ibl"])
        .arg(&src)
        .arg("-o")
        .arg(dir.path().join("o"));
    c.args(["--format", "exr", "--layout", "faces"]);
    let e = fails(c);
    assert!(e.contains("not a single"), "{e}");
    let mut c = speculum();
    c.args(["ibl"])
        .arg(&src)
        .arg("-o")
        .arg(dir.path().join("o"));
    c.args(["--size", "64"]);
    let o = c.output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "a usage error: {e}");
    assert!(e.contains("--face-size"), "{e}");
    // An output that is a file.
    let mut c = speculum();
    c.args(["ibl"]).arg(&src).arg("-o").arg(&src);
    let e = fails(c);
    assert!(e.contains("not a folder"), "{e}");
}
