//! The benchmark scenes of docs/bench-scenes.md, as `scenes/bench/*.toml`, rendered at 1920x1080,
//! against the images of the OpenGL reference (Mesa llvmpipe) in `tests/data/gl_reference`.
//!
//! Both renderers rasterize the same geometry with the same formulas, so they may differ only
//! along edges (sub-pixel coverage) and by texture-filtering rounding. The images match to
//! 56-58.5 dB (printed); each test requires about 1.5 dB less than its scene measures. At 4x
//! MSAA (`tests/data/gl_reference/msaa4`, llvmpipe's multisampled framebuffer resolved by a
//! blit) both sample the same standard positions and resolve in linear light.

use std::path::PathBuf;

use raster::{Framebuffer, SampleCount};
use render::{FrameOptions, Renderer};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// sRGB encoding of a linear value in [0, 1] (IEC 61966-2-1).
fn srgb(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// PSNR in dB of our render against the reference, both as sRGB values in [0, 1], with 8-bit
/// quantization of ours as our PNGs have it.
fn psnr_against_reference(name: &str) -> f64 {
    psnr_at(name, SampleCount::X1, "")
}

/// [`psnr_against_reference`] at `samples`, against the reference images in `folder`.
fn psnr_at(name: &str, samples: SampleCount, folder: &str) -> f64 {
    let (ours, theirs) = ours_and_theirs(name, samples, folder);
    let psnr = compare::psnr(&ours, &theirs, 1.0);
    println!(
        "{name} at {} sample(s): {psnr:.2} dB against llvmpipe",
        samples.count()
    );
    psnr
}

/// Our render of `scenes/bench/{name}.toml` at `samples` (8-bit sRGB, as our PNGs) and the
/// reference image `{folder}{name}.png` (sRGB-encoded), as values in [0, 1], RGB per pixel.
fn ours_and_theirs(name: &str, samples: SampleCount, folder: &str) -> (Vec<f64>, Vec<f64>) {
    let scene = scene::load(root().join(format!("scenes/bench/{name}.toml"))).unwrap();
    let renderer = Renderer::new(&scene).unwrap();
    let mut fb = Framebuffer::with_samples(1920, 1080, samples).unwrap();
    renderer
        .render(&mut fb, &scene.camera, &FrameOptions::default())
        .unwrap();
    let ours = render::color_image(&fb);
    let reference = reference_image(&format!("{folder}{name}"));
    assert_eq!(reference.dimensions(), ours.dimensions());
    let ours: Vec<f64> = ours
        .as_raw()
        .iter()
        .map(|&a| (srgb(f64::from(a)) * 255.0).round() / 255.0)
        .collect();
    let theirs: Vec<f64> = reference
        .as_raw()
        .iter()
        .map(|&b| srgb(f64::from(b) / 255.0))
        .collect();
    (ours, theirs)
}

/// The reference image `tests/data/gl_reference/{name}.png`.
fn reference_image(name: &str) -> image::RgbImage {
    image::open(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join(format!("tests/data/gl_reference/{name}.png")),
    )
    .unwrap()
    .to_rgb8()
}

#[test]
fn envsphere_matches_llvmpipe() {
    // measured 58.45 dB; 57 dB allows 1.40x the squared error of today's render
    assert!(psnr_against_reference("envsphere") >= 57.0);
}

#[test]
fn spheremap_matches_llvmpipe() {
    // measured 58.13 dB; 56.5 dB allows 1.46x the squared error of today's render
    assert!(psnr_against_reference("spheremap") >= 56.5);
}

#[test]
fn refract_matches_llvmpipe() {
    // measured 57.82 dB; 56.5 dB allows 1.36x the squared error of today's render
    assert!(psnr_against_reference("refract") >= 56.5);
}

#[test]
fn mirror_matches_llvmpipe() {
    // measured 57.00 dB; 55.5 dB allows 1.41x the squared error of today's render
    assert!(psnr_against_reference("mirror") >= 55.5);
}

#[test]
fn mirrors2_matches_llvmpipe() {
    // measured 55.94 dB; 54.5 dB allows 1.39x the squared error of today's render
    assert!(psnr_against_reference("mirrors2") >= 54.5);
}

#[test]
fn mirror_shadows_match_llvmpipe() {
    // Scene d with the sun's shadow map, against bench/mirror_shadows_reference.py (the same
    // map fit and pcf3 lookup written in GLSL). Over the frame, and over the pixels the
    // shadows change: where the reference with shadows differs from the one without (its
    // `mirror.png`) by more than 5 of 255. measured 56.55 dB; 39.03 dB over 3,868 pixels
    let (ours, theirs) = ours_and_theirs("mirror-shadows", SampleCount::X1, "");
    let frame = compare::psnr(&ours, &theirs, 1.0);
    let (with, without) = (reference_image("mirror-shadows"), reference_image("mirror"));
    let changed: Vec<usize> = with
        .pixels()
        .zip(without.pixels())
        .enumerate()
        .filter(|(_, (a, b))| (0..3).any(|c| a[c].abs_diff(b[c]) > 5))
        .map(|(i, _)| i)
        .collect();
    let pick = |v: &[f64]| -> Vec<f64> {
        changed
            .iter()
            .flat_map(|&i| v[3 * i..3 * i + 3].iter().copied())
            .collect()
    };
    let shadowed = compare::psnr(&pick(&ours), &pick(&theirs), 1.0);
    println!(
        "mirror-shadows: {frame:.2} dB against llvmpipe; {shadowed:.2} dB over the {} pixels \
         its shadows change",
        changed.len()
    );
    assert!(changed.len() > 3_000, "{} pixels", changed.len());
    assert!(frame >= 55.0, "{frame:.2} dB");
    assert!(shadowed >= 37.5, "{shadowed:.2} dB");
}

#[test]
fn dense_matches_llvmpipe() {
    // The lit icosphere of 1.3 M triangles, about one pixel each: every pixel is a few
    // triangles' coverage and interpolation. measured 56.19 dB at 1 sample, 48.62 dB at 4:
    // every pixel off by more than 0.02 at 4x (1,265) lies on the silhouette, within 2 px of
    // the rim, whose nearly edge-on triangles llvmpipe shades at the pixel centre even where
    // it lies outside them (interpolation extrapolated, as GL allows without `centroid`),
    // speculum at a covered sample (centroid).
    assert!(psnr_against_reference("dense") >= 54.5);
    assert!(psnr_at("dense", SampleCount::X4, "msaa4/") >= 47.0);
}

#[test]
fn the_benchmark_scenes_at_4x_match_llvmpipe_at_4x() {
    // measured 55.16, 56.21, 56.15, 51.10, 43.38 dB; each bound about 1.5 dB under. The
    // mirror scenes differ most where their checker floors' cells cross a pixel: llvmpipe
    // shades the checker once per pixel, speculum looks its cells up at each sample.
    for (name, min) in [
        ("envsphere", 53.5),
        ("spheremap", 54.5),
        ("refract", 54.5),
        ("mirror", 49.5),
        ("mirrors2", 42.0),
    ] {
        let psnr = psnr_at(name, SampleCount::X4, "msaa4/");
        assert!(psnr >= min, "{name}: {psnr:.2} dB");
    }
}
