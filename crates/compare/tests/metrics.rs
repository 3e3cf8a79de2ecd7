//! The metrics and the heatmap on images whose differences are known exactly.

use compare::{CompareError, DEFAULT_HEATMAP_SCALE, ErrorMap, Metrics, colormap, srgb8};
use image::{Rgb, Rgb32FImage, RgbImage};

fn solid(w: u32, h: u32, c: [u8; 3]) -> RgbImage {
    RgbImage::from_pixel(w, h, Rgb(c))
}

#[test]
fn identical_images_have_infinite_psnr_and_no_error() {
    let a = solid(8, 4, [10, 200, 30]);
    let m = Metrics::of_rgb8(&a, &a, 0.05).unwrap();
    assert!(m.psnr.is_infinite());
    assert_eq!(m.rmse, 0.0);
    assert_eq!(m.max_abs, 0.0);
    assert_eq!(m.over_threshold, 0.0);
    assert_eq!(m.pixels, 32);
    assert_eq!(m.psnr_text(), "inf dB (identical)");
}

#[test]
fn a_uniform_offset_gives_the_textbook_psnr() {
    // Every channel off by 51/255 = 0.2: RMSE 0.2, PSNR = 20 log10(1/0.2) = 13.979 dB.
    let a = solid(16, 16, [100, 100, 100]);
    let b = solid(16, 16, [151, 151, 151]);
    let m = Metrics::of_rgb8(&a, &b, 0.05).unwrap();
    assert!((m.rmse - 0.2).abs() < 1e-12, "{m}");
    assert!((m.psnr - 20.0 * 5f64.log10()).abs() < 1e-9, "{m}");
    assert!((m.max_abs - 0.2).abs() < 1e-12);
    assert_eq!(m.over_threshold, 1.0);
}

#[test]
fn one_channel_of_one_pixel() {
    // 1 of 100 pixels has its green off by 255: MSE = 1 / 300, max error 1, 1% over.
    let a = solid(10, 10, [0, 0, 0]);
    let mut b = a.clone();
    b.put_pixel(3, 7, Rgb([0, 255, 0]));
    let m = Metrics::of_rgb8(&a, &b, 0.05).unwrap();
    assert!((m.psnr - 10.0 * 300f64.log10()).abs() < 1e-9, "{m}");
    assert_eq!(m.max_abs, 1.0);
    assert!((m.over_threshold - 0.01).abs() < 1e-12);
    let map = ErrorMap::of_rgb8(&a, &b).unwrap();
    assert_eq!(map.get(3, 7), 1.0);
    assert_eq!(map.get(4, 7), 0.0);
}

#[test]
fn the_threshold_is_strict_and_on_the_largest_channel() {
    let a = solid(2, 1, [0, 0, 0]);
    let mut b = a.clone();
    b.put_pixel(0, 0, Rgb([0, 0, 13])); // 13/255 = 0.051 > 0.05
    b.put_pixel(1, 0, Rgb([12, 12, 12])); // 12/255 = 0.047 < 0.05 on every channel
    let m = Metrics::of_rgb8(&a, &b, 0.05).unwrap();
    assert_eq!(m.over_threshold, 0.5);
    let m = Metrics::of_rgb8(&a, &b, 13.0 / 255.0).unwrap();
    assert_eq!(
        m.over_threshold, 0.0,
        "exactly at the threshold is not over it"
    );
}

