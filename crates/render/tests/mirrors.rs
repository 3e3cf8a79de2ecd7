//! Planar mirrors: the reflection matrix, the clip plane, the stencil algorithm's confinement
//! to the mirror's pixels, and reflect-first's leak, measured on pixel regions.

use crate::common;

use common::{pixel_ray, render, scene};
use glam::{Mat3, Vec3, Vec4};
use raster::Framebuffer;
use render::{FrameOptions, Renderer};
use scene::{Mirror, MirrorAlgorithm};

const W: u32 = 320;
const H: u32 = 240;

#[test]
fn reflection_matrix_is_the_seeds_and_an_involution() {
    let planes = [
        (Vec3::ZERO, Vec3::Y),
        (Vec3::new(0.0, 1.5, -2.5), Vec3::Z),
        (Vec3::new(1.0, -2.0, 3.0), Vec3::new(1.0, 2.0, -0.5)),
        (Vec3::new(-4.0, 0.5, 0.25), Vec3::new(-0.3, 0.1, 0.9)),
    ];
    for (p, n) in planes {
        let n = n.normalize();
        // A square mirror through p with normal n.
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        let m = Mirror::quad("m", p, u, v).unwrap();
        assert!(m.normal.dot(n) > 0.999_99, "the quad's normal is u × v");
        let householder = m.reflection_matrix();
        let seed = render::mirrors::seed_reflection_matrix(p, n);
        assert!(
            householder.abs_diff_eq(seed, 1e-5),
            "T(p)R(n)S(1,1,-1)R(n)^-1T(-p) = {seed} but [I - 2nn^T | 2(p.n)n] = {householder}"
        );
        assert!((householder * householder).abs_diff_eq(glam::Mat4::IDENTITY, 1e-5));
        assert!((Mat3::from_mat4(householder).determinant() + 1.0).abs() < 1e-5);
        // Points on the mirror stay, and the normal flips.
        assert!(
            householder
                .transform_point3(p + 0.3 * u - 0.7 * v)
                .abs_diff_eq(p + 0.3 * u - 0.7 * v, 1e-5)
        );
        assert!(householder.transform_vector3(n).abs_diff_eq(-n, 1e-5));
    }
}

/// Whether the view ray through pixel `(x, y)` meets mirror `m` (its convex polygon).
fn on_mirror(s: &scene::Scene, m: &Mirror, x: u32, y: u32) -> bool {
    let d = pixel_ray(&s.camera, W, H, x, y);
    let denom = d.dot(m.normal);
    if denom.abs() < 1e-9 {
        return false;
    }
    let t = (m.center - s.camera.eye).dot(m.normal) / denom;
    if t <= 0.0 {
        return false;
    }
    let q = s.camera.eye + d * t;
    let k = m.polygon.len();
    (0..k).all(|i| {
        let (a, b) = (m.polygon[i], m.polygon[(i + 1) % k]);
        (b - a).cross(q - a).dot(m.normal) >= 0.0
    })
}

/// A free-standing mirror (no wall), a box in front of it and a box behind it.
fn stage(algorithm: &str, with_mirror: bool, with_box_behind: bool) -> scene::Scene {
    staged(algorithm, with_mirror.then_some(1.0), with_box_behind)
}

