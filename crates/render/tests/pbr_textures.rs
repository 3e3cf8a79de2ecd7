//! glTF textures as the `pbr` shader reads them, against the same material without them: a
//! normal map on a flat quad shades as the quad whose normals are the ones it encodes, and a
//! base-colour texture is sRGB (a texel coded 128 is the factor 0.2159, not 0.502).

use crate::common;
#[path = "../../scene/tests/support/gltf_writer.rs"]
mod gltf_writer;

use glam::Vec3;
use gltf_writer::{NormalMapCase, max_diff, png, write_quad};

const W: u32 = 64;
const H: u32 = 64;

/// The quad seen straight on, filling the frame, a directional light and a dim constant
/// environment (so both the lights and the image-based lighting see the normal).
fn render(model: &std::path::Path) -> image::Rgb32FImage {
    let scene = common::scene(&format!(
        r#"
        [camera]
        eye = [0, 0, 2.0]
        target = [0, 0, 0]
        fov_y = 45

        [environment]
        color = [0.25, 0.3, 0.35]
        ibl = {{ size = 16, samples = 32 }}

        [[light]]
        type = "directional"
        direction = [-0.4, 0.5, 0.8]
        intensity = 2.0

        [[object]]
        mesh = {{ file = "{}" }}

        [settings]
        background = false
        "#,
        model.display()
    ));
    common::render(&scene, W, H, &render::FrameOptions::default())
}

#[test]
fn a_normal_map_shades_as_the_normals_it_encodes() {
    let dir = tempfile::tempdir().unwrap();
    let case = NormalMapCase::new();
    let (decoded, sampler) = (case.decoded, case.sampler);
    let (material, plain, map) = (case.mapped, case.plain, case.map);
    let mapped = render(&write_quad(
        dir.path(),
        "mapped",
        Vec3::Z,
        material,
        &[map],
        sampler,
    ));
    // The tangent frame of the quad: t = +x, b = w (n × t) = +y (toward the image's up, as
    // uv's v runs down), n = +z; so the map's normal is (m.x, m.y, m.z) in world space.
    let tilted = render(&write_quad(
        dir.path(),
        "tilted",
        decoded,
        plain,
        &[],
        sampler,
    ));
    let flat = render(&write_quad(
        dir.path(),
        "flat",
        Vec3::Z,
        plain,
        &[],
        sampler,
    ));
    let (same, apart) = (max_diff(&mapped, &tilted), max_diff(&mapped, &flat));
    println!("normal-mapped vs tilted normals: {same:e}; vs the flat quad: {apart}");
    // Measured: 1.8e-7 (the same normal, up to rounding) against 0.117 for the flat quad.
    assert!(same <= 1e-4, "{same}");
    assert!(apart >= 0.1, "{apart}");
    // A map read with its green channel flipped (a DirectX-convention map) would not match.
    let flipped = render(&write_quad(
        dir.path(),
        "flipped",
        Vec3::new(decoded.x, -decoded.y, decoded.z),
        plain,
        &[],
        sampler,
    ));
    // Measured: 0.225.
    let wrong = max_diff(&mapped, &flipped);
    println!("vs the green channel flipped: {wrong}");
    assert!(wrong >= 0.15, "{wrong}");
}

#[test]
fn a_base_colour_texture_is_srgb() {
    let dir = tempfile::tempdir().unwrap();
    // A 2×2 checker: coded 128 at the top left and bottom right, 255 elsewhere; nearest
    // filtering, so each quarter of the quad is one texel.
    let (a, b) = ([128u8, 128, 128, 255], [255u8, 255, 255, 255]);
    let texels: Vec<u8> = [a, b, b, a].concat();
    let sampler = r#""magFilter": 9728, "minFilter": 9728"#;
    let textured = render(&write_quad(
        dir.path(),
        "checker",
        Vec3::Z,
        r#"{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 0.6}}"#,
        &[png(2, 2, &texels)],
        sampler,
    ));
    let factor = |c: f32, name: &str| {
        render(&write_quad(
            dir.path(),
            name,
            Vec3::Z,
            &format!(
                r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [{c}, {c}, {c}, 1], "metallicFactor": 0, "roughnessFactor": 0.6}}}}"#
            ),
            &[],
            sampler,
        ))
    };
    // The sRGB decoding of 128/255: ((0.502 + 0.055)/1.055)^2.4.
    let srgb = ((128.0f32 / 255.0 + 0.055) / 1.055).powf(2.4);
    let dark = factor(srgb, "dark");
    let linear_misread = factor(128.0 / 255.0, "misread");
    let white = factor(1.0, "white");
    // Pixels well inside each quarter (away from the texel edges).
    let at = |img: &image::Rgb32FImage, x: u32, y: u32| Vec3::from(img.get_pixel(x, y).0);
    for (x, y, want, what) in [
        (W / 4, H / 4, &dark, "top left (128)"),
        (3 * W / 4, 3 * H / 4, &dark, "bottom right (128)"),
        (3 * W / 4, H / 4, &white, "top right (255)"),
        (W / 4, 3 * H / 4, &white, "bottom left (255)"),
    ] {
        let (got, want) = (at(&textured, x, y), at(want, x, y));
        println!("{what}: {got} vs factor {want}");
        // Measured: equal to rounding (the same decoded value as the factor).
        assert!(
            (got - want).abs().max_element() <= 1e-4,
            "{what}: {got} vs {want}"
        );
    }
    let (got, misread) = (
        at(&textured, W / 4, H / 4),
        at(&linear_misread, W / 4, H / 4),
    );
    assert!(
        (got - misread).abs().max_element() >= 0.05,
        "the texel reads as if linear: {got} vs {misread}"
    );
}
