//! Glass and mirrors traced against their analytic behaviour: a slab shifts a ray without
//! turning it, total internal reflection, dispersion per channel, and the planar mirrors'
//! tint, recursion cut and one-sidedness.

use crate::common;

use std::sync::Arc;

use envmap::procedural::{Constant, DirectionColor};
use glam::Vec3;
use scene::optics;
use trace::{Event, Ray, Surface, TraceOptions, Tracer};

fn slab(extra: &str) -> scene::Scene {
    common::scene(&format!(
        r#"
        [[object]]
        name = "slab"
        mesh = {{ primitive = "box", size = [10, 10, 1] }}
        material = {{ type = "glass", ior = 1.5, fresnel = false {extra} }}
        "#
    ))
}

#[test]
fn a_glass_slab_shifts_a_ray_without_turning_it() {
    let scene = slab("");
    let tracer = Tracer::with_environment(&scene, Arc::new(DirectionColor));
    for degrees in [0.0f32, 20.0, 40.0, 60.0] {
        let theta = degrees.to_radians();
        let d = Vec3::new(theta.sin(), 0.0, -theta.cos());
        // Aimed to enter at x = 0, far from the slab's sides.
        let o = Vec3::new(-2.5 * theta.tan(), 0.3, 3.0);
        let path = tracer.path(&Ray::new(o, d), 16);
        assert_eq!(path.vertices.len(), 2, "{degrees}°: {path:?}");
        let (entry, exit) = (&path.vertices[0], &path.vertices[1]);
        assert_eq!(entry.surface, Surface::Object(0));
        assert_eq!((entry.event, entry.front), (Event::Refracted, true));
        assert_eq!((exit.event, exit.front), (Event::Refracted, false));
        assert!((entry.point.z - 0.5).abs() < 1e-4 && (exit.point.z + 0.5).abs() < 1e-4);
        // Inside, Snell's law: sin θt = sin θ / 1.5.
        let inside = entry.outgoing.unwrap();
        let theta_t = (theta.sin() / 1.5).asin();
        assert!(
            (inside.x - theta_t.sin()).abs() < 1e-5,
            "{degrees}°: {inside}"
        );
        // Out: the same direction as it came in...
        let out = path.escaped.expect("escapes");
        assert!((out - d).length() < 1e-5, "{degrees}°: {out} vs {d}");
        // ...displaced sideways by t sin(θ − θt) / cos θt (t = 1, the slab's thickness).
        let shift = (exit.point - o).cross(d).length();
        // (Secondary rays start 1e-4 off the surface, hence the tolerance.)
        let expected = (theta - theta_t).sin() / theta_t.cos();
        assert!(
            (shift - expected).abs() < 1e-3,
            "{degrees}°: {shift} vs {expected}"
        );
        // And so the colour seen through it is the environment straight on, unturned.
        let c = tracer.radiance(&Ray::new(o, d), &TraceOptions::default());
        let env = Vec3::splat(0.5) + 0.5 * d;
        assert!(
            (c - env).abs().max_element() < 1e-4,
            "{degrees}°: {c} vs {env}"
        );
    }
}

