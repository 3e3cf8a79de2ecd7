//! Timing of the present path (ignored: run with `--ignored --nocapture`).

fn min_ms(mut f: impl FnMut()) -> f64 {
    (0..15)
        .map(|_| {
            let t = std::time::Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
#[ignore]
fn present_timing() {
    let mut fb = raster::Framebuffer::new(1280, 720).unwrap();
    for y in 0..720 {
        for x in 0..1280 {
            fb.set_color(
                x,
                y,
                glam::Vec4::new(x as f32 / 1280.0, y as f32 / 720.0, 0.3, 1.0),
            );
        }
    }
    let mut out = Vec::new();
    let enc = viewer::present::SrgbEncoder::get();
    let c = fb.color_buffer();
    let mut px = vec![0u32; c.len()];
    eprintln!(
        "color_buffer copy: {:.2} ms",
        min_ms(|| drop(fb.color_buffer()))
    );
    eprintln!(
        "fast encode, 1 thread: {:.2} ms",
        min_ms(|| {
            for (o, c) in px.iter_mut().zip(&c) {
                *o = viewer::present::pack(enc.encode(c.x), enc.encode(c.y), enc.encode(c.z));
            }
        })
    );
    eprintln!(
        "reference encode, 1 thread: {:.2} ms",
        min_ms(|| {
            use envmap::io::srgb::encode_u8;
            for (o, c) in px.iter_mut().zip(&c) {
                *o = viewer::present::pack(encode_u8(c.x), encode_u8(c.y), encode_u8(c.z));
            }
        })
    );
    eprintln!(
        "framebuffer_pixels ({} threads): {:.2} ms",
        rayon::current_num_threads(),
        min_ms(|| viewer::present::framebuffer_pixels(&fb, viewer::Shown::Color, &mut out))
    );
}
