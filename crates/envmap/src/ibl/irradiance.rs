//! Diffuse lighting: the environment convolved with the clamped cosine, as a small cube
//! map, by exact summation over the source's texels.
//!
//! Convention (shared with [`crate::ibl::sh`]): the value stored is the *cosine-weighted
//! mean radiance* `E(n) / π = (1/π) ∫ L(l) max(n·l, 0) dl`, what the Khronos
//! glTF-IBL-Sampler's Lambertian map and the glTF Sample Viewer use: the diffuse
//! reflection of a Lambertian surface of albedo ρ is `ρ · value`, and a white furnace of
//! radiance 1 gives 1. The irradiance `E` is `π` times it.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::cube::{CubeMap, Face};
use crate::error::Result;
use crate::ibl::texels::{Texel, texel_center, texels};
use crate::progress::Progress;

/// The default face edge of the irradiance cube (the cosine lobe is smooth: 32² faces
/// resolve it; the Khronos sampler and Filament's cmgen use 32 to 64).
pub const DEFAULT_IRRADIANCE_SIZE: u32 = 32;

/// The coarsest face the irradiance sums over: texels of a 32² face span 2.8°, against a
/// lobe of 180°, so coarser sources change the result by well under 0.1 %.
const SOURCE_FACE: u32 = 32;

/// `E(n)/π` over `texels`, exactly (in f64): `(1/π) Σ L_k Ω_k max(n·d_k, 0)`.
pub fn cosine_convolve(texels: &[Texel], n: Vec3) -> Vec3 {
    let n = n.normalize().as_dvec3();
    let mut sum = DVec3::ZERO;
    for t in texels {
        let c = n.dot(t.dir.as_dvec3());
        if c > 0.0 {
            sum += t.radiance.as_dvec3() * (t.solid_angle as f64 * c);
        }
    }
    (sum / std::f64::consts::PI).as_vec3()
}

/// The largest block that divides `n` and leaves faces of at least [`SOURCE_FACE`].
fn block_for(n: u32) -> u32 {
    (1..=n.div_ceil(SOURCE_FACE).max(1))
        .rev()
        .find(|&d| n.is_multiple_of(d) && n / d >= SOURCE_FACE.min(n))
        .unwrap_or(1)
}

/// The cosine-convolved cube (`E/π`, see the module documentation) of `source` (level 0),
/// with faces of `size`. `progress` is told about every output texel.
pub fn irradiance_cube(source: &CubeMap, size: u32, progress: &dyn Progress) -> Result<CubeMap> {
    let list = texels(source, block_for(source.size()));
    let mut faces = Vec::with_capacity(6);
    for face in Face::ALL {
        let rows: Vec<Vec<Vec3>> = (0..size)
            .into_par_iter()
            .map(|j| {
                let row = (0..size)
                    .map(|i| cosine_convolve(&list, texel_center(face, size, i, j)))
                    .collect();
                progress.advance(size as u64);
                row
            })
            .collect();
        let mut img = image::Rgb32FImage::new(size, size);
        for (j, row) in rows.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                img.put_pixel(i as u32, j as u32, image::Rgb(v.to_array()));
            }
        }
        faces.push(img);
    }
    let faces: [image::Rgb32FImage; 6] = faces
        .try_into()
        .unwrap_or_else(|_| unreachable!("six faces were made"));
    CubeMap::from_faces(faces)
}
