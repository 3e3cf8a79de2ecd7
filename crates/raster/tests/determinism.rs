//! The image is bit-identical for any number of worker threads, multisampled or not.

use crate::common;

use common::{Colored, Rng};
use glam::Vec4;
use raster::{
    Blend, CompareFunc, CullMode, DepthState, DrawState, Frame, Framebuffer, SampleCount,
    StencilOp, StencilState,
};

fn render(samples: SampleCount) -> (Vec<Vec4>, Vec<f32>, Vec<u8>) {
    let mut rng = Rng(7);
    let n = 3000;
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    for _ in 0..n {
        let (cx, cy) = (rng.next() * 2.4 - 1.2, rng.next() * 2.4 - 1.2);
        for _ in 0..3 {
            let w = 0.5 + rng.next();
            positions.push(Vec4::new(
                (cx + rng.next() * 0.6 - 0.3) * w,
                (cy + rng.next() * 0.6 - 0.3) * w,
                rng.next() * w,
                w,
            ));
            colors.push(Vec4::new(rng.next(), rng.next(), rng.next(), 0.5));
        }
    }
    let shader = Colored { positions, colors };
    let tris: Vec<[u32; 3]> = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    let mut fb = Framebuffer::with_samples(333, 217, samples).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
    // Order-dependent state on purpose: blending without depth, stencil wrapping counts.
    let blended = DrawState {
        depth: DepthState {
            func: CompareFunc::Always,
            write: false,
        },
        blend: Some(Blend::ALPHA_OVER),
        stencil: Some(StencilState::new(
            CompareFunc::Always,
            0,
            StencilOp::IncrWrap,
        )),
        ..DrawState::default()
    };
    frame
        .draw(
            &blended,
            &shader,
            shader.positions.len() as u32,
            &tris[..n / 2],
        )
        .unwrap();
    let depth_tested = DrawState {
        cull: CullMode::Back,
        ..DrawState::default()
    };
    frame
        .draw(
            &depth_tested,
            &shader,
            shader.positions.len() as u32,
            &tris[n / 2..],
        )
        .unwrap();
    frame.finish();
    // Every sample of every pixel, not only the resolve and sample 0.
    let n = samples.count() as usize;
    let every = |f: &dyn Fn(u32, u32, usize) -> Vec4| {
        (0..217)
            .flat_map(|y| (0..333).flat_map(move |x| (0..n).map(move |k| (x, y, k))))
            .map(|(x, y, k)| f(x, y, k))
            .collect::<Vec<_>>()
    };
    let mut color = fb.color_buffer();
    if n > 1 {
        color.extend(every(&|x, y, k| fb.color_sample(x, y, k)));
        color.extend(every(&|x, y, k| {
            Vec4::new(
                fb.depth_sample(x, y, k),
                fb.stencil_sample(x, y, k) as f32,
                0.0,
                0.0,
            )
        }));
    }
    (color, fb.depth_buffer(), fb.stencil_buffer())
}

#[test]
fn identical_for_one_and_many_threads() {
    for samples in [SampleCount::X1, SampleCount::X4, SampleCount::X8] {
        identical_for_one_and_many_threads_at(samples);
    }
}

fn identical_for_one_and_many_threads_at(samples: SampleCount) {
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render(samples))
    };
    let one = run(1);
    let bits = |img: &[Vec4]| {
        img.iter()
            .flat_map(|c| c.to_array().map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    for threads in [2, 3, 8] {
        let many = run(threads);
        assert!(
            bits(&one.0) == bits(&many.0),
            "colour differs with {threads} threads"
        );
        assert!(
            one.1
                .iter()
                .map(|d| d.to_bits())
                .eq(many.1.iter().map(|d| d.to_bits())),
            "depth differs with {threads} threads"
        );
        assert!(one.2 == many.2, "stencil differs with {threads} threads");
    }
    // The scene is not trivial: many pixels were blended over several times.
    assert!(one.2.iter().filter(|&&s| s >= 3).count() > 5000);
}
