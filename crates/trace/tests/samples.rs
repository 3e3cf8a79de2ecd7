//! Where the tracer's samples go through a pixel: at 2, 4 and 8 samples, and with
//! `TraceOptions::positions`, the standard multisample positions the rasterizer's MSAA
//! uses. The oracle is a flat-coloured plane whose edge crosses pixels at known sub-pixel
//! places: a pixel's value is the share of its samples that fall on the plane, counted
//! from the plane's corners projected by the scene's camera and the pattern's table.

use crate::common;

use glam::{Vec2, Vec3};
use image::Rgb32FImage;
use samples::SampleCount;
use scene::Scene;
use trace::TraceOptions;

/// The plane's colour: `phong` with `ambient = 1` and no lights is `kd` exactly.
const PLANE: Vec3 = Vec3::new(1.0, 0.5, 0.25);
/// The clear colour the camera sees off the plane (`background = false`).
const CLEAR: Vec3 = Vec3::new(0.1, 0.2, 0.3);
/// The camera's height above the plane and its vertical field of view.
const HEIGHT: f32 = 4.0;
const FOV_Y: f32 = 45.0;
/// Samples nearer an edge than this (pixels) are too close to call; their pixels are skipped.
const MARGIN: f32 = 1e-3;

/// An 8 × 8 plane seen from straight above (image right is +x, image down is +z), turned by
/// `degrees` about y and moved so that its left edge runs through world `(edge_x, 0, 0)`.
fn edge_scene(edge_x: f32, degrees: f32) -> Scene {
    let (s, c) = degrees.to_radians().sin_cos();
    // The left edge's midpoint, (−4, 0, 0) in the plane's space, turned: (−4c, 0, 4s).
    let (tx, tz) = (edge_x + 4.0 * c, -4.0 * s);
    common::scene(&format!(
        r#"
        [camera]
        eye = [0, {HEIGHT}, 0]
        target = [0, 0, 0]
        up = [0, 0, -1]
        fov_y = {FOV_Y}

        [[object]]
        mesh = {{ primitive = "plane", size = [8, 8] }}
        rotate = [0, {degrees}, 0]
        translate = [{tx}, 0, {tz}]
        material = {{ type = "phong", color = [{}, {}, {}], ambient = 1, specular = 0 }}

        [settings]
        background = false
        background_color = [{}, {}, {}]
        "#,
        PLANE.x, PLANE.y, PLANE.z, CLEAR.x, CLEAR.y, CLEAR.z
    ))
}

/// The plane's outline in pixel coordinates (a convex quad, in order around it), projected
/// as `docs/trace.md` says the camera does: `ndc = view_proj · p`, `x = (ndc_x + 1) W / 2`,
/// `y = (1 − ndc_y) H / 2`.
fn outline(scene: &Scene, w: u32, h: u32) -> Vec<Vec2> {
    let object = &scene.objects[0];
    let vp = scene.camera.view_projection(w as f32 / h as f32);
    let mut corners: Vec<Vec2> = object
        .mesh
        .positions
        .iter()
        .map(|&p| {
            let clip = vp * (object.transform * p.extend(1.0));
            let ndc = clip.truncate() / clip.w;
            Vec2::new(
                (ndc.x + 1.0) * 0.5 * w as f32,
                (1.0 - ndc.y) * 0.5 * h as f32,
            )
        })
        .collect();
    assert_eq!(corners.len(), 4, "the plane primitive is one quad");
    let centre = corners.iter().copied().sum::<Vec2>() / 4.0;
    corners.sort_by(|a, b| {
        let (da, db) = (*a - centre, *b - centre);
        da.y.atan2(da.x).total_cmp(&db.y.atan2(db.x))
    });
    corners
}

/// Whether the point `p` is inside the convex `quad`, and its distance to the nearest side.
fn inside(quad: &[Vec2], p: Vec2) -> (bool, f32) {
    let mut sides = quad
        .iter()
        .zip(quad.iter().cycle().skip(1))
        .map(|(&a, &b)| {
            let e = b - a;
            e.perp_dot(p - a) / e.length()
        });
    let first = sides.next().expect("four sides");
    let (mut same, mut nearest) = (true, first.abs());
    for d in sides {
        same &= d.signum() == first.signum();
        nearest = nearest.min(d.abs());
    }
    (same, nearest)
}

/// The oracle's image: for each pixel, the share of its `spp` samples on the plane (sample
/// `k` at standard position `k mod n`), blending the plane over the clear colour; `None`
/// where a sample lies within [`MARGIN`] of an edge.
fn expected(scene: &Scene, w: u32, h: u32, n: SampleCount, spp: u32) -> Vec<Option<Vec3>> {
    let quad = outline(scene, w, h);
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut covered = 0u32;
            let mut clear = true;
            for k in 0..spp {
                let (sx, sy) = n.position((k % n.count()) as usize);
                let (on, distance) = inside(&quad, Vec2::new(x as f32 + sx, y as f32 + sy));
                covered += u32::from(on);
                clear &= distance > MARGIN;
            }
            let f = covered as f32 / spp as f32;
            out.push(clear.then(|| f * PLANE + (1.0 - f) * CLEAR));
        }
    }
    out
}

