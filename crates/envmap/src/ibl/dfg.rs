//! The split-sum DFG table: the environment BRDF's scale and bias over (N·V, roughness).
//!
//! With Schlick's Fresnel `F = F0 + (1 − F0) (1 − v·h)⁵`, the specular reflectance of the
//! GGX BRDF under a white environment splits into `F0 · A + B` (Karis 2013, "Real Shading in
//! Unreal Engine 4", eq. 8):
//! `A = ∫ (1 − (1 − v·h)⁵) f₁ (n·l) dl`, `B = ∫ (1 − v·h)⁵ f₁ (n·l) dl`, with `f₁ = D V`
//! the BRDF at `F = 1`, `D` the GGX NDF and `V` the height-correlated Smith visibility of
//! glTF 2.0 Appendix B (what Filament and the Khronos sampler tabulate; Karis used the
//! separable Schlick-GGX G). `A + B` is the single-scattering directional albedo `E(μ)`,
//! from which the multiple-scattering compensation `1 + F0 (1/E − 1)` follows
//! (Fdez-Agüera 2019, "A Multiple-Scattering Microfacet Model for Real-Time Image-based
//! Lighting"; Filament's `energyCompensation`), see [`energy_compensation`].
//!
//! Layout: a `size` x `size` table, column `i` at `N·V = (i + 0.5)/size`, row `j` (from the
//! top of the image file, the first row in memory) at perceptual roughness
//! `(j + 0.5)/size`, `α = roughness²`; red = A, green = B, blue = 0. Looked up as the glTF
//! Sample Viewer does: `texture(lut, vec2(NdotV, roughness)).rg`.

use glam::Vec3;
use rayon::prelude::*;

use crate::error::{EnvMapError, Result};
use crate::ibl::ggx::{hammersley, sample_ggx_half, v_smith_correlated};

/// The default table edge (the Khronos sampler's and Filament's 128).
pub const DEFAULT_DFG_SIZE: u32 = 128;
/// The default samples per table entry: at 1024 the entries are off by up to 8e-3 from a
/// 64 x 64-point Gauss–Legendre integration, at 4096 by
/// 2.9e-3 (the worst, at grazing N·V; `tests/ibl_dfg.rs`).
pub const DEFAULT_DFG_SAMPLES: u32 = 4096;

/// `(A, B)` at `N·V = nov` and perceptual roughness `roughness`, by importance sampling
/// the GGX NDF at `samples` Hammersley points (Karis 2013, `IntegrateBRDF`): each sample
/// of `h` contributes `f₁ (n·l) / pdf(l) = 4 V (n·l)(v·h) / (n·h)`.
pub fn integrate(nov: f32, roughness: f32, samples: u32) -> (f32, f32) {
    let nov = nov.clamp(1e-4, 1.0) as f64;
    let alpha = (roughness * roughness).max(1e-4);
    let v = glam::DVec3::new((1.0 - nov * nov).max(0.0).sqrt(), 0.0, nov);
    let (mut a, mut b) = (0.0f64, 0.0f64);
    for i in 0..samples {
        let (u1, u2) = hammersley(i, samples);
        let h = sample_ggx_half(u1, u2, alpha).as_dvec3();
        let voh = v.dot(h);
        let l = 2.0 * voh * h - v;
        let (nol, noh) = (l.z, h.z);
        if nol <= 0.0 || voh <= 0.0 || noh <= 0.0 {
            continue;
        }
        let w = 4.0 * v_smith_correlated(nov, nol, alpha as f64) * nol * voh / noh;
        let fc = (1.0 - voh).powi(5);
        a += (1.0 - fc) * w;
        b += fc * w;
    }
    let n = samples.max(1) as f64;
    ((a / n) as f32, (b / n) as f32)
}

/// The DFG table (see the module documentation for its layout).
#[derive(Clone, Debug, PartialEq)]
pub struct DfgTable {
    size: u32,
    /// `(A, B)` row-major, row = roughness.
    values: Vec<(f32, f32)>,
}

