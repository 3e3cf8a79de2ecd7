//! The files of an [`Ibl`]: the specular chain (one KTX2 file with every level, or one image
//! per level in a single-image layout), the irradiance map, `sh.json`, the DFG table as
//! `dfg.exr` and `dfg.png`, and `ibl.json` describing them all with their conventions.
//! Written all-or-none ([`crate::io::FileSet`]).

use std::path::{Path, PathBuf};

use image::ImageEncoder;

use crate::convert::convert;
use crate::cube::CubeMap;
use crate::error::{EnvMapError, Result};
use crate::ibl::{Ibl, ROUGHNESS_CONVENTION, ROUGHNESS_KEY};
use crate::io::FileSet;
use crate::io::ktx2::{Ktx2Format, encode_ktx2_cube};
use crate::layout::{Layout, pack_cube};
use crate::projection::Projection;
use crate::resample::ConvertOptions;

/// The container of the chain and the irradiance map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IblFormat {
    /// One OpenEXR image per level, in the chosen layout.
    Exr,
    /// One Radiance `.hdr` image per level, in the chosen layout.
    Hdr,
    /// One KTX2 cube map with every level (and one for the irradiance).
    Ktx2,
}

impl IblFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            IblFormat::Exr => "exr",
            IblFormat::Hdr => "hdr",
            IblFormat::Ktx2 => "ktx2",
        }
    }

    /// The format named `exr`, `hdr` or `ktx2`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "exr" => Some(IblFormat::Exr),
            "hdr" => Some(IblFormat::Hdr),
            "ktx2" => Some(IblFormat::Ktx2),
            _ => None,
        }
    }
}

/// How [`write_ibl`] writes.
#[derive(Clone, Copy, Debug)]
pub struct WriteOptions {
    /// The container of the chain and the irradiance.
    pub format: IblFormat,
    /// The layout of per-level images (EXR and HDR): any single-image layout of speculum's
    /// own (not `faces`, not OpenEXR's conventions).
    pub layout: Layout,
    /// The texel format of KTX2 files.
    pub ktx2: Ktx2Format,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            format: IblFormat::Ktx2,
            layout: Layout::HCross,
            ktx2: Ktx2Format::Rgba16Float,
        }
    }
}

impl WriteOptions {
    /// Refuses a layout per-level images cannot be written in.
    pub fn check(&self) -> Result<()> {
        if self.format != IblFormat::Ktx2
            && (self.layout == Layout::Faces || self.layout.is_openexr())
        {
            return Err(EnvMapError::InvalidArgument(format!(
                "the IBL images are written one file per level: layout {} is not a single \
                 image of speculum's own; use hcross, vcross, hstrip, vstrip, equirect, \
                 octahedral, sphere or paraboloid",
                self.layout
            )));
        }
        Ok(())
    }
}

/// The paths [`write_ibl`] writes into `dir` for a chain of `levels` levels, specular
/// files first: for checking the destinations before the work.
pub fn output_paths(dir: &Path, levels: u32, opts: &WriteOptions) -> Vec<PathBuf> {
    let ext = opts.format.extension();
    let mut out = Vec::new();
    if opts.format == IblFormat::Ktx2 {
        out.push(dir.join("specular.ktx2"));
    } else {
        out.extend((0..levels).map(|l| dir.join(format!("specular_{l}.{ext}"))));
    }
    out.push(dir.join(format!("irradiance.{ext}")));
    for name in ["sh.json", "dfg.exr", "dfg.png", "ibl.json"] {
        out.push(dir.join(name));
    }
    out
}

/// One level as a single image in `layout`.
fn level_image(cube: &CubeMap, layout: Layout) -> Result<image::Rgb32FImage> {
    if layout.projection() == Projection::Cube {
        return pack_cube(&cube.faces(), layout);
    }
    let size = crate::convert::equivalent_size(cube.size(), layout.projection());
    let map = convert(cube, layout.projection(), size, &ConvertOptions::bilinear())?;
    map.single_image()
        .map(|(img, _)| img)
        .ok_or_else(|| EnvMapError::InvalidArgument(format!("{layout} is not a single image")))
}

/// The DFG table as a 16-bit linear PNG (not sRGB: a lookup table), red = A, green = B.
/// The encoder takes 16-bit samples in native byte order and writes PNG's big-endian.
fn dfg_png(path: &Path, img: &image::Rgb32FImage) -> Result<Vec<u8>> {
    let data: Vec<u8> = img
        .as_raw()
        .iter()
        .flat_map(|&v| (((v.clamp(0.0, 1.0) * 65535.0).round()) as u16).to_ne_bytes())
        .collect();
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf)
        .write_image(
            &data,
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb16,
        )
        .map_err(|e| EnvMapError::encode(path, e))?;
    Ok(buf)
}

