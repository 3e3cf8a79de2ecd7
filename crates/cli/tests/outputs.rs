//! Outputs of several files are all or none, and what `-o` may replace: a failure leaves
//! every old file as it was; folders and devices are refused; symlinks are written through.

use crate::common;

use std::path::Path;

use common::{fails, names, ok, speculum};

/// A small horizontal-cross cube map (8x8 faces) as a PNG.
fn cross(path: &Path) {
    image::RgbImage::from_fn(32, 24, |x, y| {
        image::Rgb([(x * 8) as u8, (y * 10) as u8, 99])
    })
    .save(path)
    .unwrap();
}

#[test]
fn convert_to_faces_with_one_face_a_folder_writes_no_face() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("in.png");
    cross(&input);
    let out = tmp.path().join("faces");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("px.png"), b"old").unwrap();
    std::fs::create_dir(out.join("nz.png")).unwrap();
    let mut c = speculum();
    c.args(["convert", "-q"])
        .arg(&input)
        .arg(&out)
        .args(["--to", "faces", "--size", "8x8"]);
    let e = fails(c);
    assert!(e.contains("nz.png: is a folder"), "{e}");
    assert_eq!(std::fs::read(out.join("px.png")).unwrap(), b"old");
    assert_eq!(names(&out), ["nz.png", "px.png"]);
}

#[test]
fn compare_with_diff_png_a_folder_keeps_the_old_comparison() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cmp");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("raster.png"), b"old").unwrap();
    std::fs::create_dir(dir.join("diff.png")).unwrap();
    let mut c = speculum();
    c.args(["compare", "-q", "--size", "16x9", "-o"]).arg(&dir);
    let e = fails(c);
    assert!(e.contains("diff.png: is a folder"), "{e}");
    assert_eq!(std::fs::read(dir.join("raster.png")).unwrap(), b"old");
    assert_eq!(names(&dir), ["diff.png", "raster.png"]);
}

#[test]
fn render_with_buffers_onto_a_file_keeps_the_old_picture() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.png");
    std::fs::write(&out, b"old").unwrap();
    let file = tmp.path().join("buffers");
    std::fs::write(&file, b"a file").unwrap();
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"])
        .arg(&out)
        .arg("--buffers")
        .arg(&file);
    fails(c);
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    assert_eq!(std::fs::read(&file).unwrap(), b"a file");
    // depth.png a folder: neither the picture nor stencil.png is written.
    let bufs = tmp.path().join("bufs");
    std::fs::create_dir_all(bufs.join("depth.png")).unwrap();
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"])
        .arg(&out)
        .arg("--buffers")
        .arg(&bufs);
    let e = fails(c);
    assert!(e.contains("depth.png: is a folder"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    assert_eq!(names(&bufs), ["depth.png"]);
}

#[test]
fn render_with_passes_writes_no_pass_when_the_picture_cannot_be_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.png");
    std::fs::create_dir(&out).unwrap();
    let passes = tmp.path().join("passes");
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"])
        .arg(&out)
        .arg("--passes")
        .arg(&passes);
    let e = fails(c);
    assert!(e.contains("out.png: is a folder"), "{e}");
    // Refused before the render: not even the passes' folder was made.
    assert!(!passes.exists());
    // And with a good picture path every pass is there.
    let good = tmp.path().join("good.png");
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"])
        .arg(&good)
        .arg("--passes")
        .arg(&passes);
    ok(c);
    let n = names(&passes);
    // Each pass of the frame is its colour, depth and stencil; each shadow map (the default
    // scene's sun casts one) its depth alone.
    let (maps, frame): (Vec<_>, Vec<_>) = n.iter().partition(|f| f.contains("-shadow-"));
    assert_eq!(maps, ["01-shadow-light0-depth.png"], "{n:?}");
    assert!(frame.len() >= 3 && frame.len().is_multiple_of(3), "{n:?}");
    assert!(n.iter().all(|f| !f.ends_with(".tmp")), "{n:?}");
}

