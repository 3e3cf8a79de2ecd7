//! One meaning per flag name, on every subcommand where it makes sense: the technique flags,
//! `--exposure` and `-q` are on every command that renders or writes and do there what they
//! say; an output's format follows its extension everywhere; a scene error shows its line and
//! a caret in every command; old spellings whose meaning moved are refused.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{fails, load, ok, share_changed, speculum};

const GLASS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/glass.toml");
const MIRROR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/mirror.toml");
const STUDIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/hdri/studio.hdr");

/// The commands that render a scene, with the arguments each needs to run here.
const RENDERING: [&str; 6] = ["render", "trace", "compare", "bake", "bench", "view"];

fn help(command: &str) -> String {
    let mut c = speculum();
    c.args([command, "--help"]);
    ok(c)
}

/// The format a file's first bytes say it is.
fn magic(path: &Path) -> &'static str {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match bytes.as_slice() {
        [0x89, b'P', b'N', b'G', ..] => "png",
        [0xff, 0xd8, 0xff, ..] => "jpg",
        [b'#', b'?', ..] => "hdr",
        [0x76, 0x2f, 0x31, 0x01, ..] => "exr",
        _ => "unknown",
    }
}

fn linear(path: &Path) -> image::Rgb32FImage {
    envmap::io::load_image(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs and expects a usage error (status 2), returning stderr.
fn usage_error(mut c: Command) -> String {
    let out = c.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{c:?}: {err}");
    err
}

#[test]
fn every_command_that_renders_or_writes_has_the_shared_flags() {
    for command in RENDERING {
        let h = help(command);
        for flag in [
            "--mirrors <ALGORITHM>",
            "--mirror-depth <N>",
            "--envmap-interp <WHERE>",
            "--envmap-filter <FILTER>",
            "--projection <PROJECTION>",
            "--projection-size <N>",
            "--texels <FORMAT>",
            "--ior <IOR>",
            "--shadows",
            "--no-shadows",
            "-q, --quiet",
        ] {
            assert!(h.contains(flag), "{command} lacks {flag}");
        }
    }
    for command in ["render", "trace", "compare", "bake", "convert", "view"] {
        let h = help(command);
        assert!(h.contains("--exposure <EV>"), "{command} lacks --exposure");
        assert!(h.contains("-q, --quiet"), "{command} lacks -q");
    }
    // One meaning per name: an image's size, a face's edge, a slice, a count, two filters.
    for command in ["render", "trace", "compare", "bench", "view", "convert"] {
        assert!(help(command).contains("--size <WxH>"), "{command}");
    }
    let bake = help("bake");
    assert!(bake.contains("--face-size <N>") && !bake.contains("--size <"));
    assert!(help("render").contains("--frames <A..B>"));
    for command in ["bench", "view"] {
        let h = help(command);
        assert!(
            h.contains("--frame-count <N>") && !h.contains("--frames"),
            "{command}"
        );
    }
    assert!(help("convert").contains("--filter <FILTER>"));
    assert!(!help("compare").contains("--filter <"));
    // Every output's help lists the one table of extensions.
    for command in ["render", "trace", "bake", "convert", "view", "diff"] {
        let h = help(command);
        for ext in [".png", ".jpg/.jpeg", ".hdr", ".exr"] {
            assert!(h.contains(ext), "{command} help lacks {ext}");
        }
    }
}

#[test]
fn old_spellings_whose_meaning_moved_are_refused_naming_the_new_flag() {
    let cases: [(&[&str], &str); 5] = [
        (&["bench", "--frames", "3"], "--frame-count"),
        (&["view", "--frames", "3"], "--frame-count"),
        (
            &[
                "bake",
                "--at",
                "0,1,0",
                "--size",
                "32",
                "-o",
                "/tmp/never.png",
            ],
            "--face-size",
        ),
        (&["compare", "--filter", "trilinear"], "--envmap-filter"),
        (
            &["convert", "in.hdr", "out.png", "--size", "64"],
            "WIDTHxHEIGHT",
        ),
    ];
    for (args, expect) in cases {
        let mut c = speculum();
        c.args(args);
        let err = usage_error(c);
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

#[test]
fn ior_changes_the_trace_and_compare_as_it_changes_the_raster() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let size = ["--size", "96x54"];
    // `speculum COMMAND GLASS -q --size 96x54 -o d/NAME EXTRA..`, loading what it wrote.
    let run = |command: &str, name: &str, extra: &[&str]| -> PathBuf {
        let out = d.join(name);
        let mut c = speculum();
        c.args([command, GLASS, "-q"])
            .args(size)
            .arg("-o")
            .arg(&out)
            .args(extra);
        ok(c);
        out
    };
    let trace = |name: &str, extra: &[&str]| load(&run("trace", name, extra));
    let plain = trace("plain.png", &[]);
    let diamond = trace("diamond.png", &["--ior", "diamond"]);
    let number = trace("number.png", &["--ior", "2.417"]);
    assert_eq!(
        diamond, number,
        "trace: --ior diamond and --ior 2.417 differ"
    );
    let share = share_changed(&plain, &diamond, 8);
    assert!(
        (0.05..0.5).contains(&share),
        "trace: {share:.3} of the pixels changed"
    );
    // The rasterizer's choices leave the trace as it is.
    let interp = trace("interp.png", &["--envmap-interp", "vertex"]);
    assert_eq!(interp, plain, "--envmap-interp changed the trace");

    // compare's two pictures are render's and trace's with the same flag.
    let dir = run("compare", "cmp", &["--ior", "diamond"]);
    assert_eq!(load(&dir.join("trace.png")), diamond, "compare's trace");
    let raster = run("render", "raster.png", &["--ior", "diamond"]);
    assert_eq!(
        load(&dir.join("raster.png")),
        load(&raster),
        "compare's raster"
    );
}

#[test]
fn mirror_depth_on_the_command_line_traces_as_the_scene_key_does() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // The scene file with its own key changed: the oracle for the flag.
    let text = std::fs::read_to_string(MIRROR).unwrap();
    assert!(text.contains("mirror_depth = 1"));
    let edited = d.join("mirror0.toml");
    std::fs::write(
        &edited,
        text.replace("mirror_depth = 1", "mirror_depth = 0"),
    )
    .unwrap();
    let trace = |scene: &Path, name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut c = speculum();
        c.arg("trace")
            .arg(scene)
            .args(["-q", "--size", "80x45", "-o"])
            .arg(&out)
            .args(extra);
        ok(c);
        load(&out)
    };
    let flag = trace(Path::new(MIRROR), "flag.png", &["--mirror-depth", "0"]);
    let key = trace(&edited, "key.png", &[]);
    let scene = trace(Path::new(MIRROR), "scene.png", &[]);
    assert_eq!(flag, key, "--mirror-depth 0 differs from mirror_depth = 0");
    assert_ne!(flag, scene, "--mirror-depth 0 changed nothing");
}

#[test]
fn exposure_scales_what_every_command_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let lines: [(&str, Vec<&str>); 4] = [
        ("render", vec!["render", "--size", "32x18"]),
        ("trace", vec!["trace", "--size", "32x18"]),
        (
            "bake",
            vec![
                "bake",
                "--at",
                "0,1,0",
                "--face-size",
                "8",
                "--to",
                "hcross",
            ],
        ),
        (
            "convert",
            vec!["convert", STUDIO, "--size", "32x16", "--filter", "bilinear"],
        ),
    ];
    for (name, args) in lines {
        let run = |file: &str, ev: &str| {
            let out = d.join(file);
            let mut c = speculum();
            c.args(&args).args(["-q", "--exposure", ev]);
            if name == "convert" {
                c.arg(&out);
            } else {
                c.arg("-o").arg(&out);
            }
            ok(c);
            linear(&out)
        };
        let base = run(&format!("{name}-0.exr"), "0");
        let half = run(&format!("{name}-1.exr"), "-1");
        assert_eq!(base.dimensions(), half.dimensions(), "{name}");
        // One stop down halves every linear value, exactly (a power of two).
        let bad = base
            .as_raw()
            .iter()
            .zip(half.as_raw())
            .filter(|(a, b)| **a * 0.5 != **b)
            .count();
        assert_eq!(bad, 0, "{name}: {bad} values are not halved");
        assert!(base.as_raw().iter().any(|v| *v > 0.0), "{name}: black");
    }
    // compare measures the exposed pictures: its raster is render's at that exposure.
    let dir = d.join("cmp");
    let mut c = speculum();
    c.args(["compare", "-q", "--size", "32x18", "--exposure", "-1", "-o"])
        .arg(&dir);
    ok(c);
    let png = d.join("render-1.png");
    let mut c = speculum();
    c.args(["render", "-q", "--size", "32x18", "--exposure", "-1", "-o"])
        .arg(&png);
    ok(c);
    assert_eq!(load(&dir.join("raster.png")), load(&png));
}

