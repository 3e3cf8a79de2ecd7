//! The top-left fill rule: triangles sharing edges cover every pixel inside their union
//! exactly once and nothing outside, and with multisampling every sample of every pixel (each
//! standard pattern's points tested against the shapes' edges). Coverage is counted with
//! stencil increments, which are per sample.

use crate::common;

use common::{Colored, at};
use glam::{Vec2, Vec4};
use raster::{
    ColorMask, CompareFunc, DepthState, DrawState, Frame, Framebuffer, SampleCount, StencilOp,
    StencilState,
};

const W: u32 = 96;
const H: u32 = 80;

/// Draws the triangles (window coordinates) counting coverage in the stencil buffer.
fn coverage(verts: &[Vec2], tris: &[[u32; 3]]) -> Vec<u8> {
    let fb = coverage_samples(verts, tris, SampleCount::X1);
    fb.stencil_buffer()
}

/// [`coverage`] into a framebuffer of `samples`, which is returned.
fn coverage_samples(verts: &[Vec2], tris: &[[u32; 3]], samples: SampleCount) -> Framebuffer {
    let mut fb = Framebuffer::with_samples(W, H, samples).unwrap();
    let shader = Colored::flat(
        verts.iter().map(|p| at(p.x, p.y, 0.5, W, H)).collect(),
        Vec4::ONE,
    );
    let state = DrawState {
        depth: DepthState::DISABLED,
        stencil: Some(StencilState::new(
            CompareFunc::Always,
            0,
            StencilOp::IncrClamp,
        )),
        color_mask: ColorMask::NONE,
        ..DrawState::default()
    };
    let mut frame = Frame::new(&mut fb);
    frame.clear(None, None, Some(0));
    frame
        .draw(&state, &shader, verts.len() as u32, tris)
        .unwrap();
    frame.finish();
    fb
}

/// Signed distance from `p` to the boundary of a convex CCW (y down: clockwise on screen)
/// polygon, positive inside.
fn inside_distance(poly: &[Vec2], p: Vec2) -> f32 {
    let mut d = f32::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let e = b - a;
        // Interior on the right of a→b in y-down coordinates when the polygon is listed
        // clockwise on screen.
        let n = Vec2::new(-e.y, e.x).normalize();
        d = d.min((p - a).dot(n));
    }
    d
}

fn check_union(counts: &[u8], hull: &[Vec2]) {
    check_union_at(|x, y| counts[(y * W + x) as usize], (0.5, 0.5), hull);
}

/// [`check_union`] at the point `(x, y) + offset` of each pixel, its count `count(x, y)`.
fn check_union_at(count: impl Fn(u32, u32) -> u8, offset: (f32, f32), hull: &[Vec2]) {
    let mut inside = 0;
    for y in 0..H {
        for x in 0..W {
            let c = count(x, y);
            let p = Vec2::new(x as f32 + offset.0, y as f32 + offset.1);
            let d = inside_distance(hull, p);
            assert!(c <= 1, "{p} covered {c} times");
            if d > 1e-3 {
                assert_eq!(c, 1, "{p} inside (d = {d}) not covered");
                inside += 1;
            } else if d < -1e-3 {
                assert_eq!(c, 0, "{p} outside (d = {d}) covered");
            }
        }
    }
    assert!(inside > 1000, "the test shape covers only {inside} points");
}

/// Every sample of every standard pattern, each checked as [`check_union`] checks pixels.
fn check_union_per_sample(verts: &[Vec2], tris: &[[u32; 3]], hull: &[Vec2]) {
    for n in [
        SampleCount::X1,
        SampleCount::X2,
        SampleCount::X4,
        SampleCount::X8,
    ] {
        let fb = coverage_samples(verts, tris, n);
        for k in 0..n.count() as usize {
            let count = |x, y| fb.stencil_sample(x, y, k);
            check_union_at(count, n.position(k), hull);
        }
    }
}

#[test]
fn fan_covers_each_inside_pixel_once() {
    // A fan around a centre on a pixel centre, its spokes through pixel centres too, so many
    // shared edges pass exactly through sample points.
    let centre = Vec2::new(48.5, 40.5);
    let n = 17;
    let mut verts = vec![centre];
    for i in 0..n {
        let a = std::f32::consts::TAU * i as f32 / n as f32;
        // Round the rim to whole pixel centres: spokes then hit centres exactly in places.
        let r = 34.0;
        let p = centre + Vec2::new(a.cos(), a.sin()) * r;
        verts.push(Vec2::new(p.x.round() + 0.5, p.y.round() + 0.5));
    }
    // Both windings appear in the fan, so the rule must hold for either orientation.
    let tris: Vec<[u32; 3]> = (0..n)
        .map(|i| {
            let (a, b) = (1 + i, 1 + (i + 1) % n);
            if i % 2 == 0 { [0, a, b] } else { [0, b, a] }
        })
        .collect();
    let counts = coverage(&verts, &tris);
    // The rim polygon, listed clockwise on screen (angles grow clockwise with y down).
    let hull: Vec<Vec2> = verts[1..].to_vec();
    check_union(&counts, &hull);
    check_union_per_sample(&verts, &tris, &hull);
}

#[test]
fn grid_covers_each_inside_pixel_once() {
    // A 6x5 grid of cells split along alternating diagonals; grid lines at whole and half
    // pixels, with interior vertices jittered by sub-pixel amounts.
    check_grid((6, 5), (8.0, 6.0), 13.0, 1.0);
}

#[test]
fn grid_of_pixel_sized_cells_covers_each_inside_pixel_once() {
    // Cells of 1.5 pixels, unjittered: triangles of about a pixel, whose boxes hold a pixel
    // centre or four (set-up tests those itself), with edges and diagonals exactly through
    // pixel centres in places.
    check_grid((56, 46), (6.0, 5.0), 1.5, 0.0);
}

/// The grid test: `nx` x `ny` cells of side `cell` from `(x0, y0)` (plus half a pixel in y),
/// interior vertices jittered by `jitter` times a fixed sub-pixel pattern.
fn check_grid((nx, ny): (u32, u32), (x0, y0): (f32, f32), cell: f32, jitter: f32) {
    let mut verts = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let border = i == 0 || j == 0 || i == nx || j == ny;
            let offset = if border {
                Vec2::ZERO
            } else {
                jitter
                    * Vec2::new(
                        ((i * 7 + j * 3) % 5) as f32 * 0.37 - 0.6,
                        ((i * 2 + j * 5) % 7) as f32 * 0.29 - 0.8,
                    )
            };
            verts.push(Vec2::new(x0 + i as f32 * cell, y0 + j as f32 * cell + 0.5) + offset);
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut tris = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    let counts = coverage(&verts, &tris);
    let hull = [
        verts[id(0, 0) as usize],
        verts[id(nx, 0) as usize],
        verts[id(nx, ny) as usize],
        verts[id(0, ny) as usize],
    ];
    check_union(&counts, &hull);
    check_union_per_sample(&verts, &tris, &hull);
}

#[test]
fn pixel_centres_on_edges_follow_top_left() {
    // A square with edges exactly through pixel centres: its top and left edges include the
    // centres on them, its bottom and right edges exclude them.
    let (x0, y0, x1, y1) = (10.5f32, 20.5f32, 30.5f32, 35.5f32);
    let verts = [
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ];
    let counts = coverage(&verts, &[[0, 1, 2], [0, 2, 3]]);
    for y in 0..H {
        for x in 0..W {
            let expected = u8::from((10..30).contains(&x) && (20..35).contains(&y));
            assert_eq!(counts[(y * W + x) as usize], expected, "pixel ({x}, {y})");
        }
    }
}
