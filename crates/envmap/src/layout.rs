//! How an environment map is laid out in image files: the projection, and for cube maps
//! how the six faces are packed (crosses, strips, or six files).
//!
//! Packings of GL faces (each face unchanged, in its GL orientation, row 0 = t = 0):
//!
//! ```text
//! hcross (4x3)          vcross (3x4)         hstrip (6x1)             vstrip (1x6)
//!     +Y                    +Y               +X -X +Y -Y +Z -Z        +X
//! -X  +Z  +X  -Z        -X  +Z  +X                                    -X
//!     -Y                    -Y                                        +Y ... -Z
//!                           -Z (rotated 180°)
//! ```
//!
//! The horizontal cross is the seamless unfolding of GL faces the data README verifies on
//! the Humus cube; the vertical cross is the same with −Z folded under −Y, which needs it
//! turned by 180° to stay seamless (the DirectX/AMD CubeMapGen vertical-cross convention).
//! Unused cells of a cross are black.
#![deny(clippy::unwrap_used)]

use image::Rgb32FImage;

use crate::cube::{Face, FaceImage};
use crate::error::{EnvMapError, Result};
use crate::projection::Projection;

/// A file layout: a projection plus, for cube maps, a packing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Six face files in a folder.
    Faces,
    /// Horizontal cross, 4:3.
    HCross,
    /// Vertical cross, 3:4.
    VCross,
    /// Six faces side by side, 6:1.
    HStrip,
    /// Six GL faces stacked, 1:6.
    VStrip,
    /// Equirectangular, 2:1.
    Equirect,
    /// Sphere map / mirror-ball photo: the circle inscribed in a square image.
    Sphere,
    /// Octahedral, square.
    Octahedral,
    /// Dual paraboloid, 2:1 (front square left, back right).
    Paraboloid,
    /// OpenEXR's latlong convention ([`crate::ExrLatLong`]): centre +z, pixel centres on
    /// the seam and the poles, about 2:1.
    OpenExrLatLong,
    /// OpenEXR's cube convention ([`crate::ExrCube`]): N x 6N, right-handed faces, pixel
    /// centres on the cube's edges.
    OpenExrCube,
}

impl vocab::Vocabulary for Layout {
    const CONCEPT: &'static str = "layout";
    const ALL: &'static [Self] = &Layout::ALL;

    fn name(self) -> &'static str {
        match self {
            Layout::Faces => "faces",
            Layout::HCross => "hcross",
            Layout::VCross => "vcross",
            Layout::HStrip => "hstrip",
            Layout::VStrip => "vstrip",
            Layout::Equirect => "equirect",
            Layout::Sphere => "sphere",
            Layout::Octahedral => "octahedral",
            Layout::Paraboloid => "paraboloid",
            Layout::OpenExrLatLong => "openexr-latlong",
            Layout::OpenExrCube => "openexr-cube",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        // The longer names scene files used before there was one list.
        match self {
            Layout::Faces => &["cube-faces"],
            Layout::HCross => &["cube-cross", "cube-cross-horizontal"],
            Layout::VCross => &["cube-cross-vertical"],
            Layout::HStrip => &["cube-strip-horizontal"],
            Layout::VStrip => &["cube-strip", "cube-strip-vertical"],
            Layout::Equirect => &["latlong", "lat-long", "equirectangular"],
            Layout::Sphere => &["sphere-map", "spheremap", "mirrorball", "mirror-ball"],
            Layout::Octahedral => &["octahedron"],
            Layout::Paraboloid => &["dual-paraboloid", "dualparaboloid"],
            Layout::OpenExrLatLong => &["exr-latlong", "openexr-equirect"],
            Layout::OpenExrCube => &["exr-cube"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            Layout::Faces => {
                "six face files in a folder (px nx py ny pz nz, posx.., right left ..)"
            }
            Layout::HCross => "cube faces in a horizontal cross, 4:3",
            Layout::VCross => "cube faces in a vertical cross, 3:4 (-Z turned 180°)",
            Layout::HStrip => "cube faces side by side +X -X +Y -Y +Z -Z, 6:1",
            Layout::VStrip => "cube faces stacked +X -X +Y -Y +Z -Z, 1:6",
            Layout::Equirect => "latitude-longitude panorama, 2:1, centre -z",
            Layout::Sphere => "sphere map (mirror ball) for one view, square",
            Layout::Octahedral => "octahedral map, square",
            Layout::Paraboloid => "dual paraboloid, front hemisphere left, back right, 2:1",
            Layout::OpenExrLatLong => {
                "OpenEXR's latlong, 2:1, centre +z, pixel centres on the seam and poles"
            }
            Layout::OpenExrCube => {
                "OpenEXR's cube, faces stacked +X -X +Y -Y +Z -Z, 1:6, right-handed"
            }
        }
    }
}
vocab::display_and_from_str!(Layout);

impl Layout {
    /// Every layout.
    pub const ALL: [Layout; 11] = [
        Layout::Faces,
        Layout::HCross,
        Layout::VCross,
        Layout::HStrip,
        Layout::VStrip,
        Layout::Equirect,
        Layout::Sphere,
        Layout::Octahedral,
        Layout::Paraboloid,
        Layout::OpenExrLatLong,
        Layout::OpenExrCube,
    ];