#[test]
fn quiet_prints_nothing_but_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    let lines: Vec<Vec<String>> = vec![
        vec![
            "render".into(),
            "--size".into(),
            "16x9".into(),
            "-o".into(),
            p("r.png"),
        ],
        vec![
            "render".into(),
            "--size".into(),
            "16x9".into(),
            "--turntable".into(),
            "2".into(),
            "-o".into(),
            p("frames"),
        ],
        vec![
            "trace".into(),
            "--size".into(),
            "16x9".into(),
            "-o".into(),
            p("t.png"),
        ],
        vec![
            "compare".into(),
            "--size".into(),
            "16x9".into(),
            "-o".into(),
            p("cmp"),
        ],
        vec![
            "bake".into(),
            "--at".into(),
            "0,1,0".into(),
            "--face-size".into(),
            "4".into(),
            "-o".into(),
            p("b.png"),
        ],
        vec![
            "convert".into(),
            STUDIO.into(),
            p("c.png"),
            "--size".into(),
            "16x8".into(),
        ],
    ];
    for args in lines {
        // Without -q each says what it wrote; with it, nothing.
        let mut c = speculum();
        c.args(&args);
        assert!(!ok(c).is_empty(), "{args:?} printed nothing without -q");
        let mut c = speculum();
        let out = c.args(&args).arg("-q").output().unwrap();
        assert!(out.status.success(), "{args:?}");
        assert!(
            out.stdout.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // bench -q prints its result line alone.
    let mut c = speculum();
    c.args([
        "bench",
        "-q",
        "--size",
        "16x9",
        "--frame-count",
        "2",
        "--warmup",
        "0",
    ]);
    let said = ok(c);
    assert!(
        said.starts_with("median_ms=") && said.lines().count() == 1,
        "{said}"
    );
}

#[test]
fn every_output_format_follows_its_extension() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for ext in ["png", "jpg", "jpeg", "hdr", "exr"] {
        let expect = if ext == "jpeg" { "jpg" } else { ext };
        let out = |name: &str| d.join(format!("{name}.{ext}"));
        let cases: [(&str, Vec<String>, PathBuf); 4] = [
            (
                "render",
                vec!["render".into(), "--size".into(), "16x9".into()],
                out("render"),
            ),
            (
                "trace",
                vec!["trace".into(), "--size".into(), "16x9".into()],
                out("trace"),
            ),
            (
                "bake",
                ["bake", "--at", "0,1,0", "--face-size", "4"]
                    .map(String::from)
                    .to_vec(),
                out("bake"),
            ),
            // The PNGs of the first round, written just before.
            (
                "diff",
                vec![
                    "diff".into(),
                    d.join("render.png").to_str().unwrap().into(),
                    d.join("trace.png").to_str().unwrap().into(),
                ],
                out("diff"),
            ),
        ];
        for (name, args, path) in cases {
            let mut c = speculum();
            c.args(&args).arg("-q").arg("-o").arg(&path);
            ok(c);
            assert_eq!(magic(&path), expect, "{name} -o {}", path.display());
        }
        let conv = out("convert");
        let mut c = speculum();
        c.args(["convert", "-q", STUDIO])
            .arg(&conv)
            .args(["--size", "16x8"]);
        ok(c);
        assert_eq!(magic(&conv), expect, "convert {}", conv.display());
    }
    // An unknown extension is refused with the list, before any work, writing nothing.
    let tif = d.join("x.tif");
    for args in [
        vec!["render", "--size", "16x9", "-o"],
        vec!["trace", "--size", "16x9", "-o"],
        vec!["bake", "--at", "0,1,0", "--face-size", "4", "-o"],
        vec!["convert", STUDIO],
    ] {
        let mut c = speculum();
        c.args(&args).arg(&tif);
        let err = fails(c);
        assert!(
            err.contains("unsupported file format \"tif\"")
                && err.contains(".png (PNG")
                && err.contains(".jpg/.jpeg")
                && err.contains(".exr (OpenEXR"),
            "{args:?}: {err}"
        );
        assert!(!tif.exists(), "{args:?} wrote {}", tif.display());
    }
}

