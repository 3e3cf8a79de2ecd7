//! Image and environment-map files for the whole project.
//!
//! - [`load_image`] / [`save_image`]: linear f32 RGB images in PNG, JPEG, Radiance `.hdr`
//!   and OpenEXR. 8-bit (and 16-bit PNG) data is sRGB-decoded on reading and encoded on
//!   writing (exactly rounded); `.hdr` and `.exr` are linear. The format is taken from the
//!   file's contents on reading and from its extension on writing.
//! - [`write_atomic`] / [`FileSet`]: every file is written to a temporary file in the same
//!   folder and renamed over the target only when complete (a set of files only when all
//!   are), so a failed or interrupted write never leaves a half-written file or a partial
//!   set; folders and devices are refused, symlinks written through (see [`write`](mod@write)).
//! - [`load_envmap`] / [`save_envmap`] / [`write_envmap`]: environment maps in every
//!   [`crate::Layout`], OpenEXR's `envmap` conventions included (see [`exr`]).
//!
//! Every error is an [`EnvMapError`] naming the file.
#![deny(clippy::unwrap_used)]

mod envfile;
pub mod exr;
pub mod ktx2;
pub mod srgb;
pub mod write;

use std::path::Path;

use image::{ImageEncoder, Rgb32FImage, RgbImage};
use rayon::prelude::*;

use crate::error::{EnvMapError, Result};

pub use write::{
    FileSet, check_destination, remove_temporaries_on_signal, write_all_atomic, write_atomic,
    write_file_atomic,
};

pub use envfile::{
    FaceNames, LoadOptions, LoadedEnvMap, Written, face_file_candidates, load_envmap,
    load_envmap_bytes, load_envmap_with, read_faces, save_envmap, write_envmap,
};

/// An image file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// PNG, 8-bit sRGB when written.
    Png,
    /// JPEG (quality 95), 8-bit sRGB.
    Jpeg,
    /// Radiance RGBE `.hdr`, linear.
    Hdr,
    /// OpenEXR, linear f32, ZIP-compressed.
    Exr,
}

/// Every file extension this crate reads and writes, and its format: the one list that
/// output paths, error messages and every command's help are built from.
pub const EXTENSIONS: &[(&str, Format)] = &[
    ("png", Format::Png),
    ("jpg", Format::Jpeg),
    ("jpeg", Format::Jpeg),
    ("hdr", Format::Hdr),
    ("pic", Format::Hdr),
    ("rgbe", Format::Hdr),
    ("exr", Format::Exr),
];

impl Format {
    /// The format named by a file's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Self::from_extension(&ext).ok_or_else(|| EnvMapError::UnsupportedFormat {
            path: path.to_path_buf(),
            extension: ext,
            known: Self::list(),
        })
    }

    /// The format of an extension without the dot (case-insensitive; see [`EXTENSIONS`]).
    pub fn from_extension(ext: &str) -> Option<Format> {
        let ext = ext.to_ascii_lowercase();
        EXTENSIONS
            .iter()
            .find(|(e, _)| *e == ext)
            .map(|&(_, format)| format)
    }

    /// Every extension with its format, for help and errors: `.png (PNG, 8-bit sRGB), ...`.
    pub fn list() -> String {
        let mut parts: Vec<String> = Vec::new();
        for format in [Format::Png, Format::Jpeg, Format::Hdr, Format::Exr] {
            let exts: Vec<String> = EXTENSIONS
                .iter()
                .filter(|(_, f)| *f == format)
                .map(|(e, _)| format!(".{e}"))
                .collect();
            parts.push(format!("{} ({})", exts.join("/"), format.description()));
        }
        parts.join(", ")
    }

    /// What the format holds, in a few words.
    pub fn description(self) -> &'static str {
        match self {
            Format::Png => "PNG, 8-bit sRGB",
            Format::Jpeg => "JPEG, 8-bit sRGB",
            Format::Hdr => "Radiance RGBE, linear",
            Format::Exr => "OpenEXR, linear float",
        }
    }

    /// The usual extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Jpeg => "jpg",
            Format::Hdr => "hdr",
            Format::Exr => "exr",
        }
    }

    /// Whether the format stores 8-bit sRGB (and so clamps to [0, 1]).
    pub fn is_8bit(self) -> bool {
        matches!(self, Format::Png | Format::Jpeg)
    }
}

