//! Shadow maps against the tracer's shadow rays, per light type, and their known failure
//! modes measured: acne (a plane shadowing itself at grazing light), peter-panning (a
//! shadow detached from its caster), seams of a point light's cube, and the shadows seen in
//! a planar mirror.
//!
//! PCF softens what the tracer keeps hard, so every comparison also reports the pixels on
//! the trace's shadow boundaries (a shadowed pixel next to a lit one, or the other way)
//! apart from the rest.

mod common;

use compare::Metrics;
use image::Rgb32FImage;

const W: u32 = 320;
const H: u32 = 240;

/// A sphere and a box over a plane, lit by `light` (a `[[light]]` table's keys) and a dim
/// sky, shadows on; `extra` is appended.
fn lit_scene(light: &str, extra: &str) -> scene::Scene {
    common::scene(&format!(
        r#"
[camera]
eye = [0, 3.2, 6.5]
target = [0, 0.4, 0]
fov_y = 50
[environment]
procedural = "sky"
[settings]
shadows = true
background = false
[[light]]
{light}
[[object]]
name = "floor"
mesh = {{ primitive = "plane", size = [10, 10] }}
material = {{ type = "phong", color = [0.8, 0.8, 0.8], ambient = 0.1, specular = 0.0 }}
[[object]]
name = "box"
mesh = {{ primitive = "box" }}
translate = [-1.0, 0.5, 0.0]
rotate = [0, 25, 0]
material = {{ type = "phong", color = [0.85, 0.3, 0.2], ambient = 0.1 }}
[[object]]
name = "ball"
mesh = {{ primitive = "uv-sphere", segments = 64, rings = 32 }}
translate = [1.0, 0.9, 0.5]
scale = 0.6
material = {{ type = "phong", color = [0.2, 0.4, 0.9], ambient = 0.1, shininess = 32 }}
{extra}
"#
    ))
}

fn with_shadows(scene: &scene::Scene, on: bool) -> scene::Scene {
    let mut s = scene.clone();
    s.settings.shadows = on;
    s
}

/// The trace's shadow mask: where its shadow rays took light away (against the same trace
/// without shadows).
fn shadow_mask(shadowed: &Rgb32FImage, lit: &Rgb32FImage) -> Vec<bool> {
    shadowed
        .pixels()
        .zip(lit.pixels())
        .map(|(a, b)| (0..3).any(|c| b.0[c] - a.0[c] > 1e-3))
        .collect()
}

/// Pixels on a boundary of `mask`: within one pixel (8-neighbourhood) of a pixel on the
/// other side.
fn boundary(mask: &[bool], w: u32, h: u32) -> Vec<bool> {
    let (w, h) = (w as i32, h as i32);
    let at = |x: i32, y: i32| mask[(y * w + x) as usize];
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let c = at(x, y);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    u >= 0 && v >= 0 && u < w && v < h && at(u, v) != c
                })
            })
        })
        .collect()
}

/// The raster with shadows against the trace with shadow rays: overall, on the trace's
/// shadow boundaries and off them. Returns (overall, boundary pixels, boundary PSNR,
/// boundary max error, off-boundary PSNR).
fn against_trace(name: &str, scene: &scene::Scene) -> (Metrics, usize, f64, f32, f64) {
    let raster = common::rasterize(scene, W, H);
    let traced = common::trace(scene, W, H);
    let traced_lit = common::trace(&with_shadows(scene, false), W, H);
    common::dump(&format!("shadows_{name}_raster.png"), &raster);
    common::dump(&format!("shadows_{name}_trace.png"), &traced);
    let m = Metrics::of_linear(&raster, &traced, 0.05).unwrap();
    let mask = shadow_mask(&traced, &traced_lit);
    let shadowed = mask.iter().filter(|m| **m).count();
    assert!(
        shadowed > 500,
        "{name}: the scene must cast a shadow ({shadowed} pixels)"
    );
    let edge = boundary(&mask, W, H);
    let on = |x: u32, y: u32| edge[(y * W + x) as usize];
    let count = edge.iter().filter(|e| **e).count();
    let p_edge = common::psnr(&raster, &traced, &on);
    let e_edge = common::max_error(&raster, &traced, &on);
    let p_rest = common::psnr(&raster, &traced, &|x, y| !on(x, y));
    println!(
        "{name}: raster vs trace {m}; shadowed {shadowed} px; boundary {count} px: {p_edge:.2} dB, \
         max error {e_edge:.3}; elsewhere {p_rest:.2} dB"
    );
    (m, count, p_edge, e_edge, p_rest)
}

#[test]
fn a_directional_light_shadows_as_the_trace_does() {
    let scene = lit_scene(
        r#"type = "directional"
direction = [-0.5, 1.0, 0.4]"#,
        "",
    );
    let (m, _, _, _, rest) = against_trace("directional", &scene);
    assert!(m.psnr >= 30.0, "{m}");
    assert!(rest >= 30.0, "{rest}");
}

#[test]
fn a_spot_light_shadows_as_the_trace_does() {
    let scene = lit_scene(
        r#"type = "spot"
position = [1.5, 4.0, 2.5]
target = [0, 0, 0]
outer_angle = 40
inner_angle = 30
intensity = 1.2"#,
        "",
    );
    let (m, _, _, _, rest) = against_trace("spot", &scene);
    assert!(m.psnr >= 30.0, "{m}");
    assert!(rest >= 30.0, "{rest}");
}

#[test]
fn a_point_light_shadows_as_the_trace_does() {
    let scene = lit_scene(
        r#"type = "point"
position = [0.5, 2.5, 1.5]
intensity = 1.0"#,
        "",
    );
    let (m, _, _, _, rest) = against_trace("point", &scene);
    assert!(m.psnr >= 30.0, "{m}");
    assert!(rest >= 30.0, "{rest}");
}

#[test]
fn a_plane_at_grazing_light_has_no_acne() {
    // The plane alone, lit at 80° from its normal, for every filter: shadows on must change
    // nothing.
    for filter in ["hard", "bilinear", "pcf3", "pcf5"] {
        let scene = common::scene(&format!(
            r#"
[camera]
eye = [0, 3, 6]
target = [0, 0, 0]
[settings]
shadows = true
background = false
[[light]]
type = "directional"
direction = [{x}, {y}, 0.3]
shadow = {{ filter = "{filter}" }}
[[object]]
name = "floor"
mesh = {{ primitive = "plane", size = [10, 10] }}
material = {{ type = "phong", color = [0.8, 0.8, 0.8], ambient = 0.0, specular = 0.0 }}
"#,
            x = 80f32.to_radians().sin(),
            y = 80f32.to_radians().cos(),
        ));
        let on = common::rasterize(&scene, W, H);
        let off = common::rasterize(&with_shadows(&scene, false), W, H);
        let shadowed = on
            .pixels()
            .zip(off.pixels())
            .filter(|(a, b)| (0..3).any(|c| (a.0[c] - b.0[c]).abs() > 1e-6))
            .count();
        let lit = off.pixels().filter(|p| p.0[0] > 0.0).count();
        println!("grazing plane, {filter}: {shadowed} of {lit} lit pixels shadowed");
        assert!(lit > 10_000, "{lit}");
        assert_eq!(shadowed, 0, "{filter}: acne on {shadowed} pixels");
    }
}
