//! Multisampling: each standard pattern reproduced sample by sample, depth tested per sample
//! at the sample's own depth, the fragment shader run once per pixel (at the centre, or at a
//! covered sample when the centre is outside: centroid), the colour resolved as the mean of
//! the samples, and the one-sample path unchanged. (Shared edges and the analytic edge test
//! per sample are in `fill_rule.rs`.)

use crate::common;

use std::sync::atomic::{AtomicU32, Ordering};

use common::{Colored, at, fullscreen, list, rect};
use glam::{Vec2, Vec4};
use raster::{
    ClipVertex, CompareFunc, DepthState, DrawState, Fragment, Frame, Framebuffer, SampleCount,
    Shader, StencilOp, StencilState,
};

const W: u32 = 16;
const H: u32 = 12;
const COUNTS: [SampleCount; 3] = [SampleCount::X2, SampleCount::X4, SampleCount::X8];

fn stencil_count() -> DrawState {
    DrawState {
        depth: DepthState::DISABLED,
        stencil: Some(StencilState::new(
            CompareFunc::Always,
            0,
            StencilOp::IncrClamp,
        )),
        ..DrawState::default()
    }
}

/// A tiny triangle (1/32 pixel across) around each sample point of pixel (5, 4) covers that
/// sample and no other: the positions are the standard ones, in the standard order.
#[test]
fn each_standard_pattern_is_reproduced_sample_by_sample() {
    let (px, py) = (5u32, 4u32);
    for n in COUNTS {
        for k in 0..n.count() as usize {
            let (sx, sy) = n.position(k);
            let c = Vec2::new(px as f32 + sx, py as f32 + sy);
            let r = 1.0 / 32.0;
            let tri = vec![
                at(c.x - r, c.y + r, 0.5, W, H),
                at(c.x + r, c.y + r, 0.5, W, H),
                at(c.x, c.y - r, 0.5, W, H),
            ];
            let mut fb = Framebuffer::with_samples(W, H, n).unwrap();
            let mut frame = Frame::new(&mut fb);
            frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
            frame
                .draw(&stencil_count(), Colored::flat(tri, Vec4::ONE), 3, &list(3))
                .unwrap();
            frame.finish();
            for y in 0..H {
                for x in 0..W {
                    for j in 0..n.count() as usize {
                        let want = u8::from((x, y, j) == (px, py, k));
                        assert_eq!(
                            fb.stencil_sample(x, y, j),
                            want,
                            "{n} samples: the triangle at sample {k} and sample {j} of ({x}, {y})"
                        );
                    }
                }
            }
            // The resolved colour is the mean: one sample of n is white.
            let c = fb.color(px, py);
            assert!((c.x - 1.0 / n.count() as f32).abs() < 1e-6, "{n}: {c}");
        }
    }
}

