//! Mip levels against a supersampled truth: a chrome sphere under the real HDRIs of `data/`,
//! rasterized with trilinear, anisotropic mip lookups (GL 4.6 §8.14), must be nearer to a
//! 4×4-supersampled trace than one sample per pixel of the finest level is. Mips that blur
//! too much (a level chosen from the long side of a stretched footprint alone) fail it.

use crate::common;

use compare::Metrics;
use image::Rgb32FImage;
use render::FrameOptions;
use trace::Surface;

const W: u32 = 96;
const H: u32 = 72;
/// Supersampling of the truth per axis.
const SS: u32 = 4;

/// The mean of each `k × k` block of `img` (a box filter, in linear light).
fn box_down(img: &Rgb32FImage, k: u32) -> Rgb32FImage {
    Rgb32FImage::from_fn(img.width() / k, img.height() / k, |x, y| {
        let mut s = [0.0f32; 3];
        for j in 0..k {
            for i in 0..k {
                let p = img.get_pixel(x * k + i, y * k + j).0;
                for (s, p) in s.iter_mut().zip(p) {
                    *s += p;
                }
            }
        }
        image::Rgb(s.map(|v| v / (k * k) as f32))
    })
}

#[test]
fn mipmapped_chrome_is_nearer_a_supersampled_truth_than_point_sampling() {
    for (file, margin) in [
        // measured: mipmapped 29.67 dB, one sample per pixel 23.86 dB (+5.8)
        ("data/hdri/studio.hdr", 5.0),
        // measured: mipmapped 37.66 dB, one sample per pixel 24.34 dB (+13.3)
        ("data/hdri/sunset.hdr", 12.0),
    ] {
        let scene = common::scene(
            &include_str!("../../trace/tests/data/chrome-sphere.toml")
                .replace("SEGMENTS", "256")
                .replace("RINGS", "128")
                .replace("ENVIRONMENT", &format!("file = \"{file}\""))
                .replace("EXTRA", ""),
        );
        // The truth: the exact trace (the environment at infinity, chrome alone) at 4×4
        // samples per pixel, box-filtered. Measured over the pixels all of whose samples
        // see the sphere, so the silhouette's coverage (which neither 1x image has) stays out.
        let truth = box_down(&common::trace(&scene, W * SS, H * SS), SS);
        let fine = common::tracer(&scene)
            .census(&scene.camera, W * SS, H * SS)
            .mask(Surface::Object(0));
        let mask: Vec<bool> = (0..W * H)
            .map(|i| {
                let (x, y) = (i % W, i / W);
                (0..SS * SS).all(|k| fine[((y * SS + k / SS) * W * SS + x * SS + k % SS) as usize])
            })
            .collect();
        // Point sampling: one trace sample at each pixel centre, the finest level.
        let point = common::trace(&scene, W, H);
        let options = FrameOptions {
            filter: Some(envmap::Filter::Trilinear),
            ..FrameOptions::default()
        };
        let mipmapped = common::render(&scene, W, H, &options);
        common::dump("mip_truth.png", &truth);
        common::dump("mip_point.png", &point);
        common::dump("mip_trilinear.png", &mipmapped);
        let p = Metrics::of_linear_masked(&point, &truth, &mask, 0.05).unwrap();
        let m = Metrics::of_linear_masked(&mipmapped, &truth, &mask, 0.05).unwrap();
        println!("{file}: point {p}\n  mipmapped {m}");
        assert!(m.psnr >= p.psnr + margin, "{file}: {m} against {p}");
    }
}

/// Half-float texels (`[environment] texels = "f16"`): each texel of normal magnitude (above
/// 2⁻¹⁴) rounds to within 2⁻¹¹ of itself, and a lookup is a weighted mean of texels with non-negative weights, so every
/// pixel of the chrome sphere and the sky stays within 2⁻¹¹ of the f32 frame's value for
/// each of the two roundings (the panorama as loaded, then the cube resampled from it), and
/// the frame is as near the supersampled truth as the f32 one.
#[test]
fn half_float_texels_stay_within_their_rounding_of_f32() {
    for file in ["data/hdri/studio.hdr", "data/hdri/sunset.hdr"] {
        let mut scene = common::scene(
            &include_str!("../../trace/tests/data/chrome-sphere.toml")
                .replace("SEGMENTS", "256")
                .replace("RINGS", "128")
                .replace("ENVIRONMENT", &format!("file = \"{file}\""))
                .replace("EXTRA", ""),
        );
        let options = FrameOptions {
            filter: Some(envmap::Filter::Trilinear),
            ..FrameOptions::default()
        };
        let truth = box_down(&common::trace(&scene, W * SS, H * SS), SS);
        let full = common::render(&scene, W, H, &options);
        scene.environment.texels = envmap::Texels::F16;
        let half = common::render(&scene, W, H, &options);
        let mut worst = 0.0f32;
        let mut differ = 0;
        for (a, b) in full.pixels().zip(half.pixels()) {
            for c in 0..3 {
                if a.0[c] > 0.0 {
                    worst = worst.max((b.0[c] - a.0[c]).abs() / a.0[c]);
                }
                differ += usize::from(a.0[c] != b.0[c]);
            }
        }
        let everywhere = vec![true; (W * H) as usize];
        let f = Metrics::of_linear_masked(&full, &truth, &everywhere, 0.05).unwrap();
        let h = Metrics::of_linear_masked(&half, &truth, &everywhere, 0.05).unwrap();
        let apart = Metrics::of_linear_masked(&half, &full, &everywhere, 0.05).unwrap();
        println!(
            "{file}: f16 against f32: largest relative difference {worst:.2e}, \
             {differ} of {} values differ, {apart}\n  against the truth: f32 {f}, f16 {h}",
            3 * W * H
        );
        // At most two roundings of 2^-11 each (9.8e-4); measured 3.9e-4 (studio) and 4.1e-4
        // (sunset), f16 against f32 at 76.4 and 72.3 dB.
        assert!(worst <= 4.5e-4, "{file}: {worst}");
        assert!(apart.psnr >= 70.0, "{file}: {apart}");
        // Rounding did happen: a map held in f32 would leave every value equal.
        assert!(differ > 1000, "{file}: {differ}");
        assert!((h.psnr - f.psnr).abs() < 0.05, "{file}: {h} against {f}");
    }
}
