//! The present path at 1280x720: copying the colour buffer out of the framebuffer, encoding
//! it to packed sRGB with the fast table encoder and with the reference encoder (one
//! thread), and the whole `framebuffer_pixels` conversion (all threads).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use viewer::present::{SrgbEncoder, framebuffer_pixels, pack};

const W: u32 = 1280;
const H: u32 = 720;

/// A framebuffer of smooth gradients, every pixel a different colour.
fn gradient() -> raster::Framebuffer {
    let mut fb = raster::Framebuffer::new(W, H).expect("framebuffer");
    for y in 0..H {
        for x in 0..W {
            fb.set_color(
                x,
                y,
                glam::Vec4::new(x as f32 / W as f32, y as f32 / H as f32, 0.3, 1.0),
            );
        }
    }
    fb
}

fn present(c: &mut Criterion) {
    let fb = gradient();
    let colors = fb.color_buffer();
    let enc = SrgbEncoder::get();
    let mut packed = vec![0u32; colors.len()];
    let mut out = Vec::new();
    let mut g = c.benchmark_group("present_1280x720");
    g.bench_function("color_buffer_copy", |b| {
        b.iter(|| black_box(fb.color_buffer()))
    });
    g.bench_function("fast_encode_1_thread", |b| {
        b.iter(|| {
            for (o, c) in packed.iter_mut().zip(&colors) {
                *o = pack(enc.encode(c.x), enc.encode(c.y), enc.encode(c.z));
            }
            black_box(&packed);
        })
    });
    g.bench_function("reference_encode_1_thread", |b| {
        use envmap::io::srgb::encode_u8;
        b.iter(|| {
            for (o, c) in packed.iter_mut().zip(&colors) {
                *o = pack(encode_u8(c.x), encode_u8(c.y), encode_u8(c.z));
            }
            black_box(&packed);
        })
    });
    g.bench_function("framebuffer_pixels", |b| {
        b.iter(|| {
            framebuffer_pixels(
                &fb,
                viewer::Shown::Color,
                tonemap::Look::default(),
                &mut out,
            );
            black_box(&out);
        })
    });
    g.finish();
}

criterion_group!(benches, present);
criterion_main!(benches);