/// The largest channel error against the oracle, the pixels checked, and how many of them
/// are partly covered (where the pattern shows).
fn check(img: &Rgb32FImage, oracle: &[Option<Vec3>]) -> (f32, usize, usize) {
    let (mut worst, mut checked, mut partial) = (0.0f32, 0, 0);
    for (p, want) in img.pixels().zip(oracle) {
        let Some(want) = want else { continue };
        let got = Vec3::from_array(p.0);
        worst = worst.max((got - *want).abs().max_element());
        checked += 1;
        let f = (*want - CLEAR).x / (PLANE - CLEAR).x;
        partial += usize::from(f > 1e-3 && f < 1.0 - 1e-3);
    }
    (worst, checked, partial)
}

fn trace(scene: &Scene, w: u32, h: u32, options: &TraceOptions) -> Rgb32FImage {
    common::trace_with(scene, w, h, options)
}

fn jittered(spp: u32) -> TraceOptions {
    TraceOptions {
        spp,
        ..TraceOptions::default()
    }
}

/// The world x where a vertical edge crosses image column `px` (continuous): gluPerspective
/// puts `ndc_x = x / (HEIGHT tan(fov_y / 2) aspect)` on the plane.
fn world_x(px: f32, w: u32, h: u32) -> f32 {
    let ndc = 2.0 * px / w as f32 - 1.0;
    ndc * HEIGHT * (FOV_Y.to_radians() / 2.0).tan() * (w as f32 / h as f32)
}

/// A vertical edge at each of 16 places across a pixel, halfway between the 1/16-pixel grid
/// lines: at 2, 4 and 8 samples the pixel holds (positions right of the edge) / n of the
/// plane, exactly.
#[test]
fn a_vertical_edge_covers_the_standard_positions_right_of_it() {
    let (w, h) = (16, 4);
    for n in [SampleCount::X2, SampleCount::X4, SampleCount::X8] {
        let mut worst = 0.0f32;
        let mut seen = Vec::new();
        for j in 0..16 {
            // Column 8 at (2j + 1)/32 of a pixel from its left side.
            let place = 8.0 + (2 * j + 1) as f32 / 32.0;
            let scene = edge_scene(world_x(place, w, h), 0.0);
            let quad = outline(&scene, w, h);
            let left = quad.iter().map(|c| c.x).fold(f32::INFINITY, f32::min);
            assert!(
                (left - place).abs() < 1e-3,
                "the edge is at {left}, not {place}"
            );
            let img = trace(&scene, w, h, &jittered(n.count()));
            let oracle = expected(&scene, w, h, n, n.count());
            let (err, checked, _) = check(&img, &oracle);
            assert_eq!(checked, (w * h) as usize, "no sample is near the edge");
            worst = worst.max(err);
            // The covered share of the edge's pixel, in samples.
            let v = Vec3::from_array(img.get_pixel(8, 1).0);
            seen.push(((v - CLEAR).x / (PLANE - CLEAR).x * n.count() as f32).round() as u32);
        }
        println!("{n} samples, vertical edge: largest error {worst:e}; covered {seen:?}");
        assert!(worst <= 1e-5, "{n}: {worst}");
        // The sweep passes every position once: n + 1 distinct shares, n down to 0.
        let mut distinct = seen.clone();
        distinct.dedup();
        assert_eq!(distinct.len(), n.count() as usize + 1, "{seen:?}");
    }
}

/// Slanted edges through the image centre, 7°, 30° and −60° from the vertical (a whole image
/// of sub-pixel places): every pixel
/// equals the oracle's share at 2, 4 and 8 samples; a stratified jittered grid does not.
#[test]
fn a_slanted_edge_covers_the_standard_positions_on_its_side() {
    let (w, h) = (32, 32);
    for degrees in [7.0, 30.0, -60.0] {
        let scene = edge_scene(0.0, degrees);
        for n in [SampleCount::X2, SampleCount::X4, SampleCount::X8] {
            let img = trace(&scene, w, h, &jittered(n.count()));
            common::dump(&format!("edge_{degrees}_{n}.png"), &img);
            let oracle = expected(&scene, w, h, n, n.count());
            let (err, checked, partial) = check(&img, &oracle);
            println!(
                "{n} samples, edge at {degrees}°: largest error {err:e} over {checked} pixels \
                 ({partial} partly covered)"
            );
            assert!(checked >= (w * h) as usize * 9 / 10, "{checked}");
            // The edge crosses some 32 to 70 pixels; the 2 diagonal positions split the fewest
            // where it runs near their diagonal (at 30°, 15° off it).
            assert!(partial >= 4, "{partial}");
            assert!(err <= 1e-5, "{n} at {degrees}°: {err}");
        }
        // Control: 9 samples (a jittered 3 × 3 grid) are not any standard pattern.
        let img = trace(&scene, w, h, &jittered(9));
        let (err, _, _) = check(&img, &expected(&scene, w, h, SampleCount::X8, 8));
        println!("9 jittered samples against the 8 positions at {degrees}°: {err}");
        assert!(err >= 0.05, "{err}");
    }
}