/// How images are written.
#[derive(Clone, Copy, Debug)]
pub struct SaveOptions {
    /// Exposure in stops: every value is scaled by `2^exposure` before encoding, in every
    /// format.
    pub exposure: f32,
    /// The tone mapper applied after the exposure, for the 8-bit formats (PNG, JPEG) only:
    /// `.hdr` and `.exr` keep the linear values.
    pub tone_map: tonemap::ToneMap,
    /// JPEG quality, 1..=100.
    pub jpeg_quality: u8,
    /// File names of the six faces when writing a [`crate::Layout::Faces`] folder.
    pub face_names: FaceNames,
    /// Format of the six faces in a folder.
    pub face_format: Format,
}

impl Default for SaveOptions {
    fn default() -> Self {
        Self {
            exposure: 0.0,
            tone_map: tonemap::ToneMap::None,
            jpeg_quality: 95,
            face_names: FaceNames::Short,
            face_format: Format::Png,
        }
    }
}

impl SaveOptions {
    /// The exposure and tone mapper of the 8-bit formats.
    pub fn look(&self) -> tonemap::Look {
        tonemap::Look {
            tone_map: self.tone_map,
            exposure: self.exposure,
        }
    }
}

/// What [`load_image_meta`] found besides the pixels.
#[derive(Clone, Debug)]
pub struct ImageMeta {
    /// The file's format.
    pub format: Format,
    /// OpenEXR attributes, for `.exr` files.
    pub exr: Option<exr::ExrMeta>,
}

/// Reads a whole regular file of at most `limit` bytes. A device, pipe or folder is refused
/// (`fs::read` of `/dev/zero` would read until memory runs out), and so is a larger file.
pub fn read_file(path: &std::path::Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a folder, device or pipe)",
        ));
    }
    if meta.len() > limit {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("{} bytes, more than the {limit} read", meta.len()),
        ));
    }
    std::fs::read(path)
}

/// The largest image or environment-map file read: 4 GiB.
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// What decoding one pixel of an image takes at most: the decoder's own buffer (RGBA in f32
/// at most, 16 bytes) and the linear RGB f32 copy made of it (12 bytes).
const DECODE_BYTES_PER_PIXEL: u64 = 16 + 12;

/// What loading a map of one pixel takes, for job estimates ([`map_bytes`]): decoding it
/// ([`DECODE_BYTES_PER_PIXEL`]), its 16-byte texel and a third more for its mip levels.
const MAP_BYTES_PER_PIXEL: u64 = DECODE_BYTES_PER_PIXEL + 16 * 4 / 3;

/// What writing a `layout` map of size parameter `size` takes: its 16-byte texels and the
/// RGB f32 image encoded from them.
pub fn written_map_bytes(layout: crate::layout::Layout, size: u32) -> u64 {
    crate::convert::texel_count(layout.projection(), size) * (16 + 12)
}

/// What loading an environment map of `pixels` pixels takes: decoding, texels, mip levels.
pub fn map_bytes(pixels: u64) -> u64 {
    pixels.saturating_mul(MAP_BYTES_PER_PIXEL)
}

/// Refuses to decode `width` x `height` pixels of `path` when that alone exceeds the memory
/// limit: a 391 KB PNG may decode to 16384x8192 pixels, 3.5 GiB.
fn check_decode(path: &Path, width: u32, height: u32) -> Result<()> {
    let pixels = u64::from(width) * u64::from(height);
    budget::check(
        &format!("{}: decoding its {width}x{height} pixels", path.display()),
        pixels * DECODE_BYTES_PER_PIXEL,
    )?;
    Ok(())
}

/// The pixel count of an environment map on disk, read from the headers only: one image, or
/// the six faces of a folder. For memory estimates made before loading ([`map_bytes`]).
pub fn envmap_pixels(path: &Path) -> Result<u64> {
    if path.is_dir() {
        let mut total = 0u64;
        for entry in std::fs::read_dir(path).map_err(|e| EnvMapError::io(path, e))? {
            let face = entry.map_err(|e| EnvMapError::io(path, e))?.path();
            let known = face
                .extension()
                .is_some_and(|e| Format::from_extension(&e.to_string_lossy()).is_some());
            if known && face.is_file() {
                total = total.saturating_add(image_pixels(&face)?);
            }
        }
        return Ok(total);
    }
    image_pixels(path)
}

