//! OpenEXR's environment-map conventions as maps sampled through their own formulas, so a
//! map in that convention is read once, at its own pixels, and never resampled into ours
//! first.
//!
//! OpenEXR's conventions (`ImfEnvmap.h` / `ImfEnvmap.cpp`; `data/README.md` §3) are
//! right-handed with +y up, like ours, but lay pixels out differently:
//! - **latlong** (`envmap` = 0): `lon = atan2(x, z)`, `lat = asin(y/|d|)`,
//!   `px = (lon/(−2π) + 1/2)(W − 1)`, `py = (lat/(−π) + 1/2)(H − 1)`: the image centre faces
//!   +z (ours faces −z), and the pixel *centres* of the outer columns and rows lie on the
//!   ±π meridian and at the poles (ours sit half a texel inside).
//! - **cube** (`envmap` = 1): an N x 6N image, faces stacked +X −X +Y −Y +Z −Z, face-local
//!   column c and row r with `c' = c/(N − 1)`, `r' = r/(N − 1)` giving
//!   +X (1, 1−2r', 2c'−1), −X (−1, 1−2r', 1−2c'), +Y (2c'−1, 1, 1−2r'),
//!   −Y (2c'−1, −1, 2r'−1), +Z (1−2c', 1−2r', 1), −Z (2c'−1, 1−2r', −1).
//!   As the data README verified, that is a GL cube map of the z-mirrored world with the
//!   ±Z faces swapped; pixel centres again lie on the cube's edges.
//!
//! [`ExrLatLong`] is an [`ImageMap`] whose projection is OpenEXR's formula; [`ExrCube`] is
//! a [`CubeMap`] of the z-mirrored world whose lookups are pulled in by `(N − 1)/N` about
//! each face centre, which moves the GL texel grid (centres at `(i + ½)/N`) onto OpenEXR's
//! (centres at `c/(N − 1)`). Both keep every lookup of the other maps: bilinear, mips
//! (box-filtered, so a level's texel `k` covers level 0's `2k` and `2k + 1` in either grid),
//! trilinear and the level of detail.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};
use image::Rgb32FImage;

use crate::cube::CubeMap;
use crate::environment::Environment;
use crate::equirect::LatLong;
use crate::error::{EnvMapError, Result};
use crate::filter::Filter;
use crate::image_map::{ImageMap, ImageProjection};
use crate::math::atan2;
use crate::resample::{ConvertOptions, fill_plane};
use crate::texture::{Border, BorderedImage, Mips};

/// OpenEXR's latitude-longitude formulas for a `w` x `h` image, as an [`ImageProjection`]
/// (`u = (px + ½)/W`, `v = (py + ½)/H` with OpenEXR's pixel position `(px, py)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpenExrLatLong {
    w: u32,
    h: u32,
}

/// An image in OpenEXR's latlong convention, looked up by OpenEXR's formulas.
pub type ExrLatLong = ImageMap<OpenExrLatLong>;

impl OpenExrLatLong {
    /// The distance between the first and last pixel centres, in pixels (1 for a one-pixel
    /// side, where OpenEXR's formula divides by zero and every pixel is the centre).
    fn spans(self) -> (f32, f32) {
        ((self.w.max(2) - 1) as f32, (self.h.max(2) - 1) as f32)
    }

    /// The direction of pixel position `(px, py)` (OpenEXR's `LatLongMap::direction`).
    pub fn pixel_direction(self, px: f32, py: f32) -> Vec3 {
        let (sw, sh) = self.spans();
        let lon = -TAU * (px / sw - 0.5);
        let lat = -PI * (py / sh - 0.5);
        let (sl, cl) = lon.sin_cos();
        let (sa, ca) = lat.sin_cos();
        Vec3::new(ca * sl, sa, ca * cl)
    }
}

