//! `--tonemap` and `--exposure` (and `[settings] tonemap`, `exposure`): what each command's
//! pictures become, measured on a scene whose every pixel is known (a constant-colour
//! environment seen from inside), that `.exr` outputs stay linear, the default by material,
//! and that bad values are refused with the vocabulary's names.

// The reference's numbers as scripts/tonemap-reference.py prints them (9 digits).
#![allow(clippy::excessive_precision)]

use crate::common;

use std::path::Path;

use common::{fails, load, ok, speculum};
use glam::Vec3;
use tonemap::{Look, ToneMap};
use vocab::Vocabulary;

/// Every pixel of this scene sees the environment, the same radiance everywhere.
const SKY: [f32; 3] = [1.0, 0.25, 0.05];

fn constant_scene(extra: &str) -> String {
    format!(
        "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 40\n\n[environment]\ncolor = \
         [{}, {}, {}]\n\n{extra}",
        SKY[0], SKY[1], SKY[2]
    )
}

/// A pbr sphere behind the camera: the scene has a pbr material but every pixel still sees
/// the environment. (Traced: the rasterizer's pbr shader is not part of this work.)
const PBR_BEHIND: &str = "[[object]]\nname = \"ball\"\nmesh = { primitive = \"uv-sphere\" }\n\
translate = [0, 0, 10]\nmaterial = { type = \"pbr\", base_color = [0.8, 0.2, 0.1] }\n";

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `command SCENE -q --size 24x16 ARGS -o OUT`.
fn run(command: &str, scene: &Path, args: &[&str], out: &Path) {
    let mut c = speculum();
    c.arg(command)
        .arg(scene)
        .args(["-q", "--size", "24x16"])
        .args(args)
        .arg("-o")
        .arg(out);
    ok(c);
}

/// `--exposure 1 --tonemap OP`: every pixel of the PNG is the sRGB byte of OP(2·sky), and
/// the values follow the operators' independent reference (scripts/tonemap-reference.py,
/// whose table has OP(2, 0.5, 0.1) — twice the sky).
#[test]
fn exposure_then_tone_map_gives_the_known_pixel_in_render_and_trace() {
    // From scripts/tonemap-reference.py (input [2.0, 0.5, 0.1]).
    let reference: [(ToneMap, [f32; 3]); 5] = [
        (ToneMap::None, [1.0, 0.5, 0.1]),
        (ToneMap::Reinhard, [0.666666667, 0.333333333, 0.0909090909]),
        (ToneMap::Aces, [0.982303922, 0.604406256, 0.224429209]),
        (ToneMap::Agx, [0.816254644, 0.45382297, 0.263108114]),
        (ToneMap::PbrNeutral, [0.96, 0.321135759, 0.150771961]),
    ];
    assert_eq!(reference.len(), ToneMap::ALL.len());
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "sky.toml", &constant_scene(""));
    for command in ["render", "trace"] {
        for (op, want) in reference {
            let png = tmp.path().join(format!("{command}-{op}.png"));
            run(
                command,
                &scene,
                &["--exposure", "1", "--tonemap", op.name()],
                &png,
            );
            let want = want.map(envmap::io::srgb::encode_u8);
            let img = load(&png);
            let off = img.pixels().filter(|p| p.0 != want).count();
            assert_eq!(
                off,
                0,
                "{command} --tonemap {op}: {off} pixels differ from {want:?} (first {:?})",
                img.get_pixel(0, 0)
            );
            // The pixels really are the operator's: distinct operators give distinct bytes
            // here (none clips red at 255, the others compress it).
            if op != ToneMap::None {
                assert_ne!(want[0], 255, "{op}");
            }
        }
    }
}

/// `.exr` is the linear radiance, exposed and never tone mapped: identical bytes whatever
/// `--tonemap`, and 2·sky at `--exposure 1`.
#[test]
fn exr_output_is_unchanged_by_the_tone_mapper() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "sky.toml", &constant_scene(""));
    for command in ["render", "trace"] {
        let mut files = vec![];
        for op in ToneMap::ALL {
            let exr = tmp.path().join(format!("{command}-{op}.exr"));
            run(
                command,
                &scene,
                &["--exposure", "1", "--tonemap", op.name()],
                &exr,
            );
            files.push(std::fs::read(&exr).unwrap());
        }
        assert!(
            files.iter().all(|f| *f == files[0]),
            "{command}: --tonemap changed the EXR"
        );
        let exr = tmp.path().join(format!("{command}-none.exr"));
        let img = envmap::io::load_image(&exr).unwrap();
        let worst = img
            .pixels()
            .flat_map(|p| (0..3).map(move |i| (p.0[i] - 2.0 * SKY[i]).abs()))
            .fold(0.0f32, f32::max);
        // The rasterizer's filtered lookups of a constant map round in the last bits.
        assert!(worst < 1e-6, "{command}: {worst}");
    }
}

