//! The equirect <-> cube fast paths: specialized bilinear resampling (one lookup per texel
//! centre) between a panorama and a cube map, the conversions the benchmark times against
//! py360convert. [`CubeMap::from_equirect`], [`Equirect::from_cube`] and the `resample_*`
//! methods live here, above both projections, so neither projection depends on the other.
//!
//! Both are the generic conversion with the direction of every output texel split into
//! per-row and per-column factors, so the trigonometry is done once per row or column:
//! - cube from panorama: on the four side faces the longitude of a texel depends on its
//!   column only, and its latitude is `atan(tc / √(1 + sc²))` with an argument in [−1, 1],
//!   one polynomial per texel; the top and bottom faces take two `atan2` per texel;
//! - panorama from cube: for a texel at colatitude θ and longitude λ every face coordinate
//!   is a product of a row factor (cot θ or tan θ) and a column factor (of sin λ, cos λ), so
//!   a texel costs a multiply, a compare and the bilinear fetch.
//!
//! The results equal [`CubeMap::from_env`] / [`Equirect::from_env`] to within
//! f32 rounding (tested).

use std::f32::consts::{PI, TAU};

use glam::Vec3A;
use rayon::prelude::*;

use crate::cube::{CubeMap, Face};
use crate::equirect::Equirect;
use crate::error::Result;
use crate::math::{atan_unit, atan2};
use crate::progress::{NoProgress, Progress};
use crate::texels::Texels;
use crate::texture::BorderedImage;

impl CubeMap {
    /// A cube map of `size` from a panorama, one bilinear lookup per texel centre, by a
    /// specialized path (trigonometry per row and column, tiled for memory locality; several
    /// times faster than [`CubeMap::from_env`], same values).
    pub fn from_equirect(eq: &Equirect, size: u32) -> Result<Self> {
        cube_from_equirect(eq, size, Texels::F32, &NoProgress)
    }

    /// [`CubeMap::from_equirect`] into a map holding its texels in `texels`: in half floats
    /// each output texel is rounded as it is written (the same values as converting in f32
    /// and then calling [`CubeMap::set_texels`], but for the corners of each face's border
    /// ring, means of three texels already rounded, rounded again: within a unit in the last
    /// place), so the conversion writes half the bytes and never holds the cube in f32.
    pub fn from_equirect_in(eq: &Equirect, size: u32, texels: Texels) -> Result<Self> {
        cube_from_equirect(eq, size, texels, &NoProgress)
    }

    /// Overwrites this map (keeping its size and texel format, dropping its mips) with a resampling of a
    /// panorama, as [`CubeMap::from_equirect`] but into memory already allocated: a renderer
    /// updating a map every frame saves the allocation and its page faults.
    pub fn resample_equirect(&mut self, eq: &Equirect) {
        fill_cube_from_equirect(self, eq, &NoProgress);
    }
}

impl Equirect {
    /// A `width` x `height` panorama from a cube map, one bilinear lookup per texel centre,
    /// by the specialized path (several times faster than [`Equirect::from_env`], same
    /// values).
    pub fn from_cube(cube: &CubeMap, width: u32, height: u32) -> Result<Self> {
        equirect_from_cube(cube, width, height, Texels::F32, &NoProgress)
    }

    /// [`Equirect::from_cube`] into a panorama holding its texels in `texels` (see
    /// [`CubeMap::from_equirect_in`]): the same values as converting in f32 and then calling
    /// [`Equirect::set_texels`], but for an odd width's border rows across the poles, means
    /// of two texels already rounded, rounded again (within a unit in the last place).
    pub fn from_cube_in(cube: &CubeMap, width: u32, height: u32, texels: Texels) -> Result<Self> {
        equirect_from_cube(cube, width, height, texels, &NoProgress)
    }

    /// Overwrites this panorama (keeping its size and texel format, dropping its mips) with a resampling of a
    /// cube map, as [`Equirect::from_cube`] but into memory already allocated.
    pub fn resample_cube(&mut self, cube: &CubeMap) {
        fill_equirect_from_cube(self, cube, &NoProgress);
    }
}