/// A plane tilted in depth, drawn over a nearer flat one at the depth of a pixel centre:
/// each sample keeps the nearer of the two at its own position, and the stored depths are
/// the tilted plane's at the sample points.
#[test]
fn depth_is_tested_at_each_sample() {
    let n = SampleCount::X4;
    let mut fb = Framebuffer::with_samples(W, H, n).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
    // z = 0.5 + 0.02·(x − 8.5) across the screen (window x), w = 1 so it is linear.
    let z = |x: f32| 0.5 + 0.02 * (x - 8.5);
    let tilted = vec![
        at(0.0, 12.0, z(0.0), W, H),
        at(16.0, 12.0, z(16.0), W, H),
        at(16.0, 0.0, z(16.0), W, H),
        at(0.0, 12.0, z(0.0), W, H),
        at(16.0, 0.0, z(16.0), W, H),
        at(0.0, 0.0, z(0.0), W, H),
    ];
    let state = DrawState::default();
    frame
        .draw(&state, Colored::flat(tilted, Vec4::X), 6, &list(6))
        .unwrap();
    // Flat at the tilted plane's depth at the centre of column 8: nearer on its left
    // samples, farther on its right ones.
    frame
        .draw(
            &state,
            Colored::flat(fullscreen(z(8.5)), Vec4::Y),
            3,
            &list(3),
        )
        .unwrap();
    frame.finish();
    let mut worst = 0.0f32;
    for k in 0..4 {
        let (sx, _) = n.position(k);
        let x = 8.0 + sx;
        let (d, c) = (fb.depth_sample(8, 5, k), fb.color_sample(8, 5, k));
        let tilted_nearer = z(x) < z(8.5);
        let expected = if tilted_nearer { z(x) } else { z(8.5) };
        worst = worst.max((d - expected).abs());
        assert_eq!(
            c,
            if tilted_nearer { Vec4::X } else { Vec4::Y },
            "sample {k}"
        );
    }
    println!("stored depth vs the plane at the sample: {worst:e}");
    assert!(worst < 1e-6, "{worst}");
    // Two of the rotated grid's samples lie left of the centre, two right: half and half.
    assert_eq!(fb.color(8, 5), Vec4::new(0.5, 0.5, 0.0, 0.0));
}

/// Counts fragment shader calls per pixel and records where each was evaluated.
struct Counting {
    positions: Vec<Vec4>,
    calls: AtomicU32,
}

impl Shader for Counting {
    /// The window position, interpolated, so the fragment knows where it was evaluated.
    type Varyings = Vec2;
    fn vertex(&self, i: u32) -> ClipVertex<Vec2> {
        let p = self.positions[i as usize];
        ClipVertex {
            position: p,
            varyings: Vec2::new((p.x + 1.0) * 0.5 * W as f32, (1.0 - p.y) * 0.5 * H as f32),
        }
    }
    fn fragment(&self, f: &Fragment<Vec2>) -> Option<Vec4> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        Some(f.varyings.extend(0.0).extend(1.0))
    }
}

/// The fragment shader runs once per covered pixel (not per sample), at the pixel centre
/// where the centre is covered, and at a covered sample, inside the triangle, where it is
/// not.
#[test]
fn shading_is_once_per_pixel_at_the_centre_or_the_centroid() {
    for n in COUNTS {
        // A rectangle whose left edge is at x = 3.45: column 3's centre (3.5) is inside,
        // and its right edge at x = 10.4: column 10's centre (10.5) is outside, though
        // samples left of it are covered.
        let shader = Counting {
            positions: rect(3.45, 2.0, 10.4, 9.0, 0.5, W, H),
            calls: AtomicU32::new(0),
        };
        let mut fb = Framebuffer::with_samples(W, H, n).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
        frame
            .draw(&DrawState::default(), &shader, 6, &list(6))
            .unwrap();
        frame.finish();
        let columns: Vec<u32> = (0..W)
            .filter(|&x| (0..n.count() as usize).any(|k| fb.color_sample(x, 5, k).w > 0.0))
            .collect();
        // Column 10 is covered by the samples left of x = 10.4 − 10 = 0.4 of the pixel.
        let left_of = |edge: f32| {
            (0..n.count() as usize)
                .filter(|&k| n.position(k).0 < edge)
                .count()
        };
        assert_eq!(columns, (3..=10).collect::<Vec<_>>(), "{n}");
        for k in 0..n.count() as usize {
            let covered = n.position(k).0 < 0.4;
            let c = fb.color_sample(10, 5, k);
            assert_eq!(c.w > 0.0, covered, "{n}: sample {k} of column 10");
            if covered {
                // Shaded at a covered sample, so at a point inside the rectangle.
                assert!(c.x < 10.4 && c.x > 10.0, "{n}: evaluated at x = {}", c.x);
            }
        }
        assert!(left_of(0.4) > 0);
        // Column 5: at its centre (to the rounding of the interpolation).
        let c = fb.color_sample(5, 5, 0);
        assert!(
            (c.x - 5.5).abs() < 2e-3 && (c.y - 5.5).abs() < 2e-3,
            "{n}: {c}"
        );
        // Once per pixel: the 8 columns by 7 rows covered, and no more than the 2x2 quads
        // that hold them (helper lanes run too), whatever the sample count; per sample
        // would be `n` times as many.
        let calls = shader.calls.load(Ordering::Relaxed);
        let (pixels, quad_lanes) = (8 * 7, 5 * 4 * 4);
        println!("{n} samples: {calls} fragment calls for {pixels} pixels");
        assert!((pixels..=quad_lanes).contains(&calls), "{n}: {calls} calls");
    }
}

