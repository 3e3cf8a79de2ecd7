//! Order-2 spherical harmonics of the diffuse lighting: 9 coefficients per channel with
//! the clamped-cosine convolution folded in (Ramamoorthi & Hanrahan 2001, "An Efficient
//! Representation for Irradiance Environment Maps", eq. 7–8, 12).
//!
//! Convention:
//! - the real SH basis `Y_lm` in the order `(l, m)` = (0,0), (1,−1), (1,0), (1,1), (2,−2),
//!   (2,−1), (2,0), (2,1), (2,2), orthonormal over the sphere, written as polynomials in
//!   the unit world direction `(x, y, z)` of speculum's frame (+y up) exactly as
//!   Ramamoorthi & Hanrahan's eq. 3 writes them with z as the polar axis: `0.282095`,
//!   `0.488603 y`, `0.488603 z`, `0.488603 x`, `1.092548 xy`, `1.092548 yz`,
//!   `0.315392 (3z² − 1)`, `1.092548 xz`, `0.546274 (x² − y²)` (the constants are
//!   `√(1/4π)`, `√(3/4π)`, `√(15/4π)`, `√(5/16π)`, `√(15/16π)`);
//! - coefficient `c_lm = (Â_l / π) L_lm` with `L_lm = ∫ L(ω) Y_lm(ω) dω` and the cosine
//!   lobe's `Â_0 = π`, `Â_1 = 2π/3`, `Â_2 = π/4`, so that `Σ c_lm Y_lm(n)` is the
//!   cosine-weighted mean radiance `E(n)/π`, the quantity of the irradiance cube
//!   ([`crate::ibl::irradiance`]); multiply by π for the irradiance `E`.

use glam::{DVec3, Vec3, Vec4};

use crate::cube::CubeMap;
use crate::ibl::texels::{Texel, texels};
use crate::lanes::Vec3x4;

/// The 9 basis functions at the unit direction `d`, in the module's order.
#[inline]
pub fn sh_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The cosine lobe's convolution factors `Â_l / π` per coefficient (1, 2/3, 1/4).
const COSINE: [f64; 9] = [
    1.0,
    2.0 / 3.0,
    2.0 / 3.0,
    2.0 / 3.0,
    0.25,
    0.25,
    0.25,
    0.25,
    0.25,
];

/// The `(l, m)` of each coefficient, for printing.
pub const SH_INDICES: [(u32, i32); 9] = [
    (0, 0),
    (1, -1),
    (1, 0),
    (1, 1),
    (2, -2),
    (2, -1),
    (2, 0),
    (2, 1),
    (2, 2),
];

/// Order-2 SH of the diffuse lighting (see the module documentation for the convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sh9 {
    /// `c_lm` per basis function, RGB.
    pub coefficients: [Vec3; 9],
}

impl Sh9 {
    /// The SH of the map `source` (level 0), by exact summation over its texels.
    pub fn from_cube(source: &CubeMap) -> Self {
        Self::from_texels(&texels(source, 1))
    }

    /// The SH of a list of texels.
    pub fn from_texels(list: &[Texel]) -> Self {
        let mut acc = [DVec3::ZERO; 9];
        for t in list {
            let y = sh_basis(t.dir);
            let l = t.radiance.as_dvec3() * t.solid_angle as f64;
            for (a, &yk) in acc.iter_mut().zip(&y) {
                *a += l * yk as f64;
            }
        }
        Self {
            coefficients: std::array::from_fn(|k| (acc[k] * COSINE[k]).as_vec3()),
        }
    }

    /// The cosine-weighted mean radiance `E(n)/π` the coefficients give at `n`.
    pub fn eval(&self, n: Vec3) -> Vec3 {
        let y = sh_basis(n.normalize());
        self.coefficients
            .iter()
            .zip(&y)
            .fold(Vec3::ZERO, |s, (c, &yk)| s + *c * yk)
    }

