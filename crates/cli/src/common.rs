//! What several subcommands share: reading a scene (or the built-in one), parsing sizes,
//! writing images without ever leaving a half-written file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::out::errln;
use image::RgbImage;

/// Loads the scene at `path`, or the built-in default scene, and prints on stderr a
/// warning line for each thing reading it simplified (`Scene::warnings`).
pub fn load_scene(path: Option<&Path>) -> Result<scene::Scene> {
    let scene = match path {
        Some(p) => scene::load(p)?,
        None => scene::default_scene(),
    };
    for w in &scene.warnings {
        errln!("warning: {}", crate::out::printable(w));
    }
    Ok(scene)
}

/// A `WIDTHxHEIGHT` argument, checked against the rasterizer's limits before anything is
/// allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl std::str::FromStr for Size {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or_else(|| format!("expected WIDTHxHEIGHT, e.g. 1280x720, got {s:?}"))?;
        let parse = |v: &str, what: &str| {
            v.trim()
                .parse::<u32>()
                .map_err(|_| format!("{what} {v:?} is not a whole number"))
        };
        let size = Size {
            width: parse(w, "width")?,
            height: parse(h, "height")?,
        };
        raster::check_size(size.width, size.height).map_err(|e| e.to_string())?;
        Ok(size)
    }
}

impl std::fmt::Display for Size {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// The size to render at: the command line's, else the scene's, else 1280x720.
pub fn frame_size(arg: Option<Size>, scene: &scene::Scene) -> Result<Size> {
    let size = arg.unwrap_or_else(|| {
        let (width, height) = scene.settings.size.unwrap_or((1280, 720));
        Size { width, height }
    });
    raster::check_size(size.width, size.height)?;
    Ok(size)
}

/// Writes an 8-bit image as PNG (bytes as given, no colour conversion), atomically.
pub fn save_png8(path: &Path, img: &RgbImage) -> Result<()> {
    let bytes = encode_png8(path, img)?;
    envmap::io::write_file_atomic(path, &bytes)?;
    Ok(())
}

/// The PNG file [`save_png8`] writes, as bytes (for an [`envmap::io::FileSet`]).
pub fn encode_png8(path: &Path, img: &RgbImage) -> Result<Vec<u8>> {
    // PNG bytes under another extension would surprise whoever opens the file.
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    anyhow::ensure!(
        ext.as_deref() == Some("png"),
        "{}: this image is written as PNG; name it with .png",
        path.display()
    );
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .with_context(|| format!("{}: cannot encode PNG", path.display()))?;
    Ok(bytes)
}

/// Checks where a set of outputs will go before the work that makes them (a folder or a
/// device among them is refused now rather than after a long render).
pub fn check_outputs(paths: &[PathBuf]) -> Result<()> {
    envmap::io::FileSet::check_all(paths.iter().map(PathBuf::as_path))?;
    Ok(())
}

/// Whether `path` is a finished output, for `--skip-existing`: a regular file there (through
/// a symlink) is complete, since every output is written to a temporary and renamed into place
/// only when whole. Anything else (nothing, a dangling symlink, a folder) is not, and is left
/// to the destination checks.
pub fn is_finished(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
}

/// Creates a folder for outputs (and its parents).
pub fn ensure_dir(dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create folder", dir.display()))?;
    Ok(dir.to_path_buf())
}

/// Milliseconds as a short human string.
pub fn ms(d: std::time::Duration) -> String {
    format!("{:.1} ms", d.as_secs_f64() * 1e3)
}
