//! From framebuffer to window pixels: softbuffer's `0x00RRGGBB` words, made exactly as
//! `speculum render` makes its PNG (the linear colour sRGB-encoded with correct rounding), or
//! the viewable depth and stencil images; scaled to the window when a frame was rendered
//! at reduced resolution; and back to an RGB image for screenshots.

use image::RgbImage;
use raster::Framebuffer;
use rayon::prelude::*;

use crate::techniques::Shown;
use tonemap::{Look, ToneMap};

/// `0x00RRGGBB`, softbuffer's pixel format.
#[inline]
pub fn pack(r: u8, g: u8, b: u8) -> u32 {
    ((r as u32) << 16) | ((g as u32) << 8) | b as u32
}

/// The bytes of a `0x00RRGGBB` word.
#[inline]
pub fn unpack(p: u32) -> [u8; 3] {
    [(p >> 16) as u8, (p >> 8) as u8, p as u8]
}

/// Fills `out` (resized to width x height, row-major, row 0 at the top) with the buffer
/// `shown` of `fb`, colour through `look` (scaled by `2^exposure`, then tone mapped).
pub fn framebuffer_pixels(fb: &Framebuffer, shown: Shown, look: Look, out: &mut Vec<u32>) {
    let (w, h) = (fb.width() as usize, fb.height() as usize);
    out.resize(w * h, 0);
    match shown {
        Shown::Color => {
            // The row-major copy is a memcpy per tile row, far cheaper than addressing the
            // tiled buffer pixel by pixel. Encoded exactly as `envmap::io::save_image`
            // encodes a PNG through the same look, so a screenshot equals `speculum render`'s
            // PNG byte for byte.
            let color = fb.color_buffer();
            let enc = SrgbEncoder::get();
            let k = tonemap::exposure_scale(look.exposure);
            let tone_map = look.tone_map;
            out.par_chunks_mut(w.max(1))
                .zip(color.par_chunks(w.max(1)))
                .for_each(|(o, c)| {
                    for (o, c) in o.iter_mut().zip(c) {
                        let mut c = c.truncate() * k;
                        // `none` is the encoder's own clamp: skipped, as the PNG path does.
                        if tone_map != ToneMap::None {
                            c = tone_map.apply(c);
                        }
                        *o = pack(enc.encode(c.x), enc.encode(c.y), enc.encode(c.z));
                    }
                });
        }
        Shown::Depth => rgb_to_pixels(&render::depth_image(fb), out),
        Shown::Stencil => rgb_to_pixels(&render::stencil_image(fb), out),
    }
    debug_assert_eq!(out.len(), w * h);
}

/// Linear -> sRGB byte, exactly [`envmap::io::srgb::encode_u8`] (the correctly rounded
/// byte) but without its binary search: a table over the top bits of the float gives the
/// byte of the bucket's smallest value, and two branch-free steps over the exact thresholds
/// finish it (the buckets are fine enough that no bucket spans more than two steps). The
/// encoding is otherwise most of the cost of showing a 720p frame.
pub struct SrgbEncoder {
    /// The byte of the smallest float in each bucket `bits >> BUCKET_SHIFT`, for floats in
    /// [0, 1).
    start: Vec<u8>,
    /// `thresholds[k]`: the smallest linear value whose byte is k + 1; `thresholds[255]` is
    /// infinite, so a step from 255 stays there.
    thresholds: [f32; 256],
}

/// Float bits dropped to index a bucket: 2^15 ulps, under 0.4 % of the value.
const BUCKET_SHIFT: u32 = 15;

