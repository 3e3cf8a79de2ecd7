//! Triangles of a few pixels take their own path (quad by quad, no 8x8 block), with one
//! sample and multisampled: it must make every pixel and depth, of every sample, exactly as
//! the block path does. A stencil test that passes everywhere and changes nothing sends the
//! same triangles down the block path.

use crate::common;

use common::{Colored, Rng};
use glam::Vec4;
use raster::{
    ColorMask, CompareFunc, DepthState, DrawState, Frame, Framebuffer, Rect, SampleCount,
    StencilOp, StencilState,
};

const W: u32 = 201;
const H: u32 = 151;

/// `n` triangles of about 0.2 to 7 pixels across, in perspective (each vertex its own `w`,
/// so no triangle is affine), overlapping so that the depth test decides.
fn tiny_triangles(n: usize) -> Colored {
    let mut rng = Rng(11);
    let (mut positions, mut colors) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let (cx, cy) = (rng.next() * 2.1 - 1.05, rng.next() * 2.1 - 1.05);
        let size = (0.2 + rng.next() * 7.0) * 2.0 / W as f32;
        for _ in 0..3 {
            let w = 0.5 + rng.next();
            positions.push(Vec4::new(
                (cx + (rng.next() - 0.5) * size) * w,
                (cy + (rng.next() - 0.5) * size) * w,
                rng.next() * w,
                w,
            ));
            colors.push(Vec4::new(rng.next(), rng.next(), rng.next(), 1.0));
        }
    }
    Colored { positions, colors }
}

/// The colours and depths of every sample (sample-major), and the resolved colours.
struct Rendered {
    colors: Vec<Vec4>,
    depths: Vec<f32>,
    resolved: Vec<Vec4>,
}

fn render(
    depth: DepthState,
    color_mask: ColorMask,
    through_blocks: bool,
    samples: SampleCount,
) -> Rendered {
    let shader = tiny_triangles(40_000);
    // The same triangles again in other colours, drawn second: every depth then ties with the
    // stored one where the first draw wrote, which tells the functions with and without
    // equality apart.
    let again = Colored {
        colors: shader
            .colors
            .iter()
            .map(|c| (1.0 - c.truncate()).extend(1.0))
            .collect(),
        positions: shader.positions.clone(),
    };
    let tris = common::list(shader.positions.len());
    let mut fb = Framebuffer::with_samples(W, H, samples).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(0.5), Some(0));
    let state = DrawState {
        depth,
        color_mask,
        stencil: through_blocks.then(|| StencilState::new(CompareFunc::Always, 0, StencilOp::Keep)),
        // Odd edges on every side (3..195, 5..145), so that a quad of a box's border holds
        // pixels outside it.
        scissor: Some(Rect::new(3, 5, W - 9, H - 11)),
        ..DrawState::default()
    };
    frame
        .draw(&state, &shader, shader.positions.len() as u32, &tris)
        .unwrap();
    frame
        .draw(&state, &again, again.positions.len() as u32, &tris)
        .unwrap();
    frame.finish();
    let n = samples.count() as usize;
    let each = |f: &dyn Fn(u32, u32, usize) -> Vec4| {
        (0..n)
            .flat_map(|s| (0..H).flat_map(move |y| (0..W).map(move |x| (x, y, s))))
            .map(|(x, y, s)| f(x, y, s))
            .collect::<Vec<_>>()
    };
    Rendered {
        colors: each(&|x, y, s| fb.color_sample(x, y, s)),
        depths: each(&|x, y, s| Vec4::splat(fb.depth_sample(x, y, s)))
            .iter()
            .map(|v| v.x)
            .collect(),
        resolved: fb.color_buffer(),
    }
}

/// The small path's image against the block path's, every sample: colours, depth bits and
/// the resolved colours equal; returns how many samples were drawn.
fn compare(depth: DepthState, mask: ColorMask, samples: SampleCount) -> usize {
    let bits = |z: &[f32]| z.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    let small = render(depth, mask, false, samples);
    let block = render(depth, mask, true, samples);
    let case = format!(
        "{:?}, depth write {}, colour {}, {samples:?}",
        depth.func,
        depth.write,
        mask.any()
    );
    let differ = |a: &[Vec4], b: &[Vec4]| a.iter().zip(b).filter(|(a, b)| a != b).count();
    let d = differ(&small.colors, &block.colors);
    assert_eq!(d, 0, "{case}: {d} samples differ from the block path");
    let d = differ(&small.resolved, &block.resolved);
    assert_eq!(
        d, 0,
        "{case}: {d} resolved pixels differ from the block path"
    );
    assert!(
        bits(&small.depths) == bits(&block.depths),
        "{case}: the depths differ"
    );
    if mask.any() {
        small.colors.iter().filter(|c| c.w > 0.0).count()
    } else {
        small.depths.iter().filter(|&&d| d != 0.5).count()
    }
}

#[test]
fn small_triangles_come_out_as_the_block_path_makes_them() {
    for func in CompareFunc::ALL {
        for write in [true, false] {
            let depth = DepthState { func, write };
            // Colour written, and a depth-only pass (as shadow maps draw).
            for mask in [ColorMask::ALL, ColorMask::NONE] {
                let drawn = compare(depth, mask, SampleCount::X1);
                // Where the test lets most fragments through, they are drawn.
                let expected = match func {
                    CompareFunc::Never | CompareFunc::Equal => 0,
                    _ if !mask.any() && !write => 0,
                    _ => 10_000,
                };
                assert!(drawn >= expected, "{depth:?}: only {drawn} pixels drawn");
            }
        }
    }
}

#[test]
fn multisampled_small_triangles_come_out_as_the_block_path_makes_them() {
    // Every sample count; at 4 samples every depth function, the others with the common
    // ones (centroid sampling, partly covered pixels and the uniform-pixel bookkeeping
    // are the same code for each function).
    for samples in [SampleCount::X2, SampleCount::X4, SampleCount::X8] {
        let funcs: &[CompareFunc] = if samples == SampleCount::X4 {
            &CompareFunc::ALL
        } else {
            &[CompareFunc::Less, CompareFunc::LessEqual]
        };
        for &func in funcs {
            for write in [true, false] {
                for mask in [ColorMask::ALL, ColorMask::NONE] {
                    let depth = DepthState { func, write };
                    let drawn = compare(depth, mask, samples);
                    let expected = match func {
                        CompareFunc::Never | CompareFunc::Equal => 0,
                        _ if !mask.any() && !write => 0,
                        _ => 10_000 * samples.count() as usize,
                    };
                    assert!(
                        drawn >= expected,
                        "{depth:?}, {samples:?}: only {drawn} samples drawn"
                    );
                }
            }
        }
    }
}