/// A triangle across the frame, tilted in depth, red, green and blue at its corners.
fn rgb_triangle() -> Colored {
    Colored {
        positions: vec![
            at(1.3, 10.7, 0.2, W, H),
            at(14.2, 9.1, 0.6, W, H),
            at(6.6, 0.4, 0.9, W, H),
        ],
        colors: vec![Vec4::X, Vec4::Y, Vec4::Z],
    }
}

/// One sample is the old pipeline: a framebuffer made with one sample draws what
/// `Framebuffer::new` draws, bit for bit.
#[test]
fn one_sample_is_the_plain_framebuffer() {
    let draw = |mut fb: Framebuffer| {
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
        let shader = rgb_triangle();
        frame
            .draw(&DrawState::default(), shader, 3, &list(3))
            .unwrap();
        frame.finish();
        (fb.color_buffer(), fb.depth_buffer())
    };
    let a = draw(Framebuffer::new(W, H).unwrap());
    let b = draw(Framebuffer::with_samples(W, H, SampleCount::X1).unwrap());
    assert_eq!(a, b);
    assert!(a.0.iter().any(|c| c.x > 0.0));
}

/// Resolving in place as the tiles are written back gives the image the framebuffer's own
/// resolve gives, bit for bit, with sample 0's depth and stencil; a frame drawn on after it
/// without a clear starts every sample from the resolved pixel.
#[test]
fn resolving_in_place_is_the_accessors_resolve() {
    let n = SampleCount::X4;
    let draw = |resolved: bool| {
        let mut fb = Framebuffer::with_samples(W, H, n).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
        let shader = rgb_triangle();
        frame.draw(&stencil_count(), shader, 3, &list(3)).unwrap();
        if resolved {
            frame.finish_resolved();
        } else {
            frame.finish();
        }
        fb
    };
    let (kept, resolved) = (draw(false), draw(true));
    let bits = |fb: &Framebuffer| {
        let c: Vec<u32> = fb
            .color_buffer()
            .iter()
            .flat_map(|c| c.to_array().map(f32::to_bits))
            .collect();
        (c, fb.depth_buffer(), fb.stencil_buffer())
    };
    assert!(bits(&kept) == bits(&resolved));
    let edge = (0..W)
        .flat_map(|x| (0..H).map(move |y| (x, y)))
        .find(|&(x, y)| {
            let covered = (0..4)
                .filter(|&k| kept.stencil_sample(x, y, k) == 1)
                .count();
            (1..4).contains(&covered)
        })
        .expect("an edge pixel, partly covered");
    let (x, y) = edge;
    for k in 0..4 {
        assert_eq!(resolved.color_sample(x, y, k), kept.color(x, y));
    }
    // Drawing on without a clear: a full-screen triangle that only counts stencil leaves the
    // colour as resolved in every sample.
    let mut fb = resolved;
    let mut frame = Frame::new(&mut fb);
    let state = DrawState {
        color_mask: raster::ColorMask::NONE,
        ..stencil_count()
    };
    frame
        .draw(
            &state,
            Colored::flat(fullscreen(0.5), Vec4::ONE),
            3,
            &list(3),
        )
        .unwrap();
    frame.finish();
    for k in 0..4 {
        assert_eq!(fb.color_sample(x, y, k), kept.color(x, y));
        assert_eq!(fb.stencil_sample(x, y, k), kept.stencil_sample(x, y, 0) + 1);
    }
}

