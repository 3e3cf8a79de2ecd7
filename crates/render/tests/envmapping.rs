//! Env-mapped rendering against independent references: the analytic image of a chrome
//! sphere, the seed's per-vertex artefact, glass that vanishes at index 1, dynamic cube maps
//! that see their neighbours, and every projection giving the same picture.

use crate::common;

use common::{hit_sphere, max_error, pixel_ray, psnr, render, scene};
use envmap::{Environment, Projection};
use glam::Vec3;
use image::Rgb32FImage;
use render::{FrameOptions, SceneEnvironment};
use scene::{EnvmapInterp, optics};

const W: u32 = 320;
const H: u32 = 240;

/// A unit chrome sphere at the origin under `env`, seen from the benchmark camera.
fn chrome(env: &str, mesh: &str, extra: &str) -> scene::Scene {
    scene(&format!(
        r#"
        [camera]
        eye = [0.0, 0.6, 3.2]
        target = [0.0, 0.0, 0.0]
        fov_y = 45
        [environment]
        {env}
        [[object]]
        name = "chrome"
        mesh = {mesh}
        material = {{ type = "mirror" }}
        {extra}
        "#
    ))
}

/// The exact image of a unit chrome sphere at the origin: per pixel, the ray's hit on the
/// true sphere, the exact normal, `R = 2N(N·I) − I`, and the environment there; the
/// environment itself along rays that miss. Also returns which pixels hit (1 px inside the
/// silhouette, so edge pixels, half covered by the tessellated sphere, are left out).
fn analytic_chrome(s: &scene::Scene, env: &dyn Environment) -> (Rgb32FImage, Vec<bool>) {
    let mut img = Rgb32FImage::new(W, H);
    let mut inside = vec![false; (W * H) as usize];
    for y in 0..H {
        for x in 0..W {
            let d = pixel_ray(&s.camera, W, H, x, y);
            let c = match hit_sphere(s.camera.eye, d, Vec3::ZERO, 1.0) {
                Some(p) => {
                    let n = p.normalize();
                    let r = optics::reflect(n, -d);
                    // Well inside the silhouette: the tessellated outline is within a pixel.
                    inside[(y * W + x) as usize] = n.dot(-d) > 0.05;
                    env.sample(r)
                }
                None => env.sample(d),
            };
            img.put_pixel(x, y, image::Rgb(c.to_array()));
        }
    }
    (img, inside)
}

fn bilinear() -> FrameOptions {
    FrameOptions {
        filter: Some(envmap::Filter::Bilinear),
        ..FrameOptions::default()
    }
}

#[test]
fn chrome_sphere_matches_its_analytic_image() {
    let s = chrome(
        r#"procedural = "directions""#,
        r#"{ primitive = "uv-sphere", segments = 256, rings = 128 }"#,
        "",
    );
    let env = SceneEnvironment::load(&s.environment).unwrap();
    let (exact, inside) = analytic_chrome(&s, &env);
    let raster = render(&s, W, H, &bilinear());
    let on_sphere = |x: u32, y: u32| inside[(y * W + x) as usize];
    let p = psnr(&raster, &exact, &on_sphere);
    println!("chrome sphere vs analytic: {p:.1} dB");
    // measured 78.5 dB; 77 dB allows 1.41x the squared error of today's render
    assert!(p >= 77.0, "{p:.1} dB");
    // The background is the environment along the view rays, to rounding.
    let off_sphere = |x: u32, y: u32| {
        let d = pixel_ray(&s.camera, W, H, x, y);
        hit_sphere(s.camera.eye, d, Vec3::ZERO, 1.02).is_none()
    };
    let background = max_error(&raster, &exact, &off_sphere);
    println!("chrome sphere's background vs the environment: max error {background:.2e}");
    // measured 5.96e-7; 8e-7 allows 1.34x today's largest error
    assert!(background < 8e-7, "{background}");
}