impl DfgTable {
    /// Integrates every entry of a `size` x `size` table with `samples` samples each.
    pub fn new(size: u32, samples: u32) -> Result<Self> {
        if size == 0 || size > 4096 || samples == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "a DFG table of {size}x{size} with {samples} samples: the size must be 1 to \
                 4096 and the samples at least 1"
            )));
        }
        let inv = 1.0 / size as f32;
        let values = (0..size * size)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % size, k / size);
                integrate((i as f32 + 0.5) * inv, (j as f32 + 0.5) * inv, samples)
            })
            .collect();
        Ok(Self { size, values })
    }

    /// [`DfgTable::new`], made once per process for each size and sample count (the table
    /// depends on nothing else), cloned from then on.
    pub fn shared(size: u32, samples: u32) -> Result<Self> {
        static MADE: std::sync::Mutex<Vec<DfgTable>> = std::sync::Mutex::new(Vec::new());
        static SAMPLES: std::sync::Mutex<Vec<u32>> = std::sync::Mutex::new(Vec::new());
        let mut made = MADE.lock().unwrap_or_else(|p| p.into_inner());
        let mut counts = SAMPLES.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(k) = (0..made.len()).find(|&k| made[k].size == size && counts[k] == samples) {
            return Ok(made[k].clone());
        }
        let table = Self::new(size, samples)?;
        made.push(table.clone());
        counts.push(samples);
        Ok(table)
    }

    /// A table from its entries, row-major (row = roughness), as [`DfgTable::get`] reads
    /// them.
    pub fn from_values(size: u32, values: Vec<(f32, f32)>) -> Result<Self> {
        if size == 0 || values.len() != (size as usize).pow(2) {
            return Err(EnvMapError::InvalidArgument(format!(
                "a DFG table of {size}x{size} needs {} entries, not {}",
                (size as usize).pow(2),
                values.len()
            )));
        }
        Ok(Self { size, values })
    }

    /// The table's edge.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// Entry `(i, j)`: column `i` (N·V), row `j` (roughness).
    pub fn get(&self, i: u32, j: u32) -> (f32, f32) {
        self.values[(j * self.size + i) as usize]
    }

    /// The table at one roughness, interpolated between its two rows as
    /// [`DfgTable::lookup`] does: a material of uniform roughness then looks `N·V` up with
    /// [`DfgRow::lookup`], one linear interpolation instead of a bilinear one per pixel.
    pub fn row(&self, roughness: f32) -> DfgRow {
        let n = self.size as f32;
        let y = (roughness.clamp(0.0, 1.0) * n - 0.5).clamp(0.0, n - 1.0);
        let j0 = y as u32;
        let j1 = (j0 + 1).min(self.size - 1);
        let fy = y - j0 as f32;
        DfgRow {
            values: (0..self.size)
                .map(|i| {
                    let (a, b) = (self.get(i, j0), self.get(i, j1));
                    (a.0 + (b.0 - a.0) * fy, a.1 + (b.1 - a.1) * fy)
                })
                .collect(),
        }
    }

    /// Bilinear lookup at `(N·V, roughness)` in [0, 1]² with clamped edges (a GPU's
    /// `texture` with `CLAMP_TO_EDGE`).
    pub fn lookup(&self, nov: f32, roughness: f32) -> (f32, f32) {
        let n = self.size as f32;
        let x = (nov.clamp(0.0, 1.0) * n - 0.5).clamp(0.0, n - 1.0);
        let y = (roughness.clamp(0.0, 1.0) * n - 0.5).clamp(0.0, n - 1.0);
        let (i0, j0) = (x as u32, y as u32);
        let (i1, j1) = ((i0 + 1).min(self.size - 1), (j0 + 1).min(self.size - 1));
        let (fx, fy) = (x - i0 as f32, y - j0 as f32);
        let mix =
            |a: (f32, f32), b: (f32, f32), t: f32| (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        mix(
            mix(self.get(i0, j0), self.get(i1, j0), fx),
            mix(self.get(i0, j1), self.get(i1, j1), fx),
            fy,
        )
    }

    /// The table as an image: red = A, green = B, blue = 0 (row 0 = roughness near 0).
    pub fn to_image(&self) -> image::Rgb32FImage {
        image::Rgb32FImage::from_fn(self.size, self.size, |i, j| {
            let (a, b) = self.get(i, j);
            image::Rgb([a, b, 0.0])
        })
    }
}

/// One roughness of a [`DfgTable`] ([`DfgTable::row`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DfgRow {
    values: Vec<(f32, f32)>,
}

