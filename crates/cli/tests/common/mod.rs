//! What the CLI tests share: running the built binary and comparing images.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// The `speculum` binary built for these tests.
pub fn speculum() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_speculum"));
    // Two threads, as CI and the viewer's responsiveness target have.
    c.args(["--threads", "2"]);
    c
}

/// Runs and checks for success, returning stdout.
pub fn ok(mut c: Command) -> String {
    let out = c.output().expect("run speculum");
    assert!(
        out.status.success(),
        "{c:?} failed ({}):\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs and checks for failure (not a crash), returning stderr.
pub fn fails(mut c: Command) -> String {
    let out: Output = c.output().expect("run speculum");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{c:?}: expected exit status 1: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{c:?} panicked: {stderr}");
    stderr
}

/// An 8-bit RGB image file.
pub fn load(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// Peak signal-to-noise ratio of two 8-bit images of one size, in dB (infinite when equal),
/// and the largest channel difference ([`compare::psnr`] and [`compare::max_abs`] of their
/// bytes, peak 255).
pub fn psnr(a: &image::RgbImage, b: &image::RgbImage) -> (f64, u8) {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let (a, b) = (a.as_raw(), b.as_raw());
    (compare::psnr(a, b, 255.0), compare::max_abs(a, b) as u8)
}

/// The names in a folder, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `speculum render --size SIZE --turntable N -o OUT EXTRA..`, checked; returns stdout.
pub fn turntable(size: &str, n: u32, extra: &[&str], out: &Path) -> String {
    let mut c = speculum();
    c.args([
        "render",
        "--size",
        size,
        "--turntable",
        &n.to_string(),
        "-o",
    ])
    .arg(out)
    .args(extra);
    ok(c)
}