impl ImageProjection for OpenExrLatLong {
    #[inline]
    fn uv(&self, dir: Vec3) -> (f32, f32) {
        let (sw, sh) = self.spans();
        let hz = (dir.x * dir.x + dir.z * dir.z).sqrt();
        let px = (atan2(dir.x, dir.z) / -TAU + 0.5) * sw;
        let py = (atan2(dir.y, hz) / -PI + 0.5) * sh;
        // OpenEXR's pixel centres are at integers, ours at i + ½.
        ((px + 0.5) / self.w as f32, (py + 0.5) / self.h as f32)
    }

    #[inline]
    fn direction(&self, u: f32, v: f32) -> Vec3 {
        self.pixel_direction(u * self.w as f32 - 0.5, v * self.h as f32 - 0.5)
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, _w: f32, _h: f32) -> Vec2 {
        // Our panorama's footprint, mirrored in z (which changes no length), measured in
        // OpenEXR's pixel spacing (W − 1 intervals round the equator, H − 1 pole to pole).
        let (sw, sh) = self.spans();
        let m = Vec3::new(1.0, 1.0, -1.0);
        LatLong.footprint(dir * m, ddx * m, ddy * m, sw, sh)
    }
}

impl ExrLatLong {
    /// An image in OpenEXR's latlong convention (any size; OpenEXR's are about 2:1).
    pub fn from_openexr_image(img: &Rgb32FImage) -> Result<Self> {
        let (w, h) = img.dimensions();
        if w == 0 || h == 0 {
            return Err(EnvMapError::InvalidArgument("empty latlong image".into()));
        }
        // Pixel centres lie on the seam and at the poles, so a lookup never needs a texel
        // beyond the edge: clamping is exact.
        let plane = BorderedImage::from_image(img, Border::Clamp);
        Ok(Self::from_mips(
            Mips::new(plane, Border::Clamp),
            OpenExrLatLong { w, h },
        ))
    }

    /// Renders any environment into a `width` x `height` image in OpenEXR's latlong
    /// convention (one lookup per pixel centre by `opts`).
    pub fn render(
        env: &dyn Environment,
        width: u32,
        height: u32,
        opts: &ConvertOptions<'_>,
    ) -> Rgb32FImage {
        let p = OpenExrLatLong {
            w: width,
            h: height,
        };
        let mut plane = BorderedImage::new(width as usize, height as usize);
        fill_plane(
            &mut plane,
            env,
            |x, y| p.pixel_direction(x - 0.5, y - 0.5),
            opts,
        );
        plane.to_image()
    }
}

/// OpenEXR's face order +X −X +Y −Y +Z −Z as GL faces of the z-mirrored world: ±Z swap.
const GL_FACE_OF_EXR_FACE: [usize; 6] = [0, 1, 2, 3, 5, 4];

/// A cube map in OpenEXR's convention (N x 6N), looked up by OpenEXR's formulas.
#[derive(Clone, Debug)]
pub struct ExrCube {
    /// The faces, unchanged, as GL faces of the z-mirrored world.
    cube: CubeMap,
    /// `(N − 1)/N`: the scale about a face centre from OpenEXR's grid to GL's.
    pull: f32,
}

impl ExrCube {
    /// An N x 6N image in OpenEXR's cube convention.
    pub fn from_openexr_image(img: &Rgb32FImage) -> Result<Self> {
        let n = img.width();
        if img.height() != 6 * n || n == 0 {
            return Err(EnvMapError::InvalidArgument(format!(
                "an OpenEXR cube map is N x 6N, not {}x{}",
                img.width(),
                img.height()
            )));
        }
        let face = |k: usize| image::imageops::crop_imm(img, 0, k as u32 * n, n, n).to_image();
        let faces = std::array::from_fn(|g| {
            face(
                GL_FACE_OF_EXR_FACE
                    .iter()
                    .position(|&x| x == g)
                    .unwrap_or(g),
            )
        });
        Ok(Self {
            cube: CubeMap::from_faces(faces)?,
            pull: (n - 1) as f32 / n as f32,
        })
    }

    /// The face edge in pixels.
    pub fn size(&self) -> u32 {
        self.cube.size()
    }