/// [`stage`] with a mirror of half-size `half` (a small mirror shows only part of what is
/// reflected: the rest is what reflect-first leaks).
fn staged(algorithm: &str, half: Option<f32>, with_box_behind: bool) -> scene::Scene {
    let mirror = match half {
        Some(h) => format!(
            r#"[[mirror]]
        name = "mirror"
        quad = {{ center = [0.0, 1.0, 0.0], u = [{h}, 0.0, 0.0], v = [0.0, {h}, 0.0] }}
        tint = [0.75, 0.80, 0.85]
        tint_mode = "blend"
        tint_alpha = 0.2"#
        ),
        None => String::new(),
    };
    let behind = if with_box_behind {
        r#"[[object]]
        name = "behind"
        mesh = { primitive = "box" }
        translate = [0.3, 0.9, -1.2]
        scale = [0.8, 0.8, 0.8]
        material = { type = "phong", color = [0.2, 0.7, 0.25] }"#
    } else {
        ""
    };
    scene(&format!(
        r#"
        [camera]
        eye = [0.4, 1.5, 5.0]
        target = [0.0, 0.9, 0.0]
        fov_y = 50
        [environment]
        procedural = "sky"
        [[light]]
        type = "directional"
        direction = [-0.4, 1.0, 0.6]
        [[object]]
        name = "in front"
        mesh = {{ primitive = "box" }}
        translate = [-0.7, 0.6, 1.4]
        rotate = [0, 25, 0]
        scale = [1.1, 1.1, 1.1]
        material = {{ type = "phong", color = [0.85, 0.2, 0.15] }}
        {behind}
        {mirror}
        [settings]
        mirrors = "{algorithm}"
        background = false
        "#
    ))
}

fn differing(
    a: &image::Rgb32FImage,
    b: &image::Rgb32FImage,
    region: &dyn Fn(u32, u32) -> bool,
) -> usize {
    a.enumerate_pixels()
        .filter(|(x, y, p)| {
            region(*x, *y) && {
                let q = b.get_pixel(*x, *y);
                (0..3).any(|k| (p[k] - q[k]).abs() > 1e-6)
            }
        })
        .count()
}

#[test]
fn nothing_behind_the_mirror_is_reflected() {
    // The box behind the mirror would be reflected into view if the clip plane let it.
    let with = stage("stencil", true, true);
    let without = stage("stencil", true, false);
    let a = render(&with, W, H, &FrameOptions::default());
    let b = render(&without, W, H, &FrameOptions::default());
    let m = &with.mirrors[0];
    let inside = |x: u32, y: u32| on_mirror(&with, m, x, y);
    let mirror_pixels = (0..W * H).filter(|i| inside(i % W, i / W)).count();
    assert!(
        mirror_pixels > 5000,
        "the mirror covers {mirror_pixels} pixels"
    );
    assert_eq!(
        differing(&a, &b, &inside),
        0,
        "the box behind shows in the mirror"
    );
    // Without the clip plane it would: reflect it by hand into the front and compare.
    let mut unclipped = without.clone();
    let mut ghost = with.objects[1].clone();
    ghost.transform = m.reflection_matrix() * ghost.transform;
    unclipped.objects.push(ghost);
    let c = render(&unclipped, W, H, &FrameOptions::default());
    assert!(
        differing(&c, &b, &inside) > 300,
        "the test box would not show anyway"
    );
}

#[test]
fn reflect_first_leaks_outside_the_mirror_and_stencil_does_not() {
    // One sample per pixel, and multisampled: both algorithms work per sample.
    for samples in [raster::SampleCount::X1, raster::SampleCount::X4] {
        reflect_first_leaks_at(samples);
    }
}