#[test]
fn total_internal_reflection_inside_a_glass_cube() {
    // Into the top of a unit glass cube at 60°: inside at 35.3° from vertical, the ray meets
    // a side wall at 54.7°, beyond the critical angle asin(1/1.5) = 41.8°: reflected.
    let scene = common::scene(
        r#"
        [[object]]
        mesh = { primitive = "box", size = [1, 1, 1] }
        material = { type = "glass", ior = 1.5, fresnel = false }
        "#,
    );
    let tracer = Tracer::with_environment(&scene, Arc::new(DirectionColor));
    let theta = 60f32.to_radians();
    let d = Vec3::new(theta.sin(), -theta.cos(), 0.0);
    let hit = Vec3::new(0.2, 0.5, 0.1);
    let path = tracer.path(&Ray::new(hit - 2.0 * d, d), 16);
    let events: Vec<Event> = path.vertices.iter().map(|v| v.event).collect();
    assert_eq!(events[0], Event::Refracted);
    assert_eq!(events[1], Event::TotalInternalReflection, "{path:?}");
    let wall = path.vertices[1].point;
    assert!((wall.x - 0.5).abs() < 1e-4, "{wall}");
    // Mirrored about the wall: x reverses, y keeps going down.
    let (before, after) = (
        path.vertices[1].incoming,
        path.vertices[1].outgoing.unwrap(),
    );
    assert!((after - Vec3::new(-before.x, before.y, before.z)).length() < 1e-5);
    assert!(optics::critical_angle(1.5, 1.0).unwrap() < (90f32 - 35.26).to_radians());
}

#[test]
fn dispersion_traces_one_path_per_channel() {
    // Channel k of a dispersive sphere equals channel k of the same sphere with the scalar
    // index ior[k] (Fresnel included), and the channels do differ.
    let sphere = |ior: &str| {
        common::scene(&format!(
            r#"
            [camera]
            eye = [0, 0.3, 3]
            fov_y = 40
            [[object]]
            mesh = {{ primitive = "uv-sphere", segments = 48, rings = 24 }}
            material = {{ type = "glass", ior = {ior} }}
            "#
        ))
    };
    let render = |s: &scene::Scene| {
        Tracer::with_environment(s, Arc::new(DirectionColor))
            .render(
                &s.camera,
                48,
                36,
                &TraceOptions::default(),
                &trace::progress::NoProgress,
            )
            .unwrap()
            .image
    };
    let rgb = render(&sphere("[1.3, 1.5, 1.9]"));
    let per: Vec<_> = ["1.3", "1.5", "1.9"]
        .iter()
        .map(|n| render(&sphere(n)))
        .collect();
    let mut worst = 0.0f32;
    let mut spread = 0.0f32;
    for (i, p) in rgb.pixels().enumerate() {
        for (k, single) in per.iter().enumerate() {
            let q = single.as_raw()[3 * i + k];
            worst = worst.max((p.0[k] - q).abs());
        }
        spread = spread.max((per[0].as_raw()[3 * i] - per[2].as_raw()[3 * i]).abs());
    }
    assert!(worst < 1e-5, "channel mismatch {worst}");
    assert!(
        spread > 0.05,
        "the indices should disperse visibly ({spread})"
    );
}

/// Two facing mirrors: A at z = −1 facing +z, B at z = +1 facing −z, the camera between
/// them looking at A, both mirrors tinted by `tint` (the mirror keys after the shape). The
/// centre ray bounces A, B, A, ... and every bounce applies the tint.
fn corridor(depth: u32, tint: &str) -> scene::Scene {
    common::scene(&format!(
        r#"
        [camera]
        eye = [0, 0, 0]
        target = [0, 0, -1]
        fov_y = 20
        [environment]
        color = [1, 1, 1]
        [[mirror]]
        name = "A"
        quad = {{ center = [0, 0, -1], u = [3, 0, 0], v = [0, 3, 0] }}
        {tint}
        [[mirror]]
        name = "B"
        quad = {{ center = [0, 0, 1], u = [-3, 0, 0], v = [0, 3, 0] }}
        {tint}
        [settings]
        mirror_depth = {depth}
        "#
    ))
}

