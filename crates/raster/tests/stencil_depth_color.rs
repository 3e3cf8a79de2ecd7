//! Every stencil operation and compare function, the depth functions, depth and colour
//! masks, blending, culling and winding, scissor and viewport, the stencil-limited depth
//! clear, and early depth rejection.

use crate::common;

use std::sync::atomic::{AtomicU32, Ordering};

use common::{Colored, at, fullscreen, list, rect};
use glam::Vec4;
use raster::{
    Blend, ClipVertex, ColorMask, CompareFunc, CullMode, DepthState, DrawState, Fragment, Frame,
    Framebuffer, Rect, Shader, StencilOp, StencilState, Viewport, Winding,
};

/// 16x16 framebuffer whose pixel `i = y*16 + x` holds stencil `i` and depth `i/256`.
fn ramp() -> Framebuffer {
    let mut fb = Framebuffer::new(16, 16).unwrap();
    for y in 0..16 {
        for x in 0..16 {
            let i = y * 16 + x;
            fb.set_stencil(x, y, i as u8);
            fb.set_depth(x, y, i as f32 / 256.0);
        }
    }
    fb
}

/// The comparison, written out independently of the library.
fn compare(func: CompareFunc, a: u32, b: u32) -> bool {
    match func {
        CompareFunc::Never => false,
        CompareFunc::Less => a < b,
        CompareFunc::Equal => a == b,
        CompareFunc::LessEqual => a <= b,
        CompareFunc::Greater => a > b,
        CompareFunc::NotEqual => a != b,
        CompareFunc::GreaterEqual => a >= b,
        CompareFunc::Always => true,
    }
}

/// The stencil operation, written out independently of the library.
fn op(op: StencilOp, s: u32, reference: u32) -> u32 {
    match op {
        StencilOp::Keep => s,
        StencilOp::Zero => 0,
        StencilOp::Replace => reference,
        StencilOp::IncrClamp => (s + 1).min(255),
        StencilOp::DecrClamp => s.saturating_sub(1),
        StencilOp::Invert => 255 - s,
        StencilOp::IncrWrap => (s + 1) % 256,
        StencilOp::DecrWrap => (s + 255) % 256,
    }
}

fn draw_fullscreen(fb: &mut Framebuffer, state: &DrawState, z: f32, color: Vec4) {
    let shader = Colored::flat(fullscreen(z), color);
    let mut frame = Frame::new(fb);
    frame.draw(state, &shader, 3, &list(3)).unwrap();
    frame.finish();
}

#[test]
fn every_stencil_function_and_operation() {
    // The fragment depth 0.5 fails "less" against stored depths below 0.5 (pixels < 128),
    // so each of fail, depth-fail and pass is exercised on some pixels.
    let reference = 100u32;
    for func in CompareFunc::ALL {
        for (read_mask, write_mask) in [(0xFFu32, 0xFFu32), (0xF0, 0x3C)] {
            for (fail, depth_fail, pass) in [
                (StencilOp::Keep, StencilOp::Zero, StencilOp::Replace),
                (
                    StencilOp::IncrClamp,
                    StencilOp::DecrClamp,
                    StencilOp::Invert,
                ),
                (
                    StencilOp::IncrWrap,
                    StencilOp::DecrWrap,
                    StencilOp::IncrClamp,
                ),
                (StencilOp::Replace, StencilOp::Invert, StencilOp::DecrWrap),
                (StencilOp::Zero, StencilOp::IncrWrap, StencilOp::Keep),
                (StencilOp::DecrClamp, StencilOp::Replace, StencilOp::Zero),
            ] {
                let mut fb = ramp();
                let state = DrawState {
                    depth: DepthState {
                        func: CompareFunc::Less,
                        write: true,
                    },
                    stencil: Some(StencilState {
                        func,
                        reference: reference as u8,
                        read_mask: read_mask as u8,
                        write_mask: write_mask as u8,
                        fail,
                        depth_fail,
                        pass,
                    }),
                    ..DrawState::default()
                };
                draw_fullscreen(&mut fb, &state, 0.5, Vec4::ONE);
                for i in 0..256u32 {
                    let (x, y) = (i % 16, i / 16);
                    let stencil_pass = compare(func, reference & read_mask, i & read_mask);
                    let depth_pass = 0.5 < i as f32 / 256.0;
                    let chosen = if !stencil_pass {
                        fail
                    } else if !depth_pass {
                        depth_fail
                    } else {
                        pass
                    };
                    let new = op(chosen, i, reference);
                    let expected = (i & !write_mask) | (new & write_mask);
                    let ctx = format!("{func:?} {fail:?}/{depth_fail:?}/{pass:?} at {i}");
                    assert_eq!(u32::from(fb.stencil(x, y)), expected, "stencil, {ctx}");
                    let drawn = stencil_pass && depth_pass;
                    assert_eq!(fb.color(x, y) == Vec4::ONE, drawn, "colour, {ctx}");
                    let depth = if drawn { 0.5 } else { i as f32 / 256.0 };
                    assert_eq!(fb.depth(x, y), depth, "depth, {ctx}");
                }
            }
        }
    }
}

