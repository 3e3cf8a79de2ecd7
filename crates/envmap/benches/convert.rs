//! Criterion benchmarks: the equirect 4096x2048 <-> cube 6x1024² conversion
//! (bilinear, one lookup per texel centre, as py360convert's `e2c` / `c2e` do), and the
//! per-lookup cost of the samplers the renderer calls per pixel.
//!
//! `cargo bench -p envmap --bench convert`; compare with
//! `~/.cache/speculum-bench/venv/bin/python ../shared/bench/conv_reference.py --runs 3` run in
//! the same session (the crate README has both figures and their accuracy).

use criterion::{Criterion, criterion_group, criterion_main};
use envmap::lanes::Vec3x4;
use envmap::procedural::BenchChecker;
use envmap::{
    CubeMap, Environment, Equirect, Filter, Sampler, Texels, metrics::fibonacci_direction,
};
use glam::Vec3;
use std::hint::black_box;
use std::time::Duration;

fn conversion(c: &mut Criterion) {
    // The analytic environment of docs/bench-scenes.md, as py360convert's benchmark input is.
    let eq = Equirect::from_fn(4096, 2048, |d| BenchChecker.sample(d)).expect("panorama");
    let cube = CubeMap::from_equirect(&eq, 1024).expect("cube");
    let mut g = c.benchmark_group("equirect4096_cube1024");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("e2c_bilinear", |b| {
        b.iter(|| CubeMap::from_equirect(black_box(&eq), 1024).expect("cube"))
    });
    // The same conversion into a map allocated once: what the page faults of a fresh
    // 100 MB cube cost.
    let mut reused = cube.clone();
    g.bench_function("e2c_bilinear_into_existing", |b| {
        b.iter(|| reused.resample_equirect(black_box(&eq)))
    });
    g.bench_function("c2e_bilinear", |b| {
        b.iter(|| Equirect::from_cube(black_box(&cube), 4096, 2048).expect("panorama"))
    });
    // Both maps in half floats (`Texels::F16`): half the bytes read and written.
    let mut eq16 = eq.clone();
    eq16.set_texels(Texels::F16);
    let cube16 = CubeMap::from_equirect_in(&eq16, 1024, Texels::F16).expect("cube");
    g.bench_function("e2c_bilinear_f16", |b| {
        b.iter(|| CubeMap::from_equirect_in(black_box(&eq16), 1024, Texels::F16).expect("cube"))
    });
    g.bench_function("c2e_bilinear_f16", |b| {
        b.iter(|| {
            Equirect::from_cube_in(black_box(&cube16), 4096, 2048, Texels::F16).expect("panorama")
        })
    });
    g.finish();
}

fn lookups(c: &mut Criterion) {
    let cube = CubeMap::from_fn(512, |d| BenchChecker.sample(d)).expect("cube");
    let mut mipped = cube.clone();
    mipped.build_mips();
    let eq = Equirect::from_env(&cube, 2048, 1024).expect("panorama");
    // Directions of neighbouring pixels of a reflective sphere: coherent, like a shader's.
    let dirs: Vec<Vec3> = (0..4096)
        .map(|k| {
            let a = k as f32 * 1e-3;
            Vec3::new(a.sin(), 0.3 * (2.0 * a).cos(), -a.cos())
        })
        .collect();
    let scattered: Vec<Vec3> = (0..4096).map(|k| fibonacci_direction(k, 4096)).collect();
    let mut g = c.benchmark_group("lookup_per_4096");
    let envs: [(&str, &dyn Environment); 2] = [("cube512", &cube), ("equirect2048", &eq)];
    for (name, env) in envs {
        g.bench_function(format!("{name}_bilinear_coherent"), |b| {
            b.iter(|| dirs.iter().map(|&d| env.sample(d)).sum::<Vec3>())
        });
        g.bench_function(format!("{name}_bilinear_scattered"), |b| {
            b.iter(|| scattered.iter().map(|&d| env.sample(d)).sum::<Vec3>())
        });
    }
    let env: &dyn Environment = &mipped;
    let (dx, dy) = (Vec3::new(4e-3, 0.0, 0.0), Vec3::new(0.0, 4e-3, 0.0));
    // The renderer's two paths for a mipmapped map: one lookup at a time, and four (a quad)
    // in SIMD lanes; isotropic here, so each pixel is one trilinear lookup.
    for aniso in [1, 16] {
        let sampler = Sampler::with_anisotropy(Filter::Trilinear, aniso);
        g.bench_function(format!("cube512_trilinear_with_lod_aniso{aniso}"), |b| {
            b.iter(|| {
                dirs.iter()
                    .map(|&d| env.sample_grad(d, dx, dy, sampler))
                    .sum::<Vec3>()
            })
        });
        g.bench_function(
            format!("cube512_trilinear_with_lod_aniso{aniso}_lanes"),
            |b| {
                let (ddx, ddy) = (Vec3x4::splat(dx), Vec3x4::splat(dy));
                b.iter(|| {
                    dirs.chunks_exact(4)
                        .map(|q| {
                            let d = Vec3x4::from_array([q[0], q[1], q[2], q[3]]);
                            let c = env.sample4_grad(&d, &ddx, &ddy, sampler);
                            Vec3::from(c[0] + c[1] + c[2] + c[3])
                        })
                        .sum::<Vec3>()
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, conversion, lookups);
criterion_main!(benches);