/// Each sample of a multisampled frame is the one-sample frame whose pixel centres are moved
/// onto that sample (the viewport shifted by the sample's offset, a multiple of the 1/256
/// grid, so the snapped triangles move exactly): flat-coloured, overlapping, blended and
/// depth-tested triangles, drawn in several orders, must give every sample's colour, depth
/// and stencil bit for bit. This checks coverage, per-sample depth, blending per sample and
/// the compressed storage of pixels whose samples agree, against the one-sample pipeline.
#[test]
fn every_sample_is_the_one_sample_frame_moved_onto_it() {
    let (w, h) = (40u32, 28u32);
    // Triangles in window coordinates, each flat-coloured, translucent, at its own depth.
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let tris: Vec<([Vec2; 3], Vec4, f32)> = (0..60)
        .map(|_| {
            let c = Vec2::new(next() * w as f32, next() * h as f32);
            let r = 2.0 + next() * 10.0;
            let v = [0, 1, 2].map(|_| c + Vec2::new(next() - 0.5, next() - 0.5) * 2.0 * r);
            let color = Vec4::new(next(), next(), next(), 0.3 + 0.6 * next());
            (v, color, 0.1 + 0.8 * next())
        })
        .collect();
    let draw = |fb: &mut Framebuffer, shift: Vec2| {
        let mut frame = Frame::new(fb);
        frame.clear(Some(Vec4::new(0.1, 0.2, 0.3, 1.0)), Some(1.0), Some(0));
        let viewport = raster::Viewport {
            x: shift.x,
            y: shift.y,
            width: w as f32,
            height: h as f32,
        };
        for (i, (v, color, z)) in tris.iter().enumerate() {
            let positions = v.iter().map(|p| at(p.x, p.y, *z, w, h)).collect();
            let state = DrawState {
                viewport: Some(viewport),
                blend: (i % 3 != 0).then_some(raster::Blend::ALPHA_OVER),
                depth: if i % 2 == 0 {
                    DepthState::default()
                } else {
                    DepthState::DISABLED
                },
                cull: raster::CullMode::None,
                stencil: Some(StencilState::new(
                    CompareFunc::Always,
                    0,
                    StencilOp::IncrClamp,
                )),
                ..DrawState::default()
            };
            frame
                .draw(&state, Colored::flat(positions, *color), 3, &list(3))
                .unwrap();
        }
        frame.finish();
    };
    for n in COUNTS {
        let mut multi = Framebuffer::with_samples(w, h, n).unwrap();
        draw(&mut multi, Vec2::ZERO);
        let mut partial = 0;
        for k in 0..n.count() as usize {
            let (sx, sy) = n.position(k);
            // The one-sample centre (0.5, 0.5) lands on the sample when the image moves by
            // its offset the other way.
            let mut one = Framebuffer::new(w, h).unwrap();
            draw(&mut one, Vec2::new(0.5 - sx, 0.5 - sy));
            for y in 0..h {
                for x in 0..w {
                    let (a, b) = (multi.color_sample(x, y, k), one.color(x, y));
                    assert_eq!(a, b, "{n}: colour of sample {k} of ({x}, {y})");
                    assert_eq!(
                        multi.stencil_sample(x, y, k),
                        one.stencil(x, y),
                        "{n}: stencil of sample {k} of ({x}, {y})"
                    );
                    let (da, db) = (multi.depth_sample(x, y, k), one.depth(x, y));
                    assert!((da - db).abs() <= 1e-6, "{n}: depth {da} vs {db}");
                    partial += usize::from(multi.color_sample(x, y, k) != multi.color(x, y));
                }
            }
        }
        // Edges everywhere: many pixels' samples differ.
        assert!(partial > 500, "{n}: {partial}");
    }
}
