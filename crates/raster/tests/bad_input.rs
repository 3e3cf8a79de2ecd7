//! Bad input never panics: absurd sizes are refused before allocating, non-finite vertices
//! and degenerate triangles are skipped, indices out of range are skipped.

use crate::common;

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

#[test]
fn a_draw_binning_too_many_triangle_tile_pairs_is_refused() {
    // 2048x2048 is 32x32 = 1024 tiles; one more full-screen triangle than the bound allows.
    // Before the bound, the tile counts wrapped in u32 for enough of them at 8192x8192, and
    // fewer asked for one bin entry per triangle and tile (gigabytes).
    let (w, h) = (2048, 2048);
    let n = raster::MAX_BIN_ENTRIES / 1024 + 1;
    let shader = Colored::flat(fullscreen(0.5), Vec4::ONE);
    let tris = vec![[0u32, 1, 2]; n as usize];
    // Drawn after the refused draw: the frame goes on.
    let small = Colored::flat(
        vec![
            at(0.0, 8.0, 0.5, w, h),
            at(8.0, 8.0, 0.5, w, h),
            at(0.0, 0.0, 0.5, w, h),
        ],
        Vec4::ONE,
    );
    let mut fb = Framebuffer::new(w, h).unwrap();
    let mut frame = Frame::new(&mut fb);
    let err = frame
        .draw(&DrawState::default(), &shader, 3, &tris)
        .expect_err("refused before binning");
    assert_eq!(
        err,
        RasterError::TooManyBinEntries {
            triangles: n,
            entries: n * 1024,
            tiles: 1024,
            max: raster::MAX_BIN_ENTRIES,
        }
    );
    assert!(
        err.to_string().contains("134218752 triangle-tile pairs"),
        "{err}"
    );
    frame
        .draw(&DrawState::default(), &small, 3, &list(3))
        .unwrap();
    frame.finish();
    assert_eq!(fb.color(1, 6), Vec4::ONE);
    assert_eq!(fb.color(100, 100), Vec4::ZERO);
}