fn reflect_first_leaks_at(samples: raster::SampleCount) {
    // scenes/reflect-first.toml: a free-standing mirror (no wall), a red box beside it in
    // front, a green box behind it, a black background.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/reflect-first.toml"
    );
    let s = scene::load(path).unwrap();
    let plain = render(
        &scene::Scene {
            mirrors: Vec::new(),
            ..s.clone()
        },
        W,
        H,
        &FrameOptions {
            msaa: Some(samples),
            ..FrameOptions::default()
        },
    );
    let m = &s.mirrors[0];
    // Pixels clearly outside the mirror (one pixel of margin for its edges).
    let outside = |x: u32, y: u32| {
        (-1i32..=1).all(|dy| {
            (-1i32..=1).all(|dx| {
                let (px, py) = (x as i32 + dx, y as i32 + dy);
                px < 0
                    || py < 0
                    || px >= W as i32
                    || py >= H as i32
                    || !on_mirror(&s, m, px as u32, py as u32)
            })
        })
    };
    let with = |algorithm| FrameOptions {
        mirrors: Some(algorithm),
        msaa: Some(samples),
        ..FrameOptions::default()
    };
    let stencil = render(&s, W, H, &with(MirrorAlgorithm::Stencil));
    assert_eq!(
        differing(&stencil, &plain, &outside),
        0,
        "{samples} samples: stencil drew outside the mirror"
    );
    let leaky = render(&s, W, H, &with(MirrorAlgorithm::ReflectFirst));
    // The leak: reflected world where the real one has only background.
    let leaked = leaky
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            let q = plain.get_pixel(*x, *y);
            outside(*x, *y) && q.0 == [0.0; 3] && p.0 != [0.0; 3]
        })
        .count();
    println!(
        "reflect-first, {samples} samples: {leaked} pixels of reflected world outside the mirror"
    );
    assert!(leaked > 1000, "{samples} samples: no leak: {leaked} pixels");
    // Everything else outside the mirror is the real world, as it should be.
    // Multisampled, a real surface's edge pixels mix it with whatever their other samples
    // show, the leak included: only pixels whose 3x3 neighbourhood is real surface count.
    let real = |x: i32, y: i32| {
        x >= 0
            && y >= 0
            && x < W as i32
            && y < H as i32
            && plain.get_pixel(x as u32, y as u32).0 != [0.0; 3]
    };
    let elsewhere = |x: u32, y: u32| {
        let (x, y) = (x as i32, y as i32);
        outside(x as u32, y as u32) && (-1..=1).all(|dy| (-1..=1).all(|dx| real(x + dx, y + dy)))
    };
    let overdrawn = differing(&leaky, &plain, &elsewhere);
    println!(
        "reflect-first, {samples} samples: {overdrawn} real pixels outside the mirror changed"
    );
    // measured 0 at 1x and 4x: the bound allows none
    assert_eq!(
        overdrawn, 0,
        "{samples} samples: {overdrawn} real pixels changed"
    );
}

/// Renders with every pass recorded: (name, colour, stencil) after each.
fn passes(s: &scene::Scene, options: &FrameOptions) -> Vec<(String, Vec<Vec4>, Vec<u8>)> {
    let renderer = Renderer::new(s).unwrap();
    let mut fb = Framebuffer::new(W, H).unwrap();
    let mut out = Vec::new();
    renderer
        .render_passes(&mut fb, &s.camera, options, &mut |name, fb| {
            out.push((name.to_string(), fb.color_buffer(), fb.stencil_buffer()));
        })
        .unwrap();
    out
}

#[test]
fn the_reflected_world_is_drawn_only_inside_the_stencil() {
    // Two facing mirrors, recursion depth 3: every reflected world is confined to the pixels
    // whose stencil is its level.
    let s = scene::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/bench/mirrors2.toml"
    ))
    .unwrap();
    let options = FrameOptions {
        mirror_depth: Some(3),
        ..FrameOptions::default()
    };
    let recorded = passes(&s, &options);
    let (mut checked, mut total) = (0, 0);
    for w in recorded.windows(2) {
        let (before, after) = (&w[0], &w[1]);
        if !after.0.ends_with("reflected-world") {
            continue;
        }
        let level: u8 = after.0.split('-').nth(1).unwrap()[1..].parse().unwrap();
        let mut changed = 0;
        for i in 0..before.1.len() {
            if before.1[i] != after.1[i] {
                changed += 1;
                assert_eq!(
                    after.2[i], level,
                    "{}: pixel {i} drawn outside level {level}",
                    after.0
                );
            }
        }
        total += changed;
        checked += 1;
    }
    // A, AB, ABA and B, BA, BAB (B is behind the camera: its chain draws nothing).
    assert_eq!(checked, 6, "reflected worlds");
    assert!(
        total > 10_000,
        "the reflected worlds drew only {total} pixels"
    );
    // And the frame ends with the stencil back at 0 everywhere.
    assert!(recorded.last().unwrap().2.iter().all(|&v| v == 0));
}

