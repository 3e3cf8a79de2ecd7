//! `speculum render --turntable`: frame count and names, slices, the first and last frames'
//! cameras, and the animated GIF.

use crate::common;

use std::path::Path;

use common::{fails, load, names, ok, psnr, speculum};

const SIZE: &str = "64x48";

fn turntable(n: u32, extra: &[&str], out: &Path) -> String {
    common::turntable(SIZE, n, extra, out)
}

#[test]
fn writes_n_numbered_frames_the_first_from_the_scene_camera() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("frames");
    let said = turntable(6, &[], &dir);
    let expect: Vec<String> = (0..6).map(|i| format!("frame_{i:04}.png")).collect();
    assert_eq!(names(&dir), expect);
    assert!(said.contains("wrote 6 frames (0..6 of 6"), "{said}");
    for n in &expect {
        assert_eq!(load(&dir.join(n)).dimensions(), (64, 48));
    }
    // Frame 0 is the scene's own camera: identical to a plain render.
    let single = tmp.path().join("single.png");
    let mut c = speculum();
    c.args(["render", "--size", SIZE, "-o"]).arg(&single);
    ok(c);
    let (p, max) = psnr(&load(&dir.join("frame_0000.png")), &load(&single));
    assert_eq!(
        max, 0,
        "frame 0 differs from the scene camera's render ({p:.1} dB)"
    );
    // The orbit moves: frame 3 (half a turn) looks nothing like frame 0.
    let (p, _) = psnr(&load(&dir.join("frame_0003.png")), &load(&single));
    assert!(
        p < 25.0,
        "half a turn should change the picture, PSNR {p:.1} dB"
    );
}

#[test]
fn slices_render_only_their_frames_with_global_names_and_equal_pixels() {
    let tmp = tempfile::tempdir().unwrap();
    let all = tmp.path().join("all");
    turntable(6, &[], &all);
    let half_open = tmp.path().join("a");
    turntable(6, &["--frames", "2..4"], &half_open);
    assert_eq!(names(&half_open), ["frame_0002.png", "frame_0003.png"]);
    let inclusive = tmp.path().join("b");
    turntable(6, &["--frames", "4..=5"], &inclusive);
    assert_eq!(names(&inclusive), ["frame_0004.png", "frame_0005.png"]);
    let open = tmp.path().join("c");
    turntable(6, &["--frames", "5.."], &open);
    assert_eq!(names(&open), ["frame_0005.png"]);
    // A slice rendered alone is the same frame as in the whole run (deterministic).
    for (dir, n) in [
        (&half_open, "frame_0002.png"),
        (&inclusive, "frame_0005.png"),
    ] {
        let (_, max) = psnr(&load(&dir.join(n)), &load(&all.join(n)));
        assert_eq!(max, 0, "{n} differs between the slice and the whole run");
    }
}

#[test]
fn last_frame_is_the_camera_orbited_by_all_but_one_step_of_a_turn() {
    // The last of N frames views the scene from the eye turned 2 pi (N-1)/N about the
    // vertical through the target: render a copy of the default scene with that eye
    // (computed here, independently) and compare.
    let n = 8u32;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("frames");
    turntable(n, &[], &dir);
    let (eye, target) = (
        glam::Vec3::new(0.0, 1.6, 5.5),
        glam::Vec3::new(0.0, 0.6, 0.0),
    );
    let a = std::f32::consts::TAU * (n - 1) as f32 / n as f32;
    let o = eye - target;
    let turned = target
        + glam::Vec3::new(
            o.x * a.cos() + o.z * a.sin(),
            o.y,
            -o.x * a.sin() + o.z * a.cos(),
        );
    let text = scene::DEFAULT_SCENE_TOML;
    let line = "eye = [0.0, 1.6, 5.5]";
    assert!(
        text.contains(line),
        "the default scene's camera moved: update this test"
    );
    let moved = text.replacen(
        line,
        &format!("eye = [{}, {}, {}]", turned.x, turned.y, turned.z),
        1,
    );
    let file = tmp.path().join("last.toml");
    std::fs::write(&file, moved).unwrap();
    let last = tmp.path().join("last.png");
    let mut c = speculum();
    c.args(["render", "--size", SIZE])
        .arg(&file)
        .arg("-o")
        .arg(&last);
    ok(c);
    let frame = load(&dir.join(format!("frame_{:04}.png", n - 1)));
    let (p, max) = psnr(&frame, &load(&last));
    // The eyes agree to float rounding (~1e-7), which may flip a few edge pixels.
    assert!(
        p >= 40.0,
        "last frame vs the turned camera: {p:.1} dB (max {max})"
    );
    let (p0, _) = psnr(&frame, &load(&dir.join("frame_0000.png")));
    assert!(
        p0 < p - 10.0,
        "the last frame should differ from the first ({p0:.1} dB)"
    );
}