#[test]
fn planar_mirrors_blend_their_tint_and_turn_opaque_at_the_depth() {
    let tint =
        "tint = [1, 0, 0]\ntint_mode = \"blend\"\ntint_alpha = 0.25\nopaque_color = [0, 0, 1]";
    for depth in [0u32, 1, 2, 4, 7] {
        let scene = corridor(depth, tint);
        let tracer = common::tracer(&scene);
        let ray = trace::CameraRays::new(&scene.camera, 9, 9).pixel_center(4, 4);
        let c = tracer.radiance(&ray, &TraceOptions::default());
        // c_0 = opaque; c_(k+1) = a tint + (1 − a) c_k; the pixel is c_depth.
        let mut expected = Vec3::new(0.0, 0.0, 1.0);
        for _ in 0..depth {
            expected = 0.25 * Vec3::X + 0.75 * expected;
        }
        assert!(
            (c - expected).abs().max_element() < 1e-5,
            "depth {depth}: {c} vs {expected}"
        );
        // The principal path makes exactly `depth` reflections, then meets an opaque mirror.
        let path = tracer.path(&ray, 64);
        assert_eq!(path.vertices.len() as u32, depth + 1);
        assert_eq!(path.vertices.last().unwrap().event, Event::Opaque);
    }
}

#[test]
fn planar_mirrors_multiply_by_their_tint_by_default() {
    // The default tint is a reflectance: c_(k+1) = tint ⊙ c_k, so depth k shows
    // tint^k ⊙ opaque, and a mirror reflecting black shows black.
    let tint = Vec3::new(0.5, 0.8, 0.9);
    let keys = "tint = [0.5, 0.8, 0.9]\nopaque_color = [1, 1, 1]";
    for depth in [0u32, 1, 3, 6] {
        let scene = corridor(depth, keys);
        let tracer = common::tracer(&scene);
        let ray = trace::CameraRays::new(&scene.camera, 9, 9).pixel_center(4, 4);
        let c = tracer.radiance(&ray, &TraceOptions::default());
        let expected = tint.powf(depth as f32);
        assert!(
            (c - expected).abs().max_element() < 1e-5,
            "depth {depth}: {c} vs {expected}"
        );
    }
    let black = corridor(3, "tint = [0.5, 0.8, 0.9]\nopaque_color = [0, 0, 0]");
    let ray = trace::CameraRays::new(&black.camera, 9, 9).pixel_center(4, 4);
    let c = common::tracer(&black).radiance(&ray, &TraceOptions::default());
    assert_eq!(c, Vec3::ZERO);
}

#[test]
fn a_mirror_seen_from_behind_is_not_there() {
    // A mirror at z = 1 facing +z, away from the camera, which looks along +z at its back.
    let scene = common::scene(
        r#"
        [camera]
        eye = [0, 0, 0]
        target = [0, 0, 1]
        [[mirror]]
        quad = { center = [0, 0, 1], u = [3, 0, 0], v = [0, 3, 0] }
        "#,
    );
    let tracer = Tracer::with_environment(&scene, Arc::new(DirectionColor));
    let ray = Ray::new(Vec3::ZERO, Vec3::Z);
    let c = tracer.radiance(&ray, &TraceOptions::default());
    assert!((c - Vec3::new(0.5, 0.5, 1.0)).length() < 1e-6, "{c}");
}

#[test]
fn chrome_reflects_other_objects_and_max_depth_zero_is_environment_mapping() {
    // A chrome floor under a red lit box: the reflected ray sees the box; at max depth 0 it
    // sees only the environment, as an env map would.
    let scene = common::scene(
        r#"
        [[light]]
        type = "directional"
        direction = [0, 1, 0]
        [[object]]
        name = "floor"
        mesh = { primitive = "plane", size = [10, 10] }
        material = { type = "mirror", tint = [0.5, 0.5, 0.5] }
        [[object]]
        name = "box"
        mesh = { primitive = "box" }
        translate = [0, 2, 0]
        material = { type = "phong", color = [1, 0, 0], specular = 0, ambient = 0.5 }
        "#,
    );
    let tracer = Tracer::with_environment(&scene, Arc::new(Constant(Vec3::splat(0.2))));
    let ray = Ray::new(Vec3::new(0.0, 1.0, 0.3), -Vec3::Y);
    // Reflected straight up to the box's bottom face (normal −y, lit only by the ambient).
    let c = tracer.radiance(&ray, &TraceOptions::default());
    assert!((c - Vec3::new(0.25, 0.0, 0.0)).length() < 1e-5, "{c}");
    let c = tracer.radiance(
        &ray,
        &TraceOptions {
            max_depth: Some(0),
            ..TraceOptions::default()
        },
    );
    assert!((c - Vec3::splat(0.1)).length() < 1e-6, "{c}");
}