#[test]
fn the_stencil_after_marking_is_the_mirrors_projected_polygon() {
    // A mirror nothing covers: after the marking pass, stencil 1 is exactly the pixels whose
    // centres the mirror's projection covers.
    let s = stage("stencil", true, false);
    let s = scene::Scene {
        objects: Vec::new(),
        ..s
    };
    let recorded = passes(&s, &FrameOptions::default());
    let (name, _, stencil) = &recorded[1];
    assert!(name.ends_with("mark"), "{name}");
    let m = &s.mirrors[0];
    let (mut inside, mut mismatched) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let expected = on_mirror(&s, m, x, y);
            inside += usize::from(expected);
            if (stencil[(y * W + x) as usize] == 1) != expected {
                mismatched += 1;
            }
        }
    }
    assert!(inside > 5000);
    // Exact but for pixel centres on the polygon's edges, decided by the fill rule.
    assert!(
        mismatched <= 2,
        "{mismatched} pixels differ from the projected mirror"
    );
}

#[test]
fn mirror_depth_zero_draws_mirrors_as_plain_surfaces() {
    let s = stage("stencil", true, false);
    let img = render(
        &s,
        W,
        H,
        &FrameOptions {
            mirror_depth: Some(0),
            ..FrameOptions::default()
        },
    );
    let m = &s.mirrors[0];
    let opaque = m.opaque_color;
    let on = |x: u32, y: u32| on_mirror(&s, m, x, y);
    let mut n = 0;
    for (x, y, p) in img.enumerate_pixels() {
        if on(x, y) && (Vec3::from(p.0) - opaque).abs().max_element() < 1e-6 {
            n += 1;
        }
    }
    println!("mirror depth 0: {n} pixels show the mirror's opaque colour");
    // measured 8179; 8000 allows 2 % fewer
    assert!(n > 8000, "only {n} pixels show the mirror's opaque colour");
}

#[test]
fn chrome_on_a_mirror_floor_shows_in_it_and_the_mirror_in_its_cube_map() {
    let with = |mirror: bool, sphere: bool| {
        let m = if mirror {
            r#"[[mirror]]
            name = "floor mirror"
            quad = { center = [0.0, 0.0, 0.0], u = [3.0, 0.0, 0.0], v = [0.0, 0.0, -3.0] }"#
        } else {
            ""
        };
        let o = if sphere {
            r#"[[object]]
            name = "chrome"
            mesh = { primitive = "uv-sphere", segments = 96, rings = 48 }
            translate = [0.0, 1.0, 0.0]
            scale = 0.75
            material = { type = "mirror" }
            environment = { kind = "dynamic", size = 64 }"#
        } else {
            ""
        };
        scene(&format!(
            r#"
            [camera]
            eye = [0.0, 2.4, 6.0]
            target = [0.0, 0.5, 0.0]
            fov_y = 50
            [environment]
            procedural = "directions"
            [[object]]
            name = "red box"
            mesh = {{ primitive = "box" }}
            translate = [-1.6, 0.5, 0.2]
            material = {{ type = "phong", color = [0.85, 0.2, 0.15] }}
            {o}
            {m}
            "#
        ))
    };
    // 1. The sphere shows in the mirror: below it, on the mirror, the image changes when the
    //    sphere is there.
    let s = with(true, true);
    let a = render(&s, W, H, &FrameOptions::default());
    let b = render(&with(true, false), W, H, &FrameOptions::default());
    let m = &s.mirrors[0];
    // The sphere's mirror image lies around (0, −1, 0): its pixels are on the mirror.
    let reflected_sphere = |x: u32, y: u32| {
        on_mirror(&s, m, x, y) && {
            let d = pixel_ray(&s.camera, W, H, x, y);
            common::hit_sphere(s.camera.eye, d, Vec3::new(0.0, -1.0, 0.0), 0.7).is_some()
        }
    };
    let n = differing(&a, &b, &reflected_sphere);
    println!("sphere's reflection: {n} mirror pixels change");
    assert!(
        n > 1000,
        "the sphere does not show in the mirror ({n} pixels)"
    );
    // 2. The mirror shows in the sphere's dynamic cube map: its −y face (looking down at the
    //    mirror floor) sees the reflected world, not the environment's ground.
    let down = |s: &scene::Scene| {
        let renderer = Renderer::new(s).unwrap();
        let cube = renderer
            .bake_cube(Vec3::new(0.0, 1.0, 0.0), 64, &[1], &FrameOptions::default())
            .unwrap();
        cube.face_image(envmap::Face::NegY)
    };
    let (seen, unseen) = (down(&with(true, true)), down(&with(false, true)));
    let changed = seen
        .pixels()
        .zip(unseen.pixels())
        .filter(|(p, q)| (0..3).any(|k| (p[k] - q[k]).abs() > 0.05))
        .count();
    println!("dynamic cube map: {changed} of 4096 texels of its -y face show the mirror");
    assert!(
        changed > 2000,
        "the mirror does not show in the cube map ({changed} texels)"
    );
}

