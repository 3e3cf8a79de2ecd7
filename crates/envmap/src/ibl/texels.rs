//! Cube-map texels as a list of (direction, solid angle, radiance): what the exact
//! integrals (the brute-force references, the irradiance and the spherical harmonics) sum.

use glam::{DVec3, Vec3};

use crate::cube::{CubeMap, Face};

/// One cube texel (or block of texels) as a point of a quadrature over the sphere.
#[derive(Clone, Copy, Debug)]
pub struct Texel {
    /// Unit direction through the texel's solid-angle-weighted centre.
    pub dir: Vec3,
    /// The texel's exact solid angle in steradians.
    pub solid_angle: f32,
    /// Its radiance (the mean over its area, for a block).
    pub radiance: Vec3,
}

/// The integral `∫∫ dω` over the face rectangle `[0, x] × [0, y]` of the face at distance 1
/// (face coordinates in [−1, 1]): `atan2(x y, √(x² + y² + 1))`, the "area element" of cube
/// texel solid angles (Driscoll, "Cubemap texel solid angle", 2012; cmft and Filament's cmgen).
#[inline]
fn area_element(x: f64, y: f64) -> f64 {
    (x * y).atan2((x * x + y * y + 1.0).sqrt())
}

/// The exact solid angle of texel `(i, j)` of a face of `n` x `n` texels.
pub fn texel_solid_angle(n: u32, i: u32, j: u32) -> f64 {
    let inv = 2.0 / n as f64;
    let (x0, y0) = (i as f64 * inv - 1.0, j as f64 * inv - 1.0);
    let (x1, y1) = (x0 + inv, y0 + inv);
    area_element(x0, y0) - area_element(x0, y1) - area_element(x1, y0) + area_element(x1, y1)
}

/// Every level-0 texel of `cube`, merged into blocks of `block` x `block` texels (`block`
/// must divide the face size): the block's radiance is the solid-angle-weighted mean of its
/// texels, its solid angle their sum, so the sum over the list of `radiance · solid_angle`
/// is the exact integral of the map (as constant texels) at every block size.
pub fn texels(cube: &CubeMap, block: u32) -> Vec<Texel> {
    let n = cube.size();
    let block = block.clamp(1, n);
    debug_assert_eq!(n % block, 0, "the block divides the face");
    let m = n / block;
    let inv = 1.0 / n as f64;
    let mut out = Vec::with_capacity(6 * (m * m) as usize);
    for face in Face::ALL {
        for bj in 0..m {
            for bi in 0..m {
                let mut sum_l = DVec3::ZERO;
                let mut sum_d = DVec3::ZERO;
                let mut sum_w = 0.0;
                for j in bj * block..(bj + 1) * block {
                    for i in bi * block..(bi + 1) * block {
                        let w = texel_solid_angle(n, i, j);
                        let d = face
                            .direction_f64((i as f64 + 0.5) * inv, (j as f64 + 0.5) * inv)
                            .normalize();
                        sum_l += cube.texel(face, i, j).as_dvec3() * w;
                        sum_d += d * w;
                        sum_w += w;
                    }
                }
                out.push(Texel {
                    dir: sum_d.normalize().as_vec3(),
                    solid_angle: sum_w as f32,
                    radiance: (sum_l / sum_w).as_vec3(),
                });
            }
        }
    }
    out
}

/// The unit direction through the centre of texel `(i, j)` of `face` at face size `n`.
#[inline]
pub fn texel_center(face: Face, n: u32, i: u32, j: u32) -> Vec3 {
    let inv = 1.0 / n as f32;
    face.direction((i as f32 + 0.5) * inv, (j as f32 + 0.5) * inv)
        .normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_texels_cover_the_sphere() {
        for n in [1u32, 3, 16] {
            let mut s = 0.0;
            for i in 0..n {
                for j in 0..n {
                    s += texel_solid_angle(n, i, j);
                }
            }
            let sphere = 6.0 * s;
            assert!(
                (sphere - 4.0 * std::f64::consts::PI).abs() < 1e-9,
                "{n}: {sphere}"
            );
        }
    }
}
