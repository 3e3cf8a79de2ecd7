//! Environment maps in files: every layout, the face-folder naming schemes, layout
//! detection, and OpenEXR's `envmap` convention on reading and writing.

use std::path::{Path, PathBuf};

use glam::Mat3;
use image::Rgb32FImage;

use super::exr::{ExrEnvmap, LAYOUT_ATTRIBUTE, VIEW_ATTRIBUTE};
use super::{Format, SaveOptions, encode_file, load_image, load_image_meta, save_image_as};
use crate::convert::{EnvMapImage, convert};
use crate::cube::{CubeMap, Face, FaceImage};
use crate::environment::Environment;
use crate::error::{EnvMapError, Result};
use crate::layout::{Layout, pack_cube, unpack_cube};
use crate::openexr::{ExrCube, ExrLatLong};
use crate::projection::Projection;
use crate::resample::ConvertOptions;

/// The naming schemes of six face files in a folder. All map to GL faces unchanged (no
/// flips): the file's first row is t = 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FaceNames {
    /// `px nx py ny pz nz` (the benchmark data).
    #[default]
    Short,
    /// `posx negx posy negy posz negz` (Humus, three.js examples).
    Long,
    /// `right left top bottom front back` as LearnOpenGL's skybox loader uploads them:
    /// right = +X, left = −X, top = +Y, bottom = −Y, front = +Z, back = −Z.
    Words,
}

impl FaceNames {
    /// All schemes, in the order a folder is searched.
    pub const ALL: [FaceNames; 3] = [FaceNames::Short, FaceNames::Long, FaceNames::Words];

    /// File stems in GL face order.
    pub fn stems(self) -> [&'static str; 6] {
        match self {
            FaceNames::Short => ["px", "nx", "py", "ny", "pz", "nz"],
            FaceNames::Long => ["posx", "negx", "posy", "negy", "posz", "negz"],
            FaceNames::Words => ["right", "left", "top", "bottom", "front", "back"],
        }
    }

    /// Parses `px`, `posx` or `right` (the scheme's name is its +X stem).
    pub fn parse(name: &str) -> Option<FaceNames> {
        Self::ALL
            .into_iter()
            .find(|s| s.stems()[0].eq_ignore_ascii_case(name.trim()))
    }
}

/// Every file name looked for as `face`: each scheme's stem with each image extension.
pub fn face_file_candidates(face: Face) -> Vec<String> {
    let mut v = Vec::new();
    for scheme in FaceNames::ALL {
        for ext in ["png", "jpg", "jpeg", "hdr", "exr"] {
            v.push(format!("{}.{ext}", scheme.stems()[face.index()]));
        }
    }
    v
}

/// Reads the six faces of a folder in any naming scheme (case-insensitive names, any of our
/// formats). Errors name the folder and the missing face, or the offending face file.
/// Negative and non-finite values are set to 0 ([`super::clamp_radiance`]).
pub fn read_faces(dir: &Path) -> Result<[FaceImage; 6]> {
    read_faces_counted(dir).map(|(faces, _)| faces)
}

