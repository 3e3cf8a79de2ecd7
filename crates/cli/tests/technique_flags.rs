//! The technique flags every rendering command shares take effect: `--ior` by name or number,
//! `--projection` resampling the environment, and bad values refused clearly; and
//! `compare`'s report follows the `--max-depth` the trace was given.

use crate::common;

use std::path::Path;

use common::{load, ok, psnr, share_changed, speculum};

const GLASS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/glass.toml");

fn render(scene: &str, out: &Path, extra: &[&str]) -> image::RgbImage {
    let mut c = speculum();
    c.args(["render", scene, "--size", "160x90", "-o"])
        .arg(out)
        .args(extra);
    ok(c);
    load(out)
}

#[test]
fn ior_by_name_equals_ior_by_number_and_changes_only_the_glass() {
    let dir = tempfile::tempdir().unwrap();
    let scene = render(GLASS, &dir.path().join("scene.png"), &[]);
    let named = render(GLASS, &dir.path().join("named.png"), &["--ior", "diamond"]);
    let number = render(GLASS, &dir.path().join("number.png"), &["--ior", "2.417"]);
    assert_eq!(named, number, "--ior diamond and --ior 2.417 differ");
    // The scene's glass is 1.5, 1.333 and a dispersive diamond: forcing 2.417 changes the
    // glass objects' pixels, and nothing of the background around them.
    let share = share_changed(&scene, &named, 8);
    assert!(
        (0.05..0.5).contains(&share),
        "{:.1} % of the pixels changed",
        100.0 * share
    );
    for (x, y) in [(2, 2), (157, 2), (2, 87), (157, 87), (80, 2)] {
        assert_eq!(
            scene.get_pixel(x, y),
            named.get_pixel(x, y),
            "background at {x},{y}"
        );
    }
}

#[test]
fn projection_flag_resamples_the_same_environment() {
    let dir = tempfile::tempdir().unwrap();
    let loaded = render(
        GLASS,
        &dir.path().join("loaded.png"),
        &["--projection", "as-loaded"],
    );
    // The default holds the panorama as a 256² cube map: the same as asking for one.
    let default = render(GLASS, &dir.path().join("default.png"), &[]);
    let cube = render(
        GLASS,
        &dir.path().join("cube256.png"),
        &["--projection", "cube", "--projection-size", "256"],
    );
    assert_eq!(psnr(&default, &cube).1, 0, "the default is a 256² cube");
    // (Not the sphere map: the background looks away from the viewer, into the map's rim,
    // where it is coarsest; the render crate's tests compare it on chrome.)
    // Measured 37.18, 35.98 and 36.87 dB (the scene's 1024x512 panorama held at 256):
    // each bound allows about 1.4x today's squared error.
    for (projection, at_least) in [("cube", 35.7), ("octahedral", 34.5), ("paraboloid", 35.4)] {
        let other = render(
            GLASS,
            &dir.path().join(format!("{projection}.png")),
            &["--projection", projection, "--projection-size", "256"],
        );
        let (db, max) = psnr(&loaded, &other);
        // The same panorama held in another projection: close (resampled once more), and
        // not identical (the flag took effect).
        println!("{projection}: {db:.2} dB against the loaded map, max {max}");
        assert!(
            db > at_least,
            "{projection}: {db:.1} dB against the loaded map"
        );
        assert!(max > 0, "{projection}: identical to the loaded map");
    }
}

#[test]
fn texels_flag_holds_the_environment_in_half_floats() {
    let dir = tempfile::tempdir().unwrap();
    let full = render(GLASS, &dir.path().join("f32.png"), &[]);
    let half = render(GLASS, &dir.path().join("f16.png"), &["--texels", "f16"]);
    let named = render(GLASS, &dir.path().join("half.png"), &["--texels", "half"]);
    // Rounded to within 2^-11 of each value: the 8-bit picture moves by a level at most,
    // here and there. Measured 72.06 dB, max 1 (of 255).
    let (db, max) = psnr(&full, &half);
    println!("f16 against f32: {db:.2} dB, max {max}");
    assert!(db > 70.0 && max <= 1, "{db} dB, max {max}");
    assert!(max > 0, "--texels f16 took no effect");
    assert_eq!(psnr(&half, &named).1, 0, "`half` names f16");
}

