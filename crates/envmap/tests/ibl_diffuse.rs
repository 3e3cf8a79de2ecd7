//! Oracles of the diffuse lighting (`envmap::ibl::irradiance` and `envmap::ibl::sh`): the
//! white furnace, closed forms of the cosine-weighted mean radiance `E(n)/π` for a
//! constant, a linear gradient and a clamped cosine lobe, and the real HDRIs against the
//! brute-force cosine convolution.

use std::f64::consts::PI;
use std::path::Path;

use envmap::ibl::irradiance::{cosine_convolve, irradiance_cube};
use envmap::ibl::sh::Sh9;
use envmap::ibl::texels::texels;
use envmap::metrics::fibonacci_direction;
use envmap::procedural::Constant;
use envmap::{ConvertOptions, CubeMap, Environment, NoProgress};
use glam::Vec3;

/// `L(ω) = a + b·ω`.
struct Gradient {
    a: f32,
    b: Vec3,
}
impl Environment for Gradient {
    fn sample(&self, d: Vec3) -> Vec3 {
        Vec3::splat(self.a + self.b.dot(d.normalize()))
    }
}

/// `L(ω) = max(ω·d, 0)`.
struct CosineLobe(Vec3);
impl Environment for CosineLobe {
    fn sample(&self, d: Vec3) -> Vec3 {
        Vec3::splat(self.0.dot(d.normalize()).max(0.0))
    }
}

/// `E(n)/π` of the clamped cosine lobe around `d` at angle γ from `n`:
/// `(1/π) ∫ max(ω·d, 0) max(ω·n, 0) dω = (2 / 3π) ((π − γ) cos γ + sin γ)`.
fn cosine_lobe_closed_form(n: Vec3, d: Vec3) -> f64 {
    let g = (n.normalize().dot(d.normalize()) as f64)
        .clamp(-1.0, 1.0)
        .acos();
    2.0 / (3.0 * PI) * ((PI - g) * g.cos() + g.sin())
}

fn cube(env: &dyn Environment, size: u32) -> CubeMap {
    // Point-sampled at texel centres: the sums then integrate exactly what is stored.
    CubeMap::from_env_with(env, size, &ConvertOptions::bilinear()).unwrap()
}

fn hdri(name: &str, size: u32) -> CubeMap {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/hdri")
        .join(name);
    let mut loaded = envmap::io::load_envmap(&path, None, None).unwrap();
    loaded.map.build_mips();
    CubeMap::from_env_with(loaded.map.as_env(), size, &ConvertOptions::default()).unwrap()
}

/// The worst error over the texel centres of `cube` against `want`, relative to `scale`.
fn worst_texels(cube: &CubeMap, want: impl Fn(Vec3) -> f64, scale: f64) -> f64 {
    let n = cube.size();
    let mut w = 0.0f64;
    for face in envmap::Face::ALL {
        for j in 0..n {
            for i in 0..n {
                let d = envmap::ibl::texels::texel_center(face, n, i, j);
                w = w.max((cube.texel(face, i, j).x as f64 - want(d)).abs() / scale);
            }
        }
    }
    w
}