/// A cube map of `size` from a panorama, held in `texels`: one bilinear lookup per texel
/// centre.
pub(crate) fn cube_from_equirect(
    eq: &Equirect,
    size: u32,
    texels: Texels,
    progress: &dyn Progress,
) -> Result<CubeMap> {
    let mut cube = CubeMap::for_overwrite(size, texels)?;
    fill_cube_from_equirect(&mut cube, eq, progress);
    Ok(cube)
}

/// Output tiles are `TILE` x `TILE` texels, walked row by row: the source texels a tile reads
/// then lie in a compact patch, read as short contiguous runs that the hardware prefetcher
/// follows, instead of the scattered cache lines a whole output row's curve through the
/// source touches (which left these loops waiting on memory most of the time).
const TILE: usize = 64;

/// Overwrites level 0 of `cube` (dropping its mips) from a panorama.
fn fill_cube_from_equirect(cube: &mut CubeMap, eq: &Equirect, progress: &dyn Progress) {
    let n = cube.size() as usize;
    let src = eq.base_plane();
    let (w, h) = (src.w as f32, src.h as f32);
    let inv = 1.0 / n as f32;
    progress.start(6 * n as u64 * n as u64);
    let coords: Vec<f32> = (0..n).map(|i| 2.0 * (i as f32 + 0.5) * inv - 1.0).collect();
    for face in Face::ALL {
        let plane = cube.level0_face_mut(face);
        let axis = face.axis();
        if axis.y == 0.0 {
            // Side face: d = h(column) − tc·ŷ with h horizontal, |h| = √(1 + sc²).
            let xs: Vec<f32> = (0..n)
                .map(|i| {
                    let hd = face.direction((i as f32 + 0.5) * inv, 0.5);
                    (0.5 + atan2(hd.x, -hd.z) * (0.5 / PI)) * w
                })
                .collect();
            let ks: Vec<f32> = coords.iter().map(|&a| 1.0 / (1.0 + a * a).sqrt()).collect();
            plane.bands_mut(TILE).for_each_init(
                || (vec![0.0f32; TILE], vec![Vec3A::ZERO; TILE]),
                |(ys, out), mut band| {
                    for i0 in (0..n).step_by(TILE) {
                        let i1 = (i0 + TILE).min(n);
                        let m = i1 - i0;
                        let (ys, ks, xs) = (&mut ys[..m], &ks[i0..i1], &xs[i0..i1]);
                        for r in 0..band.rows() {
                            let b = coords[band.j0 + r];
                            // Indexed over pre-sliced buffers: LLVM vectorizes this (8 lanes).
                            for i in 0..m {
                                ys[i] = (0.5 + atan_unit(b * ks[i]) * (1.0 / PI)) * h;
                            }
                            src.bilinear_run(xs, ys, &mut out[..m]);
                            band.stream(r, i0, &out[..m]);
                        }
                    }
                    progress.advance((band.rows() * n) as u64);
                },
            );
        } else {
            // Top (+Y: d = (sc, 1, tc)) or bottom (−Y: d = (sc, −1, −tc)).
            let sy = axis.y;
            plane.bands_mut(TILE).for_each_init(
                || {
                    (
                        vec![0.0f32; TILE],
                        vec![0.0f32; TILE],
                        vec![Vec3A::ZERO; TILE],
                    )
                },
                |(xs, ys, out), mut band| {
                    for i0 in (0..n).step_by(TILE) {
                        let i1 = (i0 + TILE).min(n);
                        let m = i1 - i0;
                        let (xs, ys, cols) = (&mut xs[..m], &mut ys[..m], &coords[i0..i1]);
                        for r in 0..band.rows() {
                            let z = sy * coords[band.j0 + r];
                            for i in 0..m {
                                let a = cols[i];
                                let rho = (a * a + z * z).sqrt();
                                xs[i] = (0.5 + atan2(a, -z) * (0.5 / PI)) * w;
                                ys[i] = atan2(rho, sy) * (h / PI);
                            }
                            src.bilinear_run(xs, ys, &mut out[..m]);
                            band.stream(r, i0, &out[..m]);
                        }
                    }
                    progress.advance((band.rows() * n) as u64);
                },
            );
        }
    }
    cube.finish_level0();
}

