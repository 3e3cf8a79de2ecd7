//! The bakes of the benchmark environment against `bench/data/*.png` (copied into
//! `tests/data/bench/`), which `gl_reference.py --write-data` made with numpy.

use std::path::Path;

use envmap::procedural::{bench_cube_faces_u8, bench_sphere_map_u8};
use image::RgbImage;

fn reference(name: &str) -> RgbImage {
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bench")).join(name);
    image::open(&p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .to_rgb8()
}

/// (max byte difference, mean byte difference, fraction of bytes that differ).
fn compare(a: &RgbImage, b: &RgbImage) -> (u8, f64, f64) {
    assert_eq!(a.dimensions(), b.dimensions());
    let (mut max, mut sum, mut n) = (0u8, 0u64, 0usize);
    for (x, y) in a.as_raw().iter().zip(b.as_raw()) {
        let d = x.abs_diff(*y);
        max = max.max(d);
        sum += d as u64;
        n += (d != 0) as usize;
    }
    let len = a.as_raw().len() as f64;
    (max, sum as f64 / len, n as f64 / len)
}

#[test]
fn baked_cube_faces_match_the_benchmark_pngs() {
    let faces = bench_cube_faces_u8(512);
    for (face, name) in faces.iter().zip(["px", "nx", "py", "ny", "pz", "nz"]) {
        let (max, mean, frac) = compare(face, &reference(&format!("{name}.png")));
        eprintln!(
            "{name}: max diff {max}/255, mean {mean:.2e}, {:.4}% of bytes differ",
            frac * 100.0
        );
        assert!(max <= 1 && frac < 1e-3, "{name}: max {max}, {frac}");
    }
}

#[test]
fn baked_sphere_map_matches_the_benchmark_png() {
    let ours = bench_sphere_map_u8(512);
    let theirs = reference("spheremap.png");
    // Where do they differ: inside the disc, or in the corners (the singular rim value)?
    let (mut inside, mut outside) = (0usize, 0usize);
    for (x, y, p) in ours.enumerate_pixels() {
        if p != theirs.get_pixel(x, y) {
            let (u, v) = (
                (x as f64 + 0.5) / 256.0 - 1.0,
                (y as f64 + 0.5) / 256.0 - 1.0,
            );
            if u * u + v * v <= 1.0 {
                inside += 1
            } else {
                outside += 1
            }
        }
    }
    eprintln!("spheremap: texels differing inside the disc {inside}, outside {outside}");
    let (max, mean, frac) = compare(&ours, &theirs);
    eprintln!(
        "spheremap: max diff {max}/255, mean {mean:.2e}, {:.4}% of bytes differ",
        frac * 100.0
    );
    assert!(max <= 1 && frac < 1e-3, "spheremap: max {max}, {frac}");
}

#[test]
fn baked_maps_sample_back_the_analytic_environment() {
    use envmap::Environment;
    use envmap::procedural::BenchChecker;
    // Away from checker edges a bilinear lookup of the 8-bit bake is env(d) to within
    // quantization (1/255) plus the gradient's interpolation error.
    let cube = envmap::procedural::bench_cube_map(512).unwrap();
    let mut within = 0;
    let n = 4000;
    for k in 0..n {
        let d = envmap::metrics::fibonacci_direction(k, n);
        if (cube.sample(d) - BenchChecker.sample(d))
            .abs()
            .max_element()
            < 2.0 / 255.0
        {
            within += 1;
        }
    }
    eprintln!("cube bake: {within} of {n} lookups within 2/255 of the environment");
    // measured 3931 of 4000 (98.3 %); 97 % allows 1.3 % fewer
    assert!(within as f64 / n as f64 > 0.97, "{within} of {n}");
    let sphere = envmap::procedural::bench_sphere_map(512).unwrap();
    let v = sphere.view();
    let (mut within, mut tried) = (0, 0);
    for k in 0..n {
        let d = envmap::metrics::fibonacci_direction(k, n);
        if (v * d).z < -0.5 {
            continue; // the sphere map's compressed back half
        }
        tried += 1;
        if (sphere.sample(d) - BenchChecker.sample(d))
            .abs()
            .max_element()
            < 2.0 / 255.0
        {
            within += 1;
        }
    }
    eprintln!("sphere map bake: {within} of {tried} lookups within 2/255 of the environment");
    // measured 2860 of 3000 (95.3 %); 93 % allows 2.4 % fewer
    assert!(within as f64 / tried as f64 > 0.93, "{within} of {tried}");
}
