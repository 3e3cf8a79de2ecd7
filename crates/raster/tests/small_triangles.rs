//! Triangles of a few pixels take their own path (quad by quad, no 8x8 block): it must make
//! every pixel and depth exactly as the block path does. A stencil test that passes
//! everywhere and changes nothing sends the same triangles down the block path.

use crate::common;

use common::{Colored, Rng};
use glam::Vec4;
use raster::{
    ColorMask, CompareFunc, DepthState, DrawState, Frame, Framebuffer, Rect, StencilOp,
    StencilState,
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

fn render(depth: DepthState, color_mask: ColorMask, through_blocks: bool) -> (Vec<Vec4>, Vec<f32>) {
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
    let mut fb = Framebuffer::new(W, H).unwrap();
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
    (fb.color_buffer(), fb.depth_buffer())
}

#[test]
fn small_triangles_come_out_as_the_block_path_makes_them() {
    let bits = |z: &[f32]| z.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    for func in CompareFunc::ALL {
        for write in [true, false] {
            let depth = DepthState { func, write };
            // Colour written, and a depth-only pass (as shadow maps draw).
            for mask in [ColorMask::ALL, ColorMask::NONE] {
                let (color, z) = render(depth, mask, false);
                let (block_color, block_z) = render(depth, mask, true);
                let case = format!("{func:?}, depth write {write}, colour {}", mask.any());
                let differ = color
                    .iter()
                    .zip(&block_color)
                    .filter(|(a, b)| a != b)
                    .count();
                assert_eq!(
                    differ, 0,
                    "{case}: {differ} pixels differ from the block path"
                );
                assert!(bits(&z) == bits(&block_z), "{case}: the depths differ");
                // Where the test lets most fragments through, they are drawn.
                let drawn = if mask.any() {
                    color.iter().filter(|c| c.w > 0.0).count()
                } else {
                    z.iter().filter(|&&d| d != 0.5).count()
                };
                let expected = match func {
                    CompareFunc::Never | CompareFunc::Equal => 0,
                    _ if !mask.any() && !write => 0,
                    _ => 10_000,
                };
                assert!(drawn >= expected, "{case}: only {drawn} pixels drawn");
            }
        }
    }
}