/// `positions: Some(n)` sends sample `k` through position `k mod n`: 8 samples on the 4
/// positions equal the 4 standard samples (each position twice, averaged), on a scene
/// without Monte Carlo; 6 samples weigh the first two positions double; jitter is ignored.
#[test]
fn positions_cycle_round_robin() {
    let (w, h) = (24, 24);
    let scene = edge_scene(0.0, 30.0);
    let four = trace(&scene, w, h, &jittered(4));
    let with = |spp, jitter| TraceOptions {
        spp,
        jitter,
        positions: Some(SampleCount::X4),
        ..TraceOptions::default()
    };
    let eight = trace(&scene, w, h, &with(8, true));
    let worst = four
        .as_raw()
        .iter()
        .zip(eight.as_raw())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    println!("positions X4 at 8 spp against 4 standard samples: largest difference {worst:e}");
    assert!(worst <= 1e-6, "{worst}");
    // The same 4 samples in the same order: the same image to the bit.
    assert!(trace(&scene, w, h, &with(4, false)) == four);
    let six = trace(&scene, w, h, &with(6, false));
    let (err, _, partial) = check(&six, &expected(&scene, w, h, SampleCount::X4, 6));
    println!("positions X4 at 6 spp: largest error {err:e} ({partial} partly covered pixels)");
    assert!(err <= 1e-5, "{err}");
    // And the two weightings differ where the edge is: the test can tell them apart.
    let (apart, _, _) = check(&six, &expected(&scene, w, h, SampleCount::X4, 4));
    assert!(apart >= 0.05, "{apart}");
}

/// One sample is the pixel centre, and `jitter: false` sends every sample through it, as
/// before: `positions: Some(X1)` (the centre, every sample) gives the same images to the bit.
#[test]
fn one_sample_and_no_jitter_stay_at_the_centre() {
    let (w, h) = (24, 24);
    let scene = edge_scene(0.0, 30.0);
    let centre = |spp| TraceOptions {
        spp,
        positions: Some(SampleCount::X1),
        ..TraceOptions::default()
    };
    assert!(trace(&scene, w, h, &jittered(1)) == trace(&scene, w, h, &centre(1)));
    let unjittered = TraceOptions {
        spp: 4,
        jitter: false,
        ..TraceOptions::default()
    };
    let img = trace(&scene, w, h, &unjittered);
    assert!(img == trace(&scene, w, h, &centre(4)));
    let (err, _, _) = check(&img, &expected(&scene, w, h, SampleCount::X1, 1));
    assert!(err <= 1e-5, "{err}");
}

/// The standard positions with Monte Carlo samples (a rough metal ball on a pbr floor): the
/// image is the same on one thread and on three, at 4 spp and at 8 spp on the 4 positions.
#[test]
fn standard_positions_trace_the_same_on_any_number_of_threads() {
    let scene = common::scene(
        r#"
        [camera]
        eye = [0, 1.2, 3]
        target = [0, 0.4, 0]

        [environment]
        color = [0.8, 0.9, 1.0]

        [[object]]
        mesh = { primitive = "uv-sphere", segments = 32, rings = 16 }
        translate = [0, 0.5, 0]
        scale = 0.5
        material = { type = "pbr", base_color = [0.9, 0.6, 0.3], metallic = 1, roughness = 0.4 }
        [[object]]
        mesh = { primitive = "plane", size = [6, 6] }
        material = { type = "pbr", base_color = [0.5, 0.5, 0.5], roughness = 0.6 }
        "#,
    );
    let tracer = common::tracer(&scene);
    for options in [
        jittered(4),
        TraceOptions {
            spp: 8,
            positions: Some(SampleCount::X4),
            ..TraceOptions::default()
        },
    ] {
        let render = |threads| common::trace_on(threads, &tracer, &scene, (48, 32), &options);
        let one = render(1);
        assert!(
            one == render(3),
            "{options:?}: the image depends on the thread count"
        );
        assert!(one.as_raw().iter().all(|v| v.is_finite()));
    }
}