/// The pixel count an image file's header states (0 for what is not a regular file: opening
/// a pipe would wait for a writer, and the loader refuses it with its own error).
fn image_pixels(path: &Path) -> Result<u64> {
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(0);
    }
    let mut magic = [0u8; 4];
    {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| EnvMapError::io(path, e))?;
        // A short file has no header to read: its decode will say so.
        if f.read_exact(&mut magic).is_err() {
            return Ok(0);
        }
    }
    if magic == [0xAB, 0x4B, 0x54, 0x58] {
        return ktx2::ktx2_pixels(path);
    }
    if magic == [0x76, 0x2f, 0x31, 0x01] {
        let file = std::fs::File::open(path).map_err(|e| EnvMapError::io(path, e))?;
        let meta = ::exr::meta::MetaData::read_from_buffered(std::io::BufReader::new(file), false)
            .map_err(|e| EnvMapError::decode(path, e))?;
        return Ok(meta
            .headers
            .first()
            .map_or(0, |h| h.layer_size.area() as u64));
    }
    let (w, h) = image::ImageReader::open(path)
        .and_then(image::ImageReader::with_guessed_format)
        .map_err(|e| EnvMapError::io(path, e))?
        .into_dimensions()
        .map_err(|e| EnvMapError::decode(path, e))?;
    Ok(u64::from(w) * u64::from(h))
}

/// Loads an image as linear f32 RGB (sRGB-decoded if 8- or 16-bit; alpha dropped).
pub fn load_image(path: impl AsRef<Path>) -> Result<Rgb32FImage> {
    load_image_meta(path.as_ref()).map(|(img, _)| img)
}

/// [`load_image`] plus the format and, for OpenEXR, the attributes.
pub fn load_image_meta(path: &Path) -> Result<(Rgb32FImage, ImageMeta)> {
    let bytes = read_file(path, MAX_FILE_BYTES).map_err(|e| EnvMapError::io(path, e))?;
    decode_image_meta(&bytes, path)
}

/// [`load_image_meta`] of a file's bytes already in memory (an image compiled into a
/// program, say); `path` names it in errors.
pub fn decode_image_meta(bytes: &[u8], path: &Path) -> Result<(Rgb32FImage, ImageMeta)> {
    if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        let (img, meta) = exr::read_exr_bytes(bytes, path)?;
        return Ok((
            img,
            ImageMeta {
                format: Format::Exr,
                exr: Some(meta),
            },
        ));
    }
    let open = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| EnvMapError::io(path, e))
    };
    let mut reader = open()?;
    let format = match reader.format() {
        Some(image::ImageFormat::Png) => Format::Png,
        Some(image::ImageFormat::Jpeg) => Format::Jpeg,
        Some(image::ImageFormat::Hdr) => Format::Hdr,
        Some(other) => {
            return Err(EnvMapError::UnsupportedFormat {
                path: path.to_path_buf(),
                extension: format!("{other:?}"),
                known: Format::list(),
            });
        }
        None => {
            return Err(EnvMapError::decode(
                path,
                "not a PNG, JPEG, Radiance HDR or OpenEXR file",
            ));
        }
    };
    // JPEG decoders fill a truncated scan with grey rather than failing; a complete file has
    // an end-of-image marker after its last start-of-scan.
    if format == Format::Jpeg && !jpeg_is_complete(bytes) {
        return Err(EnvMapError::decode(
            path,
            "the JPEG file is truncated (no end-of-image marker)",
        ));
    }
    // The header's size is checked against the job's memory limit before anything is
    // decoded, and the decoder may allocate up to that limit (its own default, 512 MiB,
    // would refuse a 16384x8192 HDR panorama that fits).
    if let Ok((w, h)) = open()?.into_dimensions() {
        check_decode(path, w, h)?;
    }
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(budget::limit());
    reader.limits(limits);
    let img = reader.decode().map_err(|e| match e {
        image::ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            EnvMapError::decode(path, "the file is truncated")
        }
        other => EnvMapError::decode(path, other),
    })?;
    Ok((to_linear(img), ImageMeta { format, exr: None }))
}