#[test]
fn per_vertex_sphere_map_shows_the_lectures_wrong_texels() {
    // A coarse sphere with a sphere map made for this view: per pixel is right, per vertex
    // interpolates (u, v) linearly across big triangles and picks up the wrong texels.
    let coarse = r#"{ primitive = "uv-sphere", segments = 12, rings = 6 }"#;
    let sphere_map = r#"environment = { kind = "sphere-map", view = "camera", size = 512 }"#;
    let s = scene(&format!(
        r#"
        [camera]
        eye = [0.0, 0.6, 3.2]
        target = [0.0, 0.0, 0.0]
        fov_y = 45
        [environment]
        procedural = "bench-checker"
        [[object]]
        mesh = {coarse}
        material = {{ type = "mirror", shading = "sphere-map" }}
        {sphere_map}
        "#
    ));
    let pixel = render(&s, W, H, &bilinear());
    let vertex = render(
        &s,
        W,
        H,
        &FrameOptions {
            envmap_interp: Some(EnvmapInterp::Vertex),
            ..bilinear()
        },
    );
    // Over the sphere (the same pixels in both: the geometry is the same).
    let on_sphere = |x: u32, y: u32| {
        let d = pixel_ray(&s.camera, W, H, x, y);
        hit_sphere(s.camera.eye, d, Vec3::ZERO, 0.9).is_some()
    };
    let p = psnr(&pixel, &vertex, &on_sphere);
    let worst = max_error(&pixel, &vertex, &on_sphere);
    println!("per-vertex vs per-pixel on a 12x6 sphere: {p:.1} dB, max error {worst:.2}");
    assert!(p < 22.0, "per-vertex barely differs: {p:.1} dB");
    assert!(worst > 0.3, "max error only {worst}");
    // And it is the interpolation, not the geometry: on a fine sphere the two agree.
    let fine = s.clone();
    let fine = scene::Scene {
        objects: fine
            .objects
            .into_iter()
            .map(|mut o| {
                o.mesh = std::sync::Arc::new(scene::mesh::primitives::uv_sphere(1.0, 256, 128));
                o
            })
            .collect(),
        ..fine
    };
    let fine_pixel = render(&fine, W, H, &bilinear());
    let fine_vertex = render(
        &fine,
        W,
        H,
        &FrameOptions {
            envmap_interp: Some(EnvmapInterp::Vertex),
            ..bilinear()
        },
    );
    let p_fine = psnr(&fine_pixel, &fine_vertex, &on_sphere);
    println!("per-vertex vs per-pixel on a 256x128 sphere: {p_fine:.1} dB");
    // measured 63.0 dB; 61.5 dB allows 1.41x the squared difference of today's renders
    assert!(p_fine >= 61.5, "fine {p_fine:.1} dB vs coarse {p:.1} dB");
}

#[test]
fn glass_of_index_one_disappears() {
    let s = scene(
        r#"
        [camera]
        eye = [0.0, 0.6, 3.2]
        target = [0.0, 0.0, 0.0]
        [environment]
        procedural = "directions"
        [[object]]
        mesh = { primitive = "uv-sphere", segments = 64, rings = 32 }
        material = { type = "glass", ior = 1.0, fresnel = false }
        "#,
    );
    let empty = scene::Scene {
        objects: Vec::new(),
        ..s.clone()
    };
    let glass = render(&s, W, H, &bilinear());
    let background = render(&empty, W, H, &bilinear());
    let all = |_: u32, _: u32| true;
    let worst = max_error(&glass, &background, &all);
    println!("index-1 glass against the background: max error {worst:.2e}");
    // measured 3.58e-6; 5e-6 allows 1.4x today's largest difference
    assert!(worst < 5e-6, "{worst}");
    // While glass of index 1.5 bends the background visibly.
    let mut bent = s.clone();
    if let scene::Material::Glass(g) = &mut bent.objects[0].material {
        g.ior = scene::Ior::Scalar(1.5);
    }
    assert!(max_error(&render(&bent, W, H, &bilinear()), &background, &all) > 0.2);
}

#[test]
fn total_internal_reflection_inside_diamond_at_grazing_angles() {
    let n = scene::optics::ior_by_name("diamond").unwrap();
    // Leaving diamond (index 2.417) into vacuum: the critical angle is asin(1/2.417) ≈ 24.4°.
    let normal = Vec3::Y; // facing the incident ray's side is −Y inside: use the inward normal
    for (degrees, tir) in [
        (10.0f32, false),
        (24.0, false),
        (25.0, true),
        (60.0, true),
        (89.0, true),
    ] {
        let a = degrees.to_radians();
        // Travelling up toward the surface y = 0 from inside, at `a` from the normal.
        let i = Vec3::new(a.sin(), a.cos(), 0.0);
        let t = optics::refract(i, -normal, n);
        assert_eq!(t.is_none(), tir, "{degrees}°");
        let exit = render::shaders::exit_direction(i, -normal, n);
        if tir {
            // The branch reflects: back down, mirror image about the surface.
            assert!(
                (exit - Vec3::new(i.x, -i.y, 0.0)).length() < 1e-5,
                "{degrees}°: {exit}"
            );
        } else {
            // Snell: sin θt = n sin θi.
            let sin_t = exit.normalize().x;
            assert!((sin_t - n * a.sin()).abs() < 1e-4, "{degrees}°");
        }
    }
}

