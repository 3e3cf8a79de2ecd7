//! Bad input never panics: absurd sizes are refused before allocating, non-finite vertices
//! and degenerate triangles are skipped, indices out of range are skipped.

mod common;

use common::{Colored, at, fullscreen, list};
use glam::Vec4;
use raster::{ClipPlane, DrawState, Frame, Framebuffer, RasterError};

#[test]
fn absurd_sizes_are_errors() {
    for (w, h) in [
        (0, 0),
        (0, 10),
        (10, 0),
        (100_000, 100_000),
        (16385, 16),
        (16384, 16384),
    ] {
        let err = Framebuffer::new(w, h).unwrap_err();
        assert!(
            matches!(err, RasterError::InvalidSize { .. }),
            "{w}x{h}: {err}"
        );
        assert!(err.to_string().contains(&format!("{w}x{h}")));
    }
    assert!(Framebuffer::new(1, 1).is_ok());
}

#[test]
fn non_finite_and_degenerate_triangles_are_skipped() {
    let (w, h) = (32, 32);
    let good = [
        at(2.0, 30.0, 0.5, w, h),
        at(30.0, 30.0, 0.5, w, h),
        at(2.0, 2.0, 0.5, w, h),
    ];
    let mut positions = good.to_vec();
    // NaN, infinity, a zero-area sliver, a point.
    positions.extend([Vec4::NAN, good[1], good[2]]);
    positions.extend([good[0], Vec4::new(f32::INFINITY, 0.0, 0.5, 1.0), good[2]]);
    positions.extend([good[0], good[1], (good[0] + good[1]) * 0.5]);
    positions.extend([good[0], good[0], good[0]]);
    let shader = Colored::flat(positions, Vec4::ONE);
    let mut tris = list(15);
    tris.push([0, 1, 99]); // index out of range
    let mut fb = Framebuffer::new(w, h).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame
        .draw(&DrawState::default(), &shader, 15, &tris)
        .unwrap();
    let stats = frame.finish();
    assert_eq!(stats.triangles, 6);
    assert_eq!(stats.invalid, 3, "NaN, infinity and the bad index");
    assert_eq!(stats.empty, 2, "the sliver and the point");
    assert_eq!(stats.rasterized, 1);
    assert_eq!(fb.color(4, 27), Vec4::ONE);
    assert_eq!(fb.color(28, 4), Vec4::ZERO);
}

#[test]
fn too_many_clip_planes_is_an_error() {
    let shader = Colored::flat(fullscreen(0.5), Vec4::ONE);
    let state = DrawState {
        clip_planes: vec![ClipPlane(Vec4::W); 9],
        ..DrawState::default()
    };
    let mut fb = Framebuffer::new(4, 4).unwrap();
    let mut frame = Frame::new(&mut fb);
    assert_eq!(
        frame.draw(&state, &shader, 3, &list(3)),
        Err(RasterError::TooManyClipPlanes(9))
    );
    frame.finish();
}

#[test]
fn huge_coordinates_do_not_overflow() {
    // Vertices far outside the guard band still clip and rasterize the visible part.
    let shader = Colored::flat(
        vec![
            Vec4::new(-1e9, -1e9, 0.5, 1.0),
            Vec4::new(1e9, -1e9, 0.5, 1.0),
            Vec4::new(0.0, 1e9, 0.5, 1.0),
        ],
        Vec4::ONE,
    );
    let mut fb = Framebuffer::new(16, 16).unwrap();
    let mut frame = Frame::new(&mut fb);
    frame
        .draw(&DrawState::default(), &shader, 3, &list(3))
        .unwrap();
    frame.finish();
    assert!(fb.color_buffer().iter().all(|&c| c == Vec4::ONE));
}