    /// The layout's name (its [`vocab::Vocabulary`] name).
    pub fn name(self) -> &'static str {
        vocab::Vocabulary::name(self)
    }

    /// Parses a layout name or alias (case-insensitive), as every front end does.
    pub fn parse(name: &str) -> Result<Layout> {
        <Layout as vocab::Vocabulary>::from_name(name).map_err(|_| EnvMapError::UnknownLayout {
            name: name.to_string(),
            known: vocab::names::<Layout>(),
        })
    }

    /// The projection this layout stores.
    pub fn projection(self) -> Projection {
        match self {
            Layout::Faces
            | Layout::HCross
            | Layout::VCross
            | Layout::HStrip
            | Layout::VStrip
            | Layout::OpenExrCube => Projection::Cube,
            Layout::Equirect | Layout::OpenExrLatLong => Projection::Equirect,
            Layout::Sphere => Projection::Sphere,
            Layout::Octahedral => Projection::Octahedral,
            Layout::Paraboloid => Projection::Paraboloid,
        }
    }

    /// Whether this is one of OpenEXR's conventions (sampled by OpenEXR's formulas, and
    /// written with the `envmap` attribute into an `.exr` file).
    pub fn is_openexr(self) -> bool {
        matches!(self, Layout::OpenExrLatLong | Layout::OpenExrCube)
    }

    /// The layout in OpenEXR's convention that stores what this one does (the attribute of
    /// a file read as this layout): `equirect` is OpenEXR's latlong, `vstrip` its cube.
    pub fn openexr_counterpart(self) -> Option<Layout> {
        match self {
            Layout::Equirect | Layout::OpenExrLatLong => Some(Layout::OpenExrLatLong),
            Layout::VStrip | Layout::OpenExrCube => Some(Layout::OpenExrCube),
            _ => None,
        }
    }

    /// This project's layout of the same projection and packing as an OpenEXR one
    /// (`equirect`, `vstrip`); every other layout is its own.
    pub fn speculum_counterpart(self) -> Layout {
        match self {
            Layout::OpenExrLatLong => Layout::Equirect,
            Layout::OpenExrCube => Layout::VStrip,
            other => other,
        }
    }

    /// The layout a single image of `width` x `height` most likely holds: 4:3 hcross,
    /// 3:4 vcross, 6:1 hstrip, 1:6 vstrip, 2:1 equirect, 1:1 sphere. Octahedral (also
    /// square) and paraboloid (also 2:1) maps need `--from` (or our EXR tag), and so do
    /// OpenEXR's conventions in a file without the `envmap` attribute.
    pub fn detect(width: u32, height: u32) -> Option<Layout> {
        let (w, h) = (width as u64, height as u64);
        if w == 0 || h == 0 {
            return None;
        }
        match () {
            _ if 3 * w == 4 * h => Some(Layout::HCross),
            _ if 4 * w == 3 * h => Some(Layout::VCross),
            _ if w == 6 * h => Some(Layout::HStrip),
            _ if h == 6 * w => Some(Layout::VStrip),
            _ if w == 2 * h => Some(Layout::Equirect),
            _ if w == h => Some(Layout::Sphere),
            _ => None,
        }
    }

    /// For a cube packing, the face edge of a `width` x `height` image, if the aspect fits.
    pub fn cube_face_size(self, width: u32, height: u32) -> Option<u32> {
        let (cols, rows) = self.grid()?;
        let n = width / cols;
        // In u64: a 1:6 strip of a wide image would overflow `n * rows` in u32.
        (n > 0 && n * cols == width && u64::from(n) * u64::from(rows) == u64::from(height))
            .then_some(n)
    }

