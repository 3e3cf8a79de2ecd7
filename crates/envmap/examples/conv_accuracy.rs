//! The figures of `../shared/bench/conv_reference.py`, for this crate: time and accuracy of equirect
//! 4096x2048 -> cube 6x1024² -> equirect (bilinear), against the analytic environment.
//!
//! `cargo run --release -p envmap --example conv_accuracy -- [runs]`; run
//! `conv_reference.py --runs 3` in the same session and compare (crate README).

use std::time::Instant;

use compare::psnr;
use envmap::procedural::{BenchChecker, DirectionColor};
use envmap::{CubeMap, Environment, Equirect, Face};

/// CPU seconds this process has used, all threads (Linux `/proc/self/stat`, 10 ms ticks):
/// a figure less at the mercy of other processes on a shared machine than wall time.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let (w, h, n) = (4096, 2048, 1024);
    println!(
        "equirect {w}x{h} <-> cube 6x{n}², bilinear, {runs} runs, {} threads",
        rayon::current_num_threads()
    );
    let variants: [(&str, &dyn Environment); 2] =
        [("full", &BenchChecker), ("smooth", &DirectionColor)];
    for (name, env) in variants {
        // E: the analytic environment at the panorama's texel centres (as conv_reference.py).
        let eq = Equirect::from_fn(w, h, |d| env.sample(d)).expect("panorama");
        let (mut t_e2c, mut t_c2e, mut r_e2c, mut r_c2e) = (vec![], vec![], vec![], vec![]);
        let (mut cpu_e2c, mut cpu_c2e) = (0.0, 0.0);
        // The first conversions of the process: fresh memory, page faults included (later
        // ones reuse the pages of the maps they replace).
        let t = Instant::now();
        let mut cube = CubeMap::from_equirect(&eq, n).expect("cube");
        let first_e2c = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut back = Equirect::from_cube(&cube, w, h).expect("panorama");
        let first_c2e = t.elapsed().as_secs_f64();
        for _ in 0..runs {
            let (t, c) = (Instant::now(), cpu_seconds().unwrap_or(0.0));
            cube = CubeMap::from_equirect(&eq, n).expect("cube");
            t_e2c.push(t.elapsed().as_secs_f64());
            cpu_e2c += cpu_seconds().unwrap_or(0.0) - c;
            let (t, c) = (Instant::now(), cpu_seconds().unwrap_or(0.0));
            back = Equirect::from_cube(&cube, w, h).expect("panorama");
            t_c2e.push(t.elapsed().as_secs_f64());
            cpu_c2e += cpu_seconds().unwrap_or(0.0) - c;
            // The same into the maps already allocated (no allocation, no page faults).
            let t = Instant::now();
            cube.resample_equirect(&eq);
            r_e2c.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            back.resample_cube(&cube);
            r_c2e.push(t.elapsed().as_secs_f64());
        }
        // e2c against the analytic environment at GL texel centres.
        let exact = CubeMap::from_fn(n, |d| env.sample(d)).expect("cube");
        let flat = |c: &CubeMap| -> Vec<f32> {
            Face::ALL
                .iter()
                .flat_map(|&f| c.face_image(f).into_raw())
                .collect()
        };
        let e2c_db = psnr(&flat(&cube), &flat(&exact), 1.0);
        let rt_db = psnr(back.to_image().as_raw(), eq.to_image().as_raw(), 1.0);
        println!(
            "{name:>6}: e2c median {:.1} ms (CPU {:.0} ms), c2e median {:.1} ms (CPU {:.0} ms) (first calls: {:.1}, {:.1}; into allocated maps: {:.1}, {:.1}); e2c vs analytic at GL texel centres {e2c_db:.2} dB, round trip c2e(e2c(E)) vs E {rt_db:.2} dB",
            1e3 * median(t_e2c),
            1e3 * cpu_e2c / runs as f64,
            1e3 * median(t_c2e),
            1e3 * cpu_c2e / runs as f64,
            1e3 * first_e2c,
            1e3 * first_c2e,
            1e3 * median(r_e2c),
            1e3 * median(r_c2e)
        );
    }
}
