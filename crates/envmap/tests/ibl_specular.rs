//! Oracles of the prefiltered specular chain (`envmap::ibl::specular`): the white furnace,
//! the brute-force GGX integral per level (smooth maps and the real HDRIs of `data/`), the
//! lobe of a delta light against D(h), seams, and determinism.
//!
//! PSNR here is of linear radiance: `10 log10(peak² / MSE)` with `peak` the largest channel
//! value of the reference level, over every texel and channel of the level.

use std::path::Path;

use envmap::ibl::ggx::{alpha_of, d_ggx_f64};
use envmap::ibl::reference::{ggx_filtered_cube, quadrature};
use envmap::ibl::specular::{SpecularOptions, Strategy, level_roughness, level_size, prefilter};
use envmap::ibl::texels::texel_center;
use envmap::procedural::{Constant, DirectionColor, Sky};
use envmap::{ConvertOptions, CubeMap, Environment, Face, NoProgress};
use glam::Vec3;

/// PSNR of `a` against the reference `b` (same size), see the file's documentation.
fn psnr(a: &CubeMap, b: &CubeMap) -> f64 {
    let n = b.size();
    let (mut se, mut peak, mut count) = (0.0f64, 0.0f64, 0.0f64);
    for face in Face::ALL {
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (a.texel(face, i, j), b.texel(face, i, j));
                for c in 0..3 {
                    se += ((x[c] - y[c]) as f64).powi(2);
                    peak = peak.max(y[c] as f64);
                    count += 1.0;
                }
            }
        }
    }
    10.0 * (peak * peak / (se / count).max(1e-30)).log10()
}

/// A source cube of `size` from `env` (area-filtered from its mips).
fn source(env: &dyn Environment, size: u32) -> CubeMap {
    CubeMap::from_env_with(env, size, &ConvertOptions::default()).unwrap()
}

fn hdri(name: &str, size: u32) -> CubeMap {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/hdri")
        .join(name);
    let mut loaded = envmap::io::load_envmap(&path, None, None).unwrap();
    loaded.map.build_mips();
    source(loaded.map.as_env(), size)
}

/// The worst level's PSNR of the fast chain against the brute-force one, with every level's.
fn chain_psnr(src: &CubeMap, samples: u32, strategy: Strategy) -> (f64, Vec<f64>) {
    let opts = SpecularOptions {
        strategy,
        ..SpecularOptions::new(src.size(), samples)
    };
    let chain = prefilter(src, &opts, &NoProgress).unwrap();
    let points = quadrature(src, 4);
    let mut all = Vec::new();
    for l in 1..opts.levels {
        let alpha = alpha_of(level_roughness(l, opts.levels));
        let want = ggx_filtered_cube(src, &points, level_size(src.size(), l), alpha);
        all.push(psnr(&chain.levels()[l as usize], &want));
    }
    let worst = all.iter().copied().fold(f64::INFINITY, f64::min);
    (worst, all)
}

#[test]
fn a_white_furnace_stays_white_at_every_level() {
    let src = source(&Constant(Vec3::splat(1.0)), 32);
    let opts = SpecularOptions::new(32, 256);
    let chain = prefilter(&src, &opts, &NoProgress).unwrap();
    assert_eq!(chain.level_count(), 6);
    let mut worst = 0.0f32;
    for level in chain.levels() {
        for face in Face::ALL {
            for j in 0..level.size() {
                for i in 0..level.size() {
                    let v = level.texel(face, i, j);
                    worst = worst.max((v - Vec3::ONE).abs().max_element());
                }
            }
        }
    }
    // Measured 1.2e-7 (the weights are normalized: only rounding remains).
    assert!(worst < 1e-3, "furnace error {worst}");
}

#[test]
fn smooth_maps_match_the_brute_force_integral() {
    // 16² faces, 1024 samples (the default), every level against the exact integral.
    let sky = Sky::default();
    for (name, env) in [
        ("sky", &sky as &dyn Environment),
        ("direction colour", &DirectionColor),
    ] {
        let src = source(env, 16);
        for strategy in [Strategy::Auto, Strategy::Sampled] {
            let (worst, all) = chain_psnr(&src, 1024, strategy);
            eprintln!("{name} {strategy:?}: PSNR per level 1.. {all:.1?}");
            // Measured (worst level, Auto / Sampled): sky 66.2 / 63.2 dB, direction colour
            // 66.9 / 73.3 dB.
            assert!(
                worst >= 60.0,
                "{name} {strategy:?}: worst level {worst:.1} dB ({all:.1?})"
            );
        }
    }
}

#[test]
fn real_hdris_match_the_brute_force_integral() {
    for name in ["studio.hdr", "sunset.hdr"] {
        let src = hdri(name, 16);
        for strategy in [Strategy::Auto, Strategy::Sampled] {
            let (worst, all) = chain_psnr(&src, 1024, strategy);
            eprintln!("{name} {strategy:?}: PSNR per level 1.. {all:.1?}");
            // Measured (worst level): Auto studio 51.1 dB, sunset 61.3 dB; sampling alone
            // (Sampled) studio 32.0 dB, sunset 49.2 dB: the roughest levels of a map with small
            // bright lights are where 1024 samples fall short, and why Auto sums them.
            let floor = match strategy {
                Strategy::Auto => 48.0,
                Strategy::Sampled => 30.0,
            };
            assert!(
                worst >= floor,
                "{name} {strategy:?}: worst level {worst:.1} dB ({all:.1?})"
            );
        }
    }
}

