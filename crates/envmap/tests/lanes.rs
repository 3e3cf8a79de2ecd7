//! Every four-lane lookup (SIMD lanes where a projection has them) returns, lane by lane, bit
//! for bit what the one-direction lookup returns: `sample4` and `sample`, the eight lanes of
//! `sample_row8` and `sample`, `sample4_lod` and
//! `sample_lod` (every filter, levels between, beyond and outside the chain, NaN),
//! `footprint4` and `footprint`, `sample4_grad` and `sample_grad` (isotropic and anisotropic,
//! footprints from magnified to the whole map), for every projection and the wrappers, over
//! quads of neighbouring directions (the renderer's case: one face, one level) and of
//! unrelated ones (faces and levels differing per lane), the edges, ties and bad directions.

use envmap::lanes::Vec3x4;
use envmap::{
    CubeMap, DualParaboloid, Environment, Equirect, Filter, Octahedral, Sampler, SphereMap,
    Transformed,
};
use glam::{Mat3, Vec3, Vec4};

/// A field whose values differ everywhere.
fn field(d: Vec3) -> Vec3 {
    let d = d.normalize();
    Vec3::new(
        0.5 + 0.5 * d.x,
        (3.0 * d.y).sin().abs(),
        0.5 + 0.25 * d.z * d.x,
    )
}

struct Field;
impl Environment for Field {
    fn sample(&self, d: Vec3) -> Vec3 {
        field(d)
    }
}

fn cube() -> CubeMap {
    let mut m = CubeMap::from_fn(37, field).unwrap();
    m.build_mips();
    m
}

#[test]
fn cube_lanes_equal_single_lookups_bit_for_bit() {
    check(&cube());
    // A cube without mip levels (what a bake is) takes the same paths at level 0.
    check(&CubeMap::from_fn(37, field).unwrap());
    // Held in half floats: the lane fetches widen the same texels the single lookup reads.
    let mut half = cube();
    half.set_texels(envmap::Texels::F16);
    assert_eq!(half.texels(), envmap::Texels::F16);
    check(&half);
}

#[test]
fn equirect_in_half_floats_lanes_equal_single_lookups_bit_for_bit() {
    let mut m = Equirect::from_fn(70, 35, field).unwrap();
    m.build_mips();
    m.set_texels(envmap::Texels::F16);
    check(&m);
}

#[test]
fn equirect_lanes_equal_single_lookups_bit_for_bit() {
    let mut m = Equirect::from_fn(70, 35, field).unwrap();
    m.build_mips();
    check(&m);
}

#[test]
fn octahedral_lanes_equal_single_lookups_bit_for_bit() {
    let mut m = Octahedral::from_env(&Field, 33).unwrap();
    m.build_mips();
    check(&m);
}

#[test]
fn sphere_map_lanes_equal_single_lookups_bit_for_bit() {
    let view = envmap::view_rotation(Vec3::new(0.3, -0.2, -1.0), Vec3::Y).unwrap();
    let mut m = SphereMap::from_env(&Field, 41, view).unwrap();
    m.build_mips();
    check(&m);
}

#[test]
fn paraboloid_lanes_equal_single_lookups_bit_for_bit() {
    let mut m = DualParaboloid::from_env(&Field, 21).unwrap();
    m.build_mips();
    check(&m);
}

#[test]
fn wrappers_forward_the_lanes_bit_for_bit() {
    let rot = Mat3::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize(), 0.7);
    check(&Transformed::new(cube(), rot));
    check(&Transformed::mirror_x(cube()));
    let boxed: Box<dyn Environment> = Box::new(cube());
    check(&boxed);
}

/// Deterministic pseudo-random numbers in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn dir(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * 2.0 - Vec3::ONE
    }
}

/// Quads of directions: a sweep over the sphere with neighbours one small step apart (as a
/// quad of pixels sees them), unrelated directions, and the special ones.
fn quads() -> Vec<[Vec3; 4]> {
    let mut out = Vec::new();
    let mut rng = Rng(7);
    for i in 0..60 {
        for j in 0..30 {
            let phi = std::f32::consts::TAU * i as f32 / 60.0;
            let theta = std::f32::consts::PI * (j as f32 + 0.5) / 30.0;
            let d = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ) * (0.5 + rng.next());
            let (sx, sy) = (rng.dir() * 0.02, rng.dir() * 0.02);
            out.push([d, d + sx, d + sy, d + sx + sy]);
        }
    }
    for _ in 0..400 {
        out.push([rng.dir(), rng.dir(), rng.dir(), rng.dir()]);
    }
    let special = [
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
    ];
    for c in special.chunks_exact(4) {
        out.push([c[0], c[1], c[2], c[3]]);
    }
    for s in special {
        out.push([s, Vec3::Y, s, Vec3::NEG_X]);
    }
    out
}

fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// Four-lane lookups of `env` equal one-by-one lookups.
fn check(env: &dyn Environment) {
    let mut rng = Rng(11);
    let levels = env.levels() as f32;
    let filters = [Filter::Nearest, Filter::Bilinear, Filter::Trilinear];
    for q in quads() {
        let d = Vec3x4::from_array(q);
        let four = env.sample4(&d);
        for k in 0..4 {
            assert_eq!(
                bits(four[k].into()),
                bits(env.sample(q[k])),
                "sample {}",
                q[k]
            );
        }
        // Rows of eight along a linear ray (the sky's case): from the quad's first direction
        // by a small step (one face, nearly always), by the step to an unrelated direction
        // (faces differ), and by a bad one.
        for step in [
            q[1] - q[0],
            q[3] - q[0],
            rng.dir() * 0.3,
            Vec3::NAN,
            Vec3::ZERO,
        ] {
            let row = env.sample_row8(q[0], step);
            for (k, got) in row.iter().enumerate() {
                let h = (k / 4 * 4) as f32;
                let dir = Vec3x4::ramp(q[0] + step * h, step).to_array()[k % 4];
                assert_eq!(
                    bits((*got).into()),
                    bits(env.sample(dir)),
                    "sample_row8 from {} by {step}, lane {k}",
                    q[0]
                );
            }
        }
        // Explicit levels: one for the quad (the renderer's case) or one per lane, inside,
        // between and outside the chain, and NaN.
        let shared = rng.next() * (levels + 1.0) - 0.5;
        let lods = [
            Vec4::splat(shared),
            Vec4::new(0.0, 0.25, 1.5, 2.0),
            Vec4::new(-3.0, levels + 3.0, f32::NAN, f32::INFINITY),
            Vec4::new(
                rng.next() * levels,
                rng.next() * levels,
                rng.next() * levels,
                rng.next() * levels,
            ),
        ];
        for filter in filters {
            for lod in lods {
                let four = env.sample4_lod(&d, filter, lod);
                for k in 0..4 {
                    let one = env.sample_lod(q[k], filter, lod[k]);
                    assert_eq!(
                        bits(four[k].into()),
                        bits(one),
                        "sample_lod {} {filter} lod {}",
                        q[k],
                        lod[k]
                    );
                }
            }
        }
        // Derivatives: the quad's own differences scaled from magnified to huge, and a
        // stretched footprint (one side 30 times the other).
        for scale in [0.01, 1.0, 10.0, 300.0] {
            let ddx = d.quad_ddx().scale(Vec4::splat(scale));
            let ddy = d.quad_ddy().scale(Vec4::splat(scale));
            let stretched = ddy.scale(Vec4::splat(1.0 / 30.0));
            for (dx, dy) in [(ddx, ddy), (ddx, stretched)] {
                let (fx, fy) = env.footprint4(&d, &dx, &dy);
                let (xs, ys) = (dx.to_array(), dy.to_array());
                for k in 0..4 {
                    // Bit for bit, but for the sign of a NaN (a footprint of a bad
                    // direction), which no lookup reads.
                    let one = env.footprint(q[k], xs[k], ys[k]);
                    let same =
                        |a: f32, b: f32| a.to_bits() == b.to_bits() || a.is_nan() && b.is_nan();
                    assert!(
                        same(fx[k], one.x) && same(fy[k], one.y),
                        "footprint {}: {} {} vs {one}",
                        q[k],
                        fx[k],
                        fy[k]
                    );
                }
                for filter in filters {
                    for aniso in [1, 16] {
                        let sampler = Sampler::with_anisotropy(filter, aniso);
                        let four = env.sample4_grad(&d, &dx, &dy, sampler);
                        for k in 0..4 {
                            let one = env.sample_grad(q[k], xs[k], ys[k], sampler);
                            assert_eq!(
                                bits(four[k].into()),
                                bits(one),
                                "sample_grad {} {filter} anisotropy {aniso} scale {scale}",
                                q[k]
                            );
                        }
                    }
                }
            }
        }
    }
}