#[cfg(unix)]
#[test]
fn render_writes_through_a_symlink_and_refuses_a_pipe() {
    let tmp = tempfile::tempdir().unwrap();
    let real = tmp.path().join("real.png");
    std::fs::write(&real, b"old").unwrap();
    let link = tmp.path().join("link.png");
    std::os::unix::fs::symlink("real.png", &link).unwrap();
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"]).arg(&link);
    ok(c);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        image::open(&real).unwrap().to_rgb8().dimensions(),
        (16, 9),
        "the symlink's target holds the picture"
    );
    let fifo = tmp.path().join("fifo.png");
    common::mkfifo(&fifo);
    let mut c = speculum();
    c.args(["render", "--size", "16x9", "-o"]).arg(&fifo);
    let e = fails(c);
    assert!(e.contains("fifo.png: is a named pipe"), "{e}");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

#[test]
fn convert_warns_once_about_negative_and_non_finite_radiance() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("bad.exr");
    let mut img = image::Rgb32FImage::from_pixel(8, 4, image::Rgb([0.5, 0.5, 0.5]));
    img.put_pixel(1, 1, image::Rgb([-3.0, f32::NAN, 0.5]));
    img.put_pixel(2, 2, image::Rgb([0.5, 0.5, f32::INFINITY]));
    envmap::io::save_image(&input, &img).unwrap();
    let out = tmp.path().join("out.exr");
    let mut c = speculum();
    c.args(["convert"])
        .arg(&input)
        .arg(&out)
        .args(["--to", "hcross", "--size", "16x12"]);
    let o = c.output().unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("bad.exr: 3 negative or non-finite values set to 0"),
        "{err}"
    );
    let back = envmap::io::load_image(&out).unwrap();
    assert!(back.as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
}

/// `render` and `trace` say what `convert` says about a map with negative or non-finite
/// values, once, for the scene's environment file and for an object's sphere-map file.
#[test]
fn render_and_trace_warn_once_about_clamped_radiance() {
    let tmp = tempfile::tempdir().unwrap();
    let mut img = image::Rgb32FImage::from_pixel(16, 8, image::Rgb([0.5, 0.5, 0.5]));
    img.put_pixel(1, 1, image::Rgb([-3.0, f32::NAN, 0.5]));
    img.put_pixel(2, 2, image::Rgb([0.5, 0.5, f32::INFINITY]));
    envmap::io::save_image(tmp.path().join("bad.exr"), &img).unwrap();
    let ball = image::Rgb32FImage::from_pixel(8, 8, image::Rgb([-1.0, 0.5, 0.5]));
    envmap::io::save_image(tmp.path().join("ball.exr"), &ball).unwrap();
    let environment = "[environment]\nfile = \"bad.exr\"\nlayout = \"equirect\"\n\
                       [[object]]\nmesh = { primitive = \"uv-sphere\" }\nmaterial = { type = \"mirror\" }\n";
    let sphere_map = "[[object]]\nmesh = { primitive = \"uv-sphere\" }\n\
                      material = { type = \"mirror\", shading = \"sphere-map\" }\n\
                      environment = { kind = \"sphere-map\", file = \"ball.exr\" }\n";
    let cases = [
        (
            environment,
            "render",
            "bad.exr: 3 negative or non-finite values set to 0",
        ),
        (
            environment,
            "trace",
            "bad.exr: 3 negative or non-finite values set to 0",
        ),
        (
            sphere_map,
            "render",
            "ball.exr: 64 negative or non-finite values set to 0",
        ),
    ];
    for (toml, command, warning) in cases {
        std::fs::write(tmp.path().join("s.toml"), toml).unwrap();
        let mut c = speculum();
        c.args([command, "s.toml", "--size", "16x9", "-o", "out.png"])
            .current_dir(tmp.path());
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{command}: {err}");
        let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
        assert_eq!(warnings.len(), 1, "{command}: {err}");
        assert!(warnings[0].contains(warning), "{command}: {err}");
        // The clamped values are zeros, not NaN: nothing black or speckled spreads.
        let out = envmap::io::load_image(tmp.path().join("out.png")).unwrap();
        assert!(out.as_raw().iter().all(|v| v.is_finite()));
    }
}