#[test]
fn every_depth_function_with_and_without_writes() {
    for func in CompareFunc::ALL {
        for write in [false, true] {
            let mut fb = ramp();
            let state = DrawState {
                depth: DepthState { func, write },
                ..DrawState::default()
            };
            // 0.5 is exactly the stored depth of pixel 128, so Equal and the others are
            // exercised on an exact tie too.
            draw_fullscreen(&mut fb, &state, 0.5, Vec4::ONE);
            for i in 0..256u32 {
                let (x, y) = (i % 16, i / 16);
                let stored = i as f32 / 256.0;
                let pass = match func {
                    CompareFunc::Never => false,
                    CompareFunc::Less => 0.5 < stored,
                    CompareFunc::Equal => 0.5 == stored,
                    CompareFunc::LessEqual => 0.5 <= stored,
                    CompareFunc::Greater => 0.5 > stored,
                    CompareFunc::NotEqual => 0.5 != stored,
                    CompareFunc::GreaterEqual => 0.5 >= stored,
                    CompareFunc::Always => true,
                };
                assert_eq!(fb.color(x, y) == Vec4::ONE, pass, "{func:?} at {i}");
                let depth = if pass && write { 0.5 } else { stored };
                assert_eq!(fb.depth(x, y), depth, "{func:?} write={write} at {i}");
                assert_eq!(u32::from(fb.stencil(x, y)), i, "stencil untouched");
            }
        }
    }
}

#[test]
fn color_mask_writes_only_selected_channels() {
    let before = Vec4::new(0.1, 0.2, 0.3, 0.4);
    let src = Vec4::new(0.9, 0.8, 0.7, 0.6);
    for bits in 0u8..16 {
        let mask = ColorMask {
            r: bits & 1 != 0,
            g: bits & 2 != 0,
            b: bits & 4 != 0,
            a: bits & 8 != 0,
        };
        let mut fb = Framebuffer::new(8, 8).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(before), Some(1.0), Some(0));
        frame.finish();
        let state = DrawState {
            color_mask: mask,
            ..DrawState::default()
        };
        draw_fullscreen(&mut fb, &state, 0.5, src);
        let pick = |on: bool, s: f32, d: f32| if on { s } else { d };
        let expected = Vec4::new(
            pick(mask.r, src.x, before.x),
            pick(mask.g, src.y, before.y),
            pick(mask.b, src.z, before.z),
            pick(mask.a, src.w, before.w),
        );
        assert_eq!(fb.color(3, 5), expected, "mask {bits:04b}");
        // Depth is written even with every colour channel masked.
        assert_eq!(fb.depth(3, 5), 0.5);
    }
}

#[test]
fn blending_equations() {
    let dst = Vec4::new(0.2, 0.4, 0.6, 1.0);
    let src = Vec4::new(1.0, 0.5, 0.0, 0.25);
    let cases = [
        (
            Blend::ALPHA_OVER,
            src * 0.25 + dst * 0.75,
            0.25 + 1.0 * 0.75,
        ),
        (Blend::TINT, src * 0.25 + dst * 0.75, 1.0),
        (Blend::ADD, src + dst, 1.25),
    ];
    for (blend, rgb, alpha) in cases {
        let mut fb = Framebuffer::new(4, 4).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(dst), Some(1.0), Some(0));
        frame.finish();
        let state = DrawState {
            blend: Some(blend),
            ..DrawState::default()
        };
        draw_fullscreen(&mut fb, &state, 0.5, src);
        let got = fb.color(1, 1);
        assert!(
            (got.truncate() - rgb.truncate()).abs().max_element() < 1e-6,
            "{blend:?}"
        );
        assert!((got.w - alpha).abs() < 1e-6, "{blend:?} alpha {}", got.w);
    }
}