impl DfgRow {
    /// Linear lookup at `N·V` in [0, 1] with clamped ends, the same as
    /// [`DfgTable::lookup`] at this row's roughness up to rounding.
    #[inline]
    pub fn lookup(&self, nov: f32) -> (f32, f32) {
        let size = self.values.len();
        let n = size as f32;
        let x = (nov.clamp(0.0, 1.0) * n - 0.5).clamp(0.0, n - 1.0);
        let i0 = x as usize;
        let i1 = (i0 + 1).min(size - 1);
        let fx = x - i0 as f32;
        let (a, b) = (self.values[i0], self.values[i1]);
        (a.0 + (b.0 - a.0) * fx, a.1 + (b.1 - a.1) * fx)
    }

    /// [`DfgRow::lookup`] of four lanes (a quad's pixels): the same operations in lanes, so
    /// the same values; `(A, B)` per lane.
    #[inline(always)]
    pub fn lookup4(&self, nov: glam::Vec4) -> (glam::Vec4, glam::Vec4) {
        use glam::Vec4;
        let size = self.values.len();
        let n = size as f32;
        let x = (nov.clamp(Vec4::ZERO, Vec4::ONE) * n - Vec4::splat(0.5))
            .clamp(Vec4::ZERO, Vec4::splat(n - 1.0));
        let i0 = x.to_array().map(|x| x as usize);
        let fx = x - Vec4::from_array(i0.map(|i| i as f32));
        let i1 = i0.map(|i| (i + 1).min(size - 1));
        let (lo, hi) = (i0.map(|i| self.values[i]), i1.map(|i| self.values[i]));
        let (a0, b0) = (
            Vec4::from_array(lo.map(|v| v.0)),
            Vec4::from_array(lo.map(|v| v.1)),
        );
        let (a1, b1) = (
            Vec4::from_array(hi.map(|v| v.0)),
            Vec4::from_array(hi.map(|v| v.1)),
        );
        (a0 + (a1 - a0) * fx, b0 + (b1 - b0) * fx)
    }
}

/// The multiple-scattering energy compensation of Fdez-Agüera 2019 as Filament applies it:
/// the single-scattering specular `F0·A + B` times `1 + F0 (1/(A + B) − 1)`.
pub fn energy_compensation(f0: Vec3, a: f32, b: f32) -> Vec3 {
    let e = (a + b).max(1e-4);
    Vec3::ONE + f0 * (1.0 / e - 1.0)
}

/// [`energy_compensation`] of four lanes (a quad's pixels), the same operations in the same
/// order, so the same values.
#[inline(always)]
pub fn energy_compensation4(
    f0: crate::lanes::Vec3x4,
    a: glam::Vec4,
    b: glam::Vec4,
) -> crate::lanes::Vec3x4 {
    let k = glam::Vec4::ONE / (a + b).max(glam::Vec4::splat(1e-4)) - glam::Vec4::ONE;
    crate::lanes::Vec3x4::splat(Vec3::ONE) + f0.scale(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_compensation_in_lanes_equals_the_scalar_bit_for_bit() {
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32
        };
        for _ in 0..1000 {
            let f0: [Vec3; 4] = std::array::from_fn(|_| Vec3::new(next(), next(), next()));
            // A + B down to 0, where the floor of 1e-4 applies.
            let a = glam::Vec4::from_array(std::array::from_fn(|_| next() * next()));
            let b = glam::Vec4::from_array(std::array::from_fn(|_| next() * next() * 0.1));
            let lanes = energy_compensation4(crate::lanes::Vec3x4::from_array(f0), a, b).to_array();
            for i in 0..4 {
                let scalar = energy_compensation(f0[i], a.to_array()[i], b.to_array()[i]);
                assert_eq!(
                    lanes[i].to_array().map(f32::to_bits),
                    scalar.to_array().map(f32::to_bits)
                );
            }
        }
        let zero = glam::Vec4::ZERO;
        let at_zero = energy_compensation4(crate::lanes::Vec3x4::splat(Vec3::ONE), zero, zero);
        assert_eq!(
            at_zero.to_array()[0],
            energy_compensation(Vec3::ONE, 0.0, 0.0)
        );
    }

    #[test]
    fn a_row_looks_up_as_the_table() {
        let t = DfgTable::from_values(
            8,
            (0..64)
                .map(|k| ((k as f32 * 0.37).sin().abs(), (k as f32 * 0.11).cos().abs()))
                .collect(),
        )
        .unwrap();
        for r in [0.0f32, 0.3, 0.55, 1.0] {
            let row = t.row(r);
            for k in 0..=40 {
                let nov = k as f32 / 40.0;
                let (a, b) = (t.lookup(nov, r), row.lookup(nov));
                assert!(
                    (a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5,
                    "{r} {nov}"
                );
            }
        }
    }
}