/// Whether a JPEG stream has an end-of-image marker (FF D9) after its last start-of-scan
/// (FF DA). Inside entropy-coded data 0xFF is always followed by 0x00 or a restart marker, so
/// neither pair can occur there by accident.
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    let last_sos = bytes.windows(2).rposition(|w| w == [0xFF, 0xDA]);
    let last_eoi = bytes.windows(2).rposition(|w| w == [0xFF, 0xD9]);
    matches!((last_sos, last_eoi), (Some(s), Some(e)) if e > s)
}

/// Converts a decoded image to linear f32 RGB: float data as is, integer data through the
/// sRGB curve.
fn to_linear(img: image::DynamicImage) -> Rgb32FImage {
    use image::DynamicImage as D;
    match img {
        D::ImageRgb32F(i) => i,
        D::ImageRgba32F(_) => img.to_rgb32f(),
        D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_) => {
            let rgb = img.to_rgb16();
            let raw: Vec<f32> = rgb
                .as_raw()
                .par_iter()
                .map(|&v| srgb::srgb_to_linear(v as f32 / 65535.0))
                .collect();
            Rgb32FImage::from_raw(rgb.width(), rgb.height(), raw).expect("same size")
        }
        other => {
            let rgb = other.to_rgb8();
            let raw: Vec<f32> = rgb
                .as_raw()
                .par_iter()
                .map(|&b| srgb::decode_u8(b))
                .collect();
            Rgb32FImage::from_raw(rgb.width(), rgb.height(), raw).expect("same size")
        }
    }
}

/// Sets every negative, NaN or infinite value of a map to 0 and returns how many there were.
/// Radiance is never negative; real files hold such values from lossy compression or a
/// resize with a sharpening filter, and each spreads through filtering into black or
/// coloured speckles.
pub fn clamp_radiance(img: &mut Rgb32FImage) -> u64 {
    let raw: &mut [f32] = img;
    raw.par_iter_mut()
        .map(|v| {
            if v.is_finite() && *v >= 0.0 {
                0
            } else {
                *v = 0.0;
                1
            }
        })
        .sum()
}

/// An 8-bit image whose bytes are *linear* values (b/255), as the benchmark's textures are.
pub fn u8_linear_to_f32(img: &RgbImage) -> Rgb32FImage {
    let raw = img.as_raw().iter().map(|&b| b as f32 / 255.0).collect();
    Rgb32FImage::from_raw(img.width(), img.height(), raw).expect("same size")
}

/// sRGB-encodes a linear image to 8 bits after scaling by `2^exposure` (exact rounding).
pub fn encode_srgb8(img: &Rgb32FImage, exposure: f32) -> RgbImage {
    let k = exposure.exp2();
    let raw: Vec<u8> = img
        .as_raw()
        .par_iter()
        .map(|&v| srgb::encode_u8(v * k))
        .collect();
    RgbImage::from_raw(img.width(), img.height(), raw).expect("same size")
}

/// sRGB-encodes a linear image to 8 bits through a [`tonemap::Look`]: each pixel scaled by
/// `2^exposure`, tone mapped, then correctly rounded to sRGB bytes. With
/// [`tonemap::ToneMap::None`] this is [`encode_srgb8`] exactly.
pub fn encode_srgb8_look(img: &Rgb32FImage, look: tonemap::Look) -> RgbImage {
    if look.tone_map == tonemap::ToneMap::None {
        return encode_srgb8(img, look.exposure);
    }
    let raw: Vec<u8> = img
        .as_raw()
        .par_chunks_exact(3)
        .flat_map_iter(|p| {
            look.apply(glam::Vec3::from_slice(p))
                .to_array()
                .map(srgb::encode_u8)
        })
        .collect();
    RgbImage::from_raw(img.width(), img.height(), raw).expect("same size")
}

/// Saves a linear image; format from the extension; sRGB-encoded for PNG and JPEG.
pub fn save_image(path: impl AsRef<Path>, img: &Rgb32FImage) -> Result<()> {
    save_image_with(path.as_ref(), img, &SaveOptions::default())
}