#[test]
fn culling_and_winding() {
    // One counter-clockwise (in NDC) and one clockwise triangle, side by side.
    let ccw = [
        at(1.0, 7.0, 0.5, 16, 8),
        at(7.0, 7.0, 0.5, 16, 8),
        at(1.0, 1.0, 0.5, 16, 8),
    ];
    let cw = [
        at(9.0, 7.0, 0.5, 16, 8),
        at(9.0, 1.0, 0.5, 16, 8),
        at(15.0, 7.0, 0.5, 16, 8),
    ];
    let positions: Vec<Vec4> = ccw.iter().chain(cw.iter()).copied().collect();
    /// Red when front-facing, blue when back-facing.
    struct Facing(Vec<Vec4>);
    impl Shader for Facing {
        type Varyings = ();
        fn vertex(&self, i: u32) -> ClipVertex<()> {
            ClipVertex {
                position: self.0[i as usize],
                varyings: (),
            }
        }
        fn fragment(&self, f: &Fragment<()>) -> Option<Vec4> {
            Some(if f.front_facing { Vec4::X } else { Vec4::Z })
        }
    }
    let shader = Facing(positions);
    let probe_ccw = (2, 5);
    let probe_cw = (10, 5);
    for front_face in [Winding::CounterClockwise, Winding::Clockwise] {
        for cull in [CullMode::None, CullMode::Back, CullMode::Front] {
            let mut fb = Framebuffer::new(16, 8).unwrap();
            let state = DrawState {
                cull,
                front_face,
                ..DrawState::default()
            };
            let mut frame = Frame::new(&mut fb);
            frame.draw(&state, &shader, 6, &list(6)).unwrap();
            let stats = frame.finish();
            let ccw_front = front_face == Winding::CounterClockwise;
            for (probe, front) in [(probe_ccw, ccw_front), (probe_cw, !ccw_front)] {
                let drawn = match cull {
                    CullMode::None => true,
                    CullMode::Back => front,
                    CullMode::Front => !front,
                };
                let expected = match (drawn, front) {
                    (false, _) => Vec4::ZERO,
                    (true, true) => Vec4::X,
                    (true, false) => Vec4::Z,
                };
                assert_eq!(
                    fb.color(probe.0, probe.1),
                    expected,
                    "{front_face:?} {cull:?} probe {probe:?}"
                );
            }
            let culled = if cull == CullMode::None { 0 } else { 1 };
            assert_eq!(stats.culled, culled);
        }
    }
}

#[test]
fn scissor_and_viewport() {
    let mut fb = Framebuffer::new(32, 16).unwrap();
    // The full-screen triangle through a viewport covering the right half, scissored to a
    // band of rows.
    let state = DrawState {
        viewport: Some(Viewport {
            x: 16.0,
            y: 0.0,
            width: 16.0,
            height: 16.0,
        }),
        scissor: Some(Rect::new(0, 4, 32, 6)),
        ..DrawState::default()
    };
    draw_fullscreen(&mut fb, &state, 0.5, Vec4::ONE);
    for y in 0..16 {
        for x in 0..32 {
            let inside = x >= 16 && (4..10).contains(&y);
            assert_eq!(fb.color(x, y) == Vec4::ONE, inside, "pixel ({x}, {y})");
        }
    }
    // The viewport maps NDC: a rectangle over NDC x in [-1, 0] lands in columns 16..24.
    let mut fb = Framebuffer::new(32, 16).unwrap();
    let vp_state = DrawState {
        viewport: state.viewport,
        ..DrawState::default()
    };
    let shader = Colored::flat(rect(0.0, 0.0, 8.0, 16.0, 0.5, 16, 16), Vec4::ONE);
    let mut frame = Frame::new(&mut fb);
    frame.draw(&vp_state, &shader, 6, &list(6)).unwrap();
    frame.finish();
    for x in 0..32 {
        assert_eq!(
            fb.color(x, 8) == Vec4::ONE,
            (16..24).contains(&x),
            "column {x}"
        );
    }
}

