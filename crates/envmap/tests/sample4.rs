//! `sample4` (four lookups at once, SIMD lanes where a projection has them) returns exactly
//! the values of four `sample` calls, for every face, the edges, ties and bad directions.

use envmap::lanes::Vec3x4;
use envmap::{CubeMap, Environment, SphereMap};
use glam::Vec3;

/// A field whose values differ everywhere.
fn field(d: Vec3) -> Vec3 {
    let d = d.normalize();
    Vec3::new(
        0.5 + 0.5 * d.x,
        (3.0 * d.y).sin().abs(),
        0.5 + 0.25 * d.z * d.x,
    )
}

#[test]
fn cube_sample4_equals_four_samples_bit_for_bit() {
    // A cube map whose texels differ everywhere, with seamless borders.
    check(&CubeMap::from_fn(37, field).unwrap());
}

#[test]
fn sphere_map_sample4_equals_four_samples_bit_for_bit() {
    struct Field;
    impl Environment for Field {
        fn sample(&self, d: Vec3) -> Vec3 {
            field(d)
        }
    }
    let view = envmap::view_rotation(Vec3::new(0.3, -0.2, -1.0), Vec3::Y).unwrap();
    check(&SphereMap::from_env(&Field, 41, view).unwrap());
}

/// Four-lane lookups of `env` equal one-by-one lookups over a sweep of directions.
fn check(env: &dyn Environment) {
    let mut dirs = Vec::new();
    // A dense sweep over the sphere (every face, every edge region).
    for i in 0..200 {
        for j in 0..100 {
            let phi = std::f32::consts::TAU * i as f32 / 200.0;
            let theta = std::f32::consts::PI * (j as f32 + 0.5) / 100.0;
            dirs.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    // Ties between axes (z over y over x), axis directions, unnormalized, zero and NaN.
    dirs.extend([
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(-1.0, 1.0, -1.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(-1.0, -1.0, 0.5),
        Vec3::X * 7.0,
        Vec3::NEG_Y,
        Vec3::NEG_Z * 0.001,
        Vec3::ZERO,
        Vec3::NAN,
        Vec3::new(f32::INFINITY, 0.0, 1.0),
        Vec3::new(0.3, 0.2, 0.8),
        Vec3::new(-0.0, -0.0, -1.0),
    ]);
    while dirs.len() % 4 != 0 {
        dirs.push(Vec3::Y);
    }
    for quad in dirs.chunks_exact(4) {
        let q = [quad[0], quad[1], quad[2], quad[3]];
        let four = env.sample4(&Vec3x4::from_array(q));
        for k in 0..4 {
            let one = env.sample(q[k]);
            assert_eq!(
                Vec3::from(four[k]).to_array().map(f32::to_bits),
                one.to_array().map(f32::to_bits),
                "direction {}: sample4 {} vs sample {}",
                q[k],
                four[k],
                one
            );
        }
    }
}
