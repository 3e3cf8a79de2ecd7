//! Importance sampling the environment: a piecewise-constant 2D distribution over an
//! equirectangular grid of the environment's luminance (Pharr, Jakob & Humphreys,
//! "Physically Based Rendering", 3rd ed., §13.6.7 and §14.2.4), sampled as the tracer
//! samples the environment (`Environment::sample` in world directions, so the scene's
//! rotation and exposure are in it).
//!
//! The grid is this module's own parametrization of the sphere (the equirect convention of
//! docs/conventions.md: `u = 1/2 + atan2(x, −z)/(2π)`, `v = acos(y)/π`), whatever the
//! environment's projection. A cell's weight is its mean luminance over 2 × 2 points times
//! `sin θ` at its centre, plus a floor of 1/1000 of the mean so that every direction keeps a
//! positive density (the environment-only estimator then stays unbiased where the grid
//! missed a small bright feature). Within a cell the sample is uniform in `(u, v)`; the
//! solid-angle density of direction `d` is `p(u, v) / (2π² sin θ)`.

use std::f32::consts::PI;

use envmap::Environment;
use glam::Vec3;

/// Columns of the grid (rows are half as many): 0.7° cells, finer than the sun.
pub const GRID_WIDTH: usize = 512;
/// Rows of the grid.
pub const GRID_HEIGHT: usize = GRID_WIDTH / 2;

/// What the distribution holds in memory (its CDFs and weights), for the memory estimate.
pub const BYTES: u64 = ((GRID_WIDTH + 1) * GRID_HEIGHT * 2 + GRID_HEIGHT + 1) as u64 * 4;

/// The distribution over directions.
#[derive(Clone, Debug)]
pub struct EnvDistribution {
    /// Per row, the cumulative weights of its cells (`GRID_WIDTH + 1` values from 0).
    conditional: Vec<f32>,
    /// Per row, its cells' weights.
    weights: Vec<f32>,
    /// The cumulative weights of the rows (`GRID_HEIGHT + 1` values from 0).
    marginal: Vec<f32>,
}

/// The luminance of linear Rec. 709 RGB (ITU-R BT.709 weights).
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// The world direction of grid coordinates `(u, v)` in [0, 1]² (the equirect convention).
#[inline]
fn direction(u: f32, v: f32) -> Vec3 {
    let theta = PI * v;
    let phi = 2.0 * PI * (u - 0.5);
    let s = theta.sin();
    Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
}

