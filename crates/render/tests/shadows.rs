//! Shadow maps against the tracer's shadow rays, per light type, and their known failure
//! modes measured: acne (a plane shadowing itself at grazing light), peter-panning (a
//! shadow detached from its caster), seams of a point light's cube, and the shadows seen in
//! a planar mirror.
//!
//! PCF softens what the tracer keeps hard, so every comparison also reports the pixels on
//! the trace's shadow boundaries (a shadowed pixel next to a lit one, or the other way)
//! apart from the rest.

use crate::common;

use compare::Metrics;
use glam::Vec3;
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

/// What [`against_trace`] measures.
struct Measured {
    /// Over the whole image.
    overall: Metrics,
    /// Off the trace's shadow boundaries (PSNR, dB).
    rest: f64,
    /// Inside the trace's shadows, off their boundaries (PSNR, dB): where a raster without
    /// shadows is wrong by the light's whole contribution.
    umbra: f64,
}

impl Measured {
    /// Fails below the given PSNRs (overall, off the boundaries, inside the shadows).
    fn check(&self, overall: f64, rest: f64, umbra: f64) {
        assert!(self.overall.psnr >= overall, "{}", self.overall);
        assert!(self.rest >= rest, "off the boundaries {:.2} dB", self.rest);
        assert!(
            self.umbra >= umbra,
            "inside the shadows {:.2} dB",
            self.umbra
        );
    }
}

/// The raster with shadows against the trace with shadow rays: overall, on the trace's
/// shadow boundaries, off them, and inside the shadows.
fn against_trace(name: &str, scene: &scene::Scene) -> Measured {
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
    let inside = |x: u32, y: u32| mask[(y * W + x) as usize] && !on(x, y);
    let umbra = common::psnr(&raster, &traced, &inside);
    let unshadowed = common::rasterize(&with_shadows(scene, false), W, H);
    let umbra_off = common::psnr(&unshadowed, &traced, &inside);
    println!(
        "{name}: raster vs trace {m}; shadowed {shadowed} px; boundary {count} px: {p_edge:.2} dB, \
         max error {e_edge:.3}; elsewhere {p_rest:.2} dB; inside the shadows {umbra:.2} dB \
         ({umbra_off:.2} dB without shadow maps)"
    );
    Measured {
        overall: m,
        rest: p_rest,
        umbra,
    }
}

#[test]
fn a_directional_light_shadows_as_the_trace_does() {
    let scene = lit_scene(
        r#"type = "directional"
direction = [-0.5, 1.0, 0.4]"#,
        "",
    );
    let r = against_trace("directional", &scene);
    // Measured 41.86 dB overall, 49.41 dB off the shadows' boundaries, no error inside them
    // (a raster without shadow maps: under 5 dB there); the issue asks 30 dB overall.
    r.check(40.0, 48.0, 40.0);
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
    let r = against_trace("spot", &scene);
    // Measured 43.07 dB overall, 53.76 dB off the shadows' boundaries, no error inside them
    // (a raster without shadow maps: under 5 dB there); the issue asks 30 dB overall.
    r.check(41.5, 52.0, 40.0);
}