/// The worst error over 400 directions of `got` against `want`, relative to `scale`.
fn worst(got: impl Fn(Vec3) -> f64, want: impl Fn(Vec3) -> f64, scale: f64) -> f64 {
    (0..400)
        .map(|k| {
            let n = fibonacci_direction(k, 400);
            (got(n) - want(n)).abs() / scale
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_white_furnace_gives_one() {
    let src = cube(&Constant(Vec3::ONE), 32);
    let irr = irradiance_cube(&src, 16, &NoProgress).unwrap();
    let sh = Sh9::from_cube(&src);
    let e_cube = worst(|n| irr.sample(n).x as f64, |_| 1.0, 1.0);
    let e_sh = worst(|n| sh.eval(n).x as f64, |_| 1.0, 1.0);
    eprintln!("furnace: cube {e_cube:.2e}, SH {e_sh:.2e}");
    // Measured: 5.3e-5 (cube), 1.4e-6 (SH): exact solid angles (in f32) sum to 4π; the
    // issue asks for 1e-3.
    assert!(e_cube < 1e-3 && e_sh < 1e-3, "cube {e_cube}, SH {e_sh}");
}

#[test]
fn a_linear_gradient_matches_its_closed_form() {
    // E(n)/π = a + (2/3) b·n (the l = 1 band times Â_1/π = 2/3); order 2 holds it exactly.
    let b = Vec3::new(0.3, -0.5, 0.2);
    let env = Gradient { a: 1.0, b };
    let src = cube(&env, 32);
    let irr = irradiance_cube(&src, 16, &NoProgress).unwrap();
    let sh = Sh9::from_cube(&src);
    let want = |n: Vec3| 1.0 + 2.0 / 3.0 * b.dot(n.normalize()) as f64;
    let e_cube = worst_texels(&irr, want, 1.0);
    let e_sh = worst(|n| sh.eval(n).x as f64, want, 1.0);
    eprintln!("gradient: cube {e_cube:.2e}, SH {e_sh:.2e}");
    // Measured: cube 5.5e-5 at its texel centres (the sum over 2x2 blocks of the source),
    // SH 2.3e-6.
    assert!(e_cube < 1e-3, "cube {e_cube}");
    assert!(e_sh < 1e-5, "SH {e_sh}");
}

#[test]
fn a_clamped_cosine_lobe_matches_its_closed_form() {
    let d = Vec3::new(0.2, 0.9, -0.4).normalize();
    let src = cube(&CosineLobe(d), 64);
    let list = texels(&src, 1);
    let irr = irradiance_cube(&src, 32, &NoProgress).unwrap();
    let sh = Sh9::from_cube(&src);
    let want = |n: Vec3| cosine_lobe_closed_form(n, d);
    // The peak, E/π at n = d, is 2/3.
    let peak = 2.0 / 3.0;
    let e_sum = worst(|n| cosine_convolve(&list, n).x as f64, want, peak);
    let e_cube = worst_texels(&irr, want, peak);
    let e_sh = worst(|n| sh.eval(n).x as f64, want, peak);
    eprintln!("cosine lobe, of the peak: sum {e_sum:.2e}, cube {e_cube:.2e}, SH {e_sh:.2e}");
    // Measured: exact sum 1.5e-5, cube 1.5e-4 (2x2 source blocks), SH 7.3e-3: the
    // order-2 truncation (the lobe's l = 4 band and above).
    assert!(e_sum < 5e-5, "sum {e_sum}");
    assert!(e_cube < 3e-4, "cube {e_cube}");
    assert!(e_sh < 1e-2, "SH {e_sh}");
    // ... and not much less: SH of order 2 cannot hold the lobe's kink exactly.
    assert!(e_sh > 5e-3, "SH {e_sh}: closer than order 2 can be");
}

#[test]
fn real_hdris_sh_against_the_brute_force_convolution() {
    for name in ["studio.hdr", "sunset.hdr"] {
        let src = hdri(name, 64);
        let list = texels(&src, 1);
        let sh = Sh9::from_cube(&src);
        let irr = irradiance_cube(&src, 32, &NoProgress).unwrap();
        let lum = |v: Vec3| (0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z) as f64;
        let exact = |n: Vec3| lum(cosine_convolve(&list, n));
        let peak = (0..400)
            .map(|k| exact(fibonacci_direction(k, 400)))
            .fold(0.0, f64::max);
        let e_sh = worst(|n| lum(sh.eval(n)), exact, peak);
        let e_cube = worst(|n| lum(irr.sample(n)), exact, peak);
        // The RMS error over the mean, and the mean relative error per direction.
        let (mut se, mut mean, mut rel) = (0.0, 0.0, 0.0);
        for k in 0..400 {
            let n = fibonacci_direction(k, 400);
            let (e, s) = (exact(n), lum(sh.eval(n)));
            se += (s - e).powi(2) / 400.0;
            mean += e / 400.0;
            rel += ((s - e) / e).abs() / 400.0;
        }
        let rms_rel = se.sqrt() / mean;
        let mean_rel = rel;
        eprintln!(
            "{name}: SH worst {e_sh:.4} of the peak, RMS {rms_rel:.4} of the mean, mean \
             relative {mean_rel:.4}; cube {e_cube:.2e}"
        );
        // Measured, the order-2 error (docs/ibl.md): studio worst 9.1 % of the peak, RMS
        // 9.6 % of the mean, mean relative 27 % (its softboxes are small and bright: the
        // truncated bands ring into the dim directions); sunset 2.1 %, 1.6 %, 1.9 %. The
        // irradiance cube: 4.1e-3 and 2.6e-3 of the peak (2x2 source blocks, bilinear
        // lookups between its texel centres).
        let (worst_limit, rms_limit, rel_limit) = if name == "studio.hdr" {
            (0.10, 0.105, 0.30)
        } else {
            (0.025, 0.02, 0.022)
        };
        assert!(e_sh < worst_limit, "{name}: SH worst {e_sh}");
        assert!(rms_rel < rms_limit, "{name}: SH RMS {rms_rel}");
        assert!(mean_rel < rel_limit, "{name}: SH mean relative {mean_rel}");
        assert!(e_cube < 5e-3, "{name}: cube {e_cube}");
    }
}