/// [`read_faces`] and the number of values it set to 0.
fn read_faces_counted(dir: &Path) -> Result<([FaceImage; 6], u64)> {
    let entries = std::fs::read_dir(dir).map_err(|e| EnvMapError::io(dir, e))?;
    let mut files: Vec<(String, PathBuf)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| EnvMapError::io(dir, e))?;
        let path = entry.path();
        let (Some(stem), Some(ext)) = (path.file_stem(), path.extension()) else {
            continue;
        };
        if Format::from_extension(&ext.to_string_lossy()).is_some() {
            files.push((stem.to_string_lossy().to_ascii_lowercase(), path));
        }
    }
    files.sort();
    let find = |stem: &str| {
        files
            .iter()
            .find(|(s, _)| s == stem)
            .map(|(_, p)| p.clone())
    };
    // The scheme with the most faces present wins (ties: px, posx, right).
    let scheme = FaceNames::ALL
        .into_iter()
        .max_by_key(|s| {
            let found = s.stems().iter().filter(|st| find(st).is_some()).count();
            (
                found,
                3 - FaceNames::ALL.iter().position(|x| x == s).unwrap_or(0),
            )
        })
        .unwrap_or_default();
    let mut paths = Vec::with_capacity(6);
    for face in Face::ALL {
        let stem = scheme.stems()[face.index()];
        let path = find(stem).ok_or_else(|| EnvMapError::MissingFace {
            path: dir.to_path_buf(),
            face: face.axis_name(),
            tried: format!(
                "{}.{{png,jpg,jpeg,hdr,exr}}{}",
                stem,
                if scheme == FaceNames::Short {
                    format!(
                        ", or {} / {}",
                        FaceNames::Long.stems()[face.index()],
                        FaceNames::Words.stems()[face.index()]
                    )
                } else {
                    String::new()
                }
            ),
        })?;
        // Two files of one face (`px.png` and `px.jpg`): either could be meant, and reading
        // one would blame another face's size; say which and let the user keep one.
        let same: Vec<String> = files
            .iter()
            .filter(|(s, _)| s == stem)
            .map(|(_, p)| {
                p.file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        if same.len() > 1 {
            return Err(EnvMapError::InvalidArgument(format!(
                "{}: {} files for the {} face ({}); keep one and move or rename the others",
                dir.display(),
                same.len(),
                face.axis_name(),
                same.join(", ")
            )));
        }
        paths.push(path);
    }
    let mut faces: Vec<FaceImage> = Vec::with_capacity(6);
    for path in &paths {
        let img = load_image(path)?;
        let (w, h) = img.dimensions();
        if w != h {
            return Err(EnvMapError::NonSquareFace {
                path: path.clone(),
                width: w,
                height: h,
            });
        }
        if let Some(first) = faces.first()
            && first.width() != w
        {
            return Err(EnvMapError::MismatchedFaces {
                path: path.clone(),
                width: w,
                height: h,
                expected: first.width(),
            });
        }
        faces.push(img);
    }
    let clamped = faces.iter_mut().map(super::clamp_radiance).sum();
    Ok((
        faces
            .try_into()
            .unwrap_or_else(|_| unreachable!("six faces were pushed")),
        clamped,
    ))
}

/// A map read from disk.
#[derive(Clone, Debug)]
pub struct LoadedEnvMap {
    /// The map: in our conventions, or, for a file in OpenEXR's, that map as it is
    /// ([`EnvMapImage::ExrLatLong`], [`EnvMapImage::ExrCube`]), never resampled.
    pub map: EnvMapImage,
    /// The layout it was read as.
    pub layout: Layout,
    /// Whether the file was in OpenEXR's `envmap` convention.
    pub openexr_convention: bool,
    /// How many values (colour channels of texels) were negative, NaN or infinite in the
    /// file and were set to 0: radiance is never negative, and one such value spreads
    /// through every filter into black or coloured speckles. A program reading a user's
    /// file should say so when this is not 0.
    pub clamped: u64,
    /// The image's size before it was cropped to its centred square, when it was (a
    /// mirror-ball photo read with [`LoadOptions::crop`]).
    pub cropped_from: Option<(u32, u32)>,
}

/// How [`load_envmap_with`] reads a map.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadOptions {
    /// The layout (default: OpenEXR's `envmap` attribute, else our EXR layout tag, else
    /// the aspect ratio). A file with the `envmap` attribute named as the layout of our own
    /// that stores the same (`equirect` for a latlong, `vstrip` for a cube) is still read
    /// in OpenEXR's convention, which the attribute says it is in.
    pub from: Option<Layout>,
    /// The world-to-eye rotation a sphere map was made for (default: the EXR tag, else
    /// looking along −z).
    pub view: Option<Mat3>,
    /// Cut a sphere-map image that is not square to its centred square (the circle
    /// inscribed in the image is the ball); without it such an image is an error.
    pub crop: bool,
}

/// Reads an environment map: a folder of faces, or one image whose layout is `from`, else
/// OpenEXR's `envmap` attribute, else our EXR layout tag, else the aspect ratio. `view` is
/// the world-to-eye rotation a sphere map was made for (default: the EXR tag, else looking
/// along −z). See [`load_envmap_with`].
pub fn load_envmap(path: &Path, from: Option<Layout>, view: Option<Mat3>) -> Result<LoadedEnvMap> {
    load_envmap_with(
        path,
        &LoadOptions {
            from,
            view,
            crop: false,
        },
    )
}

