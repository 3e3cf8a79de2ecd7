//! Equirectangular (latitude-longitude) panoramas in this project's convention.
//!
//! `docs/conventions.md`: direction (x, y, z) -> `u = 1/2 + atan2(x, −z)/(2π)`, `v = acos(y/|d|)/π`,
//! `v` down the image (row 0 is the zenith, the last row the nadir). The middle of the
//! panorama looks straight ahead of the default camera (−z), +x is a quarter to the right of
//! it, and the left and right edges meet behind (+z). Texel `(i, j)` of a W x H image has its
//! centre at `u = (i + 0.5)/W`, `v = (j + 0.5)/H`.
//!
//! This is three.js's and Poly Haven's picture turned so that its centre faces −z; OpenEXR's
//! `LatLongMap` differs (centre +z, and pixel centres on the edges): a map in that
//! convention is a [`crate::ExrLatLong`], sampled by OpenEXR's own formulas.
//!
//! Lookups wrap horizontally and, above the first (below the last) row, continue across
//! the pole half a turn round, so bilinear filtering has no seam at the ±π meridian and no
//! discontinuity at the poles.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3, Vec3A, Vec4};
use image::Rgb32FImage;

use crate::environment::{Environment, footprint_of};
use crate::error::{EnvMapError, Result};
use crate::image_map::{ImageMap, ImageProjection};
use crate::lanes::Vec3x4;
use crate::math::{atan2, atan2_lanes};
use crate::progress::NoProgress;
use crate::resample::{ConvertOptions, Sampling, fill_plane};
use crate::texels::Texels;
use crate::texture::{Border, BorderedImage, Mips, check_map_size};

/// `(u, v)` in `[0, 1]²` of a direction (need not be unit length).
#[inline]
pub fn equirect_uv(dir: Vec3) -> (f32, f32) {
    let h = (dir.x * dir.x + dir.z * dir.z).sqrt();
    // acos(y/|d|) = atan2(sqrt(x² + z²), y), which needs no normalization and stays
    // accurate at the poles where acos loses precision.
    (
        0.5 + atan2(dir.x, -dir.z) * (0.5 / PI),
        atan2(h, dir.y) * (1.0 / PI),
    )
}

/// The unit direction at `(u, v)`: `lon = 2π(u − 1/2)`, `θ = πv` from +y,
/// `d = (sin θ sin lon, cos θ, −sin θ cos lon)`.
#[inline]
pub fn equirect_direction(u: f32, v: f32) -> Vec3 {
    let (sl, cl) = ((u - 0.5) * TAU).sin_cos();
    let (st, ct) = (v * PI).sin_cos();
    Vec3::new(st * sl, ct, -st * cl)
}

/// The equirectangular projection (this module's formulas), as an [`ImageProjection`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LatLong;

/// An equirectangular panorama, W x H (any size; 2:1 is usual), with an optional mip chain.
pub type Equirect = ImageMap<LatLong>;

impl ImageProjection for LatLong {
    #[inline]
    fn uv(&self, dir: Vec3) -> (f32, f32) {
        equirect_uv(dir)
    }

    #[inline]
    fn direction(&self, u: f32, v: f32) -> Vec3 {
        equirect_direction(u, v)
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, w: f32, hh: f32) -> Vec2 {
        // u = 1/2 + atan2(x, −z)/2π:  du = (x dz − z dx) / (2π (x² + z²))
        // v = atan2(h, y)/π, h = √(x² + z²):  dv = (y dh − h dy) / (π (h² + y²)),
        // dh = (x dx + z dz)/h. Both are homogeneous of degree 0, so d need not be unit.
        //
        // The u extent is weighted by sin θ = h/|d|: the footprint is measured in texels of
        // the equator, i.e. by its angle. Near the poles a footprint spans many (tiny) u
        // texels, and GL's max(|∂u|, |∂v|) rule would pick a level that blurs the v
        // direction, where texels are as large as anywhere, for the sake of u, where
        // neighbouring texels are nearly the same direction anyway.
        let (x, y, z) = (dir.x, dir.y, dir.z);
        let h2 = (x * x + z * z).max(1e-30);
        let h = h2.sqrt();
        let r2 = h2 + y * y;
        let sin_theta = h / r2.sqrt();
        let jac = |d: Vec3| {
            let du = (x * d.z - z * d.x) / (TAU * h2);
            let dh = (x * d.x + z * d.z) / h;
            let dv = (y * dh - h * d.y) / (PI * r2);
            Vec2::new(du * w * sin_theta, dv * hh)
        };
        footprint_of(jac(ddx), jac(ddy))
    }