/// The grid coordinates of unit direction `d`.
#[inline]
fn coordinates(d: Vec3) -> (f32, f32) {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// The index of the interval of a cumulative table `cdf` (`cdf[0] = 0`, non-decreasing)
/// holding `x` in [0, cdf.last()), skipping empty intervals.
fn find(cdf: &[f32], x: f32) -> usize {
    let n = cdf.len() - 1;
    // The first entry greater than x, minus one.
    let i = cdf.partition_point(|&c| c <= x);
    i.saturating_sub(1).min(n - 1)
}

impl EnvDistribution {
    /// The distribution of `env`'s luminance, from `GRID_WIDTH` × `GRID_HEIGHT` cells of
    /// 2 × 2 lookups each.
    pub fn new(env: &dyn Environment) -> EnvDistribution {
        use rayon::prelude::*;
        let (w, h) = (GRID_WIDTH, GRID_HEIGHT);
        let mut weights: Vec<f32> = (0..h)
            .into_par_iter()
            .flat_map_iter(|j| {
                (0..w).map(move |i| {
                    let mut sum = 0.0;
                    for k in 0..4 {
                        let u = (i as f32 + 0.25 + 0.5 * (k % 2) as f32) / w as f32;
                        let v = (j as f32 + 0.25 + 0.5 * (k / 2) as f32) / h as f32;
                        let l = luminance(env.sample(direction(u, v)));
                        // Negative or non-finite radiance gets no weight (the floor covers).
                        sum += if l.is_finite() { l.max(0.0) } else { 0.0 };
                    }
                    sum / 4.0
                })
            })
            .collect();
        let mean = weights.iter().map(|&x| x as f64).sum::<f64>() / weights.len() as f64;
        let floor = (1e-3 * mean).max(1e-6) as f32;
        for (k, x) in weights.iter_mut().enumerate() {
            let theta = PI * ((k / w) as f32 + 0.5) / h as f32;
            *x = (*x + floor) * theta.sin();
        }
        let mut conditional = Vec::with_capacity((w + 1) * h);
        let mut marginal = Vec::with_capacity(h + 1);
        marginal.push(0.0f32);
        let mut total = 0.0f64;
        for row in weights.chunks(w) {
            let mut acc = 0.0f64;
            conditional.push(0.0);
            for &x in row {
                acc += x as f64;
                conditional.push(acc as f32);
            }
            total += acc;
            marginal.push(total as f32);
        }
        EnvDistribution {
            conditional,
            weights,
            marginal,
        }
    }

    /// A direction drawn from the distribution with `(u1, u2)` uniform in [0, 1)², and its
    /// solid-angle density (0 at the poles, where the sample is useless).
    pub fn sample(&self, u1: f32, u2: f32) -> (Vec3, f32) {
        let (w, h) = (GRID_WIDTH, GRID_HEIGHT);
        let total = *self.marginal.last().unwrap_or(&0.0);
        let x = u1 * total;
        let j = find(&self.marginal, x);
        let (m0, m1) = (self.marginal[j], self.marginal[j + 1]);
        let fv = if m1 > m0 {
            ((x - m0) / (m1 - m0)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let row = &self.conditional[j * (w + 1)..(j + 1) * (w + 1)];
        let y = u2 * row[w];
        let i = find(row, y);
        let (c0, c1) = (row[i], row[i + 1]);
        let fu = if c1 > c0 {
            ((y - c0) / (c1 - c0)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let u = (i as f32 + fu) / w as f32;
        let v = ((j as f32 + fv) / h as f32).min(1.0 - 1e-7);
        let d = direction(u, v);
        (d, self.pdf_cell(i, j, v))
    }

    /// The solid-angle density of unit direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let (u, v) = coordinates(d);
        let i = ((u * GRID_WIDTH as f32) as usize).min(GRID_WIDTH - 1);
        let j = ((v * GRID_HEIGHT as f32) as usize).min(GRID_HEIGHT - 1);
        self.pdf_cell(i, j, v)
    }

    fn pdf_cell(&self, i: usize, j: usize, v: f32) -> f32 {
        let total = *self.marginal.last().unwrap_or(&0.0);
        let sin = (PI * v).sin();
        if total <= 0.0 || sin <= 1e-6 {
            return 0.0;
        }
        let p_uv = self.weights[j * GRID_WIDTH + i] / total * (GRID_WIDTH * GRID_HEIGHT) as f32;
        p_uv / (2.0 * PI * PI * sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// An environment bright in one small patch: the distribution's samples integrate the
    /// radiance (`E[L/pdf]` = ∫ L dω, known in closed form here) and its pdf integrates to 1.
    struct Patch;
    impl Environment for Patch {
        fn sample(&self, d: Vec3) -> Vec3 {
            // A cap of half-angle 10° about +x of radiance 100, 1 elsewhere.
            if d.x > 10f32.to_radians().cos() {
                Vec3::splat(100.0)
            } else {
                Vec3::ONE
            }
        }
    }

    #[test]
    fn samples_integrate_the_environment_and_the_pdf_matches() {
        let dist = EnvDistribution::new(&Patch);
        let cap = 2.0 * std::f64::consts::PI * (1.0 - 10f64.to_radians().cos());
        let exact = 4.0 * std::f64::consts::PI + 99.0 * cap;
        let mut rng = Rng::new(5);
        let n = 400_000;
        let mut sum = 0.0f64;
        let mut mismatched = 0;
        for _ in 0..n {
            let (d, pdf) = dist.sample(rng.next_f32(), rng.next_f32());
            if pdf > 0.0 {
                sum += (Patch.sample(d).x / pdf) as f64;
                // sample's pdf is pdf(d), but where rounding puts d in the next cell.
                if (dist.pdf(d) - pdf).abs() > 1e-3 * pdf {
                    mismatched += 1;
                }
            }
            assert!((d.length() - 1.0).abs() < 1e-4);
        }
        let estimate = sum / n as f64;
        assert!(
            (estimate - exact).abs() < 0.01 * exact,
            "∫L = {exact:.3}, estimated {estimate:.3}"
        );
        assert!(
            mismatched < n / 1000,
            "{mismatched} samples off their cell's pdf"
        );
        // ∫ pdf dω = 1 by a uniform-sphere estimator.
        let mut s = 0.0f64;
        for _ in 0..n {
            let z = 1.0 - 2.0 * rng.next_f32();
            let phi = 2.0 * PI * rng.next_f32();
            let r = (1.0 - z * z).max(0.0).sqrt();
            let d = Vec3::new(r * phi.cos(), z, r * phi.sin());
            s += dist.pdf(d) as f64 * 4.0 * std::f64::consts::PI;
        }
        let s = s / n as f64;
        assert!((s - 1.0).abs() < 0.02, "∫pdf = {s}");
    }
}