/// `ibl.json`: the files and the conventions they follow.
fn manifest(ibl: &Ibl, paths: &[PathBuf], opts: &WriteOptions) -> String {
    let name = |p: &PathBuf| {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let chain = &ibl.specular;
    let mut levels = Vec::new();
    for l in 0..chain.level_count() {
        let file = if opts.format == IblFormat::Ktx2 {
            format!("specular.ktx2 level {l}")
        } else {
            name(&paths[l as usize])
        };
        levels.push(format!(
            "    {{ \"level\": {l}, \"roughness\": {}, \"size\": {}, \"file\": \"{file}\" }}",
            chain.roughness(l),
            chain.levels()[l as usize].size()
        ));
    }
    let layout = if opts.format == IblFormat::Ktx2 {
        "ktx2 cube (Vulkan face order +X -X +Y -Y +Z -Z)".to_string()
    } else {
        opts.layout.name().to_string()
    };
    format!(
        "{{\n  \"{ROUGHNESS_KEY}\": \"{ROUGHNESS_CONVENTION}\",\n  \"layout\": \"{layout}\",\n  \
         \"specular\": [\n{}\n  ],\n  \"irradiance\": {{ \"file\": \"{}\", \"size\": {}, \
         \"value\": \"E/pi, the cosine-weighted mean radiance\" }},\n  \"sh\": \"sh.json\",\n  \
         \"dfg\": {{ \"files\": [\"dfg.exr\", \"dfg.png\"], \"size\": {}, \"x\": \"N.V = (i + \
         0.5)/size\", \"y\": \"perceptual roughness = (j + 0.5)/size, row 0 at the top of the \
         file\", \"r\": \"scale A\", \"g\": \"bias B\", \"specular\": \"F0 * A + B\", \"png\": \
         \"16-bit linear\" }}\n}}\n",
        levels.join(",\n"),
        name(&paths[paths.len() - 5]),
        ibl.irradiance.size(),
        ibl.dfg.size(),
    )
}

/// Writes every file of `ibl` into `dir` (created if needed), all or none; returns them.
pub fn write_ibl(ibl: &Ibl, dir: &Path, opts: &WriteOptions) -> Result<Vec<PathBuf>> {
    let mut set = FileSet::new();
    stage_ibl(ibl, dir, opts, &mut set)?;
    set.commit()
}

/// [`write_ibl`]'s files written into `set` (creating `dir`), to be committed with other
/// files as one set (`speculum bake --probe --ibl`: the cube and its set, all or none).
pub fn stage_ibl(ibl: &Ibl, dir: &Path, opts: &WriteOptions, set: &mut FileSet) -> Result<()> {
    opts.check()?;
    std::fs::create_dir_all(dir).map_err(|e| EnvMapError::io(dir, e))?;
    let paths = output_paths(dir, ibl.specular.level_count(), opts);
    FileSet::check_all(paths.iter().map(PathBuf::as_path))?;
    let save = crate::io::SaveOptions::default();
    let pairs = [(ROUGHNESS_KEY, ROUGHNESS_CONVENTION)];
    let mut k = 0;
    if opts.format == IblFormat::Ktx2 {
        let bytes = encode_ktx2_cube(ibl.specular.levels(), opts.ktx2, &pairs)?;
        set.add_bytes(&paths[0], &bytes)?;
        k += 1;
        let irr = encode_ktx2_cube(std::slice::from_ref(&ibl.irradiance), opts.ktx2, &[])?;
        set.add_bytes(&paths[k], &irr)?;
    } else {
        for level in ibl.specular.levels() {
            let img = level_image(level, opts.layout)?;
            set.add_bytes(&paths[k], &crate::io::encode_image(&paths[k], &img, &save)?)?;
            k += 1;
        }
        let img = level_image(&ibl.irradiance, opts.layout)?;
        set.add_bytes(&paths[k], &crate::io::encode_image(&paths[k], &img, &save)?)?;
    }
    k += 1;
    set.add_bytes(&paths[k], ibl.sh.to_json().as_bytes())?;
    let dfg = ibl.dfg.to_image();
    set.add_bytes(
        &paths[k + 1],
        &crate::io::encode_image(&paths[k + 1], &dfg, &save)?,
    )?;
    set.add_bytes(&paths[k + 2], &dfg_png(&paths[k + 2], &dfg)?)?;
    set.add_bytes(&paths[k + 3], manifest(ibl, &paths, opts).as_bytes())?;
    Ok(())
}