    #[inline]
    fn uv4(&self, d: &Vec3x4) -> Option<(Vec4, Vec4)> {
        // `equirect_uv` in SIMD lanes: the same operations, so the same values.
        let h = (d.x * d.x + d.z * d.z).sqrt();
        Some((
            Vec4::splat(0.5) + atan2_lanes(d.x, -d.z) * (0.5 / PI),
            atan2_lanes(h, d.y) * (1.0 / PI),
        ))
    }

    #[inline]
    fn footprint4(
        &self,
        d: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        w: f32,
        hh: f32,
    ) -> Option<(Vec4, Vec4)> {
        // `footprint` in SIMD lanes: the same operations, so the same values.
        let (x, y, z) = (d.x, d.y, d.z);
        let h2 = (x * x + z * z).max(Vec4::splat(1e-30));
        let h = h2.sqrt();
        let r2 = h2 + y * y;
        let sin_theta = h / r2.sqrt();
        let side = |dd: &Vec3x4| {
            let du = (x * dd.z - z * dd.x) / (TAU * h2);
            let dh = (x * dd.x + z * dd.z) / h;
            let dv = (y * dh - h * dd.y) / (PI * r2);
            let (ju, jv) = (du * w * sin_theta, dv * hh);
            ju * ju + jv * jv
        };
        Some((side(ddx), side(ddy)))
    }
}

impl Equirect {
    /// From an image in this project's convention (row 0 = zenith, centre = −z).
    pub fn from_image(img: &Rgb32FImage) -> Result<Self> {
        if img.width() == 0 || img.height() == 0 {
            return Err(EnvMapError::InvalidArgument(
                "empty equirectangular image".into(),
            ));
        }
        Ok(Self::with_level0(BorderedImage::from_image(
            img,
            Border::Equirect,
        )))
    }

    fn with_level0(plane: BorderedImage) -> Self {
        Self::from_mips(Mips::new(plane, Border::Equirect), LatLong)
    }

