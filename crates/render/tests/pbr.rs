//! The `pbr` material in the rasterizer against closed forms: the white furnace (a white
//! surface under a constant white environment reflects exactly the constant when nothing is
//! lost), and a polished metal against the mirror material it must equal.

use crate::common;

use compare::Metrics;
use trace::Surface;

const W: u32 = 96;
const H: u32 = 96;

/// A sphere filling most of the frame under `environment`, with `material`, the IBL small
/// so the test filters in a moment.
fn sphere_scene(environment: &str, material: &str, extra: &str) -> scene::Scene {
    common::scene(&format!(
        r#"
        [camera]
        eye = [0, 0, 3.2]
        target = [0, 0, 0]
        fov_y = 45

        [environment]
        {environment}

        [[object]]
        mesh = {{ primitive = "uv-sphere", radius = 1.0, segments = 96, rings = 48 }}
        material = {material}

        [settings]
        background = true
        {extra}
        "#
    ))
}

/// The pixels of the sphere (from the tracer's census), and their values in `img`.
fn sphere_pixels(scene: &scene::Scene, img: &image::Rgb32FImage) -> (Vec<bool>, Vec<[f32; 3]>) {
    let mask = common::tracer(scene)
        .census(&scene.camera, W, H)
        .mask(Surface::Object(0));
    let values = img
        .pixels()
        .zip(&mask)
        .filter(|(_, m)| **m)
        .map(|(p, _)| p.0)
        .collect();
    (mask, values)
}

#[test]
fn white_furnace_with_energy_compensation_returns_the_constant() {
    let env = "color = [1, 1, 1]\nibl = { size = 32, samples = 64 }";
    for (metallic, roughness) in [(1.0, 0.3), (1.0, 0.7), (1.0, 1.0), (0.0, 0.5), (0.0, 1.0)] {
        let material = format!(
            "{{ type = \"pbr\", base_color = [1, 1, 1], metallic = {metallic}, roughness = {roughness} }}"
        );
        let scene = sphere_scene(env, &material, "");
        let img = common::rasterize(&scene, W, H);
        let (_, values) = sphere_pixels(&scene, &img);
        assert!(
            values.len() > 3000,
            "the sphere covers {} pixels",
            values.len()
        );
        let worst = values
            .iter()
            .flat_map(|p| p.iter())
            .map(|c| (c - 1.0).abs())
            .fold(0.0f32, f32::max);
        println!("metallic {metallic}, roughness {roughness}: worst |c − 1| = {worst:.5}");
        // Measured: at most 0.0037 (the dielectrics' diffuse weight 1 − E is exact only
        // for the split sum, the DFG table bilinear).
        assert!(
            worst <= 0.01,
            "metallic {metallic} roughness {roughness}: {worst}"
        );
    }
}

/// The single-scattering directional albedo `E(N·V) = ∫ f(v, l) (n·l) dl` of a white metal
/// (F0 = 1) by midpoint quadrature over the hemisphere: the glTF BRDF integrated directly,
/// not through the DFG table.
fn albedo(nov: f32, roughness: f32) -> f32 {
    use std::f32::consts::PI;
    let s = scene::PbrSample {
        base_color: glam::Vec3::ONE,
        metallic: 1.0,
        roughness,
        ior: 1.5,
    };
    let n = glam::Vec3::Z;
    let v = glam::Vec3::new((1.0 - nov * nov).max(0.0).sqrt(), 0.0, nov);
    let (nt, np) = (192, 96);
    let mut sum = 0.0f64;
    for i in 0..nt {
        let theta = (i as f32 + 0.5) / nt as f32 * PI / 2.0;
        for j in 0..np {
            // The lobe is symmetric about the plane of n and v: half the circle, twice.
            let phi = (j as f32 + 0.5) / np as f32 * PI;
            let l = glam::Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let dw = theta.sin() * (PI / 2.0 / nt as f32) * (PI / np as f32);
            sum += 2.0 * (s.brdf(n, v, l).y * dw) as f64;
        }
    }
    sum as f32
}