    /// The image this layout writes for a size parameter `n` (as [`crate::convert()`] takes
    /// it): a face's for `faces`, the whole packing's, or the single image's.
    pub fn image_size(self, n: u32) -> (u32, u32) {
        match self.grid() {
            Some((cols, rows)) => (cols * n, rows * n),
            None => match self {
                Layout::Equirect | Layout::OpenExrLatLong => (n, n.div_ceil(2)),
                // OpenEXR's cube: six faces stacked, as a vertical strip.
                Layout::OpenExrCube => (n, 6 * n),
                Layout::Paraboloid => (2 * n, n),
                _ => (n, n),
            },
        }
    }

    /// The size parameter whose image is exactly `width` x `height` in this layout, if one
    /// is (the inverse of [`Layout::image_size`]).
    pub fn size_for_image(self, width: u32, height: u32) -> Option<u32> {
        let n = match self.grid() {
            Some((cols, _)) => width / cols,
            None if self == Layout::Paraboloid => width / 2,
            None => width,
        };
        (n > 0 && self.image_size(n) == (width, height)).then_some(n)
    }

    /// Cells of a cube packing (columns, rows); `None` for other layouts.
    fn grid(self) -> Option<(u32, u32)> {
        match self {
            Layout::HCross => Some((4, 3)),
            Layout::VCross => Some((3, 4)),
            Layout::HStrip => Some((6, 1)),
            Layout::VStrip => Some((1, 6)),
            _ => None,
        }
    }

    /// The aspect this layout needs, in words (for errors).
    pub fn aspect_words(self) -> &'static str {
        match self {
            Layout::HCross => "4:3 (4 faces wide, 3 high)",
            Layout::VCross => "3:4 (3 faces wide, 4 high)",
            Layout::HStrip => "6:1 (6 faces side by side)",
            Layout::VStrip | Layout::OpenExrCube => "1:6 (6 faces stacked)",
            Layout::Equirect | Layout::Paraboloid | Layout::OpenExrLatLong => "2:1",
            Layout::Sphere | Layout::Octahedral => "square",
            Layout::Faces => "six square faces of one size",
        }
    }
}

/// Where each face sits in a packing: (face, column, row, rotated by 180°).
fn cells(layout: Layout) -> [(Face, u32, u32, bool); 6] {
    use Face::*;
    match layout {
        Layout::HCross => [
            (PosX, 2, 1, false),
            (NegX, 0, 1, false),
            (PosY, 1, 0, false),
            (NegY, 1, 2, false),
            (PosZ, 1, 1, false),
            (NegZ, 3, 1, false),
        ],
        Layout::VCross => [
            (PosX, 2, 1, false),
            (NegX, 0, 1, false),
            (PosY, 1, 0, false),
            (NegY, 1, 2, false),
            (PosZ, 1, 1, false),
            (NegZ, 1, 3, true),
        ],
        Layout::HStrip => Face::ALL.map(|f| (f, f.index() as u32, 0, false)),
        _ => Face::ALL.map(|f| (f, 0, f.index() as u32, false)),
    }
}

/// Packs six GL faces (all `n` x `n`) into a cross or strip image.
pub fn pack_cube(faces: &[FaceImage; 6], layout: Layout) -> Result<Rgb32FImage> {
    let (cols, rows) = layout.grid().ok_or_else(|| {
        EnvMapError::InvalidArgument(format!("{layout} is not a single-image cube packing"))
    })?;
    let n = faces[0].width();
    let mut out = Rgb32FImage::new(cols * n, rows * n);
    for (face, c, r, rot) in cells(layout) {
        let img = &faces[face.index()];
        let img = if rot {
            image::imageops::rotate180(img)
        } else {
            img.clone()
        };
        image::imageops::replace(&mut out, &img, (c * n) as i64, (r * n) as i64);
    }
    Ok(out)
}

