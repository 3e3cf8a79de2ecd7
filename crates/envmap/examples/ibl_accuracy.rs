//! The accuracy of prefiltered specular chains (KTX2 files: speculum's, the Khronos
//! glTF-IBL-Sampler's, any other's) against the exact GGX integral over the original
//! equirectangular map, per level, in PSNR of linear radiance (`10 log10(peak² / MSE)`,
//! `peak` the largest reference value of the level). `bench/ibl_khronos.sh` runs it.
//!
//! The reference sums every texel of the panorama with its exact solid angle
//! (`Δφ (cos θ₀ − cos θ₁)`), weighted by `D(h) (n·l)` (N = V = R, α = roughness²,
//! roughness = level / (levels − 1)): independent of either tool's resampling to a cube.
//! Level 0 (roughness 0) is compared with the panorama's bilinear lookup. Levels of more
//! than 1536 texels are measured at 1536 texels spread evenly over them (exact sums of
//! 500k panorama texels each).
//!
//! `cargo run --release -p envmap --example ibl_accuracy -- PANORAMA A.ktx2 [B.ktx2 ...]`

use std::path::Path;

use envmap::ibl::ggx::d_ggx_f64;
use envmap::ibl::texels::{Texel, texel_center};
use envmap::{Environment, Face};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

fn panorama_texels(path: &Path) -> (Vec<Texel>, envmap::EnvMapImage) {
    let loaded = envmap::io::load_envmap(path, None, None).expect("the panorama");
    let img = envmap::io::load_image(path).expect("the panorama image");
    let (w, h) = img.dimensions();
    let mut out = Vec::with_capacity((w * h) as usize);
    let dphi = 2.0 * std::f64::consts::PI / w as f64;
    for j in 0..h {
        let (t0, t1) = (
            std::f64::consts::PI * j as f64 / h as f64,
            std::f64::consts::PI * (j + 1) as f64 / h as f64,
        );
        let omega = dphi * (t0.cos() - t1.cos());
        for i in 0..w {
            let d = envmap::equirect_direction(
                (i as f32 + 0.5) / w as f32,
                (j as f32 + 0.5) / h as f32,
            );
            let p = img.get_pixel(i, j).0;
            out.push(Texel {
                dir: d,
                solid_angle: omega as f32,
                radiance: Vec3::from(p).max(Vec3::ZERO),
            });
        }
    }
    (out, loaded.map)
}

fn reference(texels: &[Texel], n: Vec3, alpha: f64) -> Vec3 {
    let n = n.as_dvec3();
    let (mut s, mut ws) = (DVec3::ZERO, 0.0);
    for t in texels {
        let l = t.dir.as_dvec3();
        let nol = n.dot(l);
        if nol <= 0.0 {
            continue;
        }
        let noh = ((1.0 + nol) / 2.0).sqrt();
        let w = d_ggx_f64(noh, alpha) * nol * t.solid_angle as f64;
        s += t.radiance.as_dvec3() * w;
        ws += w;
    }
    (s / ws).as_vec3()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (texels, pano) = panorama_texels(Path::new(&args[0]));
    let chains: Vec<(String, envmap::io::ktx2::Ktx2Cube)> = args[1..]
        .iter()
        .map(|p| {
            (
                p.clone(),
                envmap::io::ktx2::read_ktx2_cube(Path::new(p)).expect("a KTX2 cube"),
            )
        })
        .collect();
    let levels = chains[0].1.levels.len();
    // Each file's orientation: the signed permutation of axes (a symmetry of the cube, so
    // texel centres land on texel centres) under which its level 0 best matches the
    // panorama, found over all 48.
    let probe: Vec<Vec3> = (0..2000)
        .map(|k| envmap::metrics::fibonacci_direction(k, 2000))
        .collect();
    let probe_want: Vec<Vec3> = probe.iter().map(|&d| pano.as_env().sample(d)).collect();
    let mut frames = Vec::new();
    for (name, chain) in &chains {
        let mut best = (f64::INFINITY, glam::Mat3::IDENTITY);
        for perm in [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ] {
            for signs in 0..8 {
                let mut cols = [Vec3::ZERO; 3];
                for (k, &p) in perm.iter().enumerate() {
                    let s = if signs >> k & 1 == 1 { -1.0 } else { 1.0 };
                    cols[k][p] = s;
                }
                let m = glam::Mat3::from_cols(cols[0], cols[1], cols[2]);
                let se: f64 = probe
                    .iter()
                    .zip(&probe_want)
                    .map(|(&d, w)| {
                        (chain.levels[0].sample(m * d) - *w)
                            .as_dvec3()
                            .length_squared()
                    })
                    .sum();
                if se < best.0 {
                    best = (se, m);
                }
            }
        }
        println!("{name}: looked up at M·d, M = {:?}", best.1.to_cols_array());
        frames.push(best.1);
    }
    println!(
        "PSNR (dB) per level against the exact GGX integral over {}",
        args[0]
    );
    print!("level  roughness  size ");
    for (name, _) in &chains {
        print!(
            " {:>28}",
            Path::new(name).file_name().unwrap().to_string_lossy()
        );
    }
    println!();
    for l in 0..levels {
        let size = chains[0].1.levels[l].size();
        let roughness = l as f64 / (levels - 1).max(1) as f64;
        let alpha = roughness * roughness;
        let all: Vec<(Face, u32, u32)> = Face::ALL
            .iter()
            .flat_map(|&f| (0..size * size).map(move |k| (f, k % size, k / size)))
            .collect();
        let step = (all.len() / 1536).max(1);
        let picked: Vec<(Face, u32, u32)> = all.iter().copied().step_by(step).collect();
        let want: Vec<Vec3> = picked
            .par_iter()
            .map(|&(f, i, j)| {
                let n = texel_center(f, size, i, j);
                if l == 0 {
                    pano.as_env().sample(n)
                } else {
                    reference(&texels, n, alpha)
                }
            })
            .collect();
        let peak = want.iter().map(|v| v.max_element()).fold(0.0f32, f32::max) as f64;
        print!("{l:>5}  {roughness:>9.3}  {size:>4} ");
        for ((_, chain), m) in chains.iter().zip(&frames) {
            let cube = &chain.levels[l];
            let mut se = 0.0f64;
            for (&(f, i, j), w) in picked.iter().zip(&want) {
                let g = cube.sample(*m * texel_center(f, size, i, j));
                se += (g - *w).as_dvec3().length_squared() / 3.0;
            }
            let mse = se / picked.len() as f64;
            print!(" {:>28.2}", 10.0 * (peak * peak / mse).log10());
        }
        println!();
    }
}