#[test]
fn bad_technique_values_are_refused_with_the_reason() {
    for (args, expect) in [
        (&["--ior", "0.5"][..], "at least 1"),
        (&["--ior", "glas"][..], "neither a number nor one of vacuum"),
        (&["--ior", "NaN"][..], "finite"),
        (
            &["--projection", "mercator"][..],
            "invalid value 'mercator'",
        ),
        (&["--anisotropy", "17"][..], "1..=16"),
        (&["--projection-size", "0"][..], "1..=4096"),
        (&["--texels", "f8"][..], "[possible values: f32, f16]"),
    ] {
        let out = speculum()
            .args(["render", GLASS, "-o", "/nonexistent/never.png"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn absurd_counts_and_values_are_refused_before_any_work() {
    for (args, expect) in [
        (&["--threads", "100000", "render"][..], "1..=1024"),
        (
            &["render", "--turntable", "4294967295", "-o", "/tmp/never/"][..],
            "1..=1000000",
        ),
        (&["bench", "--frame-count", "4294967295"][..], "1..=100000"),
        (&["bench", "--warmup", "4294967295"][..], "0..=10000"),
        (
            &[
                "bake",
                "--at",
                "0,1,0",
                "--face-size",
                "8192",
                "-o",
                "/tmp/never.exr",
            ][..],
            "1..=4096",
        ),
        (
            &["convert", "in.hdr", "out.exr", "--exposure", "nan"][..],
            "from -64 to 64",
        ),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_speculum"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

#[test]
fn an_unwritable_output_names_the_output_not_a_temporary_file() {
    let out = speculum()
        .args(["render", "--size", "16x12", "-o", "/nonexistent-dir/x.png"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/nonexistent-dir/x.png") && err.contains("cannot create a file in"),
        "{err}"
    );
    assert!(!err.contains(".tmp"), "{err}");
}

#[test]
fn compare_report_follows_the_trace_depth() {
    let tmp = tempfile::tempdir().unwrap();
    let report = |extra: &[&str]| {
        let dir = tmp.path().join(format!("cmp{}", extra.len()));
        let mut c = speculum();
        c.args(["compare", "-q", "--size", "128x72", "-o"])
            .arg(&dir)
            .args(extra);
        ok(c);
        std::fs::read_to_string(dir.join("report.txt")).unwrap()
    };
    // The default scene's own depth (8): the trace follows the glass ball's rays out and
    // sees what is nearer than the environment.
    let full = report(&[]);
    assert!(full.contains("max depth 8"), "{full}");
    assert!(
        full.contains("the trace refracts in and out again"),
        "{full}"
    );
    assert!(full.contains("In the trace"), "{full}");
    // At 0 the trace env-maps like the raster: no refracting out, nothing shown nearer.
    let zero = report(&["--max-depth", "0"]);
    assert!(zero.contains("max depth 0"), "{zero}");
    assert!(!zero.contains("refracts in and out"), "{zero}");
    assert!(!zero.contains("In the trace"), "{zero}");
    assert!(zero.contains("stopped at max depth 0"), "{zero}");
}

#[test]
fn shadows_flags_switch_both_renderers_and_passes_write_the_maps() {
    // The default scene casts its sun's shadow: --no-shadows takes it away in the raster and
    // the trace alike, --shadows puts it back, and the two renderers agree on which.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let render = |name: &str, extra: &[&str]| {
        let mut c = speculum();
        c.args(["render", "--size", "160x90", "-q", "-o"])
            .arg(d.join(name))
            .args(extra);
        ok(c);
        load(&d.join(name))
    };
    let with = render("with.png", &[]);
    let without = render("without.png", &["--no-shadows"]);
    let forced = render("forced.png", &["--no-shadows", "--shadows"]);
    assert_eq!(with, forced, "--shadows after --no-shadows");
    let share = share_changed(&with, &without, 8);
    println!(
        "the showroom's shadows change {:.1} % of the pixels",
        100.0 * share
    );
    assert!((0.005..0.3).contains(&share), "{share}");
    let trace = |name: &str, extra: &[&str]| {
        let mut c = speculum();
        c.args(["trace", "--size", "160x90", "-q", "-o"])
            .arg(d.join(name))
            .args(extra);
        ok(c);
        load(&d.join(name))
    };
    let traced = trace("t.png", &[]);
    let traced_without = trace("t0.png", &["--no-shadows"]);
    let (with_db, _) = psnr(&with, &traced);
    let (cross_db, _) = psnr(&without, &traced);
    let (without_db, _) = psnr(&without, &traced_without);
    println!(
        "raster vs trace: shadows on both {with_db:.1} dB, off both {without_db:.1} dB, raster \
         off against trace on {cross_db:.1} dB"
    );
    assert!(with_db > cross_db, "{with_db} against {cross_db}");
    // --passes: each map as a depth image, before the frame's passes.
    let passes = d.join("passes");
    let mut c = speculum();
    c.args(["render", "--size", "160x90", "-q", "-o"])
        .arg(d.join("p.png"))
        .arg("--passes")
        .arg(&passes);
    ok(c);
    let names = common::names(&passes);
    assert!(
        names.iter().any(|n| n == "01-shadow-light0-depth.png"),
        "{names:?}"
    );
    assert!(
        !names
            .iter()
            .any(|n| n.contains("shadow") && n.contains("color"))
    );
}
