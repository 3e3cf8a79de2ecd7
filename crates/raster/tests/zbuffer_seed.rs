//! The lecture's z-buffer example (seed, "Z buffer example"): a 4x4 depth buffer cleared to
//! −1.0, the depth test "greater" (larger z is closer), three polygons drawn in turn. After
//! each step the buffer must equal the slide's table exactly.

use crate::common;

use common::{Colored, list, rect};
use glam::Vec4;
use raster::{CompareFunc, DepthState, DrawState, Frame, Framebuffer};

const BLUE: Vec4 = Vec4::new(0.0, 0.0, 1.0, 1.0);
const YELLOW: Vec4 = Vec4::new(1.0, 1.0, 0.0, 1.0);
const RED: Vec4 = Vec4::new(1.0, 0.0, 0.0, 1.0);

/// The depth buffer as rows, top row first.
fn table(fb: &Framebuffer) -> [[f32; 4]; 4] {
    std::array::from_fn(|y| std::array::from_fn(|x| fb.depth(x as u32, y as u32)))
}

#[test]
fn seed_zbuffer_tables_step_by_step() {
    let mut fb = Framebuffer::new(4, 4).unwrap();
    // The slide's z values are not in [0, 1]: store them as given, unclipped.
    let state = DrawState {
        depth: DepthState {
            func: CompareFunc::Greater,
            write: true,
        },
        depth_clip: false,
        ..DrawState::default()
    };
    // Polygons as the slides draw them: cells (row, column) of the 4x4 grid.
    let blue = Colored::flat(rect(0.0, 2.0, 2.0, 4.0, -0.5, 4, 4), BLUE);
    let yellow = Colored::flat(rect(1.0, 1.0, 3.0, 3.0, -0.3, 4, 4), YELLOW);
    let red = Colored::flat(rect(2.0, 0.0, 4.0, 2.0, -0.8, 4, 4), RED);

    // Step 1: initialize the depth buffer.
    let mut frame = Frame::new(&mut fb);
    frame.clear(Some(Vec4::new(1.0, 1.0, 1.0, 1.0)), Some(-1.0), Some(0));
    frame.flush();
    assert_eq!(table(frame.framebuffer()), [[-1.0; 4]; 4]);

    // Step 2: the blue polygon.
    frame.draw(&state, &blue, 6, &list(6)).unwrap();
    frame.flush();
    assert_eq!(
        table(frame.framebuffer()),
        [
            [-1.0, -1.0, -1.0, -1.0],
            [-1.0, -1.0, -1.0, -1.0],
            [-0.5, -0.5, -1.0, -1.0],
            [-0.5, -0.5, -1.0, -1.0],
        ]
    );

    // Step 3: the yellow polygon.
    frame.draw(&state, &yellow, 6, &list(6)).unwrap();
    frame.flush();
    assert_eq!(
        table(frame.framebuffer()),
        [
            [-1.0, -1.0, -1.0, -1.0],
            [-1.0, -0.3, -0.3, -1.0],
            [-0.5, -0.3, -0.3, -1.0],
            [-0.5, -0.5, -1.0, -1.0],
        ]
    );

    // Step 4: the red polygon; where yellow is closer, red loses.
    frame.draw(&state, &red, 6, &list(6)).unwrap();
    frame.finish();
    assert_eq!(
        table(&fb),
        [
            [-1.0, -1.0, -0.8, -0.8],
            [-1.0, -0.3, -0.3, -0.8],
            [-0.5, -0.3, -0.3, -1.0],
            [-0.5, -0.5, -1.0, -1.0],
        ]
    );
    // "The order does not affect the final result": the colours are those of the closest.
    let w = Vec4::ONE;
    let expected = [
        [w, w, RED, RED],
        [w, YELLOW, YELLOW, RED],
        [BLUE, YELLOW, YELLOW, w],
        [BLUE, BLUE, w, w],
    ];
    for (y, row) in expected.iter().enumerate() {
        for (x, c) in row.iter().enumerate() {
            assert_eq!(fb.color(x as u32, y as u32), *c, "pixel ({x}, {y})");
        }
    }
}

#[test]
fn seed_zbuffer_order_does_not_matter() {
    let state = DrawState {
        depth: DepthState {
            func: CompareFunc::Greater,
            write: true,
        },
        depth_clip: false,
        ..DrawState::default()
    };
    let polys = [
        Colored::flat(rect(0.0, 2.0, 2.0, 4.0, -0.5, 4, 4), BLUE),
        Colored::flat(rect(1.0, 1.0, 3.0, 3.0, -0.3, 4, 4), YELLOW),
        Colored::flat(rect(2.0, 0.0, 4.0, 2.0, -0.8, 4, 4), RED),
    ];
    let render = |order: [usize; 3]| {
        let mut fb = Framebuffer::new(4, 4).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.clear(Some(Vec4::ONE), Some(-1.0), Some(0));
        for i in order {
            frame.draw(&state, &polys[i], 6, &list(6)).unwrap();
        }
        frame.finish();
        (fb.depth_buffer(), fb.color_buffer())
    };
    let reference = render([0, 1, 2]);
    for order in [[0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
        assert_eq!(render(order), reference, "order {order:?}");
    }
}