    /// [`Sh9::eval`] of four unit directions in SIMD lanes (the directions are used as
    /// given: normalize them first). The basis and the sum in lanes, per colour channel.
    pub fn eval4(&self, n: &Vec3x4) -> Vec3x4 {
        let (x, y, z) = (n.x, n.y, n.z);
        let b = [
            Vec4::splat(0.282_095),
            0.488_603 * y,
            0.488_603 * z,
            0.488_603 * x,
            1.092_548 * x * y,
            1.092_548 * y * z,
            0.315_392 * (3.0 * z * z - Vec4::ONE),
            1.092_548 * x * z,
            0.546_274 * (x * x - y * y),
        ];
        let mut out = Vec3x4::splat(Vec3::ZERO);
        for (c, bk) in self.coefficients.iter().zip(b) {
            out.x += c.x * bk;
            out.y += c.y * bk;
            out.z += c.z * bk;
        }
        out
    }

    /// The coefficients as JSON: the convention in words and `coefficients`, nine `[r, g,
    /// b]` triples in the basis order with their `l` and `m`.
    pub fn to_json(&self) -> String {
        let mut s = String::from("{\n");
        s.push_str("  \"order\": 2,\n");
        s.push_str(
            "  \"basis\": \"real orthonormal SH, (l,m) order 00 1-1 10 11 2-2 2-1 20 21 22, \
             polynomials in the unit world direction (x, y, z), +y up, z the polar axis\",\n",
        );
        s.push_str(
            "  \"value\": \"sum of c_lm Y_lm(n) = E(n)/pi, the cosine-weighted mean radiance \
             (the cosine convolution folded in: c_lm = (A_l/pi) L_lm, A = pi, 2pi/3, pi/4)\",\n",
        );
        s.push_str("  \"coefficients\": [\n");
        for (k, c) in self.coefficients.iter().enumerate() {
            let (l, m) = SH_INDICES[k];
            s.push_str(&format!(
                "    {{ \"l\": {l}, \"m\": {m}, \"rgb\": [{:e}, {:e}, {:e}] }}{}\n",
                c.x,
                c.y,
                c.z,
                if k < 8 { "," } else { "" }
            ));
        }
        s.push_str("  ]\n}\n");
        s
    }

    /// The coefficients as text, one line per coefficient: `l m  r g b`.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for (k, c) in self.coefficients.iter().enumerate() {
            let (l, m) = SH_INDICES[k];
            s.push_str(&format!(
                "l={l} m={m:+}  {:>12.6} {:>12.6} {:>12.6}\n",
                c.x, c.y, c.z
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn eval4_agrees_with_eval() {
        let sh = Sh9 {
            coefficients: std::array::from_fn(|k| {
                Vec3::new(0.3 - 0.05 * k as f32, 0.1 * k as f32, (k as f32).sin())
            }),
        };
        let dirs = [
            Vec3::new(0.3, 0.8, -0.52).normalize(),
            Vec3::X,
            Vec3::new(-0.7, -0.1, 0.7).normalize(),
            Vec3::new(0.0, -1.0, 0.0),
        ];
        let got = sh.eval4(&Vec3x4::from_array(dirs)).to_array();
        for (d, g) in dirs.iter().zip(got) {
            let want = sh.eval(*d);
            assert!((g - want).abs().max_element() < 1e-5, "{d}: {g} vs {want}");
        }
    }

    use super::*;

    #[test]
    fn the_basis_is_orthonormal() {
        // Gram matrix over a fine Fibonacci sphere: identity within the quadrature's error.
        let n = 20_000;
        let mut g = [[0.0f64; 9]; 9];
        for k in 0..n {
            let y = sh_basis(crate::testutil::fib_dir(k, n));
            for (row, &ya) in g.iter_mut().zip(&y) {
                for (v, &yb) in row.iter_mut().zip(&y) {
                    *v += (ya * yb) as f64 * 4.0 * std::f64::consts::PI / n as f64;
                }
            }
        }
        for (a, row) in g.iter().enumerate() {
            for (b, &v) in row.iter().enumerate() {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 2e-3, "{a} {b}: {v}");
            }
        }
    }
}
