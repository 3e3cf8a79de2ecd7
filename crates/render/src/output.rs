//! From framebuffer to pictures: the colour buffer as a linear float image, and the depth
//! and stencil buffers made viewable.

use glam::Vec3;
use image::{Rgb, Rgb32FImage, RgbImage};
use raster::Framebuffer;

/// The colour buffer as a linear RGB float image (alpha dropped), row 0 at the top.
pub fn color_image(fb: &Framebuffer) -> Rgb32FImage {
    let data = fb
        .color_buffer()
        .iter()
        .flat_map(|c| [c.x, c.y, c.z])
        .collect();
    Rgb32FImage::from_raw(fb.width(), fb.height(), data).expect("buffer size matches")
}

/// The depth buffer as a grey image: near is white, far black, scaled to the range of depths
/// present (pixels at the clear depth 1.0 are black). NDC depth is very non-linear, so the
/// grey is linear in the reciprocal depth, i.e. in eye-space distance terms.
pub fn depth_image(fb: &Framebuffer) -> RgbImage {
    let depth = fb.depth_buffer();
    let finite = depth.iter().copied().filter(|d| *d < 1.0 && d.is_finite());
    let (lo, hi) = finite.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    // `1 / (1 − d)` grows with eye distance for a [0, 1] perspective depth.
    let key = |d: f32| 1.0 / (1.0 - d).max(1e-7);
    let (klo, khi) = (key(lo), key(hi));
    let data = depth
        .iter()
        .flat_map(|&d| {
            let g = if d >= 1.0 || !d.is_finite() || lo > hi {
                0
            } else if khi > klo {
                (255.0 * (1.0 - 0.85 * (key(d) - klo) / (khi - klo))).round() as u8
            } else {
                255
            };
            [g, g, g]
        })
        .collect();
    RgbImage::from_raw(fb.width(), fb.height(), data).expect("buffer size matches")
}

/// A shadow map's depth buffer as a grey image: near the light white, far black, linear in
/// the stored depth between the least and greatest present (what nothing covers, at the
/// clear depth 1.0, black). A directional light's orthographic depth is linear in distance,
/// so [`depth_image`]'s reciprocal key would wash it out.
pub fn shadow_depth_image(fb: &Framebuffer) -> RgbImage {
    let depth = fb.depth_buffer();
    let (lo, hi) = depth
        .iter()
        .copied()
        .filter(|d| *d < 1.0 && d.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    let data = depth
        .iter()
        .flat_map(|&d| {
            let g = if d >= 1.0 || !d.is_finite() || lo > hi {
                0
            } else if hi > lo {
                (255.0 * (1.0 - 0.85 * (d - lo) / (hi - lo))).round() as u8
            } else {
                255
            };
            [g, g, g]
        })
        .collect();
    RgbImage::from_raw(fb.width(), fb.height(), data).expect("buffer size matches")
}

/// A distinct colour per stencil level: 0 black, then well-separated hues.
pub fn stencil_color(level: u8) -> Rgb<u8> {
    const PALETTE: [[u8; 3]; 8] = [
        [0, 0, 0],
        [255, 255, 255],
        [230, 60, 50],
        [60, 180, 75],
        [0, 130, 200],
        [245, 200, 40],
        [145, 30, 180],
        [70, 240, 240],
    ];
    if (level as usize) < PALETTE.len() {
        Rgb(PALETTE[level as usize])
    } else {
        // Beyond the palette: a golden-angle hue walk, so neighbours stay distinct.
        let h = (level as f32 * 137.508).rem_euclid(360.0) / 60.0;
        let x = 1.0 - (h.rem_euclid(2.0) - 1.0).abs();
        let c = match h as u32 {
            0 => Vec3::new(1.0, x, 0.0),
            1 => Vec3::new(x, 1.0, 0.0),
            2 => Vec3::new(0.0, 1.0, x),
            3 => Vec3::new(0.0, x, 1.0),
            4 => Vec3::new(x, 0.0, 1.0),
            _ => Vec3::new(1.0, 0.0, x),
        };
        let c = (c * 220.0 + 35.0).round();
        Rgb([c.x as u8, c.y as u8, c.z as u8])
    }
}

/// The stencil buffer with a distinct colour per level (see [`stencil_color`]).
pub fn stencil_image(fb: &Framebuffer) -> RgbImage {
    let data = fb
        .stencil_buffer()
        .iter()
        .flat_map(|&s| stencil_color(s).0)
        .collect();
    RgbImage::from_raw(fb.width(), fb.height(), data).expect("buffer size matches")
}