/// A `width` x `height` panorama from a cube map, held in `texels`: one bilinear lookup per
/// texel centre.
pub(crate) fn equirect_from_cube(
    cube: &CubeMap,
    width: u32,
    height: u32,
    texels: Texels,
    progress: &dyn Progress,
) -> Result<Equirect> {
    let mut eq = Equirect::for_overwrite(width, height, texels)?;
    fill_equirect_from_cube(&mut eq, cube, progress);
    Ok(eq)
}

/// Overwrites level 0 of `eq` (dropping its mips) from a cube map.
fn fill_equirect_from_cube(eq: &mut Equirect, cube: &CubeMap, progress: &dyn Progress) {
    let (width, height) = (eq.width(), eq.height());
    let n = cube.size() as f32;
    let faces: [&BorderedImage; 6] = std::array::from_fn(|k| cube.level0_face(Face::from_index(k)));
    progress.start(width as u64 * height as u64);
    // Per column (longitude λ, d = (sin θ sin λ, cos θ, −sin θ cos λ)): the side face, its
    // s, the factor k = 1/max(|sin λ|, |cos λ|) with y/|ma| = cot θ · k, and sin λ, cos λ.
    struct Col {
        face: usize,
        s: f32,
        k: f32,
        sl: f32,
        cl: f32,
    }
    let cols: Vec<Col> = (0..width)
        .map(|i| {
            let (sl, cl) = (((i as f32 + 0.5) / width as f32 - 0.5) * TAU).sin_cos();
            let (ax, az) = (sl.abs(), cl.abs());
            // z = −sin θ cos λ: the +Z face is where cos λ < 0. Ties pick z over x.
            let (face, s, m) = if az >= ax {
                if cl < 0.0 {
                    (Face::PosZ, sl / az, az)
                } else {
                    (Face::NegZ, -sl / az, az)
                }
            } else if sl > 0.0 {
                (Face::PosX, cl / ax, ax)
            } else {
                (Face::NegX, -cl / ax, ax)
            };
            Col {
                face: face.index(),
                s: (s * 0.5 + 0.5) * n,
                k: 1.0 / m,
                sl,
                cl,
            }
        })
        .collect();
    let h = height as f32;
    let (py, ny) = (faces[Face::PosY.index()], faces[Face::NegY.index()]);
    // Per row: cot θ (side faces: y/|ma| = cot θ · k), |tan θ| (±Y: x/|y| = |tan θ| sin λ,
    // z/|y| = ∓|tan θ| cos λ) and whether the row is in the upper hemisphere.
    let rows: Vec<(f32, f32, bool)> = (0..height)
        .map(|j| {
            let (st, ct) = (((j as f32 + 0.5) / h) * PI).sin_cos();
            (ct / st, st / ct.abs(), ct > 0.0)
        })
        .collect();
    let wu = width as usize;
    eq.base_plane_mut().bands_mut(TILE).for_each_init(
        || vec![Vec3A::ZERO; TILE],
        |out, mut band| {
            for i0 in (0..wu).step_by(TILE) {
                let i1 = (i0 + TILE).min(wu);
                let cols = &cols[i0..i1];
                for r in 0..band.rows() {
                    let (cot, tan_abs, top) = rows[band.j0 + r];
                    for (t, c) in out.iter_mut().zip(cols) {
                        let q = cot * c.k;
                        *t = if q.abs() <= 1.0 {
                            faces[c.face].bilinear(c.s, (0.5 - 0.5 * q) * n)
                        } else {
                            let s = (0.5 + 0.5 * tan_abs * c.sl) * n;
                            if top {
                                py.bilinear(s, (0.5 - 0.5 * tan_abs * c.cl) * n)
                            } else {
                                ny.bilinear(s, (0.5 + 0.5 * tan_abs * c.cl) * n)
                            }
                        };
                    }
                    band.stream(r, i0, &out[..i1 - i0]);
                }
            }
            progress.advance((band.rows() * wu) as u64);
        },
    );
    eq.finish_level0();
}

