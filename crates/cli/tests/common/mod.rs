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

/// Makes a named pipe at `path` (with the system's `mkfifo`).
pub fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(made.success(), "mkfifo {}", path.display());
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

/// The share of pixels of two same-sized 8-bit images with a channel more than `by` apart.
pub fn share_changed(a: &image::RgbImage, b: &image::RgbImage, by: u8) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let changed = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > by))
        .count();
    changed as f64 / (a.width() as f64 * a.height() as f64)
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