#[test]
fn a_point_light_shadows_as_the_trace_does() {
    let scene = lit_scene(
        r#"type = "point"
position = [0.5, 2.5, 1.5]
intensity = 1.0"#,
        "",
    );
    let r = against_trace("point", &scene);
    // Measured 42.46 dB overall, 57.59 dB off the shadows' boundaries, no error inside them
    // (a raster without shadow maps: under 5 dB there); the issue asks 30 dB overall.
    r.check(41.0, 56.0, 40.0);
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

/// The shadow maps of `scene` (fitted to the whole scene), through the renderer.
fn maps(scene: &scene::Scene) -> std::sync::Arc<render::shadows::ShadowMaps> {
    let renderer = render::Renderer::new(scene).unwrap();
    renderer
        .shadow_maps(
            None,
            &render::FrameOptions::default(),
            &mut render::mirrors::PassLog::none(),
        )
        .unwrap()
        .expect("shadows are on")
}

#[test]
fn a_box_on_the_plane_has_its_shadow_at_its_foot() {
    // A unit box on the floor, the sun 30° above the horizon toward −x: its shadow runs
    // from the box's +x face (x = 0.5) to x = 0.5 + 1/tan 30° = 2.23 on the floor. Peter-
    // panning would leave the floor lit for some distance beyond x = 0.5.
    let elevation = 30f32.to_radians();
    let scene = common::scene(&format!(
        r#"
[settings]
shadows = true
[[light]]
type = "directional"
direction = [{x}, {y}, 0]
[[object]]
name = "floor"
mesh = {{ primitive = "plane", size = [10, 10] }}
material = {{ type = "phong" }}
[[object]]
name = "box"
mesh = {{ primitive = "box" }}
translate = [0, 0.5, 0]
material = {{ type = "phong" }}
"#,
        x = -elevation.cos(),
        y = elevation.sin(),
    ));
    let maps = maps(&scene);
    let at = |x: f32| Vec3::new(x, 0.0, 0.1);
    let texel = maps.texel_size(0, at(0.5)).unwrap();
    // The first point beyond the foot (in steps of a tenth of a texel) where the floor is
    // at most half lit.
    let step = texel / 10.0;
    let first_dark = (0..100)
        .map(|k| 0.5 + step * k as f32)
        .find(|&x| maps.visibility(0, at(x), Vec3::Y) <= 0.5)
        .expect("a shadow beyond the box");
    let gap = (first_dark - 0.5) / texel;
    // Where it ends: the first point past x = 1.5 that is more than half lit.
    let end = 0.5 + 1.0 / elevation.tan();
    let last = (0..4000)
        .map(|k| 1.5 + step * k as f32)
        .find(|&x| maps.visibility(0, at(x), Vec3::Y) > 0.5)
        .expect("the shadow ends");
    let off = (last - end) / texel;
    println!(
        "box on the floor: texel {texel:.4}; the shadow starts {gap:.2} texels beyond the foot \
         and ends {off:+.2} texels from x = {end:.3}"
    );
    assert!(gap <= 1.0, "peter-panning: {gap:.2} texels");
    assert!(off.abs() <= 1.5, "{off:.2} texels");
}

/// A closed room of six inward planes 6 units wide around the origin (floor at y = 0),
/// lit by a point light at `light`, off the room's centre so that the cube map's face edges
/// cross the walls; `extra` appended.
fn room(light: Vec3, extra: &str) -> scene::Scene {
    let wall = |name: &str, t: [f32; 3], r: [f32; 3]| {
        format!(
            r#"
[[object]]
name = "{name}"
mesh = {{ primitive = "plane", size = [6, 6] }}
translate = [{}, {}, {}]
rotate = [{}, {}, {}]
material = {{ type = "phong", color = [0.8, 0.8, 0.8], ambient = 0.0, specular = 0.0 }}
"#,
            t[0], t[1], t[2], r[0], r[1], r[2]
        )
    };
    let walls = [
        wall("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        wall("ceiling", [0.0, 6.0, 0.0], [180.0, 0.0, 0.0]),
        wall("west", [-3.0, 3.0, 0.0], [0.0, 0.0, -90.0]),
        wall("east", [3.0, 3.0, 0.0], [0.0, 0.0, 90.0]),
        wall("north", [0.0, 3.0, -3.0], [90.0, 0.0, 0.0]),
        wall("south", [0.0, 3.0, 3.0], [-90.0, 0.0, 0.0]),
    ]
    .concat();
    common::scene(&format!(
        r#"
[camera]
eye = [0.3, 2.5, 2.8]
target = [-0.5, 2.2, -3]
fov_y = 100
[settings]
shadows = true
background = false
[[light]]
type = "point"
position = [{}, {}, {}]
{walls}
{extra}
"#,
        light.x, light.y, light.z
    ))
}

/// Points on the six walls of [`room`], with their inward normals: a grid, and every
/// point where a line through the light at 45° to two axes (a cube face edge) meets a
/// wall, where seams would show.
fn wall_points(light: Vec3) -> Vec<(Vec3, Vec3)> {
    let mut points = Vec::new();
    let walls: [(Vec3, Vec3); 6] = [
        (Vec3::new(0.0, 0.0, 0.0), Vec3::Y),
        (Vec3::new(0.0, 6.0, 0.0), Vec3::NEG_Y),
        (Vec3::new(-3.0, 3.0, 0.0), Vec3::X),
        (Vec3::new(3.0, 3.0, 0.0), Vec3::NEG_X),
        (Vec3::new(0.0, 3.0, -3.0), Vec3::Z),
        (Vec3::new(0.0, 3.0, 3.0), Vec3::NEG_Z),
    ];
    for (centre, n) in walls {
        // Two axes in the wall.
        let a = if n.x.abs() > 0.5 { Vec3::Y } else { Vec3::X };
        let b = n.cross(a);
        for i in 0..=58 {
            for j in 0..=58 {
                let (s, t) = (-2.9 + 0.1 * i as f32, -2.9 + 0.1 * j as f32);
                points.push((centre + a * s + b * t, n));
            }
        }
        // The face edges: directions (±1, ±1, 0) and permutations from the light.
        for k in 0..12 {
            let (e1, e2) = [(0, 1), (1, 2), (0, 2)][k / 4];
            let mut d = [0.0f32; 3];
            d[e1] = if k & 1 == 0 { 1.0 } else { -1.0 };
            d[e2] = if k & 2 == 0 { 1.0 } else { -1.0 };
            // Sweep a line across the edge: d plus a bit of the third axis.
            for m in -40..=40 {
                let mut dd = d;
                dd[3 - e1 - e2] = m as f32 * 0.02;
                let dir = Vec3::from_array(dd);
                let t = (centre - light).dot(n) / dir.dot(n);
                if dir.dot(n) < 0.0 && t > 0.0 {
                    let p = light + dir * t;
                    if (p - centre).abs().max_element() < 2.9 {
                        points.push((p, n));
                    }
                }
            }
        }
    }
    points
}

#[test]
fn a_point_light_in_an_empty_room_shadows_nothing_even_at_the_cube_edges() {
    let light = Vec3::new(0.7, 2.4, -0.5);
    let scene = room(light, "");
    let maps = maps(&scene);
    let points = wall_points(light);
    let shadowed: Vec<_> = points
        .iter()
        .filter(|(p, n)| maps.visibility(0, *p, *n) < 1.0)
        .collect();
    println!(
        "empty room: {} of {} wall points shadowed",
        shadowed.len(),
        points.len()
    );
    assert!(
        shadowed.is_empty(),
        "{:?}",
        &shadowed[..shadowed.len().min(5)]
    );
    // And the render is the unshadowed one, but along the room's concave edges, where the
    // filter's taps beyond one wall land on the next one, nearer the light than the first
    // wall's plane continued (the contact darkening every PCF has).
    let on = common::rasterize(&scene, W, H);
    let off = common::rasterize(&with_shadows(&scene, false), W, H);
    common::dump("shadows_room_on.png", &on);
    common::dump("shadows_room_off.png", &off);
    let (mut differ, mut near_edges, mut edge_error) = (0, 0, 0.0f32);
    for (x, y, a) in on.enumerate_pixels() {
        let b = off.get_pixel(x, y);
        let e = (0..3).map(|c| (a.0[c] - b.0[c]).abs()).fold(0.0, f32::max);
        // The wall point seen: the ray's exit from the room's box, and how far it is from
        // the nearest edge (the second smallest distance to the box's planes).
        let d = common::pixel_ray(&scene.camera, W, H, x, y);
        let o = scene.camera.eye;
        let (lo, hi) = (Vec3::new(-3.0, 0.0, -3.0), Vec3::new(3.0, 6.0, 3.0));
        let t = (0..3)
            .map(|i| {
                let bound = if d[i] > 0.0 { hi[i] } else { lo[i] };
                (bound - o[i]) / d[i]
            })
            .fold(f32::INFINITY, f32::min);
        let p = o + d * t;
        let mut dist: Vec<f32> = (0..3).map(|i| (p[i] - lo[i]).min(hi[i] - p[i])).collect();
        dist.sort_by(f32::total_cmp);
        if dist[1] < 0.1 {
            near_edges += 1;
            edge_error = edge_error.max(e);
        } else if e > 1e-6 {
            differ += 1;
        }
    }
    println!(
        "empty room: {differ} pixels away from the room's edges differ from the unshadowed \
         render; within 0.1 of an edge ({near_edges} pixels) up to {edge_error:.3}"
    );
    assert_eq!(differ, 0);
}

#[test]
fn a_point_light_in_a_room_casts_on_all_six_walls_without_seams() {
    // One small ball toward each wall, and one toward a corner of the cube's faces (its
    // shadow straddles three faces): every wall point agrees with the analytic hard shadow
    // (a ray from the point to the light through a ball), but within the filter's reach of
    // a shadow edge.
    let light = Vec3::new(0.7, 2.4, -0.5);
    let r = 0.25;
    let balls: Vec<Vec3> = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::new(1.0, 1.0, 1.0).normalize(),
    ]
    .iter()
    .map(|d| light + *d * 1.2)
    .collect();
    let extra: String = balls
        .iter()
        .enumerate()
        .map(|(i, c)| {
            format!(
                "[[object]]\nname = \"ball{i}\"\nmesh = {{ primitive = \"icosphere\", subdivisions = 4 }}\n\
                 translate = [{}, {}, {}]\nscale = {r}\nmaterial = {{ type = \"phong\" }}\n",
                c.x, c.y, c.z
            )
        })
        .collect();
    let scene = room(light, &extra);
    let maps = maps(&scene);
    // Within `margin` of a ball's silhouette the filter may blur: its reach is 4 texels of
    // the 512-texel faces (90°/512 each: 0.012 rad, 0.015 units at a ball 1.2 away), and
    // the icosphere's facets lie inside the sphere by up to 0.3 % of its radius; twice that.
    let blocked = |p: Vec3, radius: f32| {
        let to_light = light - p;
        let d = to_light.normalize();
        balls.iter().any(|c| {
            common::hit_sphere(p, d, *c, radius).is_some_and(|h| {
                let t = (h - p).dot(d);
                t > 0.0 && t < to_light.length()
            })
        })
    };
    let (mut checked, mut wrong, mut dark_walls) = (0, Vec::new(), [0usize; 6]);
    for (p, n) in wall_points(light) {
        let v = maps.visibility(0, p, n);
        let margin = 0.03;
        let (inner, outer) = (blocked(p, r - margin), blocked(p, r + margin));
        if inner == outer {
            checked += 1;
            let want = if inner { 0.0 } else { 1.0 };
            if (v - want).abs() > 1e-6 {
                wrong.push((p, v, want));
            }
            if inner {
                dark_walls[wall_index(n)] += 1;
            }
        }
    }
    println!(
        "room with balls: {checked} wall points away from shadow edges, {} wrong; points in \
         shadow per wall {dark_walls:?}",
        wrong.len()
    );
    for w in wrong.iter().step_by((wrong.len() / 12).max(1)) {
        println!("  {w:?}");
    }
    assert!(wrong.is_empty(), "{:?}", &wrong[..wrong.len().min(5)]);
    assert!(dark_walls.iter().all(|&d| d > 0), "{dark_walls:?}");
}

/// Which of [`wall_points`]' walls has inward normal `n`.
fn wall_index(n: Vec3) -> usize {
    [
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Z,
        Vec3::NEG_Z,
    ]
    .iter()
    .position(|w| w.dot(n) > 0.5)
    .unwrap()
}

#[test]
fn the_world_in_a_planar_mirror_shows_the_shadows() {
    // The lit scene with a mirror standing behind it: the reflected world's shadows are
    // looked up in the real world. Against the trace (which reflects exactly), and the
    // mirror's pixels alone.
    let mirror = r#"
[[mirror]]
name = "back"
quad = { center = [0, 1.2, -2.0], u = [2.5, 0, 0], v = [0, 1.2, 0] }
tint = [0.9, 0.9, 0.9]
"#;
    let scene = lit_scene(
        r#"type = "directional"
direction = [-0.5, 1.0, 0.8]"#,
        mirror,
    );
    let r = against_trace("mirror", &scene);
    // Measured 41.22 dB overall, 49.89 dB off the shadows' boundaries, no error inside them
    // (a raster without shadow maps: under 5 dB there); the issue asks 30 dB overall.
    r.check(39.5, 48.0, 40.0);
    // Over the mirror: the shadows there must be the trace's too (without them the
    // reflected floor would be lit where the trace's is dark).
    let census = common::tracer(&scene).census(&scene.camera, W, H);
    let mask = census.mask(trace::Surface::Mirror(0));
    let raster = common::rasterize(&scene, W, H);
    let traced = common::trace(&scene, W, H);
    let unshadowed = common::rasterize(
        &scene::Scene {
            light_shadows: vec![None],
            ..scene.clone()
        },
        W,
        H,
    );
    let s = Metrics::of_linear_masked(&raster, &traced, &mask, 0.05).unwrap();
    let u = Metrics::of_linear_masked(&unshadowed, &traced, &mask, 0.05).unwrap();
    println!("  over the mirror: {s}; with no shadow maps: {u}");
    // measured 38.49 dB (22.45 dB without shadow maps)
    assert!(s.psnr >= 37.0, "{s}");
    assert!(
        s.psnr > u.psnr + 3.0,
        "the shadows in the mirror: {s} against {u}"
    );
}

#[test]
fn dynamic_cube_maps_see_the_shadows() {
    // A cube map baked above a box's shadow: looking down it sees the shadowed floor (the
    // light's 45° from +x: the shadow lies toward −x of the box), as the frame would.
    let scene = common::scene(
        r#"
[settings]
shadows = true
[[light]]
type = "directional"
direction = [1, 1, 0]
[[object]]
name = "floor"
mesh = { primitive = "plane", size = [10, 10] }
material = { type = "phong", color = [0.8, 0.8, 0.8], ambient = 0.1, specular = 0.0 }
[[object]]
name = "box"
mesh = { primitive = "box" }
translate = [0, 0.5, 0]
material = { type = "phong" }
"#,
    );
    let renderer = render::Renderer::new(&scene).unwrap();
    let bake = |shadows| {
        let options = render::FrameOptions {
            shadows: Some(shadows),
            ..render::FrameOptions::default()
        };
        renderer
            .bake_cube(Vec3::new(-1.0, 2.0, 0.0), 32, &[], &options)
            .unwrap()
    };
    use envmap::Environment;
    let (on, off) = (bake(true), bake(false));
    let (dark, lit) = (on.sample(Vec3::NEG_Y), off.sample(Vec3::NEG_Y));
    // Lit: 0.8 (0.1 + cos 45°) = 0.646; in shadow the ambient alone, 0.08.
    println!("cube map looking down at the shadow: {dark} with shadows, {lit} without");
    assert!((dark.x - 0.08).abs() < 0.01, "{dark}");
    assert!((lit.x - 0.646).abs() < 0.01, "{lit}");
}

#[test]
fn maps_fitted_the_same_way_are_drawn_once_and_are_those_a_fresh_drawing_makes() {
    use std::sync::Arc;
    let options = render::FrameOptions::default();
    let none = || render::mirrors::PassLog::none();
    let sun = r#"type = "directional"
direction = [-0.5, 1.0, 0.8]"#;
    // Fitted to the camera (nothing seen beyond the frustum): the same camera reuses the
    // maps, a moved one draws them again, as a fresh renderer would.
    let scene = lit_scene(sun, "");
    let renderer = render::Renderer::new(&scene).unwrap();
    let aspect = W as f32 / H as f32;
    let at = |c: &scene::Camera| {
        renderer
            .shadow_maps(Some((c, aspect)), &options, &mut none())
            .unwrap()
            .expect("shadows are on")
    };
    let first = at(&scene.camera);
    assert!(
        Arc::ptr_eq(&first, &at(&scene.camera)),
        "redrawn for the same camera"
    );
    let mut moved = scene.camera.clone();
    moved.eye.x += 1.5;
    let second = at(&moved);
    assert!(!Arc::ptr_eq(&first, &second), "reused for a moved camera");
    let fresh = render::Renderer::new(&scene)
        .unwrap()
        .draw_shadow_maps(Some((&moved, aspect)), &mut none())
        .unwrap();
    let depths = |m: &render::shadows::ShadowMaps| match &m.lights[0] {
        Some((render::shadows::LightMap::Single(v), _)) => (v.view_proj, v.depth.clone()),
        _ => panic!("the sun has one map"),
    };
    assert_eq!(
        depths(&second),
        depths(&fresh),
        "the reused maps differ from a fresh drawing"
    );
    // Recording passes always draws (and logs) the maps.
    let mut logged = Vec::new();
    let mut sink = |name: &str, _: &raster::Framebuffer| logged.push(name.to_string());
    let recorded = renderer
        .shadow_maps(
            Some((&moved, aspect)),
            &options,
            &mut render::mirrors::PassLog::new(&mut sink),
        )
        .unwrap()
        .unwrap();
    assert!(!Arc::ptr_eq(&second, &recorded));
    assert_eq!(logged, ["01-shadow-light0"]);

    // With a mirror the maps cover the whole scene: every frame, moved or not, and the
    // frame's probe and cube-map captures share one drawing; the images are those of a
    // fresh renderer.
    let mirror = r#"
[[mirror]]
name = "back"
quad = { center = [0, 1.2, -2.0], u = [2.5, 0, 0], v = [0, 1.2, 0] }
"#;
    let scene = lit_scene(sun, mirror);
    let renderer = render::Renderer::new(&scene).unwrap();
    let a = renderer
        .shadow_maps(Some((&scene.camera, aspect)), &options, &mut none())
        .unwrap()
        .unwrap();
    let b = renderer
        .shadow_maps(Some((&moved, aspect)), &options, &mut none())
        .unwrap()
        .unwrap();
    let c = renderer
        .shadow_maps(None, &options, &mut none())
        .unwrap()
        .unwrap();
    assert!(Arc::ptr_eq(&a, &b) && Arc::ptr_eq(&b, &c));
    let mut fb = options.framebuffer(&scene.settings, W, H).unwrap();
    for _ in 0..2 {
        renderer.render(&mut fb, &moved, &options).unwrap();
    }
    let mut fresh = scene.clone();
    fresh.camera = moved;
    let want = common::render(&fresh, W, H, &options);
    assert!(
        render::color_image(&fb).as_raw() == want.as_raw(),
        "a frame with reused maps differs"
    );
}