/// Reads an environment map as `opts` says.
pub fn load_envmap_with(path: &Path, opts: &LoadOptions) -> Result<LoadedEnvMap> {
    if path.is_dir() || opts.from == Some(Layout::Faces) {
        if !path.is_dir() {
            return Err(EnvMapError::InvalidArgument(format!(
                "{}: layout `faces` needs a folder of six face files",
                path.display()
            )));
        }
        let (faces, clamped) = read_faces_counted(path)?;
        let cube = CubeMap::from_faces(faces).map_err(|e| EnvMapError::decode(path, e))?;
        return Ok(LoadedEnvMap {
            map: EnvMapImage::Cube(cube),
            layout: Layout::Faces,
            openexr_convention: false,
            clamped,
            cropped_from: None,
        });
    }
    if super::ktx2::file_is_ktx2(path) {
        return load_ktx2(path, opts);
    }
    let (img, meta) = load_image_meta(path)?;
    envmap_from_image(img, meta, path, opts)
}

/// A KTX2 cube map's level 0, read as the six GL faces it stores (layout `faces`).
fn load_ktx2(path: &Path, opts: &LoadOptions) -> Result<LoadedEnvMap> {
    if let Some(from) = opts.from
        && from.projection() != crate::projection::Projection::Cube
    {
        return Err(EnvMapError::InvalidArgument(format!(
            "{}: a KTX2 file is a cube map, not {from}; drop --from",
            path.display()
        )));
    }
    let ktx = super::ktx2::read_ktx2_cube(path)?;
    let cube = ktx
        .levels
        .into_iter()
        .next()
        .ok_or_else(|| EnvMapError::decode(path, "KTX2: no levels"))?;
    let mut faces = cube.faces();
    let clamped = faces.iter_mut().map(super::clamp_radiance).sum();
    Ok(LoadedEnvMap {
        map: EnvMapImage::Cube(
            CubeMap::from_faces(faces).map_err(|e| EnvMapError::decode(path, e))?,
        ),
        layout: Layout::Faces,
        openexr_convention: false,
        clamped,
        cropped_from: None,
    })
}

/// [`load_envmap`] of one image file's bytes already in memory (a map compiled into a
/// program, say); `name` names it in errors and its extension does not matter (the bytes
/// say the format).
pub fn load_envmap_bytes(
    bytes: &[u8],
    name: &Path,
    from: Option<Layout>,
    view: Option<Mat3>,
) -> Result<LoadedEnvMap> {
    if from == Some(Layout::Faces) {
        return Err(EnvMapError::InvalidArgument(format!(
            "{}: layout `faces` needs a folder of six face files",
            name.display()
        )));
    }
    let (img, meta) = super::decode_image_meta(bytes, name)?;
    let opts = LoadOptions {
        from,
        view,
        crop: false,
    };
    envmap_from_image(img, meta, name, &opts)
}