/// The default: pbr-neutral for a scene with a pbr material, none otherwise; the scene's
/// `tonemap` and `exposure` are used without flags, and the flags override them.
#[test]
fn the_default_follows_the_materials_and_flags_override_the_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let png = |name: &str| d.join(format!("{name}.png"));
    let plain = write(d, "plain.toml", &constant_scene(""));
    let pbr = write(d, "pbr.toml", &constant_scene(PBR_BEHIND));
    let set = write(
        d,
        "set.toml",
        &constant_scene("[settings]\ntonemap = \"aces\"\nexposure = 1\n"),
    );
    run("render", &plain, &[], &png("plain"));
    run("render", &plain, &["--tonemap", "none"], &png("plain-none"));
    run("trace", &pbr, &[], &png("pbr"));
    run(
        "trace",
        &pbr,
        &["--tonemap", "pbr-neutral"],
        &png("pbr-neutral"),
    );
    run("trace", &pbr, &["--tonemap", "none"], &png("pbr-none"));
    run("render", &set, &[], &png("set"));
    run(
        "render",
        &plain,
        &["--tonemap", "aces", "--exposure", "1"],
        &png("plain-aces"),
    );
    run(
        "render",
        &set,
        &["--tonemap", "agx", "--exposure", "0"],
        &png("set-agx"),
    );
    run("render", &plain, &["--tonemap", "agx"], &png("plain-agx"));
    assert_eq!(load(&png("plain")), load(&png("plain-none")));
    assert_eq!(load(&png("pbr")), load(&png("pbr-neutral")));
    assert_ne!(load(&png("pbr")), load(&png("pbr-none")));
    assert_eq!(load(&png("set")), load(&png("plain-aces")));
    assert_eq!(load(&png("set-agx")), load(&png("plain-agx")));
    // The pbr default's pixel is the operator's on the sky (0.76 and above compress).
    let want = Look {
        tone_map: ToneMap::PbrNeutral,
        exposure: 0.0,
    }
    .apply(Vec3::from_array(SKY))
    .to_array()
    .map(envmap::io::srgb::encode_u8);
    assert_eq!(load(&png("pbr")).get_pixel(3, 3).0, want);
    // `scene check` says which applies.
    let mut c = speculum();
    c.args(["scene", "check"]).arg(&pbr);
    assert!(ok(c).contains("tone map pbr-neutral (the default for its materials)"));
}

/// One meaning on every command that makes a picture: the turntable's frame 0, compare's
/// two pictures and the viewer's help take the same flags and give render's pixels.
#[test]
fn every_picture_command_takes_the_flags_and_agrees_with_render() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let scene = write(d, "sky.toml", &constant_scene(""));
    let flags = ["--tonemap", "agx", "--exposure", "-0.5"];
    let single = d.join("single.png");
    run("render", &scene, &flags, &single);
    let frames = d.join("frames");
    let mut c = speculum();
    c.arg("render")
        .arg(&scene)
        .args([
            "-q",
            "--size",
            "24x16",
            "--turntable",
            "4",
            "--frames",
            "0..1",
        ])
        .args(flags)
        .arg("-o")
        .arg(&frames);
    ok(c);
    assert_eq!(load(&frames.join("frame_0000.png")), load(&single));
    let cmp = d.join("cmp");
    run("compare", &scene, &flags, &cmp);
    assert_eq!(load(&cmp.join("raster.png")), load(&single));
    let traced = d.join("trace.png");
    run("trace", &scene, &flags, &traced);
    assert_eq!(load(&cmp.join("trace.png")), load(&traced));
    let report = std::fs::read_to_string(cmp.join("report.txt")).unwrap();
    assert!(
        report.contains("tone map agx; exposure -0.5 EV"),
        "{report}"
    );
    for command in ["render", "trace", "compare", "view"] {
        let mut c = speculum();
        c.args([command, "--help"]);
        let h = ok(c);
        assert!(h.contains("--tonemap <OPERATOR>"), "{command}");
        assert!(
            h.contains("pbr-neutral"),
            "{command} help lists the operators"
        );
    }
    // Environment-map writers scale, but do not tone map.
    for command in ["bake", "convert"] {
        let mut c = speculum();
        c.args([command, "--help"]);
        let h = ok(c);
        assert!(!h.contains("--tonemap <"), "{command}");
        assert!(h.contains("--exposure <EV>"), "{command}");
    }
}

#[test]
fn bad_values_are_refused_with_the_vocabulary() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let scene = write(d, "sky.toml", &constant_scene(""));
    for command in ["render", "trace", "compare", "view"] {
        let mut c = speculum();
        c.arg(command).arg(&scene).args(["--tonemap", "filmic"]);
        let out = c.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        assert!(
            err.contains("filmic") && err.contains("none, reinhard, aces, agx, pbr-neutral"),
            "{command}: {err}"
        );
    }
    let bad = write(
        d,
        "bad.toml",
        &constant_scene("[settings]\ntonemap = \"filmic\"\n"),
    );
    let mut c = speculum();
    c.arg("render").arg(&bad).args(["-o"]).arg(d.join("x.png"));
    let err = fails(c);
    assert!(
        err.contains("bad.toml") && err.contains("tonemap") && err.contains("pbr-neutral"),
        "{err}"
    );
    let bad = write(
        d,
        "ev.toml",
        &constant_scene("[settings]\nexposure = 100\n"),
    );
    let mut c = speculum();
    c.arg("render").arg(&bad).args(["-o"]).arg(d.join("x.png"));
    let err = fails(c);
    assert!(
        err.contains("exposure") && err.contains("-64 to 64"),
        "{err}"
    );
}