/// Cuts the six GL faces out of a cross or strip image; `path` names the file in errors.
pub fn unpack_cube(
    img: &Rgb32FImage,
    layout: Layout,
    path: &std::path::Path,
) -> Result<[FaceImage; 6]> {
    let n = layout
        .cube_face_size(img.width(), img.height())
        .ok_or_else(|| EnvMapError::BadAspect {
            path: path.to_path_buf(),
            layout: layout.name(),
            expected: layout.aspect_words(),
            width: img.width(),
            height: img.height(),
        })?;
    let mut faces: [FaceImage; 6] = std::array::from_fn(|_| FaceImage::new(1, 1));
    for (face, c, r, rot) in cells(layout) {
        let sub = image::imageops::crop_imm(img, c * n, r * n, n, n).to_image();
        faces[face.index()] = if rot {
            image::imageops::rotate180(&sub)
        } else {
            sub
        };
    }
    Ok(faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn face_size_of_huge_images_does_not_overflow() {
        // 6 · 2^30 wraps to 2^31 in u32: a 2^30 x 2^31 image is no vertical strip.
        assert_eq!(Layout::VStrip.cube_face_size(1 << 30, 1 << 31), None);
        assert_eq!(Layout::VStrip.cube_face_size(u32::MAX, u32::MAX), None);
        assert_eq!(Layout::VStrip.cube_face_size(7, 42), Some(7));
        assert_eq!(Layout::HCross.cube_face_size(u32::MAX, u32::MAX), None);
    }

    #[test]
    fn detection_by_aspect() {
        assert_eq!(Layout::detect(4096, 3072), Some(Layout::HCross));
        assert_eq!(Layout::detect(768, 1024), Some(Layout::VCross));
        assert_eq!(Layout::detect(6144, 1024), Some(Layout::HStrip));
        assert_eq!(Layout::detect(256, 1536), Some(Layout::VStrip));
        assert_eq!(Layout::detect(1000, 500), Some(Layout::Equirect));
        assert_eq!(Layout::detect(480, 480), Some(Layout::Sphere));
        assert_eq!(Layout::detect(1000, 501), None);
    }

    #[test]
    fn face_sizes_of_huge_claimed_sizes_do_not_overflow() {
        // A vstrip 1:6 of width 2^30 would be 6·2^30 high, more than u32 holds.
        assert_eq!(Layout::VStrip.cube_face_size(1 << 30, 0x8000_0000), None);
        assert_eq!(Layout::VCross.cube_face_size(u32::MAX - 2, u32::MAX), None);
        assert_eq!(Layout::VStrip.cube_face_size(1000, 6000), Some(1000));
    }

    #[test]
    fn names_parse_and_unknown_names_are_errors() {
        for l in Layout::ALL {
            assert_eq!(Layout::parse(l.name()).unwrap(), l);
        }
        assert_eq!(Layout::parse("LatLong").unwrap(), Layout::Equirect);
        let e = Layout::parse("cubic").unwrap_err().to_string();
        assert!(e.contains("cubic") && e.contains("hcross"), "{e}");
    }

    #[test]
    fn every_packing_round_trips_and_the_hcross_is_where_the_readme_says() {
        let faces: [FaceImage; 6] = std::array::from_fn(|k| {
            FaceImage::from_fn(4, 4, |i, j| image::Rgb([k as f32, i as f32, j as f32]))
        });
        for layout in [
            Layout::HCross,
            Layout::VCross,
            Layout::HStrip,
            Layout::VStrip,
        ] {
            let img = pack_cube(&faces, layout).unwrap();
            assert_eq!(Layout::detect(img.width(), img.height()), Some(layout));
            let back = unpack_cube(&img, layout, Path::new("x.png")).unwrap();
            for k in 0..6 {
                assert_eq!(back[k], faces[k], "{layout} face {k}");
            }
        }
        let h = pack_cube(&faces, Layout::HCross).unwrap();
        // Row 1: -X +Z +X -Z; +Y above +Z.
        for (col, face) in [
            (0, Face::NegX),
            (1, Face::PosZ),
            (2, Face::PosX),
            (3, Face::NegZ),
        ] {
            assert_eq!(h.get_pixel(col * 4 + 1, 5).0[0], face.index() as f32);
        }
        assert_eq!(h.get_pixel(5, 1).0[0], Face::PosY.index() as f32);
        // The vertical cross's -Z is turned by 180 degrees.
        let v = pack_cube(&faces, Layout::VCross).unwrap();
        assert_eq!(v.get_pixel(4, 12).0, [Face::NegZ.index() as f32, 3.0, 3.0]);
    }

    #[test]
    fn a_cross_with_the_wrong_aspect_names_the_file() {
        let img = Rgb32FImage::new(400, 301);
        let e = unpack_cube(&img, Layout::HCross, Path::new("sky/cross.png")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("sky/cross.png") && msg.contains("4:3"),
            "{msg}"
        );
    }
}