#[test]
fn glass_standing_on_a_floor_shows_the_floor_not_the_space_under_it() {
    // The glass box's bottom face and the floor coincide at y = 0, up to the rounding of the
    // object's transform (here 1e-7 above it, as a composed glTF transform leaves it): far
    // below the distance secondary rays start off a surface. Every ray that goes down
    // inside the glass must meet the floor; leaving through the bottom into the space under
    // the one-sided floor would speckle the box with the environment's ground.
    let scene = common::scene(
        r#"
        [camera]
        eye = [0, 1.4, 3.5]
        target = [0, 0.3, 0]
        [[object]]
        name = "floor"
        mesh = { primitive = "plane", size = [20, 20] }
        material = { type = "phong" }
        [[object]]
        name = "glass"
        mesh = { primitive = "box" }
        translate = [0, 0.5000001, 0]
        rotate = [0, 37, 0]
        material = { type = "glass", ior = 1.45 }
        "#,
    );
    let tracer = Tracer::with_environment(&scene, Arc::new(DirectionColor));
    let rays = trace::CameraRays::new(&scene.camera, 80, 60);
    let (mut on_glass, mut under) = (0, 0);
    for y in 0..60 {
        for x in 0..80 {
            let path = tracer.path(&rays.pixel_center(x, y), 32);
            if path.vertices.first().map(|v| v.surface) == Some(Surface::Object(1)) {
                on_glass += 1;
                if path.escaped.is_some_and(|d| d.y < 0.0) {
                    under += 1;
                }
            }
        }
    }
    assert!(on_glass > 300, "{on_glass}");
    assert_eq!(
        under, 0,
        "{under} of {on_glass} glass pixels leak under the floor"
    );
}

#[test]
fn without_a_background_planar_mirrors_show_the_clear_colour_and_chrome_the_environment() {
    // background = false: the camera and its planar-mirror reflections see the clear colour
    // (the stencil algorithm draws no sky in the mirrored world either); a chrome reflection
    // still sees the environment (it is env-mapped in the rasterizer).
    let scene = common::scene(
        r#"
        [camera]
        eye = [0, 0, 0]
        target = [0, 0, -1]
        [environment]
        color = [0, 1, 0]
        [[object]]
        mesh = { primitive = "uv-sphere", segments = 32, rings = 16 }
        translate = [3, 0, -4]
        material = { type = "mirror" }
        [[mirror]]
        quad = { center = [0, 0, -2], u = [1, 0, 0], v = [0, 1, 0] }
        tint = [1, 0, 0]
        tint_mode = "blend"
        tint_alpha = 0.5
        [settings]
        background = false
        background_color = [0, 0, 1]
        "#,
    );
    let tracer = common::tracer(&scene);
    let o = TraceOptions::default();
    let sky = tracer.radiance(&Ray::new(Vec3::ZERO, Vec3::new(-1.0, 0.5, -1.0)), &o);
    assert_eq!(sky, Vec3::Z);
    let mirror = tracer.radiance(&Ray::new(Vec3::ZERO, -Vec3::Z), &o);
    assert!(
        (mirror - Vec3::new(0.5, 0.0, 0.5)).length() < 1e-6,
        "{mirror}"
    );
    let chrome = tracer.radiance(&Ray::new(Vec3::ZERO, Vec3::new(3.0, 0.0, -4.0)), &o);
    assert!((chrome - Vec3::Y).length() < 1e-5, "{chrome}");
}