#[test]
fn white_furnace_without_compensation_is_the_directional_albedo() {
    // Without compensation a white rough metal reflects its single-scattering albedo
    // E(N·V) < 1 (the energy lost to single scattering), pixel by pixel.
    let env = "color = [1, 1, 1]\nibl = { size = 32, samples = 64 }";
    for roughness in [0.5f32, 1.0] {
        let material = format!(
            "{{ type = \"pbr\", base_color = [1, 1, 1], metallic = 1, roughness = {roughness}, \
             energy_compensation = false }}"
        );
        let scene = sphere_scene(env, &material, "");
        let img = common::rasterize(&scene, W, H);
        let (mask, _) = sphere_pixels(&scene, &img);
        // E on a table of N·V, interpolated.
        let table: Vec<f32> = (0..=64)
            .map(|k| albedo((k as f32 / 64.0).max(1e-3), roughness))
            .collect();
        let e_at = |nov: f32| {
            let x = nov.clamp(0.0, 1.0) * 64.0;
            let i = (x as usize).min(63);
            table[i] + (table[i + 1] - table[i]) * (x - i as f32)
        };
        let (mut worst, mut count, mut mean) = (0.0f32, 0, 0.0f64);
        for y in 0..H {
            for x in 0..W {
                if !mask[(y * W + x) as usize] {
                    continue;
                }
                let d = common::pixel_ray(&scene.camera, W, H, x, y);
                let eye = scene.camera.eye;
                let Some(p) = common::hit_sphere(eye, d, glam::Vec3::ZERO, 1.0) else {
                    continue;
                };
                let nov = p.normalize().dot(-d);
                // The silhouette's last ring, where the mesh's normals and the sphere's part.
                if nov < 0.15 {
                    continue;
                }
                let want = e_at(nov);
                let got = img.get_pixel(x, y).0[1];
                worst = worst.max((got - want).abs());
                mean += got as f64;
                count += 1;
            }
        }
        mean /= count as f64;
        println!("roughness {roughness}: {count} pixels, mean {mean:.4}, worst |c − E| {worst:.4}");
        assert!(count > 3000);
        // The loss is real: well under 1 on average.
        assert!(mean < 0.95, "mean {mean}");
        // Measured: worst 0.0022 (roughness 0.5), 0.0095 (1): the table's 128 steps and the
        // mesh's interpolated normals against the exact sphere's.
        assert!(worst <= 0.012, "roughness {roughness}: worst {worst}");
    }
}

#[test]
fn polished_metal_equals_the_mirror_material() {
    // Roughness 0, metallic 1, white: the split sum's lookup at level 0 is the environment
    // read as the mirror reads it (see render's pbr shader), and F0 = 1.
    let env = "file = \"data/hdri/sunset.hdr\"";
    let extra = "anisotropy = 1";
    let pbr = sphere_scene(
        env,
        "{ type = \"pbr\", base_color = [1, 1, 1], metallic = 1, roughness = 0 }",
        extra,
    );
    let mirror = sphere_scene(env, "{ type = \"mirror\" }", extra);
    let options = render::FrameOptions {
        filter: Some(envmap::Filter::Trilinear),
        ..render::FrameOptions::default()
    };
    let a = common::render(&pbr, W, H, &options);
    let b = common::render(&mirror, W, H, &options);
    common::dump("pbr_polished.png", &a);
    common::dump("pbr_mirror.png", &b);
    let (mask, _) = sphere_pixels(&pbr, &a);
    let m = Metrics::of_linear_masked(&a, &b, &mask, 0.05).unwrap();
    println!("polished pbr against mirror: {m}");
    // F0 = 1, so (A + B)·ec = 1 and the lookup is the mirror's own.
    let worst = common::max_error(&a, &b, &|x, y| mask[(y * W + x) as usize]);
    println!("worst channel difference {worst:e}");
    assert!(worst <= 1e-4, "{m}, worst {worst}");
}