    /// The N x 6N image, faces stacked +X −X +Y −Y +Z −Z.
    pub fn to_image(&self) -> Rgb32FImage {
        let n = self.size();
        let faces = self.cube.faces();
        let mut out = Rgb32FImage::new(n, 6 * n);
        for (k, &g) in GL_FACE_OF_EXR_FACE.iter().enumerate() {
            image::imageops::replace(&mut out, &faces[g], 0, i64::from(k as u32 * n));
        }
        out
    }

    /// Builds the mip chain (box filter per face, seamless).
    pub fn build_mips(&mut self) {
        self.cube.build_mips();
    }

    /// How the map holds its texels.
    pub fn texels(&self) -> crate::texels::Texels {
        self.cube.texels()
    }

    /// Holds the texels in `format` (see [`CubeMap::set_texels`]).
    pub fn set_texels(&mut self, format: crate::texels::Texels) {
        self.cube.set_texels(format);
    }

    /// The direction of pixel position `(c, r)` of face `face` (0..6 = +X −X +Y −Y +Z −Z) of
    /// an `n`-pixel face, OpenEXR's `CubeMap::direction`.
    pub fn pixel_direction(n: u32, face: usize, c: f32, r: f32) -> Vec3 {
        let k = (n.max(2) - 1) as f32;
        let (a, b) = (2.0 * c / k - 1.0, 2.0 * r / k - 1.0);
        match face {
            0 => Vec3::new(1.0, -b, a),
            1 => Vec3::new(-1.0, -b, -a),
            2 => Vec3::new(a, 1.0, -b),
            3 => Vec3::new(a, -1.0, b),
            4 => Vec3::new(-a, -b, 1.0),
            _ => Vec3::new(a, -b, -1.0),
        }
    }

    /// Renders any environment into an N x 6N image in OpenEXR's cube convention.
    pub fn render(env: &dyn Environment, n: u32, opts: &ConvertOptions<'_>) -> Rgb32FImage {
        let mut out = Rgb32FImage::new(n, 6 * n);
        for face in 0..6 {
            let mut p = BorderedImage::new(n as usize, n as usize);
            fill_plane(
                &mut p,
                env,
                |x, y| Self::pixel_direction(n, face, x - 0.5, y - 0.5),
                opts,
            );
            image::imageops::replace(&mut out, &p.to_image(), 0, (face as u32 * n) as i64);
        }
        out
    }

    /// The GL lookup direction of OpenEXR direction `d`: z mirrored, then the two minor
    /// components scaled by `(N − 1)/N`, which maps OpenEXR's `c/(N − 1)` onto GL's
    /// `(c + ½)/N` (`2s − 1` scales by the same factor). The major axis stays major (ties
    /// included: only the others shrink), so the face is the same.
    #[inline]
    fn gl_direction(&self, d: Vec3) -> Vec3 {
        let (a, k) = (d.abs(), self.pull);
        let z = -d.z;
        if a.z >= a.x && a.z >= a.y {
            Vec3::new(d.x * k, d.y * k, z)
        } else if a.y >= a.x {
            Vec3::new(d.x * k, d.y, z * k)
        } else {
            Vec3::new(d.x, d.y * k, z * k)
        }
    }
}