/// Four mirrors as the walls of a room around the camera, all facing in: each sees the
/// other three, so the reflected worlds multiply by three at every level.
fn mirror_room(depth: u32, extra: &str) -> scene::Scene {
    let wall = |name: &str, c: [f32; 3], u: [f32; 3]| {
        format!(
            r#"[[mirror]]
            name = "{name}"
            quad = {{ center = {c:?}, u = {u:?}, v = [0.0, 1.0, 0.0] }}"#
        )
    };
    // u × v is the normal: each wall's normal points into the room.
    let walls = [
        wall("north", [0.0, 1.0, -3.0], [3.0, 0.0, 0.0]),
        wall("south", [0.0, 1.0, 3.0], [-3.0, 0.0, 0.0]),
        wall("east", [3.0, 1.0, 0.0], [0.0, 0.0, 3.0]),
        wall("west", [-3.0, 1.0, 0.0], [0.0, 0.0, -3.0]),
    ]
    .join("\n");
    scene(&format!(
        r#"
        [camera]
        eye = [0.5, 1.2, 1.0]
        target = [0.0, 1.0, -3.0]
        fov_y = 60
        [environment]
        procedural = "sky"
        [[object]]
        name = "ball"
        mesh = {{ primitive = "uv-sphere", segments = 24, rings = 12 }}
        translate = [0.0, 1.0, -1.0]
        scale = 0.4
        material = {{ type = "phong", color = [0.85, 0.2, 0.15] }}
        {walls}
        {extra}
        [settings]
        mirror_depth = {depth}
        "#
    ))
}

/// The reflected worlds a render of `s` draws at mirror depth `depth` (from its pass log).
fn reflected_worlds(s: &scene::Scene, depth: u32) -> usize {
    let renderer = Renderer::new(s).unwrap();
    let mut fb = Framebuffer::new(64, 48).unwrap();
    let mut n = 0;
    let options = FrameOptions {
        mirror_depth: Some(depth),
        ..FrameOptions::default()
    };
    renderer
        .render_passes(&mut fb, &s.camera, &options, &mut |name, _| {
            n += usize::from(name.ends_with("-reflected-world"));
        })
        .unwrap();
    n
}

#[test]
fn mirrors_that_see_each_other_multiply_and_are_bounded_by_a_clear_error() {
    let room = mirror_room(3, "");
    // From inside the room the eye sees all four walls; in each wall's world two or three
    // of the others turn their front to the eye (the wall behind the eye, seen twice
    // reflected, may face away), so every level has two to three times the worlds of the
    // one before.
    let counts: Vec<usize> = (1..=4).map(|d| reflected_worlds(&room, d)).collect();
    assert_eq!(counts[0], 4, "{counts:?}");
    for d in 1..counts.len() {
        let (new, before) = (
            counts[d] - counts[d - 1],
            counts[d - 1] - if d >= 2 { counts[d - 2] } else { 0 },
        );
        assert!(
            2 * before <= new && new <= 3 * before,
            "level {}: {new} new worlds after {before}: {counts:?}",
            d + 1
        );
    }
    // So at depth 255 there would be more than 2^255: refused before anything is drawn,
    // with what to do about it.
    let deep = mirror_room(255, "");
    let mut fb = Framebuffer::new(64, 48).unwrap();
    let err = Renderer::new(&deep)
        .unwrap()
        .render(&mut fb, &deep.camera, &FrameOptions::default())
        .expect_err("depth 255 in a mirror room");
    let msg = err.to_string();
    assert!(
        msg.contains(&render::mirrors::MAX_REFLECTED_WORLDS.to_string())
            && msg.contains("lower the mirror depth"),
        "{msg}"
    );
}