#[cfg(test)]
mod tests {
    use crate::metrics::fibonacci_direction;
    use crate::procedural::BenchChecker;
    use crate::{ConvertOptions, CubeMap, Environment, Equirect, Face, Texels};

    #[test]
    fn specialized_paths_equal_the_generic_conversion() {
        let eq = Equirect::from_fn(512, 256, |d| BenchChecker.sample(d)).unwrap();
        let generic = CubeMap::from_env_with(&eq, 100, &ConvertOptions::bilinear()).unwrap();
        let fast = CubeMap::from_equirect(&eq, 100).unwrap();
        let mut worst = 0.0f32;
        for face in Face::ALL {
            let (a, b) = (generic.face_image(face), fast.face_image(face));
            for (x, y) in a.as_raw().iter().zip(b.as_raw()) {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(worst < 1e-3, "cube: max difference {worst}");
        let generic =
            Equirect::from_env_with(&fast, 400, 200, &ConvertOptions::bilinear()).unwrap();
        let quick = Equirect::from_cube(&fast, 400, 200).unwrap();
        let (a, b) = (generic.to_image(), quick.to_image());
        let worst = a
            .as_raw()
            .iter()
            .zip(b.as_raw())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "equirect: max difference {worst}");
    }

    #[test]
    fn half_float_outputs_are_the_f32_outputs_rounded() {
        // Values from 0 to 37: several binades of half floats.
        let eq = Equirect::from_fn(512, 256, |d| {
            BenchChecker.sample(d) * (1.0 + 36.0 * d.y * d.y)
        })
        .unwrap();
        let exact = CubeMap::from_equirect(&eq, 100).unwrap();
        let mut rounded = exact.clone();
        rounded.set_texels(Texels::F16);
        let half = CubeMap::from_equirect_in(&eq, 100, Texels::F16).unwrap();
        assert_eq!(half.texels(), Texels::F16);
        // Every texel as the f32 conversion's rounded once, bit for bit.
        for face in Face::ALL {
            let (a, b) = (half.face_image(face), rounded.face_image(face));
            assert!(
                a.as_raw()
                    .iter()
                    .zip(b.as_raw())
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            );
        }
        // Lookups everywhere, across edges and corners: the edge rings copy rounded texels;
        // a corner of a ring is the mean of three, here of rounded texels rounded again (set
        // on f32 texels, a mean of exact ones rounded once): within a unit in the last place.
        let close = |a: glam::Vec3, b: glam::Vec3| {
            (0..3).all(|c| (a[c] - b[c]).abs() <= b[c].abs() / 1024.0 + 1e-7)
        };
        let mut same = 0;
        for k in 0..20_000 {
            let d = fibonacci_direction(k, 20_000);
            let (a, b) = (half.sample(d), rounded.sample(d));
            assert!(close(a, b), "at {d}: {a} against {b}");
            same += usize::from(a.to_array() == b.to_array());
        }
        assert!(same > 19_500, "{same} of 20000 lookups equal");
        // An odd width: the rows across the poles are means of two texels, rounded again.
        let mut rounded = Equirect::from_cube(&exact, 401, 201).unwrap();
        rounded.set_texels(Texels::F16);
        let back = Equirect::from_cube_in(&exact, 401, 201, Texels::F16).unwrap();
        for k in 0..20_000 {
            let d = fibonacci_direction(k, 20_000);
            let (a, b) = (back.sample(d), rounded.sample(d));
            assert!(close(a, b), "at {d}: {a} against {b}");
        }
        // The panorama from each cube, f32 and half: its ring only copies texels (wrapping
        // and across the poles of an even width), so every lookup is bit for bit.
        for src in [&exact, &half] {
            let mut rounded = Equirect::from_cube(src, 400, 200).unwrap();
            rounded.set_texels(Texels::F16);
            let back = Equirect::from_cube_in(src, 400, 200, Texels::F16).unwrap();
            assert_eq!(back.texels(), Texels::F16);
            for k in 0..20_000 {
                let d = fibonacci_direction(k, 20_000);
                assert_eq!(
                    back.sample(d).to_array(),
                    rounded.sample(d).to_array(),
                    "at {d}"
                );
            }
        }
    }
}