#[test]
fn a_delta_light_gives_the_ggx_lobe() {
    // One bright texel at the centre of +z, every other texel black. At each texel centre
    // n of a filtered level the exact answer is `E D(h) (n·l) / ∫ D(h') (n·l') dl'` (the
    // lobe of Walter et al. 2007 eq. 33 around n, evaluated at the light), with `E` the
    // light's radiance times its solid angle and the normalization a 1D integral, since
    // with N = V, (n·h)² = (1 + n·l)/2.
    let n = 64;
    let (ci, cj) = (n / 2, n / 2);
    let radiance = 1000.0f32;
    let mut faces: [image::Rgb32FImage; 6] = std::array::from_fn(|_| image::Rgb32FImage::new(n, n));
    faces[Face::PosZ.index()].put_pixel(ci, cj, image::Rgb([radiance; 3]));
    let src = CubeMap::from_faces(faces).unwrap();
    let light = texel_center(Face::PosZ, n, ci, cj).as_dvec3();
    let energy = radiance as f64 * envmap::ibl::texels::texel_solid_angle(n, ci, cj);
    let levels = 7;
    for strategy in [Strategy::Auto, Strategy::Sampled] {
        let opts = SpecularOptions {
            levels,
            strategy,
            ..SpecularOptions::new(n, 1024)
        };
        let chain = prefilter(&src, &opts, &NoProgress).unwrap();
        for l in [2u32, 3, 4] {
            let alpha = alpha_of(level_roughness(l, levels)) as f64;
            let dh = |nol: f64| d_ggx_f64(((1.0 + nol) / 2.0).sqrt(), alpha);
            let m = 200_000;
            let norm: f64 = (0..m)
                .map(|k| {
                    let mu = (k as f64 + 0.5) / m as f64;
                    dh(mu) * mu * 2.0 * std::f64::consts::PI / m as f64
                })
                .sum();
            let level = &chain.levels()[l as usize];
            let size = level.size();
            let (mut worst, mut peak) = (0.0f64, 0.0f64);
            for j in 0..size {
                for i in 0..size {
                    let nrm = texel_center(Face::PosZ, size, i, j).as_dvec3();
                    let nol = nrm.dot(light);
                    let want = if nol > 0.0 {
                        energy * dh(nol) * nol / norm
                    } else {
                        0.0
                    };
                    let got = level.texel(Face::PosZ, i, j).x as f64;
                    worst = worst.max((got - want).abs());
                    peak = peak.max(want);
                }
            }
            let rel = worst / peak;
            eprintln!("{strategy:?} level {l} ({size}²): worst error {rel:.4} of the peak");
            // Measured (levels 2, 3, 4): Auto 0.067, 0.055, 0.034 (level 2 sampled, 3 and 4
            // summed over 2x2 blocks, which move the delta by half a texel); Sampled 0.067,
            // 0.142, 0.098 (a near-delta read from mip texels at 1024 points).
            let limit = match strategy {
                Strategy::Auto => 0.08,
                Strategy::Sampled => 0.16,
            };
            assert!(
                rel < limit,
                "{strategy:?} level {l}: lobe off by {rel:.4} of its peak"
            );
        }
    }
}

#[test]
fn no_level_has_a_seam() {
    // Along every cube edge, the texel just inside (a), the one before it (c) and the
    // point one texel across the edge (b, on the neighbouring face) lie one texel apart on
    // a line: a smooth filtered map has a small second difference c − 2a + b there, and a
    // seam (filtering that stopped at the face's edge) shows up as a jump in it. Measured
    // over the edges of every level, against the largest value of the level.
    let src = source(&DirectionColor, 32);
    for strategy in [Strategy::Auto, Strategy::Sampled] {
        let opts = SpecularOptions {
            strategy,
            ..SpecularOptions::new(32, 256)
        };
        let chain = prefilter(&src, &opts, &NoProgress).unwrap();
        for (l, level) in chain.levels().iter().enumerate() {
            let m = level.size();
            if m < 4 {
                continue;
            }
            let step = 1.0 / m as f32;
            let (mut edge, mut inner) = (0.0f32, 0.0f32);
            for face in Face::ALL {
                for k in 0..m {
                    let s = (k as f32 + 0.5) * step;
                    let v = |x: f32| level.sample(face.direction(x, s));
                    let second =
                        |x: f32| (v(x - step) - 2.0 * v(x) + v(x + step)).abs().max_element();
                    edge = edge.max(second(1.0 - 0.5 * step));
                    // The same measure in the middle of the face, for scale.
                    inner = inner.max(second(0.5 + 0.5 * step));
                }
            }
            eprintln!(
                "{strategy:?} level {l} ({m}²): second difference at edges {edge:.5}, mid-face {inner:.5}"
            );
            // Measured: edge / mid-face 0.57, 0.61, 0.73, 1.11 for levels 0 to 3 (the 4²
            // level's texels are 22° apart, and the curvature of the cube's edges shows).
            assert!(
                edge <= 1.5 * inner + 1e-3,
                "{strategy:?} level {l}: {edge} at the edges (mid-face {inner})"
            );
        }
    }
}

#[test]
fn the_chain_is_deterministic() {
    let src = hdri("sunset.hdr", 16);
    let opts = SpecularOptions::new(16, 128);
    let a = prefilter(&src, &opts, &NoProgress).unwrap();
    let b = prefilter(&src, &opts, &NoProgress).unwrap();
    for (x, y) in a.levels().iter().zip(b.levels()) {
        assert_eq!(x.faces(), y.faces());
    }
}