#[test]
fn facing_mirrors_deep_over_a_heavy_mesh_are_refused_by_the_triangles_they_would_draw() {
    // Two facing walls of the room make a corridor: about two worlds per level, so depth 255
    // keeps well under MAX_REFLECTED_WORLDS, but a 1.3M-triangle ball drawn in every one of
    // them is over half a billion triangles.
    let corridor = |depth: u32, subdivisions: u32| {
        scene(&format!(
            r#"
            [camera]
            eye = [0.0, 1.0, 0.0]
            target = [-3.0, 1.0, -0.5]
            [environment]
            procedural = "sky"
            [[object]]
            mesh = {{ primitive = "icosphere", subdivisions = {subdivisions} }}
            translate = [0.0, 1.0, -1.0]
            scale = 0.4
            [[mirror]]
            quad = {{ center = [3.0, 1.0, 0.0], u = [0.0, 0.0, 3.0], v = [0.0, 1.0, 0.0] }}
            [[mirror]]
            quad = {{ center = [-3.0, 1.0, 0.0], u = [0.0, 0.0, -3.0], v = [0.0, 1.0, 0.0] }}
            [settings]
            mirror_depth = {depth}
            "#
        ))
    };
    let heavy = corridor(255, 8);
    let worlds = reflected_worlds(&corridor(255, 0), 255);
    let triangles = heavy.triangle_count() as u64;
    assert!(worlds < render::mirrors::MAX_REFLECTED_WORLDS, "{worlds}");
    assert!((worlds as u64 + 1) * triangles > render::mirrors::MAX_TRIANGLES_PER_FRAME);
    let mut fb = Framebuffer::new(64, 48).unwrap();
    let err = Renderer::new(&heavy)
        .unwrap()
        .render(&mut fb, &heavy.camera, &FrameOptions::default())
        .expect_err("depth 255 over a heavy mesh");
    let msg = err.to_string();
    assert!(
        msg.contains("reflected worlds besides the real one")
            && msg.contains(&triangles.to_string())
            && msg.contains("lower the mirror depth"),
        "{msg}"
    );
    // The same corridor at depth 8 draws.
    let light = corridor(8, 8);
    Renderer::new(&light)
        .unwrap()
        .render(&mut fb, &light.camera, &FrameOptions::default())
        .expect("depth 8");
}

#[test]
fn each_mirror_opens_a_world_only_where_it_faces_the_eye() {
    // A fifth, small mirror inside the room, turned to the north wall (away from the
    // camera): the real world culls it, so it adds no world at level 1, and it adds worlds
    // further down only where a wall shows its front.
    let away = r#"[[mirror]]
        name = "turned away"
        quad = { center = [1.5, 1.0, -2.0], u = [-0.5, 0.0, 0.0], v = [0.0, 0.5, 0.0] }"#;
    let (plain, with) = (mirror_room(3, ""), mirror_room(3, away));
    assert_eq!(reflected_worlds(&with, 1), reflected_worlds(&plain, 1));
    assert!(reflected_worlds(&with, 2) > reflected_worlds(&plain, 2));
}

