//! Exact (brute-force) references of the filtered maps, for tests and benchmarks: every
//! output texel integrates over every source texel, each split into `k` x `k` parts
//! weighted by their exact solid angles, the source read bilinearly at each part (the same
//! reconstruction the fast path reads). Quadratic in the texel count: for faces of 16 to
//! 64 texels.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::cube::{CubeMap, Face};
use crate::environment::Environment;
use crate::ibl::ggx::d_ggx_f64;
use crate::ibl::texels::{Texel, texel_center, texel_solid_angle};

/// The quadrature points of `src`: each level-0 texel split into `k` x `k` parts, each
/// with its exact solid angle and the bilinear (seamless) radiance at its centre.
pub fn quadrature(src: &CubeMap, k: u32) -> Vec<Texel> {
    let n = src.size() * k.max(1);
    let inv = 1.0 / n as f32;
    let mut out = Vec::with_capacity(6 * (n * n) as usize);
    for face in Face::ALL {
        for j in 0..n {
            for i in 0..n {
                let d = face
                    .direction((i as f32 + 0.5) * inv, (j as f32 + 0.5) * inv)
                    .normalize();
                out.push(Texel {
                    dir: d,
                    solid_angle: texel_solid_angle(n, i, j) as f32,
                    radiance: src.sample(d),
                });
            }
        }
    }
    out
}

/// The exact GGX-filtered value around the unit `n` (N = V = R) for `alpha`:
/// `Σ L_k D(h_k) (n·l_k)⁺ Ω_k / Σ D(h_k) (n·l_k)⁺ Ω_k`, in f64.
pub fn ggx_filtered(points: &[Texel], n: Vec3, alpha: f32) -> Vec3 {
    let n = n.as_dvec3();
    let mut sum = DVec3::ZERO;
    let mut wsum = 0.0;
    for p in points {
        let l = p.dir.as_dvec3();
        let nol = n.dot(l);
        if nol <= 0.0 {
            continue;
        }
        let h = (n + l).normalize();
        let w = d_ggx_f64(n.dot(h), alpha as f64) * nol * p.solid_angle as f64;
        sum += p.radiance.as_dvec3() * w;
        wsum += w;
    }
    if wsum > 0.0 {
        (sum / wsum).as_vec3()
    } else {
        Vec3::ZERO
    }
}

/// A cube with faces of `size` whose every texel is [`ggx_filtered`] at its centre (for
/// `alpha` 0: the bilinear lookup of the source there).
pub fn ggx_filtered_cube(src: &CubeMap, points: &[Texel], size: u32, alpha: f32) -> CubeMap {
    let faces: [image::Rgb32FImage; 6] = std::array::from_fn(|f| {
        let face = Face::from_index(f);
        let values: Vec<Vec3> = (0..size * size)
            .into_par_iter()
            .map(|k| {
                let d = texel_center(face, size, k % size, k / size);
                if alpha <= 0.0 {
                    src.sample(d)
                } else {
                    ggx_filtered(points, d, alpha)
                }
            })
            .collect();
        image::Rgb32FImage::from_fn(size, size, |i, j| {
            image::Rgb(values[(j * size + i) as usize].to_array())
        })
    });
    CubeMap::from_faces(faces).unwrap_or_else(|_| unreachable!("six square faces"))
}