#[test]
fn depth_clear_limited_by_stencil() {
    let mut fb = ramp();
    let mut frame = Frame::new(&mut fb);
    frame.clear_depth_where(
        1.0,
        StencilState::new(CompareFunc::Equal, 7, StencilOp::Zero),
    );
    frame.clear_depth_where(
        0.25,
        StencilState {
            read_mask: 0xF0,
            ..StencilState::new(CompareFunc::Equal, 0x30, StencilOp::Keep)
        },
    );
    frame.finish();
    for i in 0..256u32 {
        let (x, y) = (i % 16, i / 16);
        let expected = if i == 7 {
            1.0
        } else if i & 0xF0 == 0x30 {
            0.25
        } else {
            i as f32 / 256.0
        };
        assert_eq!(fb.depth(x, y), expected, "pixel {i}");
        // The clear only reads the stencil (its operation is ignored).
        assert_eq!(u32::from(fb.stencil(x, y)), i);
    }
}

#[test]
fn depth_clear_follows_every_stencil_function() {
    // Each function against the comparison written out, on a ramp wide enough that a tile's
    // rows hold 64 consecutive values, with references that leave whole rows passing
    // nowhere or only in their second half (48 under Equal), and read masks.
    let (w, h) = (160u32, 4u32);
    let value = |x: u32, y: u32| (y * w + x) % 256;
    for func in CompareFunc::ALL {
        for (reference, read_mask) in [
            (200u8, 0xFFu8),
            (3, 0xFF),
            (48, 0xFF),
            (0x50, 0xF0),
            (0, 0x01),
        ] {
            let mut fb = Framebuffer::new(w, h).unwrap();
            for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
                fb.set_stencil(x, y, value(x, y) as u8);
                fb.set_depth(x, y, value(x, y) as f32 / 256.0);
            }
            let mut frame = Frame::new(&mut fb);
            let stencil = StencilState {
                read_mask,
                ..StencilState::new(func, reference, StencilOp::Keep)
            };
            frame.clear_depth_where(0.75, stencil);
            frame.finish();
            for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
                let (i, m) = (value(x, y), u32::from(read_mask));
                let pass = compare(func, u32::from(reference) & m, i & m);
                let expected = if pass { 0.75 } else { i as f32 / 256.0 };
                assert_eq!(
                    fb.depth(x, y),
                    expected,
                    "{func:?}, reference {reference}, mask {read_mask:#x}, pixel ({x}, {y})"
                );
            }
        }
    }
}

/// Counts fragment invocations; optionally declares it may discard (disabling early tests).
struct Counting<const DISCARD: bool> {
    positions: Vec<Vec4>,
    calls: AtomicU32,
}

impl<const DISCARD: bool> Shader for Counting<DISCARD> {
    type Varyings = ();
    const MAY_DISCARD: bool = DISCARD;
    fn vertex(&self, i: u32) -> ClipVertex<()> {
        ClipVertex {
            position: self.positions[i as usize],
            varyings: (),
        }
    }
    fn fragment(&self, f: &Fragment<()>) -> Option<Vec4> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        // The discarding variant drops the left half.
        if DISCARD && f.x < 8 {
            None
        } else {
            Some(Vec4::ONE)
        }
    }
}

#[test]
fn early_depth_rejection_skips_hidden_fragments() {
    let near = Colored::flat(fullscreen(0.2), Vec4::X);
    let far_early = Counting::<false> {
        positions: fullscreen(0.8),
        calls: AtomicU32::new(0),
    };
    let far_late = Counting::<true> {
        positions: fullscreen(0.8),
        calls: AtomicU32::new(0),
    };
    let mut fb = Framebuffer::new(16, 16).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
    frame
        .draw(&DrawState::default(), &near, 3, &list(3))
        .unwrap();
    frame
        .draw(&DrawState::default(), &far_early, 3, &list(3))
        .unwrap();
    frame
        .draw(&DrawState::default(), &far_late, 3, &list(3))
        .unwrap();
    frame.finish();
    assert_eq!(
        far_early.calls.load(Ordering::Relaxed),
        0,
        "hidden fragments shaded"
    );
    assert_eq!(
        far_late.calls.load(Ordering::Relaxed),
        256,
        "a discarding shader runs first"
    );
    assert_eq!(fb.color(4, 4), Vec4::X);
    assert_eq!(fb.depth(4, 4), 0.2);
}