/// Mirror A at z = −2 facing the eye (half-size 1), mirror B at z = +2 behind the eye facing
/// it (half-size 1.5), the eye at the origin looking down −z with a 90° field of view.
fn facing_pair(depth: u32, tint: &str) -> String {
    format!(
        r#"
        [camera]
        eye = [0, 0, 0]
        target = [0, 0, -1]
        fov_y = 90
        [environment]
        color = [0, 0, 0]
        [[mirror]]
        name = "A"
        quad = {{ center = [0, 0, -2], u = [1, 0, 0], v = [0, 1, 0] }}
        {tint}
        [[mirror]]
        name = "B"
        quad = {{ center = [0, 0, 2], u = [-1.5, 0, 0], v = [0, 1.5, 0] }}
        {tint}
        [settings]
        mirror_depth = {depth}
        "#
    )
}

#[test]
fn the_final_stencil_holds_the_level_each_pixel_reached() {
    // From geometry: a pixel ray meets A's plane (z = −2) at 2·d/|d_z|: level 1 where that is
    // inside A. Reflected there it runs on toward B, whose image in A lies at z = −6: level 2
    // where the ray meets z = −6 inside B's ±1.5 square. At mirror depth 2 the mirrors seen
    // inside B's image are opaque, marked no deeper. B itself is behind the eye: no pixel.
    let s = scene(&facing_pair(2, ""));
    let (w, h) = (64, 64);
    let renderer = Renderer::new(&s).unwrap();
    let mut fb = Framebuffer::new(w, h).unwrap();
    renderer
        .render(&mut fb, &s.camera, &FrameOptions::default())
        .unwrap();
    let mut counts = [0usize; 3];
    for y in 0..h {
        for x in 0..w {
            let d = pixel_ray(&s.camera, w, h, x, y);
            let at = |z: f32| d * (z.abs() / d.z.abs());
            let (a, b) = (at(-2.0), at(-6.0));
            let inside = |p: Vec3, half: f32, margin: f32| p.x.abs().max(p.y.abs()) < half - margin;
            let outside =
                |p: Vec3, half: f32, margin: f32| p.x.abs().max(p.y.abs()) > half + margin;
            // Pixels within a twentieth of a pixel-ish margin of an edge are left out.
            let expected = if inside(b, 1.5, 0.15) {
                2
            } else if inside(a, 1.0, 0.05) && outside(b, 1.5, 0.15) {
                1
            } else if outside(a, 1.0, 0.05) {
                0
            } else {
                continue;
            };
            assert_eq!(fb.stencil(x, y), expected, "pixel ({x}, {y})");
            counts[expected as usize] += 1;
        }
    }
    // Each level covers a good share of the image (A spans half the width, B's image a
    // quarter of it).
    assert!(counts.iter().all(|&c| c > 150), "{counts:?}");
}

#[test]
fn a_mirror_multiplies_by_its_tint_by_default_and_blends_when_asked() {
    // Mirror depth 1: A shows the grey environment, and in its middle B's image, opaque at
    // the cut; the tint applies to both. Pixel (22, 16) looks at tan 0.375 right of the
    // axis: inside A (±0.5), outside B's image (±0.25).
    let (w, h) = (32, 32);
    let tint = Vec3::new(0.75, 0.80, 0.85);
    let opaque = Vec3::new(0.25, 0.27, 0.30);
    let grey = Vec3::splat(0.5);
    let keys = "tint = [0.75, 0.80, 0.85]\nopaque_color = [0.25, 0.27, 0.30]";
    for (mode, shown) in [
        ("", &(|c: Vec3| tint * c) as &dyn Fn(Vec3) -> Vec3),
        ("tint_mode = \"blend\"\ntint_alpha = 0.2", &|c: Vec3| {
            0.2 * tint + 0.8 * c
        }),
    ] {
        let s = scene(
            &facing_pair(1, &format!("{keys}\n{mode}"))
                .replace("color = [0, 0, 0]", "color = [0.5, 0.5, 0.5]"),
        );
        let img = render(&s, w, h, &FrameOptions::default());
        let px = |x, y| Vec3::from(img.get_pixel(x, y).0);
        for (x, seen) in [(22, grey), (16, opaque)] {
            let (got, want) = (px(x, 16), shown(seen));
            assert!(
                (got - want).abs().max_element() < 1e-5,
                "{mode:?} ({x}, 16): {got} vs {want}"
            );
        }
    }
}