/// [`save_image`] with options (exposure, JPEG quality).
pub fn save_image_with(path: &Path, img: &Rgb32FImage, opts: &SaveOptions) -> Result<()> {
    let format = Format::from_path(path)?;
    save_image_as(path, img, format, opts, None, &[])
}

/// Saves in an explicit format, with OpenEXR attributes when the format is EXR.
pub(crate) fn save_image_as(
    path: &Path,
    img: &Rgb32FImage,
    format: Format,
    opts: &SaveOptions,
    envmap: Option<exr::ExrEnvmap>,
    tags: &[(&str, String)],
) -> Result<()> {
    let encoded = encode_to_memory(path, img, format, opts, envmap, tags)?;
    write_file_atomic(path, &encoded)
}

/// The file of an 8-bit sRGB image (a heatmap, a depth view, a screenshot) at `path`, format
/// from its extension: PNG and JPEG hold the bytes as given, `.hdr` and `.exr` their linear
/// values (sRGB-decoded), so every format shows the same picture.
pub fn encode_rgb8(path: &Path, img: &RgbImage) -> Result<Vec<u8>> {
    let format = Format::from_path(path)?;
    let (w, h) = img.dimensions();
    let mut buf = std::io::Cursor::new(Vec::new());
    let enc = |e: image::ImageError| EnvMapError::encode(path, e);
    match format {
        Format::Png => image::codecs::png::PngEncoder::new(&mut buf)
            .write_image(img.as_raw(), w, h, image::ExtendedColorType::Rgb8)
            .map_err(enc)?,
        Format::Jpeg => {
            image::codecs::jpeg::JpegEncoder::new_with_quality(
                &mut buf,
                SaveOptions::default().jpeg_quality,
            )
            .write_image(img.as_raw(), w, h, image::ExtendedColorType::Rgb8)
            .map_err(enc)?;
        }
        Format::Hdr | Format::Exr => {
            let raw = img.as_raw().iter().map(|&b| srgb::decode_u8(b)).collect();
            let linear = Rgb32FImage::from_raw(w, h, raw).expect("same size");
            return encode_to_memory(path, &linear, format, &SaveOptions::default(), None, &[]);
        }
    }
    Ok(buf.into_inner())
}

/// The bytes [`save_image_with`] would write to `path` (format from its extension), for a
/// [`FileSet`] of several images written all-or-nothing.
pub fn encode_image(path: &Path, img: &Rgb32FImage, opts: &SaveOptions) -> Result<Vec<u8>> {
    let format = Format::from_path(path)?;
    encode_to_memory(path, img, format, opts, None, &[])
}

/// Encodes an image into the bytes of a file (so that nothing touches the disk until the
/// whole file exists).
fn encode_to_memory(
    path: &Path,
    img: &Rgb32FImage,
    format: Format,
    opts: &SaveOptions,
    envmap: Option<exr::ExrEnvmap>,
    tags: &[(&str, String)],
) -> Result<Vec<u8>> {
    let (w, h) = img.dimensions();
    let scaled;
    let img = if opts.exposure != 0.0 && !format.is_8bit() {
        let k = opts.exposure.exp2();
        let raw = img.as_raw().par_iter().map(|&v| v * k).collect();
        scaled = Rgb32FImage::from_raw(w, h, raw).expect("same size");
        &scaled
    } else {
        img
    };
    let mut buf = std::io::Cursor::new(Vec::new());
    let enc = |e: image::ImageError| EnvMapError::encode(path, e);
    match format {
        Format::Png => {
            let rgb = encode_srgb8_look(img, opts.look());
            image::codecs::png::PngEncoder::new(&mut buf)
                .write_image(rgb.as_raw(), w, h, image::ExtendedColorType::Rgb8)
                .map_err(enc)?;
        }
        Format::Jpeg => {
            let rgb = encode_srgb8_look(img, opts.look());
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, opts.jpeg_quality)
                .write_image(rgb.as_raw(), w, h, image::ExtendedColorType::Rgb8)
                .map_err(enc)?;
        }
        Format::Hdr => {
            // Radiance RGBE holds values below 2^127 (its exponent byte is 128 + e): the
            // encoder's exponent overflows beyond (found by fuzzing: huge finite values
            // summed by a filter become infinite). Larger values and infinities are written
            // as the largest it holds, NaN (no radiance at all) as 0.
            const RGBE_MAX: f32 = 1.69e38;
            let px: Vec<image::Rgb<f32>> = img
                .pixels()
                .map(|p| image::Rgb(p.0.map(|c| if c.is_nan() { 0.0 } else { c.min(RGBE_MAX) })))
                .collect();
            image::codecs::hdr::HdrEncoder::new(&mut buf)
                .encode(&px, w as usize, h as usize)
                .map_err(enc)?;
        }
        Format::Exr => exr::write_exr(&mut buf, img, envmap, tags, path)?,
    }
    Ok(buf.into_inner())
}