impl Environment for ExrCube {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        self.cube.sample(self.gl_direction(dir))
    }

    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        self.cube.sample_lod(self.gl_direction(dir), filter, lod)
    }

    #[inline]
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        // The pull changes the footprint by (N − 1)/N, less than a hundredth of a level for
        // N ≥ 64: the mirror alone.
        let m = Vec3::new(1.0, 1.0, -1.0);
        self.cube.footprint(dir * m, ddx * m, ddy * m)
    }

    fn levels(&self) -> u32 {
        self.cube.levels()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fibonacci_direction;

    #[test]
    fn latlong_formulas_put_the_centre_at_plus_z_and_the_corners_where_the_readme_says() {
        let p = OpenExrLatLong { w: 1025, h: 513 };
        for ((px, py), want) in [
            ((512.0, 256.0), Vec3::Z),
            ((256.0, 256.0), Vec3::X),
            ((768.0, 256.0), Vec3::NEG_X),
            ((0.0, 256.0), Vec3::NEG_Z),
            ((0.0, 0.0), Vec3::Y),
        ] {
            let d = p.pixel_direction(px, py);
            assert!((d - want).length() < 1e-6, "({px}, {py}): {d}, want {want}");
        }
    }

    /// Maps whose every pixel holds its own direction (OpenEXR's formulas, written out
    /// here independently of the lookups).
    fn direction_maps(n: u32, w: u32, h: u32) -> (ExrCube, ExrLatLong) {
        let cube = Rgb32FImage::from_fn(n, 6 * n, |x, y| {
            let d =
                ExrCube::pixel_direction(n, (y / n) as usize, x as f32, (y % n) as f32).normalize();
            image::Rgb(d.to_array())
        });
        let p = OpenExrLatLong { w, h };
        let ll = Rgb32FImage::from_fn(w, h, |x, y| {
            image::Rgb(p.pixel_direction(x as f32, y as f32).to_array())
        });
        (
            ExrCube::from_openexr_image(&cube).unwrap(),
            ExrLatLong::from_openexr_image(&ll).unwrap(),
        )
    }

    #[test]
    fn lookups_at_pixel_directions_return_the_pixels_exactly() {
        // At OpenEXR's own pixel directions a lookup lands on the pixel centre: the pixel's
        // value, whatever its neighbours, so reading in this convention resamples nothing.
        let (n, w, h) = (16, 64, 32);
        let (cube, ll) = direction_maps(n, w, h);
        let p = OpenExrLatLong { w, h };
        let mut worst = 0.0f32;
        for face in 0..6 {
            for r in 0..n {
                for c in 0..n {
                    let d = ExrCube::pixel_direction(n, face, c as f32, r as f32);
                    worst = worst.max((cube.sample(d) - d.normalize()).abs().max_element());
                }
            }
        }
        assert!(worst < 2e-6, "cube: {worst}");
        let mut worst = 0.0f32;
        // The poles' rows and the seam's columns are each one direction: skip them.
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let d = p.pixel_direction(x as f32, y as f32);
                worst = worst.max((ll.sample(d) - d).abs().max_element());
            }
        }
        assert!(worst < 2e-5, "latlong: {worst}");
    }

    #[test]
    fn lookups_between_pixels_stay_within_a_pixel_and_mips_agree() {
        let (mut cube, mut ll) = direction_maps(16, 64, 32);
        cube.build_mips();
        ll.build_mips();
        for k in 0..500 {
            let d = fibonacci_direction(k, 500);
            // Bilinear blends of neighbouring pixel directions: within a pixel's angle.
            assert!((cube.sample(d).normalize() - d).length() < 0.05, "cube {d}");
            let l1 = cube.sample_lod(d, Filter::Trilinear, 1.0).normalize();
            assert!((l1 - d).length() < 0.15, "cube level 1 {d}: {l1}");
            if d.y.abs() < 0.95 {
                assert!((ll.sample(d).normalize() - d).length() < 0.1, "latlong {d}");
                let l1 = ll.sample_lod(d, Filter::Trilinear, 1.0).normalize();
                assert!((l1 - d).length() < 0.2, "latlong level 1 {d}: {l1}");
            }
        }
    }

    #[test]
    fn the_image_round_trips() {
        let img = Rgb32FImage::from_fn(8, 48, |x, y| image::Rgb([x as f32, y as f32, 1.0]));
        assert_eq!(ExrCube::from_openexr_image(&img).unwrap().to_image(), img);
        let img = Rgb32FImage::from_fn(16, 8, |x, y| image::Rgb([x as f32, y as f32, 1.0]));
        assert_eq!(
            ExrLatLong::from_openexr_image(&img).unwrap().to_image(),
            img
        );
    }
}
