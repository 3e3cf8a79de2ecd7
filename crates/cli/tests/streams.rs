//! Standard output and standard error that cannot be written: a reader that closed the pipe
//! is a quiet, successful exit; a full device is an error exit with a message; neither is a
//! panic (exit status 101).

#![cfg(target_os = "linux")]

use crate::common;

use std::fs::File;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use common::speculum;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/glass.toml");

/// Runs with standard output on `/dev/full`.
fn stdout_full(mut c: Command) -> Output {
    c.stdout(File::create("/dev/full").expect("open /dev/full"));
    c.output().expect("run speculum")
}

/// Runs with standard output on a pipe whose reading end is already closed.
fn stdout_closed(mut c: Command) -> Output {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    c.stdout(writer).stderr(Stdio::piped());
    c.output().expect("run speculum")
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit status 1 and the message naming standard output.
fn assert_full_reported(out: &Output, what: &str) {
    let stderr = stderr_of(out);
    assert_eq!(out.status.code(), Some(1), "{what}: {stderr}");
    assert!(!stderr.contains("panicked"), "{what} panicked: {stderr}");
    assert!(
        stderr.contains("error: cannot write to standard output: No space left on device"),
        "{what}: {stderr}"
    );
}

/// Exit status 0 and nothing said.
fn assert_quiet(out: &Output, what: &str) {
    assert_eq!(out.status.code(), Some(0), "{what}: {}", stderr_of(out));
    assert_eq!(stderr_of(out), "", "{what}");
}

fn two_images(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let a = dir.join("a.png");
    let b = dir.join("b.png");
    image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 30]))
        .save(&a)
        .unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 40]))
        .save(&b)
        .unwrap();
    (a, b)
}

#[test]
fn a_full_device_on_stdout_is_an_error_exit() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = speculum();
    c.args(["scene", "--print-default"]);
    assert_full_reported(&stdout_full(c), "scene --print-default");

    let mut c = speculum();
    c.args(["scene", "check", SCENE]);
    assert_full_reported(&stdout_full(c), "scene check");

    let (a, b) = two_images(dir.path());
    let mut c = speculum();
    c.arg("diff").arg(&a).arg(&b);
    assert_full_reported(&stdout_full(c), "diff");

    // The image is written before the report line fails.
    let png = dir.path().join("out.png");
    let mut c = speculum();
    c.args(["render", "--size", "32x18", "-o"]).arg(&png);
    assert_full_reported(&stdout_full(c), "render");
    assert!(png.is_file(), "render wrote no image");

    let mut c = speculum();
    c.arg("--help");
    assert_full_reported(&stdout_full(c), "--help");
}

#[test]
fn a_closed_pipe_on_stdout_is_a_quiet_exit() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = speculum();
    c.args(["scene", "--print-default"]);
    assert_quiet(&stdout_closed(c), "scene --print-default");

    let mut c = speculum();
    c.args(["scene", "check", SCENE]);
    assert_quiet(&stdout_closed(c), "scene check");

    let (a, b) = two_images(dir.path());
    let mut c = speculum();
    c.arg("diff").arg(&a).arg(&b);
    assert_quiet(&stdout_closed(c), "diff");

    let mut c = speculum();
    c.arg("--version");
    assert_quiet(&stdout_closed(c), "--version");
}

#[test]
fn a_full_device_on_stderr_still_exits_with_failure() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = speculum();
    c.arg("render")
        .arg(dir.path().join("missing.toml"))
        .arg("-o")
        .arg(dir.path().join("x.png"))
        .stderr(File::create("/dev/full").unwrap());
    let out = c.output().unwrap();
    assert_eq!(out.status.code(), Some(1));

    // A usage error, which clap reports on standard error.
    let mut c = speculum();
    c.args(["render", "--no-such-flag"])
        .stderr(File::create("/dev/full").unwrap());
    assert_eq!(c.output().unwrap().status.code(), Some(2));
}