impl SrgbEncoder {
    /// The shared encoder (built once, 32 KiB).
    pub fn get() -> &'static SrgbEncoder {
        static ENC: std::sync::OnceLock<SrgbEncoder> = std::sync::OnceLock::new();
        ENC.get_or_init(SrgbEncoder::new)
    }

    fn new() -> SrgbEncoder {
        use envmap::io::srgb::{decode_u8, encode_u8};
        // The smallest float that encodes to k + 1, found from the reference encoder itself
        // (bisection on the bits of non-negative floats, which order like the floats), so
        // this table cannot drift from it.
        let thresholds = std::array::from_fn(|k| {
            if k == 255 {
                return f32::INFINITY;
            }
            let target = k as u8 + 1;
            let (mut lo, mut hi) = (0u32, decode_u8(target).to_bits());
            // Invariant: encode(lo) < target <= encode(hi).
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if encode_u8(f32::from_bits(mid)) >= target {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            f32::from_bits(hi)
        });
        let buckets = (1.0f32.to_bits() >> BUCKET_SHIFT) as usize;
        let start: Vec<u8> = (0..buckets)
            .map(|b| encode_u8(f32::from_bits((b as u32) << BUCKET_SHIFT)))
            .collect();
        // `encode` takes at most two steps from a bucket's start: check it, once.
        for (b, &s) in start.iter().enumerate() {
            let last = f32::from_bits((((b as u32) + 1) << BUCKET_SHIFT) - 1);
            assert!(
                encode_u8(last) - s <= 2,
                "sRGB bucket {b} spans more than two steps"
            );
        }
        SrgbEncoder { start, thresholds }
    }

    /// The correctly rounded sRGB byte of linear `l` (clamped; NaN gives 0).
    #[inline]
    pub fn encode(&self, l: f32) -> u8 {
        // NaN and everything not above 0 (NaN compares false) encode to 0.
        if l.is_nan() || l <= 0.0 {
            return 0;
        }
        if l >= 1.0 {
            return 255;
        }
        let mut k = self.start[(l.to_bits() >> BUCKET_SHIFT) as usize];
        k += (l >= self.thresholds[k as usize]) as u8;
        k += (l >= self.thresholds[k as usize]) as u8;
        k
    }
}

/// An 8-bit image (bytes as they are) as `0x00RRGGBB` words.
pub fn rgb_to_pixels(img: &RgbImage, out: &mut Vec<u32>) {
    out.clear();
    out.extend(img.pixels().map(|p| pack(p[0], p[1], p[2])));
}

/// `0x00RRGGBB` words as an 8-bit RGB image. `None` if `pixels` is not `width * height` long.
pub fn pixels_to_rgb(pixels: &[u32], width: u32, height: u32) -> Option<RgbImage> {
    if pixels.len() != width as usize * height as usize {
        return None;
    }
    let raw = pixels.iter().flat_map(|&p| unpack(p)).collect();
    RgbImage::from_raw(width, height, raw)
}