/// Encodes an image in an explicit format for [`write_all_atomic`].
pub(crate) fn encode_file(
    path: &Path,
    img: &Rgb32FImage,
    format: Format,
    opts: &SaveOptions,
) -> Result<Vec<u8>> {
    encode_to_memory(path, img, format, opts, None, &[])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> Rgb32FImage {
        Rgb32FImage::from_fn(w, h, |x, y| {
            image::Rgb([x as f32 / w as f32, y as f32 / h as f32, 0.25])
        })
    }

    #[test]
    fn every_format_round_trips_within_its_precision() {
        let dir = tempfile::tempdir().unwrap();
        let img = gradient(37, 20);
        for (ext, tol) in [("png", 0.01), ("jpg", 0.05), ("hdr", 0.01), ("exr", 0.0)] {
            let p = dir.path().join(format!("g.{ext}"));
            save_image(&p, &img).unwrap();
            let back = load_image(&p).unwrap();
            assert_eq!(back.dimensions(), img.dimensions());
            let err = back
                .as_raw()
                .iter()
                .zip(img.as_raw())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(err <= tol, "{ext}: max error {err}");
        }
        // Exactly one file per save: no temporary files left over.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
    }

    #[test]
    fn png_is_srgb_encoded_with_exposure() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.png");
        let img = Rgb32FImage::from_pixel(2, 2, image::Rgb([0.1, 0.2, 0.5]));
        let opts = SaveOptions {
            exposure: 1.0,
            ..SaveOptions::default()
        };
        save_image_with(&p, &img, &opts).unwrap();
        let raw = image::open(&p).unwrap().to_rgb8();
        let want = |l: f32| (srgb::linear_to_srgb(l) * 255.0).round() as u8;
        assert_eq!(raw.get_pixel(0, 0).0, [want(0.2), want(0.4), want(1.0)]);
    }

    #[test]
    fn failed_writes_leave_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.png");
        std::fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |_| Err(EnvMapError::InvalidArgument("boom".into())));
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // An unknown extension fails before anything is written.
        let q = dir.path().join("x.tiff");
        let e = save_image(&q, &gradient(2, 2)).unwrap_err().to_string();
        assert!(e.contains("x.tiff"), "{e}");
        assert!(!q.exists());
    }

    #[test]
    fn truncated_and_corrupt_files_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let img = gradient(64, 64);
        for ext in ["png", "jpg", "hdr", "exr"] {
            let p = dir.path().join(format!("t.{ext}"));
            save_image(&p, &img).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            let cut = dir.path().join(format!("cut.{ext}"));
            std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
            let e = match load_image(&cut) {
                Ok(_) => panic!("{ext}: a file cut in half decoded without error"),
                Err(e) => e.to_string(),
            };
            assert!(e.contains("cut."), "{ext}: {e}");
            let mut junk = bytes.clone();
            for b in junk.iter_mut().skip(40).step_by(7) {
                *b ^= 0x5a;
            }
            let bad = dir.path().join(format!("bad.{ext}"));
            std::fs::write(&bad, &junk).unwrap();
            // Corruption must be an error or (for formats without checksums) some image,
            // never a panic.
            if let Err(e) = load_image(&bad) {
                assert!(e.to_string().contains("bad."), "{ext}: {e}");
            }
        }
        let e = load_image(dir.path().join("missing.png"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("missing.png"), "{e}");
        let txt = dir.path().join("notes.png");
        std::fs::write(&txt, b"hello, not an image").unwrap();
        let e = load_image(&txt).err().unwrap().to_string();
        assert!(e.contains("notes.png"), "{e}");
    }
}