#[test]
fn masks_select_the_pixels_compared() {
    let a = solid(4, 1, [0, 0, 0]);
    let b = RgbImage::from_raw(4, 1, vec![0, 0, 0, 0, 0, 0, 255, 255, 255, 255, 255, 255]).unwrap();
    let left = [true, true, false, false];
    let right = [false, false, true, true];
    let m = Metrics::of_rgb8_masked(&a, &b, &left, 0.05).unwrap();
    assert!(m.psnr.is_infinite());
    assert_eq!(m.pixels, 2);
    let m = Metrics::of_rgb8_masked(&a, &b, &right, 0.05).unwrap();
    assert_eq!(m.psnr, 0.0);
    assert_eq!(m.over_threshold, 1.0);
    let map = ErrorMap::of_rgb8(&a, &b).unwrap();
    assert_eq!(map.mean(Some(&left)).unwrap(), 0.0);
    assert_eq!(map.mean(Some(&right)).unwrap(), 1.0);
    assert_eq!(map.mean(None).unwrap(), 0.5);
    assert_eq!(map.share_over(0.05, None).unwrap(), 0.5);
    assert_eq!(
        Metrics::of_rgb8_masked(&a, &b, &[true], 0.05),
        Err(CompareError::MaskSize {
            expected: 4,
            found: 1
        })
    );
}

#[test]
fn different_sizes_are_an_error_naming_both() {
    let a = solid(4, 3, [0, 0, 0]);
    let b = solid(3, 4, [0, 0, 0]);
    let err = Metrics::of_rgb8(&a, &b, 0.05).unwrap_err();
    assert_eq!(err.to_string(), "the images differ in size: 4x3 and 3x4");
    assert!(ErrorMap::of_rgb8(&a, &b).is_err());
    let fa = Rgb32FImage::new(2, 2);
    let fb = Rgb32FImage::new(2, 1);
    assert!(Metrics::of_linear(&fa, &fb, 0.05).is_err());
}

#[test]
fn linear_images_are_compared_as_their_srgb_pngs() {
    // Linear 0.21586 is what sRGB byte 128 decodes to; linear 0 is byte 0.
    let a = Rgb32FImage::from_pixel(4, 4, Rgb([0.21586, 0.21586, 0.21586]));
    let b = Rgb32FImage::new(4, 4);
    assert_eq!(srgb8(&a).get_pixel(0, 0).0, [128, 128, 128]);
    let m = Metrics::of_linear(&a, &b, 0.05).unwrap();
    assert!((m.max_abs - 128.0 / 255.0).abs() < 1e-12, "{m}");
    // Values above 1 clamp, as the PNG does: 1.0 and 7.0 are the same picture.
    let c = Rgb32FImage::from_pixel(4, 4, Rgb([1.0, 1.0, 1.0]));
    let d = Rgb32FImage::from_pixel(4, 4, Rgb([7.0, 7.0, 7.0]));
    assert!(Metrics::of_linear(&c, &d, 0.05).unwrap().psnr.is_infinite());
}

#[test]
fn the_heatmap_runs_from_black_to_pale_yellow() {
    assert_eq!(colormap::inferno(0.0), [0, 0, 4]);
    assert_eq!(colormap::inferno(1.0), [252, 255, 164]);
    assert_eq!(colormap::inferno(f32::NAN), colormap::inferno(0.0));
    // Brightness (Rec. 709 luma of the sRGB bytes) grows monotonically.
    let luma = |c: [u8; 3]| 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    let mut last = -1.0;
    for k in 0..=64 {
        let l = luma(colormap::inferno(k as f32 / 64.0));
        assert!(l > last, "inferno is not monotonic in brightness at {k}/64");
        last = l;
    }
    let a = solid(3, 1, [0, 0, 0]);
    let b = RgbImage::from_raw(3, 1, vec![0, 0, 0, 32, 0, 0, 255, 0, 0]).unwrap();
    let map = ErrorMap::of_rgb8(&a, &b).unwrap();
    let heat = map.heatmap(DEFAULT_HEATMAP_SCALE);
    assert_eq!(heat.get_pixel(0, 0).0, colormap::inferno(0.0));
    assert_eq!(
        heat.get_pixel(1, 0).0,
        colormap::inferno(32.0 / 255.0 / 0.25)
    );
    assert_eq!(heat.get_pixel(2, 0).0, colormap::inferno(1.0));
    // A bad scale falls back to the default rather than dividing by zero.
    assert_eq!(map.heatmap(0.0), heat);
}