/// Copies `src` (`sw` x `sh`) into `dst` (`dw` x `dh`), nearest-neighbour scaled when the
/// sizes differ (a reduced-resolution frame shown in the full window). Each destination
/// pixel takes the source pixel whose area holds its centre.
pub fn blit_scaled(src: &[u32], sw: u32, sh: u32, dst: &mut [u32], dw: u32, dh: u32) {
    assert_eq!(src.len(), (sw * sh) as usize, "source size");
    assert_eq!(dst.len(), (dw * dh) as usize, "destination size");
    if sw == dw && sh == dh {
        dst.copy_from_slice(src);
        return;
    }
    if sw == 0 || sh == 0 {
        dst.fill(0);
        return;
    }
    let cols: Vec<usize> = (0..dw)
        .map(|x| (((x as u64 * 2 + 1) * sw as u64) / (2 * dw as u64)) as usize)
        .collect();
    dst.par_chunks_mut(dw as usize)
        .enumerate()
        .for_each(|(y, row)| {
            let sy = ((y as u64 * 2 + 1) * sh as u64 / (2 * dh as u64)) as usize;
            let srow = &src[sy * sw as usize..(sy + 1) * sw as usize];
            for (o, &sx) in row.iter_mut().zip(&cols) {
                *o = srow[sx];
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn pack_and_unpack_are_inverse() {
        let p = pack(1, 2, 3);
        assert_eq!(p, 0x0001_0203);
        assert_eq!(unpack(p), [1, 2, 3]);
    }

    #[test]
    fn colour_is_srgb_encoded_like_render_writes_it() {
        let mut fb = Framebuffer::new(3, 2).unwrap();
        let values = [0.0, 0.002, 0.18, 0.5, 1.0, 3.0];
        for (i, v) in values.iter().enumerate() {
            fb.set_color(
                i as u32 % 3,
                i as u32 / 3,
                Vec4::new(*v, *v * 0.5, 1.0 - v.min(1.0), 1.0),
            );
        }
        let mut px = Vec::new();
        framebuffer_pixels(&fb, Shown::Color, Look::default(), &mut px);
        let expect = envmap::io::encode_srgb8(&render::color_image(&fb), 0.0);
        assert_eq!(pixels_to_rgb(&px, 3, 2).unwrap(), expect);
        // With an exposure and each tone mapper: exactly what `speculum render --exposure
        // EV --tonemap OPERATOR` writes.
        for &tone_map in <ToneMap as vocab::Vocabulary>::ALL {
            let look = Look {
                tone_map,
                exposure: -1.5,
            };
            let mut lit = Vec::new();
            framebuffer_pixels(&fb, Shown::Color, look, &mut lit);
            let expect = envmap::io::encode_srgb8_look(&render::color_image(&fb), look);
            assert_eq!(pixels_to_rgb(&lit, 3, 2).unwrap(), expect, "{tone_map}");
        }
        // 18 % grey is sRGB 118 (0.18 -> 0.4614 -> 117.66).
        assert_eq!(unpack(px[2])[0], 118);
    }

    #[test]
    fn depth_and_stencil_show_the_viewable_images() {
        let mut fb = Framebuffer::new(4, 4).unwrap();
        fb.set_depth(1, 1, 0.5);
        fb.set_depth(2, 1, 0.9);
        fb.set_stencil(3, 3, 2);
        let mut px = Vec::new();
        framebuffer_pixels(&fb, Shown::Depth, Look::default(), &mut px);
        assert_eq!(pixels_to_rgb(&px, 4, 4).unwrap(), render::depth_image(&fb));
        framebuffer_pixels(&fb, Shown::Stencil, Look::default(), &mut px);
        assert_eq!(
            pixels_to_rgb(&px, 4, 4).unwrap(),
            render::stencil_image(&fb)
        );
        assert_eq!(unpack(px[15]), render::stencil_color(2).0);
    }

    #[test]
    fn blit_copies_or_scales_by_nearest_pixel() {
        let src = [1, 2, 3, 4];
        let mut same = [0; 4];
        blit_scaled(&src, 2, 2, &mut same, 2, 2);
        assert_eq!(same, src);
        let mut big = [0; 16];
        blit_scaled(&src, 2, 2, &mut big, 4, 4);
        assert_eq!(big, [1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4]);
        // Odd sizes: every destination pixel maps inside the source.
        let src: Vec<u32> = (0..15).collect();
        let mut dst = vec![0; 7 * 11];
        blit_scaled(&src, 5, 3, &mut dst, 7, 11);
        assert_eq!(dst[0], 0);
        assert_eq!(dst[7 * 11 - 1], 14);
    }

    #[test]
    fn fast_srgb_encoding_equals_the_reference_exactly() {
        use envmap::io::srgb::{decode_u8, encode_u8};
        let enc = SrgbEncoder::get();
        // Around every step (the only places a wrong table could show), a stride through
        // all floats in [0, 1], and the special values.
        for b in 0..=255u8 {
            let t = decode_u8(b).to_bits();
            for bits in t.saturating_sub(64)..t + 64 {
                let l = f32::from_bits(bits);
                assert_eq!(enc.encode(l), encode_u8(l), "{l:e}");
            }
        }
        for &t in &enc.thresholds[..255] {
            for l in [
                t,
                f32::from_bits(t.to_bits() - 1),
                f32::from_bits(t.to_bits() + 1),
            ] {
                assert_eq!(enc.encode(l), encode_u8(l), "{l:e}");
            }
        }
        for bits in (0..=1.0f32.to_bits()).step_by(997) {
            let l = f32::from_bits(bits);
            assert_eq!(enc.encode(l), encode_u8(l), "{l:e}");
        }
        for l in [
            0.0,
            -0.0,
            -1.0,
            1.0,
            1.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            1e-40,
        ] {
            assert_eq!(enc.encode(l), encode_u8(l), "{l:e}");
        }
    }

    #[test]
    fn pixels_to_rgb_checks_the_length() {
        assert!(pixels_to_rgb(&[0; 5], 2, 2).is_none());
    }
}