#[test]
fn gif_has_every_frame_looping_with_the_delay() {
    use image::AnimationDecoder;
    let tmp = tempfile::tempdir().unwrap();
    let gif = tmp.path().join("anim.gif");
    let said = turntable(5, &["--delay", "60"], &gif);
    assert!(said.contains("wrote 5 frames"), "{said}");
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 5);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (64, 48));
        assert_eq!(f.delay().numer_denom_ms(), (60, 1));
    }
    // Loops forever: the NETSCAPE2.0 extension with a loop count of 0.
    let bytes = std::fs::read(&gif).unwrap();
    let at = bytes
        .windows(11)
        .position(|w| w == b"NETSCAPE2.0")
        .expect("loop extension");
    assert_eq!(&bytes[at + 11..at + 15], &[3, 1, 0, 0]);
    // Frame i is PNG frame i up to the palette's quantization, and closer to it than to any
    // other frame: the frames, quantized in parallel batches, come out in order.
    let dir = tmp.path().join("frames");
    turntable(5, &[], &dir);
    let pngs: Vec<_> = (0..5)
        .map(|i| load(&dir.join(format!("frame_{i:04}.png"))))
        .collect();
    for (i, f) in frames.iter().enumerate() {
        let shown = image::DynamicImage::ImageRgba8(f.buffer().clone()).to_rgb8();
        let db: Vec<f64> = pngs.iter().map(|png| psnr(&shown, png).0).collect();
        assert!(
            db[i] >= 28.0,
            "GIF frame {i} vs PNG frame {i}: {:.1} dB",
            db[i]
        );
        for (j, d) in db.iter().enumerate() {
            assert!(
                j == i || *d < db[i],
                "GIF frame {i} looks like PNG frame {j}: {db:?}"
            );
        }
    }
    // A GIF of a slice holds only the slice.
    let part = tmp.path().join("part.gif");
    turntable(5, &["--frames", "1..3"], &part);
    let file = std::io::BufReader::new(std::fs::File::open(&part).unwrap());
    let n = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .count();
    assert_eq!(n, 2);
}

#[test]
fn bad_turntable_arguments_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("f");
    let mut c = speculum();
    c.args([
        "render",
        "--size",
        SIZE,
        "--turntable",
        "6",
        "--frames",
        "3..9",
        "-o",
    ])
    .arg(&dir);
    let e = fails(c);
    assert!(e.contains("has 6 frames"), "{e}");
    let mut c = speculum();
    c.args([
        "render",
        "--size",
        SIZE,
        "--turntable",
        "6",
        "--frames",
        "4..4",
        "-o",
    ])
    .arg(&dir);
    assert!(fails(c).contains("empty"));
    let mut c = speculum();
    c.args(["render", "--turntable", "6", "--frames", "x"]);
    let out = c.output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("frame range"));
    let mut c = speculum();
    c.args(["render", "--turntable", "6", "-o"])
        .arg(tmp.path().join("x.png"));
    assert!(fails(c).contains("folder"));
    let mut c = speculum();
    c.args(["render", "--frames", "0..2"]);
    let out = c.output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--turntable"));
    assert!(!dir.exists(), "nothing written on bad input");
}
