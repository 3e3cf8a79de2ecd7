//! `speculum view` in a real window, under Xvfb: the screenshot after a few frames must be
//! exactly `speculum render`'s picture of the same view, size and buffer.
//!
//! They need `xvfb-run` (and the `Xvfb` it starts). Where neither can be had, they skip with a
//! message on stderr that `cargo test` shows (it is written past the test harness's capture);
//! under CI (`CI=true`, which `.ci/run` runs after installing xvfb) a missing X server fails
//! them instead, so CI never passes without having run them.

use crate::common;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use common::{fails, load, ok, psnr, speculum};

/// `xvfb-run -a` picks a free display by looking, so two at once can pick the same one.
static XVFB: Mutex<()> = Mutex::new(());

/// The first `name` on PATH.
fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(name))
            .find(|p| p.is_file())
    })
}

/// `xvfb-run`, or `None` (with the skip announced) when there is no X server to be had
/// outside CI; `test` names the test skipped.
fn xvfb_run(test: &str) -> Option<PathBuf> {
    let missing: Vec<&str> = ["xvfb-run", "Xvfb"]
        .into_iter()
        .filter(|n| on_path(n).is_none())
        .collect();
    if missing.is_empty() {
        return on_path("xvfb-run");
    }
    let what = format!(
        "{} {} missing (Debian/Ubuntu: apt-get install xvfb xauth, or run .ci/run, which installs them)",
        missing.join(" and "),
        if missing.len() == 1 { "is" } else { "are" }
    );
    if std::env::var_os("CI").is_some_and(|v| v == "true") {
        panic!("CI=true requires the window tests, but {what}");
    }
    // Straight to the stream, not through eprintln!, which the harness captures and hides
    // for a test that passes.
    let _ = writeln!(
        std::io::stderr(),
        "\nSKIPPED window test {test}: {what}. It passes without checking anything; \
         CI (CI=true) fails instead.\n"
    );
    None
}

/// `speculum view ARGS` under a fresh virtual X server.
fn view(xvfb: &Path, args: &[&str]) -> String {
    let mut c = Command::new(xvfb);
    c.args(["-a", "-s", "-screen 0 640x480x24"])
        .arg(env!("CARGO_BIN_EXE_speculum"))
        .args(["--threads", "2", "view"])
        .args(args)
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET");
    ok(c)
}

fn render(args: &[&str]) -> String {
    let mut c = speculum();
    c.arg("render").args(args);
    ok(c)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn assert_same(shot: &Path, reference: &Path, what: &str) {
    let (a, b) = (load(shot), load(reference));
    let (p, max) = psnr(&a, &b);
    // The same renderer, camera and encoding: identical. (Allow nothing else: a difference
    // means the viewer shows something other than the scene.)
    assert_eq!(
        max, 0,
        "{what}: screenshot differs from render (PSNR {p:.1} dB, max {max})"
    );
}

#[test]
fn screenshot_is_the_rendered_scene() {
    let _x = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let Some(xvfb) = xvfb_run("screenshot_is_the_rendered_scene") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let shot = tmp.path().join("shot.png");
    let said = view(
        &xvfb,
        &[
            "--size",
            "320x240",
            "--frame-count",
            "3",
            "--screenshot",
            s(&shot),
        ],
    );
    assert!(said.contains("read back from the window"), "{said}");
    assert!(said.contains("3 frames at 320x240"), "{said}");
    let reference = tmp.path().join("render.png");
    render(&["--size", "320x240", "-o", s(&reference)]);
    assert_eq!(load(&shot).dimensions(), (320, 240));
    assert_same(&shot, &reference, "colour");
}

#[test]
fn spin_shows_the_turntable_frames() {
    let _x = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let Some(xvfb) = xvfb_run("spin_shows_the_turntable_frames") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let shot = tmp.path().join("spin.png");
    // Frames 0, 1, 2 of an 8-frame turn: the last shown is turntable frame 2.
    view(
        &xvfb,
        &[
            "--size",
            "160x120",
            "--turntable",
            "8",
            "--frame-count",
            "3",
            "--screenshot",
            s(&shot),
        ],
    );
    let dir = tmp.path().join("frames");
    render(&[
        "--size",
        "160x120",
        "--turntable",
        "8",
        "--frames",
        "0..3",
        "-o",
        s(&dir),
    ]);
    assert_same(&shot, &dir.join("frame_0002.png"), "turntable frame 2");
    let (p, _) = psnr(&load(&shot), &load(&dir.join("frame_0000.png")));
    assert!(
        p < 25.0,
        "the spin should have moved the camera ({p:.1} dB)"
    );
}

#[test]
fn depth_and_stencil_views_are_the_render_buffers() {
    let _x = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let Some(xvfb) = xvfb_run("depth_and_stencil_views_are_the_render_buffers") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let buffers = tmp.path().join("buffers");
    render(&[
        "--size",
        "160x120",
        "-o",
        s(&tmp.path().join("c.png")),
        "--buffers",
        s(&buffers),
    ]);
    for (show, file) in [("depth", "depth.png"), ("stencil", "stencil.png")] {
        let shot = tmp.path().join(format!("{show}-shot.png"));
        view(
            &xvfb,
            &[
                "--size",
                "160x120",
                "--show",
                show,
                "--frame-count",
                "1",
                "--screenshot",
                s(&shot),
            ],
        );
        assert_same(&shot, &buffers.join(file), show);
    }
}

#[test]
fn without_a_display_it_fails_with_a_clear_error() {
    let mut c = speculum();
    c.args(["view", "--frame-count", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET");
    let e = fails(c);
    assert!(e.contains("no display") && e.contains("xvfb-run"), "{e}");
}

#[test]
fn bad_view_options_are_clear_errors() {
    let mut c = speculum();
    c.args(["view", "--drag-scale", "0"]).env("DISPLAY", ":0");
    assert!(fails(c).contains("--drag-scale"));
    let mut c = speculum();
    c.args(["view", "--frame-count", "0"]);
    let out = c.output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--frame-count"));
}

#[test]
fn screenshot_format_follows_the_extension_and_exposure_is_render_s() {
    let _x = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let Some(xvfb) = xvfb_run("screenshot_format_follows_the_extension_and_exposure_is_render_s")
    else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let shot = tmp.path().join("dark.png");
    let jpg = tmp.path().join("shot.jpg");
    let args = [
        "--size",
        "160x120",
        "--frame-count",
        "1",
        "--exposure",
        "-1.5",
    ];
    view(&xvfb, &[&args[..], &["--screenshot", s(&shot)]].concat());
    let reference = tmp.path().join("dark-render.png");
    render(&[
        "--size",
        "160x120",
        "--exposure",
        "-1.5",
        "-o",
        s(&reference),
    ]);
    assert_same(&shot, &reference, "--exposure -1.5");
    let bright = tmp.path().join("bright.png");
    render(&["--size", "160x120", "-o", s(&bright)]);
    let (p, _) = psnr(&load(&shot), &load(&bright));
    assert!(p < 30.0, "--exposure changed little: {p:.1} dB");
    // A .jpg screenshot is a JPEG file, as `render -o x.jpg` writes one.
    view(&xvfb, &[&args[..], &["--screenshot", s(&jpg)]].concat());
    let bytes = std::fs::read(&jpg).unwrap();
    assert_eq!(&bytes[..3], &[0xff, 0xd8, 0xff], "not a JPEG");
}