    /// A black panorama.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        Self::with_plane(width, height, BorderedImage::new)
    }

    /// A panorama holding its texels in `texels`, whose level 0, borders included, the
    /// caller overwrites entirely: its texels are left unspecified (see
    /// [`BorderedImage::for_overwrite`]).
    pub(crate) fn for_overwrite(width: u32, height: u32, texels: Texels) -> Result<Self> {
        Self::with_plane(width, height, |w, h| {
            BorderedImage::for_overwrite(w, h, texels)
        })
    }

    fn with_plane(
        width: u32,
        height: u32,
        make: impl FnOnce(usize, usize) -> BorderedImage,
    ) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(EnvMapError::InvalidArgument(
                "an equirectangular image must be at least 1x1".into(),
            ));
        }
        check_map_size("an equirectangular map", width, height, 1)?;
        Ok(Self::with_level0(make(width as usize, height as usize)))
    }

    /// Builds a panorama by calling `f` with the unit direction through every texel centre.
    pub fn from_fn(width: u32, height: u32, f: impl Fn(Vec3) -> Vec3 + Sync) -> Result<Self> {
        let mut e = Self::new(width, height)?;
        let (w, h) = (width as f32, height as f32);
        let plane = e.base_plane_mut();
        plane.fill(
            |i, j| {
                Vec3A::from(f(equirect_direction(
                    (i as f32 + 0.5) / w,
                    (j as f32 + 0.5) / h,
                )))
            },
            &NoProgress,
        );
        e.finish_level0();
        Ok(e)
    }

    /// Resamples any environment onto a `width` x `height` panorama (one bilinear lookup per
    /// texel centre). See [`crate::convert()`] for area filtering.
    pub fn from_env(env: &dyn Environment, width: u32, height: u32) -> Result<Self> {
        Self::from_env_with(env, width, height, &ConvertOptions::bilinear())
    }

    /// Resamples any environment with the given options.
    ///
    /// The per-texel direction uses per-column and per-row sines and cosines computed once
    /// (no trigonometry per texel).
    pub fn from_env_with(
        env: &dyn Environment,
        width: u32,
        height: u32,
        opts: &ConvertOptions<'_>,
    ) -> Result<Self> {
        let mut e = Self::new(width, height)?;
        let (w, h) = (width as f32, height as f32);
        opts.progress.start(width as u64 * height as u64);
        let cols: Vec<(f32, f32)> = (0..width)
            .map(|i| ((((i as f32 + 0.5) / w) - 0.5) * TAU).sin_cos())
            .collect();
        let rows: Vec<(f32, f32)> = (0..height)
            .map(|j| (((j as f32 + 0.5) / h) * PI).sin_cos())
            .collect();
        let plane = e.base_plane_mut();
        if opts.sampling == Sampling::Bilinear {
            // The hot path of panorama output: directions from the tables.
            plane.fill(
                |i, j| {
                    let (sl, cl) = cols[i];
                    let (st, ct) = rows[j];
                    Vec3A::from(env.sample(Vec3::new(st * sl, ct, -st * cl)))
                },
                opts.progress,
            );
        } else {
            fill_plane(plane, env, |x, y| equirect_direction(x / w, y / h), opts);
        }
        e.finish_level0();
        Ok(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn centre_faces_minus_z_and_x_is_to_the_right() {
        let (u, v) = equirect_uv(Vec3::new(0.0, 0.0, -1.0));
        assert!((u - 0.5).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
        let (u, v) = equirect_uv(Vec3::new(1.0, 0.0, 0.0));
        assert!((u - 0.75).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
        let (u, _) = equirect_uv(Vec3::new(-1.0, 0.0, 0.0));
        assert!((u - 0.25).abs() < 1e-6);
        // Behind (+z) is the seam: u = 0 or 1.
        let (u, _) = equirect_uv(Vec3::new(1e-4, 0.0, 1.0));
        assert!(u > 0.999);
        // Zenith at the top row, nadir at the bottom.
        assert!(equirect_uv(Vec3::new(0.0, 2.0, 0.0)).1.abs() < 1e-6);
        assert!((equirect_uv(Vec3::new(0.0, -1.0, 0.0)).1 - 1.0).abs() < 1e-6);
    }

    #[test]
    fn direction_texel_direction_round_trips() {
        let e = Equirect::new(256, 128).unwrap();
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let d = fibonacci_direction(k, 5000);
            let (x, y) = e.direction_to_texel(d * 2.5);
            worst = worst.max((e.texel_direction(x, y) - d).length());
        }
        assert!(worst < 2e-6, "max error {worst}");
    }

    #[test]
    fn sampling_is_continuous_across_the_seam_and_the_poles() {
        // A smooth function of direction: samples just either side of the +z seam and of
        // each pole agree to within what its gradient allows over that distance.
        let e = Equirect::from_fn(128, 64, |d| Vec3::splat(0.5) + 0.5 * d).unwrap();
        for (a, b) in [
            (Vec3::new(1e-3, 0.2, 1.0), Vec3::new(-1e-3, 0.2, 1.0)),
            (Vec3::new(1e-3, 1.0, 0.0), Vec3::new(-1e-3, 1.0, 0.0)),
            (Vec3::new(0.0, -1.0, 1e-3), Vec3::new(0.0, -1.0, -1e-3)),
        ] {
            let d = (e.sample(a) - e.sample(b)).abs().max_element();
            assert!(d < 0.02, "jump {d} between {a} and {b}");
        }
    }

    #[test]
    fn lod_is_zero_for_a_one_texel_step_at_the_equator() {
        let e = Equirect::new(1024, 512).unwrap();
        let step = TAU / 1024.0;
        let d = Vec3::new(0.0, 0.0, -1.0);
        let lod = e.lod(d, Vec3::new(step, 0.0, 0.0), Vec3::new(0.0, step, 0.0));
        assert!(lod.abs() < 1e-3, "lod {lod}");
        // Against a finite difference elsewhere.
        let d = Vec3::new(0.4, 0.5, -0.3);
        let dd = Vec3::new(-1e-3, 5e-4, 2e-3);
        let (x0, y0) = e.direction_to_texel(d);
        let (x1, y1) = e.direction_to_texel(d + dd);
        let sin_theta = Vec2::new(d.x, d.z).length() / d.length();
        let fd = Vec2::new((x1 - x0) * sin_theta, y1 - y0).length().log2();
        let an = e.lod(d, dd, Vec3::ZERO);
        assert!((fd - an).abs() < 1e-2, "fd {fd} analytic {an}");
        // Near a pole a step along the parallel is small in angle, so the level stays low.
        let d = Vec3::new(0.05, 1.0, 0.0);
        let dd = Vec3::new(0.0, 0.0, 2.0 * std::f32::consts::PI / 1024.0);
        let lod = e.lod(d, dd, Vec3::ZERO);
        assert!(lod.abs() < 0.1, "near-pole lod {lod}");
    }
}