#[test]
fn discarded_fragments_leave_every_buffer_alone() {
    let shader = Counting::<true> {
        positions: fullscreen(0.5),
        calls: AtomicU32::new(0),
    };
    let state = DrawState {
        stencil: Some(StencilState::new(
            CompareFunc::Always,
            9,
            StencilOp::Replace,
        )),
        ..DrawState::default()
    };
    let mut fb = Framebuffer::new(16, 4).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
    frame.draw(&state, &shader, 3, &list(3)).unwrap();
    frame.finish();
    for x in 0..16 {
        let kept = x >= 8;
        assert_eq!(fb.color(x, 1) == Vec4::ONE, kept);
        assert_eq!(fb.depth(x, 1), if kept { 0.5 } else { 1.0 });
        assert_eq!(fb.stencil(x, 1), if kept { 9 } else { 0 });
    }
}

#[test]
fn each_pixel_is_shaded_once() {
    for (w, h) in [(960, 540), (67, 33), (64, 64), (1, 1)] {
        let shader = Counting::<false> {
            positions: fullscreen(0.5),
            calls: AtomicU32::new(0),
        };
        let mut fb = Framebuffer::new(w, h).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame
            .draw(&DrawState::default(), &shader, 3, &list(3))
            .unwrap();
        frame.finish();
        assert_eq!(shader.calls.load(Ordering::Relaxed), w * h, "{w}x{h}");
    }
}

#[test]
fn a_depth_only_frame_keeps_colour_and_stencil_as_they_were() {
    // A frame whose draws write neither colour nor stencil (a shadow map's) does not copy
    // those buffers through its tiles: what they held before must still be there, per
    // sample, also after a multisampled frame resolved in place (whose tiles hold plane 0
    // alone, the other planes still their samples' colours until spread again).
    for samples in [raster::SampleCount::X1, raster::SampleCount::X4] {
        let mut fb = Framebuffer::with_samples(80, 70, samples).unwrap();
        for y in 0..70 {
            for x in 0..80 {
                fb.set_color(x, y, Vec4::new(x as f32, y as f32, 0.5, 1.0));
                fb.set_stencil(x, y, (x + y) as u8);
            }
        }
        // A triangle whose edges cut pixels, so that their samples differ, resolved in place.
        let slanted = Colored::flat(
            vec![
                Vec4::new(-0.9, -0.8, 0.5, 1.0),
                Vec4::new(0.7, -0.3, 0.5, 1.0),
                Vec4::new(-0.2, 0.9, 0.5, 1.0),
            ],
            Vec4::new(0.0, 1.0, 0.0, 1.0),
        );
        let mut frame = Frame::new(&mut fb);
        frame
            .draw(&DrawState::default(), &slanted, 3, &list(3))
            .unwrap();
        frame.finish_resolved();
        let before: Vec<(Vec4, u8)> = (0..70)
            .flat_map(|y| (0..80).map(move |x| (x, y)))
            .flat_map(|(x, y)| (0..samples.count() as usize).map(move |s| (x, y, s)))
            .map(|(x, y, s)| (fb.color_sample(x, y, s), fb.stencil_sample(x, y, s)))
            .collect();
        let depth_only = DrawState {
            color_mask: ColorMask::NONE,
            ..DrawState::default()
        };
        let shader = Colored::flat(fullscreen(0.25), Vec4::ONE);
        let mut frame = Frame::new(&mut fb);
        frame.clear(None, Some(1.0), None);
        frame.draw(&depth_only, &shader, 3, &list(3)).unwrap();
        frame.finish();
        let mut k = 0;
        for y in 0..70 {
            for x in 0..80 {
                for s in 0..samples.count() as usize {
                    let (color, stencil) = before[k];
                    k += 1;
                    assert_eq!(
                        fb.color_sample(x, y, s),
                        color,
                        "{samples:?} ({x}, {y}) #{s}"
                    );
                    assert_eq!(fb.stencil_sample(x, y, s), stencil);
                    assert_eq!(fb.depth_sample(x, y, s), 0.25);
                }
            }
        }
    }
}
