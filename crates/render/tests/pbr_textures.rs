//! glTF textures as the `pbr` shader reads them, against the same material without them: a
//! normal map on a flat quad shades as the quad whose normals are the ones it encodes, and a
//! base-colour texture is sRGB (a texel coded 128 is the factor 0.2159, not 0.502).

mod common;
#[path = "../../scene/tests/support/gltf_writer.rs"]
mod gltf_writer;

use glam::{Vec2, Vec3, Vec4};
use gltf_writer::{Gltf, Vertices, png};

const W: u32 = 64;
const H: u32 = 64;

/// A 2×2 quad in the z = 0 plane facing +z, uv (0, 0) at its top left (glTF's origin), the
/// tangent along +u.
fn quad(normal: Vec3) -> ([Vec3; 4], [Vec3; 4], [Vec2; 4], [Vec4; 4]) {
    (
        [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        [normal; 4],
        [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        [Vec4::new(1.0, 0.0, 0.0, 1.0); 4],
    )
}

/// Writes a glTF file of the quad with `material` (JSON) and `images` (PNG bytes, each its
/// own texture with the sampler `sampler`) into `dir`; returns its path.
fn write_quad(
    dir: &std::path::Path,
    name: &str,
    normal: Vec3,
    material: &str,
    images: &[Vec<u8>],
    sampler: &str,
) -> std::path::PathBuf {
    let (p, n, uv, t) = quad(normal);
    let mut g = Gltf::default();
    let s = g.sampler(sampler);
    for img in images {
        let i = g.image_in_buffer(img, "image/png");
        g.texture(i, Some(s));
    }
    let m = g.material(material);
    g.mesh(
        "quad",
        &Vertices {
            positions: &p,
            normals: Some(&n),
            uvs: Some(&uv),
            uvs1: None,
            tangents: Some(&t),
            triangles: &[[0, 1, 2], [0, 2, 3]],
        },
        Some(m),
    );
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, g.json(None)).unwrap();
    path
}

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

fn max_diff(a: &image::Rgb32FImage, b: &image::Rgb32FImage) -> f32 {
    a.pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| {
            p.0.iter()
                .zip(q.0)
                .map(|(x, y)| (x - y).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f32::max)
}

#[test]
fn a_normal_map_shades_as_the_normals_it_encodes() {
    let dir = tempfile::tempdir().unwrap();
    // A tangent-space normal tilted toward +u (x) and toward the image's up (+y of the map).
    let m = Vec3::new(0.35, 0.45, 0.82).normalize();
    let code = ((m + Vec3::ONE) * 0.5 * 255.0).round();
    let texel = [code.x as u8, code.y as u8, code.z as u8, 255];
    let decoded = (Vec3::new(texel[0] as f32, texel[1] as f32, texel[2] as f32) / 255.0 * 2.0
        - Vec3::ONE)
        .normalize();
    let map = png(2, 2, &texel.repeat(4));
    let material = r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0, "roughnessFactor": 0.5}, "normalTexture": {"index": 0}}"#;
    let plain = r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0, "roughnessFactor": 0.5}}"#;
    let sampler = r#""magFilter": 9729, "minFilter": 9987"#;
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