#[test]
fn dynamic_cube_map_reflects_the_neighbour_on_its_side_only() {
    let with_box = |env: &str| {
        scene(&format!(
            r#"
            [camera]
            eye = [0.0, 0.0, 4.0]
            target = [0.0, 0.0, 0.0]
            fov_y = 40
            [environment]
            procedural = "sky"
            [[light]]
            type = "directional"
            direction = [0.3, 1.0, 0.5]
            [[object]]
            name = "chrome"
            mesh = {{ primitive = "uv-sphere", segments = 128, rings = 64 }}
            material = {{ type = "mirror" }}
            environment = {env}
            [[object]]
            name = "red box"
            mesh = {{ primitive = "box" }}
            translate = [2.2, 0.0, 0.0]
            scale = [1.2, 1.2, 1.2]
            material = {{ type = "phong", color = [0.9, 0.05, 0.05] }}
            "#
        ))
    };
    // Sphere pixels on one side of its centre that show red (red above green plus blue).
    let red_pixels = |img: &Rgb32FImage, s: &scene::Scene, side: f32| {
        let mut n = 0;
        for y in 0..H {
            for x in 0..W {
                let d = pixel_ray(&s.camera, W, H, x, y);
                if let Some(p) = hit_sphere(s.camera.eye, d, Vec3::ZERO, 0.98) {
                    let c = img.get_pixel(x, y);
                    if p.x * side > 0.2 && c[0] > c[1] + c[2] {
                        n += 1;
                    }
                }
            }
        }
        n
    };
    let dynamic = with_box(r#"{ kind = "dynamic", size = 128 }"#);
    let img = render(&dynamic, W, H, &bilinear());
    let (near, far) = (
        red_pixels(&img, &dynamic, 1.0),
        red_pixels(&img, &dynamic, -1.0),
    );
    println!("dynamic cube: {near} red pixels on the side facing the box, {far} on the far side");
    // The box's reflection covers 913 of the sphere's 22 000 pixels here; 870 allows 5 % fewer.
    assert!(
        near > 870,
        "the box does not show on its side: {near} pixels"
    );
    assert_eq!(far, 0, "red on the far side");
    // The static environment map cannot show the box at all.
    let fixed = with_box(r#""scene""#);
    let img = render(&fixed, W, H, &bilinear());
    assert_eq!(red_pixels(&img, &fixed, 1.0), 0);
}

#[test]
fn every_projection_gives_the_same_chrome_sphere() {
    let s = chrome(
        r#"procedural = "directions""#,
        r#"{ primitive = "uv-sphere", segments = 128, rings = 64 }"#,
        "",
    );
    let as_loaded = render(&s, W, H, &bilinear());
    let all = |_: u32, _: u32| true;
    // Measured 61.5, 62.5, 62.0, 55.6 and 61.5 dB; each bound, 1.5 dB under, allows 1.41x the
    // squared error of today's render.
    for (projection, at_least) in [
        (Projection::Cube, 60.0),
        (Projection::Equirect, 61.0),
        (Projection::Sphere, 60.5),
        (Projection::Octahedral, 54.0),
        (Projection::Paraboloid, 60.0),
    ] {
        let img = render(
            &s,
            W,
            H,
            &FrameOptions {
                projection: Some(render::EnvProjection(Some(projection))),
                projection_size: Some(256),
                ..bilinear()
            },
        );
        let p = psnr(&img, &as_loaded, &all);
        println!("{projection:?} (256² equivalent) vs the analytic environment: {p:.1} dB");
        assert!(p >= at_least, "{projection:?}: {p:.1} dB");
    }
}

#[test]
fn a_sphere_map_file_equals_the_sphere_map_baked_for_the_same_view() {
    // The converter writes a sphere map of the analytic environment for the camera's view;
    // an object reading that file must look like one whose sphere map the renderer bakes for
    // the camera itself (the file is Radiance HDR: about 1 % per channel). The camera looks
    // from the side and above, far from the identity view, so a wrong view would show.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("probe.hdr");
    let (eye, target) = (Vec3::new(2.5, 1.5, 1.5), Vec3::ZERO);
    let view = envmap::view_rotation(target - eye, Vec3::Y).unwrap();
    envmap::io::write_envmap(
        &envmap::procedural::DirectionColor,
        &file,
        envmap::Layout::Sphere,
        256,
        &envmap::ConvertOptions {
            view,
            ..envmap::ConvertOptions::bilinear()
        },
        &envmap::io::SaveOptions::default(),
    )
    .unwrap();
    let with = |env: String| {
        let s = scene(&format!(
            r#"
            [camera]
            eye = [{}, {}, {}]
            target = [0.0, 0.0, 0.0]
            fov_y = 45
            [environment]
            procedural = "directions"
            [[object]]
            mesh = {{ primitive = "uv-sphere", segments = 128, rings = 64 }}
            material = {{ type = "mirror", shading = "sphere-map" }}
            environment = {env}
            "#,
            eye.x, eye.y, eye.z
        ));
        render(&s, W, H, &FrameOptions::default())
    };
    let baked = with(r#"{ kind = "sphere-map", view = "camera", size = 256 }"#.to_owned());
    let from_file = with(format!(
        "{{ kind = \"sphere-map\", file = {:?} }}",
        file.display().to_string()
    ));
    let db = psnr(&baked, &from_file, &|_, _| true);
    println!("sphere map file against the baked sphere map: {db:.2} dB");
    // measured 57.23 dB; 55.5 dB allows 1.49x the squared difference of today's renders
    assert!(db > 55.5, "file against baked sphere map: {db:.1} dB");
}
