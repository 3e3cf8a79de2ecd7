//! Reflection probes against the ray tracer: a chrome sphere in a box room, reflecting the
//! room through a probe captured at the room's centre with the room as its proxy, and the
//! blend at an influence volume's edge.

use crate::common;

use common::{hit_sphere, pixel_ray, psnr, scene};
use glam::Vec3;
use image::Rgb32FImage;
use render::FrameOptions;

const SPHERE: (Vec3, f32) = (Vec3::new(1.2, 0.9, -0.8), 0.6);

/// A 6 x 3 x 6 room of six checkered walls, each its own colours, lit by a point light
/// (diffuse only, so what a wall shows does not depend on where it is seen from), and a
/// chrome sphere off centre. `probe` is the `[[probe]]` table, or empty.
fn room(probe: &str) -> scene::Scene {
    let wall = |name: &str, size: [f32; 2], rotate: [f32; 3], at: [f32; 3], a: &str, b: &str| {
        format!(
            r#"
[[object]]
name = "{name}"
mesh = {{ primitive = "plane", size = [{}, {}] }}
rotate = [{}, {}, {}]
translate = [{}, {}, {}]
material = {{ type = "phong", specular = 0, ambient = 0.35, checker = {{ size = 0.75, color_a = {a}, color_b = {b} }} }}
"#,
            size[0], size[1], rotate[0], rotate[1], rotate[2], at[0], at[1], at[2]
        )
    };
    let mut text = String::from(
        r#"
[camera]
eye = [-1.6, 1.7, 2.3]
target = [1.2, 0.9, -0.8]
fov_y = 40

[environment]
procedural = "sky"
# For the pbr spheres: a small chain is enough under a smooth sky.
ibl = { size = 32, samples = 64 }

[[light]]
type = "point"
position = [0.3, 2.6, 0.6]
intensity = 0.8
"#,
    );
    text += &wall(
        "floor",
        [6.0, 6.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        "[0.8, 0.8, 0.75]",
        "[0.2, 0.2, 0.25]",
    );
    text += &wall(
        "ceiling",
        [6.0, 6.0],
        [180.0, 0.0, 0.0],
        [0.0, 3.0, 0.0],
        "[0.9, 0.9, 0.9]",
        "[0.5, 0.5, 0.5]",
    );
    text += &wall(
        "west",
        [3.0, 6.0],
        [0.0, 0.0, -90.0],
        [-3.0, 1.5, 0.0],
        "[0.9, 0.2, 0.2]",
        "[0.3, 0.05, 0.05]",
    );
    text += &wall(
        "east",
        [3.0, 6.0],
        [0.0, 0.0, 90.0],
        [3.0, 1.5, 0.0],
        "[0.2, 0.9, 0.2]",
        "[0.05, 0.3, 0.05]",
    );
    text += &wall(
        "north",
        [6.0, 3.0],
        [90.0, 0.0, 0.0],
        [0.0, 1.5, -3.0],
        "[0.2, 0.3, 0.9]",
        "[0.05, 0.1, 0.3]",
    );
    text += &wall(
        "south",
        [6.0, 3.0],
        [-90.0, 0.0, 0.0],
        [0.0, 1.5, 3.0],
        "[0.9, 0.8, 0.2]",
        "[0.3, 0.25, 0.05]",
    );
    text += &format!(
        r#"
[[object]]
name = "chrome sphere"
mesh = {{ primitive = "uv-sphere", segments = 128, rings = 64 }}
translate = [{}, {}, {}]
scale = {}
material = {{ type = "mirror" }}
"#,
        SPHERE.0.x, SPHERE.0.y, SPHERE.0.z, SPHERE.1
    );
    text += probe;
    scene(&text)
}

const ROOM_PROBE: &str = r#"
[[probe]]
name = "room"
position = [0, 1.5, 0]
influence = { shape = "box", center = [0, 1.5, 0], half_size = [3, 1.5, 3] }
proxy = { shape = "box", center = [0, 1.5, 0], half_size = [3, 1.5, 3] }
size = 512
"#;

/// The pixels whose centre ray meets the sphere well inside its outline (the mesh's
/// silhouette and the tracer's agree there), and how many of them reflect a ray that meets
/// the sphere again (what no probe can hold, since the sphere is not in its own capture).
fn sphere_pixels(s: &scene::Scene, w: u32, h: u32) -> (Vec<bool>, usize) {
    let (c, r) = SPHERE;
    let mut mask = vec![false; (w * h) as usize];
    let mut self_seen = 0;
    for y in 0..h {
        for x in 0..w {
            let d = pixel_ray(&s.camera, w, h, x, y);
            let Some(hit) = hit_sphere(s.camera.eye, d, c, r * 0.97) else {
                continue;
            };
            mask[(y * w + x) as usize] = true;
            let n = (hit - c).normalize();
            let reflected = d - 2.0 * d.dot(n) * n;
            // A second meeting ahead of the surface point.
            if let Some(again) = hit_sphere(hit + reflected * 1e-3, reflected, c, r)
                && (again - hit).dot(reflected) > 1e-3
            {
                self_seen += 1;
            }
        }
    }
    (mask, self_seen)
}

/// The trace of `s` at `spp` jittered samples a pixel.
fn traced(s: &scene::Scene, w: u32, h: u32, spp: u32) -> Rgb32FImage {
    common::tracer(s)
        .render(
            &s.camera,
            w,
            h,
            &trace::TraceOptions {
                spp,
                ..trace::TraceOptions::default()
            },
            &trace::progress::NoProgress,
        )
        .expect("trace")
        .image
}

fn render(s: &scene::Scene, w: u32, h: u32) -> Rgb32FImage {
    common::render(s, w, h, &FrameOptions::default())
}

#[test]
fn a_box_projected_probe_reflects_the_room_as_the_trace_does() {
    let (w, h) = (320, 240);
    let with_probe = room(ROOM_PROBE);
    // Supersampled: the raster's lookups are filtered over each pixel's footprint (mip
    // levels), so the truth is the pixel's average, not its centre.
    let truth = traced(&with_probe, w, h, 16);
    let (mask, self_seen) = sphere_pixels(&with_probe, w, h);
    let on_sphere = |x: u32, y: u32| mask[(y * w + x) as usize];
    let count = mask.iter().filter(|&&m| m).count();
    let corrected = render(&with_probe, w, h);
    // The same capture looked up as if at infinity, and the sky the sphere sees without a
    // probe: what environment mapping alone gives.
    let at_infinity = render(
        &room(&ROOM_PROBE.replace("proxy = {", "proxy = \"none\" #")),
        w,
        h,
    );
    let environment = render(&room(""), w, h);
    let db = |img: &Rgb32FImage| psnr(img, &truth, &on_sphere);
    let (p_box, p_inf, p_env) = (db(&corrected), db(&at_infinity), db(&environment));
    common::dump("probe-room-trace.png", &truth);
    common::dump("probe-room-box.png", &corrected);
    common::dump("probe-room-infinity.png", &at_infinity);
    common::dump("probe-room-environment.png", &environment);
    println!(
        "chrome sphere, {count} pixels ({self_seen} see the sphere itself, {:.1} %): box-projected \
         probe {p_box:.1} dB, the same probe at infinity {p_inf:.1} dB, the environment {p_env:.1} dB",
        100.0 * self_seen as f64 / count as f64
    );
    assert!(count > 5000, "{count}");
    // Measured 34.0 dB (the probe's 512² faces, trilinear, against 16 samples a pixel).
    assert!(p_box >= 32.0, "box-projected probe {p_box:.1} dB");
    assert!(
        p_box > p_inf + 10.0,
        "parallax correction gains {:.1} dB",
        p_box - p_inf
    );
    // The rest of the room (away from the sphere's outline) is drawn the same with or
    // without the probe.
    let off = |x: u32, y: u32| {
        let d = pixel_ray(&with_probe.camera, w, h, x, y);
        hit_sphere(with_probe.camera.eye, d, SPHERE.0, SPHERE.1 * 1.05).is_none()
    };
    let walls = psnr(&corrected, &environment, &off);
    println!("walls with and without the probe: {walls:.1} dB");
    assert!(walls == f64::INFINITY || walls > 90.0, "{walls}");
}

/// The chrome sphere's pixels with the room probe's influence box centred at `x` (the
/// proxy stays the room), blended over `blend`.
fn sliding(x: f32, blend: f32, w: u32, h: u32) -> Rgb32FImage {
    let probe = format!(
        r#"
[[probe]]
name = "room"
position = [0, 1.5, 0]
proxy = {{ shape = "box", center = [0, 1.5, 0], half_size = [3, 1.5, 3] }}
influence = {{ shape = "box", center = [{x}, 1.5, 0], half_size = [1.5, 3, 3] }}
blend = {blend}
size = 128
"#
    );
    render(&room(&probe), w, h)
}

#[test]
fn an_influence_edge_sweeping_over_the_sphere_leaves_no_seam() {
    let (w, h) = (120, 90);
    let s = room("");
    let (mask, _) = sphere_pixels(&s, w, h);
    let largest_change = |a: &Rgb32FImage, b: &Rgb32FImage| -> f32 {
        let mut m = 0.0f32;
        for (i, (p, q)) in a.pixels().zip(b.pixels()).enumerate() {
            if mask[i] {
                for k in 0..3 {
                    m = m.max((p[k] - q[k]).abs());
                }
            }
        }
        m
    };
    // The sphere spans x 0.6 to 1.8: with the box at x = −1.5 it is outside, at 1.2 deep
    // inside (more than the blend from every face).
    let (from, to, steps) = (-1.5f32, 1.2f32, 54);
    let sweep = |blend: f32| -> (Vec<Rgb32FImage>, f32) {
        let frames: Vec<_> = (0..=steps)
            .map(|i| sliding(from + (to - from) * i as f32 / steps as f32, blend, w, h))
            .collect();
        let jump = frames
            .windows(2)
            .map(|f| largest_change(&f[0], &f[1]))
            .fold(0.0, f32::max);
        (frames, jump)
    };
    let (soft, soft_jump) = sweep(0.5);
    let (_, hard_jump) = sweep(0.0);
    // The whole change from the environment to the probe, pixel by pixel.
    let span = largest_change(&soft[0], &soft[steps]);
    println!(
        "largest change of a sphere pixel in one step of 0.05: blended over 0.5 {soft_jump:.3}, \
         hard edge {hard_jump:.3}, of a full change of {span:.3}"
    );
    // Ends: outside the volume the environment alone, deep inside the probe alone.
    let environment = render(&s, w, h);
    let probe_only = render(&room(&ROOM_PROBE.replace("size = 512", "size = 128")), w, h);
    assert_eq!(largest_change(&soft[0], &environment), 0.0);
    assert!(largest_change(&soft[steps], &probe_only) < 1e-6);
    assert!(span > 0.5, "{span}");
    // smoothstep's steepest slope is 1.5 / blend: a step of 0.05 moves a weight by at most
    // 0.15, so a pixel by at most 0.15 of its full change.
    assert!(soft_jump <= 0.16 * span, "{soft_jump} of {span}");
    // The hard edge is the seam the blend removes: a pixel jumps by most of its change.
    assert!(hard_jump >= 0.7 * span, "{hard_jump} of {span}");
}

/// The room with the sphere's material (and what follows it in its table) replaced.
fn room_with(material: &str, probe: &str) -> scene::Scene {
    let mut s = room(probe);
    let given = scene(&format!(
        "[[object]]\nmesh = {{ primitive = \"uv-sphere\" }}\nmaterial = {material}\n"
    ))
    .objects
    .remove(0);
    let sphere = s
        .objects
        .iter_mut()
        .find(|o| o.name == "chrome sphere")
        .expect("sphere");
    sphere.material = given.material;
    sphere.environment = given.environment;
    s
}

#[test]
fn a_polished_pbr_metal_reads_the_probe_as_the_mirror_does() {
    // Roughness 0, metallic 1, white: the split sum's level 0 is the probe's capture read as
    // the mirror reads it, through the same proxy, so the two agree as they do under the
    // environment (pbr.rs: polished_metal_equals_the_mirror_material).
    let (w, h) = (160, 120);
    let probe = ROOM_PROBE.replace("size = 512", "size = 128");
    // The light left out of both: the mirror material has no highlight.
    let unlit = |mut s: scene::Scene| {
        s.lights.clear();
        s
    };
    let polished = "{ type = \"pbr\", base_color = [1, 1, 1], metallic = 1, roughness = 0 }";
    let pbr = unlit(room_with(polished, &probe));
    let mirror = unlit(room(&probe));
    let (mask, _) = sphere_pixels(&mirror, w, h);
    let on = |x: u32, y: u32| mask[(y * w + x) as usize];
    let a = render(&pbr, w, h);
    let b = render(&mirror, w, h);
    let worst = common::max_error(&a, &b, &on);
    // And it is the probe it reads: without one the sphere shows the sky.
    let sky = render(&unlit(room_with(polished, "")), w, h);
    let apart = psnr(&sky, &b, &on);
    println!(
        "polished pbr against chrome, both with the probe: worst {worst:e}; without the probe {apart:.1} dB"
    );
    assert!(worst <= 1e-4, "{worst}");
    assert!(apart < 15.0, "{apart}");
}

#[test]
fn a_dynamic_cube_map_with_the_room_as_its_proxy_is_parallax_corrected() {
    // The object's own dynamic cube map, rendered from its centre, looked up through the
    // room's box: a probe at the object's centre.
    let (w, h) = (320, 240);
    let dynamic = |proxy: &str| {
        room_with(
            &format!(
                "{{ type = \"mirror\" }}\nenvironment = {{ kind = \"dynamic\", size = 512{proxy} }}"
            ),
            "",
        )
    };
    let corrected =
        dynamic(", proxy = { shape = \"box\", center = [0, 1.5, 0], half_size = [3, 1.5, 3] }");
    let plain = dynamic("");
    let truth = traced(&corrected, w, h, 16);
    let (mask, _) = sphere_pixels(&corrected, w, h);
    let on = |x: u32, y: u32| mask[(y * w + x) as usize];
    let (p_box, p_plain) = (
        psnr(&render(&corrected, w, h), &truth, &on),
        psnr(&render(&plain, w, h), &truth, &on),
    );
    println!("dynamic cube map: with the room as proxy {p_box:.1} dB, at infinity {p_plain:.1} dB");
    assert!(p_box >= 32.0, "{p_box}");
    assert!(p_box > p_plain + 5.0, "{p_box} against {p_plain}");
}

#[test]
fn a_rough_pbr_metal_is_lit_by_the_probe_as_the_trace_lights_it() {
    // Roughness 0.35: the probe's prefiltered chain along the corrected dominant direction,
    // against the trace's Monte Carlo integral over the room (no light: the walls and the
    // sky are all it sees).
    let (w, h) = (120, 90);
    let rough =
        "{ type = \"pbr\", base_color = [0.95, 0.93, 0.88], metallic = 1, roughness = 0.35 }";
    let unlit = |mut s: scene::Scene| {
        s.lights.clear();
        s
    };
    let with_probe = unlit(room_with(
        rough,
        &ROOM_PROBE.replace("size = 512", "size = 128"),
    ));
    let without = unlit(room_with(rough, ""));
    let truth = traced(&with_probe, w, h, 256);
    let (mask, _) = sphere_pixels(&with_probe, w, h);
    let on = |x: u32, y: u32| mask[(y * w + x) as usize];
    let a = render(&with_probe, w, h);
    let b = render(&without, w, h);
    common::dump("probe-rough-trace.png", &truth);
    common::dump("probe-rough-raster.png", &a);
    let (p_probe, p_env) = (psnr(&a, &truth, &on), psnr(&b, &truth, &on));
    println!(
        "rough metal (0.35) against the trace: with the probe {p_probe:.1} dB, the sky alone {p_env:.1} dB"
    );
    // Measured 33.4 dB against 9.6 dB.
    assert!(p_probe >= 31.0, "{p_probe}");
    assert!(p_probe > p_env + 8.0, "{p_probe} against {p_env}");
}