#[test]
fn a_scene_error_shows_its_line_and_a_caret_in_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("bad.toml");
    std::fs::write(&scene, "[camera]\neye = [0, 1, 5]\nfov_y = \"wide\"\n").unwrap();
    let out = tmp.path().join("out.png");
    for command in RENDERING {
        let mut c = speculum();
        c.arg(command).arg(&scene);
        match command {
            "bake" => {
                c.args(["--at", "0,1,0", "-o"]).arg(&out);
            }
            "render" | "trace" => {
                c.arg("-o").arg(&out);
            }
            "compare" => {
                c.arg("-o").arg(tmp.path().join("cmp"));
            }
            _ => {}
        }
        // No display: view reports the broken scene first, the thing to fix.
        c.env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET");
        let err = fails(c);
        assert!(
            err.contains("bad.toml:3:9: key `fov_y` in [camera]: expected a number"),
            "{command}: {err}"
        );
        assert!(
            err.contains("3 | fov_y = \"wide\"\n  |         ^"),
            "{command}: {err}"
        );
        assert!(!err.contains("no display"), "{command}: {err}");
        assert!(!out.exists(), "{command} wrote {}", out.display());
    }
}

#[test]
fn a_short_turntable_reports_its_time_in_milliseconds() {
    let tmp = tempfile::tempdir().unwrap();
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "--turntable", "2", "-o"])
        .arg(tmp.path().join("f"));
    let said = ok(c);
    assert!(!said.contains(" 0.0 s"), "{said}");
    assert!(said.contains(" ms (median frame"), "{said}");
}

