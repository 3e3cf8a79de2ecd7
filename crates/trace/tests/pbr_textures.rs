//! glTF textures as the tracer reads them, against the same material without them: a normal
//! map on a flat quad shades as the quad whose normals are the ones it encodes (the oracle the
//! rasterizer's `pbr_textures` test applies to its shader). Lit by one directional light
//! under a black sky, the traced image is the direct term alone, without noise: the light is
//! a delta, so only its shadow ray reaches it, and every sampled bounce sees black.

use crate::common;
#[path = "../../scene/tests/support/gltf_writer.rs"]
mod gltf_writer;

use glam::Vec3;
use gltf_writer::{NormalMapCase, max_diff, write_quad};

/// The quad seen straight on, filling the frame, lit by one directional light.
fn trace(model: &std::path::Path) -> image::Rgb32FImage {
    let scene = common::scene(&format!(
        r#"
        [camera]
        eye = [0, 0, 2.0]
        target = [0, 0, 0]
        fov_y = 45

        [environment]
        color = [0, 0, 0]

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
    let options = trace::TraceOptions {
        spp: 4,
        ..trace::TraceOptions::default()
    };
    common::trace_with(&scene, 32, 32, &options)
}

#[test]
fn a_normal_map_shades_as_the_normals_it_encodes() {
    let dir = tempfile::tempdir().unwrap();
    let case = NormalMapCase::new();
    let (decoded, sampler) = (case.decoded, case.sampler);
    let quad = |name: &str, normal: Vec3, material: &str, images: &[Vec<u8>]| {
        trace(&write_quad(
            dir.path(),
            name,
            normal,
            material,
            images,
            sampler,
        ))
    };
    let mapped = quad(
        "mapped",
        Vec3::Z,
        case.mapped,
        std::slice::from_ref(&case.map),
    );
    // t = +x, b = w (n × t) = +y, n = +z: the map's normal is (m.x, m.y, m.z) in world space.
    let tilted = quad("tilted", decoded, case.plain, &[]);
    let flat = quad("flat", Vec3::Z, case.plain, &[]);
    let flipped = quad(
        "flipped",
        Vec3::new(decoded.x, -decoded.y, decoded.z),
        case.plain,
        &[],
    );
    let (same, apart, wrong) = (
        max_diff(&mapped, &tilted),
        max_diff(&mapped, &flat),
        max_diff(&mapped, &flipped),
    );
    println!("normal-mapped vs tilted: {same:e}; vs flat: {apart}; vs green flipped: {wrong}");
    assert!(same <= 1e-4, "{same}");
    assert!(apart >= 0.1, "{apart}");
    assert!(wrong >= 0.15, "{wrong}");
}