/// The map in one decoded image, its layout from `opts.from`, else OpenEXR's attribute,
/// else our tag, else the aspect ratio; negative and non-finite values set to 0.
fn envmap_from_image(
    mut img: image::Rgb32FImage,
    meta: super::ImageMeta,
    path: &Path,
    opts: &LoadOptions,
) -> Result<LoadedEnvMap> {
    let clamped = super::clamp_radiance(&mut img);
    let exr = meta.exr.unwrap_or_default();
    let (w, h) = img.dimensions();
    let attribute = exr.envmap.map(|e| match e {
        ExrEnvmap::LatLong => Layout::OpenExrLatLong,
        ExrEnvmap::Cube => Layout::OpenExrCube,
    });
    let layout = match opts.from {
        Some(l) => l,
        None => match (attribute, &exr.layout) {
            (Some(l), _) => l,
            (None, Some(tag)) => Layout::parse(tag)?,
            (None, None) => Layout::detect(w, h).ok_or_else(|| EnvMapError::UnknownAspect {
                path: path.to_path_buf(),
                width: w,
                height: h,
                known: vocab::names::<Layout>(),
            })?,
        },
    };
    // The attribute says which convention the pixels are in; a layout of ours that stores
    // the same thing only names the packing.
    let layout = match attribute {
        Some(a) if layout.openexr_counterpart() == Some(a) => a,
        _ => layout,
    };
    let bad_aspect = || EnvMapError::BadAspect {
        path: path.to_path_buf(),
        layout: layout.name(),
        expected: layout.aspect_words(),
        width: w,
        height: h,
    };
    let wrap = |e: EnvMapError| match e {
        EnvMapError::InvalidArgument(m) => EnvMapError::decode(path, m),
        other => other,
    };
    let mut cropped_from = None;
    let map = match layout {
        Layout::Faces => unreachable!("handled above"),
        Layout::HCross | Layout::HStrip | Layout::VCross | Layout::VStrip => {
            EnvMapImage::Cube(CubeMap::from_faces(unpack_cube(&img, layout, path)?).map_err(wrap)?)
        }
        Layout::OpenExrCube => {
            if h != 6 * w {
                return Err(bad_aspect());
            }
            EnvMapImage::ExrCube(ExrCube::from_openexr_image(&img).map_err(wrap)?)
        }
        Layout::OpenExrLatLong => {
            if !EnvMapImage::single_image_fits(Projection::Equirect, w, h) {
                return Err(bad_aspect());
            }
            EnvMapImage::ExrLatLong(ExrLatLong::from_openexr_image(&img).map_err(wrap)?)
        }
        // Every single-image projection: its own shape rule and reader.
        single => {
            let projection = single.projection();
            if projection == Projection::Sphere && w != h && w > 0 && h > 0 {
                // A mirror-ball photo is often wider than the ball; cutting it is a choice
                // the caller makes, never a silent one.
                let side = w.min(h);
                if !opts.crop {
                    return Err(EnvMapError::NonSquareSphere {
                        path: path.to_path_buf(),
                        width: w,
                        height: h,
                        side,
                    });
                }
                img = image::imageops::crop_imm(&img, (w - side) / 2, (h - side) / 2, side, side)
                    .to_image();
                cropped_from = Some((w, h));
            }
            let (w, h) = img.dimensions();
            if !EnvMapImage::single_image_fits(projection, w, h) {
                return Err(bad_aspect());
            }
            let view = opts
                .view
                .or_else(|| exr.view.as_deref().and_then(parse_view))
                .unwrap_or(Mat3::IDENTITY);
            EnvMapImage::from_single_image(projection, img, view).map_err(wrap)?
        }
    };
    Ok(LoadedEnvMap {
        map,
        layout,
        openexr_convention: layout.is_openexr(),
        clamped,
        cropped_from,
    })
}

fn parse_view(s: &str) -> Option<Mat3> {
    let v: Vec<f32> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .ok()?;
    let a: [f32; 9] = v.try_into().ok()?;
    Some(Mat3::from_cols_array(&a).transpose())
}