#[test]
fn convert_size_is_the_image_written_and_must_fit_the_layout() {
    let tmp = tempfile::tempdir().unwrap();
    for (layout, size) in [
        ("hcross", "64x48"),
        ("equirect", "33x17"),
        ("paraboloid", "40x20"),
    ] {
        let out = tmp.path().join(format!("{layout}.png"));
        let mut c = speculum();
        c.args(["convert", "-q", STUDIO])
            .arg(&out)
            .args(["--to", layout, "--size", size]);
        ok(c);
        let img = load(&out);
        assert_eq!(
            format!("{}x{}", img.width(), img.height()),
            size,
            "{layout}"
        );
    }
    let mut c = speculum();
    c.args(["convert", "-q", STUDIO])
        .arg(tmp.path().join("bad.png"))
        .args(["--to", "hcross", "--size", "100x100"]);
    let err = fails(c);
    assert!(err.contains("4:3") && err.contains("100x75"), "{err}");
}

#[test]
fn technique_flags_change_bake_and_compare_as_they_change_render() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    const CHROME: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/chrome.toml");
    // --envmap-filter: nearest lookups of the studio map differ from trilinear ones, in
    // render and in compare's raster alike.
    let render = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut c = speculum();
        c.args(["render", CHROME, "-q", "--size", "96x54", "-o"])
            .arg(&out)
            .args(extra);
        ok(c);
        load(&out)
    };
    let trilinear = render("tri.png", &[]);
    let nearest = render("near.png", &["--envmap-filter", "nearest"]);
    // Measured 19.1 % of the pixels (the map held as its default 256² cube).
    assert!(share_changed(&trilinear, &nearest, 2) > 0.15, "no change");
    let dir = d.join("cmp");
    let mut c = speculum();
    c.args([
        "compare",
        CHROME,
        "-q",
        "--size",
        "96x54",
        "--envmap-filter",
        "nearest",
    ])
    .arg("-o")
    .arg(&dir);
    ok(c);
    assert_eq!(load(&dir.join("raster.png")), nearest, "compare's raster");
    // --ior reaches the glass a bake sees: a probe beside the glass ball.
    let bake = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut c = speculum();
        c.args([
            "bake",
            GLASS,
            "-q",
            "--at",
            "0,0.4,2",
            "--face-size",
            "32",
            "-o",
        ])
        .arg(&out)
        .args(["--to", "hcross"])
        .args(extra);
        ok(c);
        load(&out)
    };
    let own = bake("own.png", &[]);
    let diamond = bake("diamond.png", &["--ior", "diamond"]);
    let number = bake("number.png", &["--ior", "2.417"]);
    assert_eq!(diamond, number, "bake: --ior diamond and 2.417 differ");
    // Measured 2.25 % of the cross's pixels.
    assert!(
        share_changed(&own, &diamond, 8) > 0.015,
        "bake: --ior changed nothing"
    );
}