fn format_view(m: Mat3) -> String {
    let r = m.transpose().to_cols_array();
    r.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// What a write produced.
#[derive(Clone, Debug)]
pub struct Written {
    /// The files written.
    pub files: Vec<PathBuf>,
    /// Width of the (single, or each face) image.
    pub width: u32,
    /// Height of the (single, or each face) image.
    pub height: u32,
    /// Whether it was written in OpenEXR's `envmap` convention (with the attribute).
    pub openexr_convention: bool,
}

/// Saves an existing map in `layout` (which must store the map's projection): a folder of
/// faces (created if needed) for [`Layout::Faces`], else one image whose format is taken
/// from the extension. The pixels are the map's own, copied, where the layout's convention
/// is the map's (ours, or OpenEXR's for an OpenEXR map); across conventions the map is
/// resampled once (bilinear) at the layout's pixel directions. OpenEXR's layouts carry the
/// `envmap` attribute in an `.exr` file.
pub fn save_envmap(
    path: &Path,
    map: &EnvMapImage,
    layout: Layout,
    opts: &SaveOptions,
) -> Result<Written> {
    if layout.projection() != map.projection() {
        return Err(EnvMapError::InvalidArgument(format!(
            "{}: cannot save a {:?} map as {layout}; convert it first",
            path.display(),
            map.projection()
        )));
    }
    if layout.is_openexr() != map.is_openexr() {
        return write_envmap(
            map.as_env(),
            path,
            layout,
            map.size(),
            &ConvertOptions::bilinear(),
            opts,
        );
    }
    let one = |img: &Rgb32FImage, attr: Option<ExrEnvmap>, tags: &[(&str, String)]| {
        let format = Format::from_path(path)?;
        save_image_as(path, img, format, opts, attr, tags)?;
        Ok(Written {
            files: vec![path.to_path_buf()],
            width: img.width(),
            height: img.height(),
            openexr_convention: attr.is_some(),
        })
    };
    let tag = |l: Layout| vec![(LAYOUT_ATTRIBUTE, l.name().to_string())];
    match map {
        EnvMapImage::Cube(cube) => {
            let faces = cube.faces();
            if layout == Layout::Faces {
                std::fs::create_dir_all(path).map_err(|e| EnvMapError::io(path, e))?;
                let mut files = Vec::with_capacity(6);
                for (face, p) in Face::ALL.into_iter().zip(face_paths(path, opts)) {
                    let bytes = encode_file(&p, &faces[face.index()], opts.face_format, opts)?;
                    files.push((p, bytes));
                }
                // All six or none: a bad destination fails before any face replaces an old one.
                let names = super::write_all_atomic(&files)?;
                return Ok(Written {
                    files: names,
                    width: cube.size(),
                    height: cube.size(),
                    openexr_convention: false,
                });
            }
            one(&pack_cube(&faces, layout)?, None, &tag(layout))
        }
        single => {
            let (img, view) = single
                .single_image()
                .expect("only a GL cube map has no single image");
            if layout.is_openexr() {
                return one(&img, Some(openexr_attribute(layout)), &[]);
            }
            let mut t = tag(layout);
            if let Some(view) = view {
                t.push((VIEW_ATTRIBUTE, format_view(view)));
            }
            one(&img, None, &t)
        }
    }
}

/// The `envmap` attribute of one of OpenEXR's layouts.
fn openexr_attribute(layout: Layout) -> ExrEnvmap {
    if layout == Layout::OpenExrCube {
        ExrEnvmap::Cube
    } else {
        ExrEnvmap::LatLong
    }
}

/// The six files of a face folder at `path`, in GL face order.
fn face_paths(path: &Path, opts: &SaveOptions) -> Vec<PathBuf> {
    Face::ALL
        .into_iter()
        .map(|face| {
            path.join(format!(
                "{}.{}",
                opts.face_names.stems()[face.index()],
                opts.face_format.extension()
            ))
        })
        .collect()
}

/// Renders `src` at the pixel directions of one of OpenEXR's layouts and writes it (with the
/// `envmap` attribute into an `.exr` file).
fn write_openexr(
    src: &dyn Environment,
    path: &Path,
    layout: Layout,
    size: u32,
    conv: &ConvertOptions<'_>,
    opts: &SaveOptions,
) -> Result<Written> {
    let img = if layout == Layout::OpenExrLatLong {
        let (w, h) = (size, size.div_ceil(2));
        crate::texture::check_map_size("an equirectangular map", w, h, 1)?;
        conv.progress.start(w as u64 * h as u64);
        ExrLatLong::render(src, w, h, conv)
    } else {
        crate::texture::check_map_size("a cube map", size, size, 6)?;
        conv.progress.start(6 * size as u64 * size as u64);
        ExrCube::render(src, size, conv)
    };
    let format = Format::from_path(path)?;
    conv.progress.phase(&format!("writing {}", path.display()));
    save_image_as(
        path,
        &img,
        format,
        opts,
        Some(openexr_attribute(layout)),
        &[],
    )?;
    Ok(Written {
        files: vec![path.to_path_buf()],
        width: img.width(),
        height: img.height(),
        openexr_convention: true,
    })
}

/// Converts `src` into `layout` at `size` (see [`convert()`]) and writes it, in one
/// resampling: outputs in OpenEXR's conventions are rendered straight from `src`.
pub fn write_envmap(
    src: &dyn Environment,
    path: &Path,
    layout: Layout,
    size: u32,
    conv: &ConvertOptions<'_>,
    opts: &SaveOptions,
) -> Result<Written> {
    // Fail on a bad extension or destination before the (possibly long) conversion.
    if layout != Layout::Faces {
        Format::from_path(path)?;
        super::check_destination(path)?;
    } else if path.is_dir() {
        super::FileSet::check_all(face_paths(path, opts).iter().map(PathBuf::as_path))?;
    }
    if size == 0 {
        return Err(EnvMapError::InvalidArgument(
            "the output size must be at least 1".into(),
        ));
    }
    if layout.is_openexr() {
        return write_openexr(src, path, layout, size, conv, opts);
    }
    let map = convert(src, layout.projection(), size, conv)?;
    conv.progress.phase(&format!("writing {}", path.display()));
    save_envmap(path, &map, layout, opts)
}
