//! What several subcommands share: reading a scene (or the built-in one), parsing sizes,
//! writing images without ever leaving a half-written file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::out::errln;
use image::RgbImage;

/// Loads the scene at `path`, or the built-in default scene, and prints on stderr a
/// warning line for each thing reading it simplified (`Scene::warnings`). A scene error keeps
/// its type, so that `main` shows the line it is about with a caret ([`scene_excerpt`]).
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

/// The source line and caret of the scene error in `err`'s chain, if it has one: a scene's
/// own error, or one at the key that names an environment map which failed to load when a
/// renderer was made.
pub fn scene_excerpt(err: &anyhow::Error) -> Option<String> {
    err.chain().find_map(|cause| {
        let scene_error = if let Some(e) = cause.downcast_ref::<scene::SceneError>() {
            Some(e)
        } else if let Some(e) = cause.downcast_ref::<scene::EnvironmentError>() {
            e.scene_error()
        } else if let Some(render::RenderError::Environment(e)) = cause.downcast_ref() {
            e.scene_error()
        } else if let Some(trace::TraceError::SceneEnvironment(e)) = cause.downcast_ref() {
            e.scene_error()
        } else {
            None
        };
        scene_error.and_then(scene::SceneError::excerpt)
    })
}

/// Says on stderr, one line a file, that values of an environment-map file were clamped on
/// reading (radiance cannot be negative; NaN and infinities spread through every filter).
pub fn warn_clamped(inputs: &[(PathBuf, u64)]) {
    for (path, n) in inputs {
        crate::out::errln!(
            "warning: {}: {n} negative or non-finite values set to 0 (radiance cannot be negative)",
            path.display()
        );
    }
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
        let size = Size::parse_unchecked(s)?;
        raster::check_size(size.width, size.height).map_err(|e| e.to_string())?;
        Ok(size)
    }
}

impl Size {
    /// `WIDTHxHEIGHT` without the rasterizer's limits (for environment maps, which have
    /// their own).
    pub fn parse_unchecked(s: &str) -> Result<Self, String> {
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or_else(|| format!("expected WIDTHxHEIGHT, e.g. 1280x720, got {s:?}"))?;
        let parse = |v: &str, what: &str| {
            v.trim()
                .parse::<u32>()
                .map_err(|_| format!("{what} {v:?} is not a whole number"))
        };
        Ok(Size {
            width: parse(w, "width")?,
            height: parse(h, "height")?,
        })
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

/// Writes an 8-bit sRGB image (a heatmap, a buffer view), format from the extension,
/// atomically.
pub fn save_rgb8(path: &Path, img: &RgbImage) -> Result<()> {
    let bytes = envmap::io::encode_rgb8(path, img)?;
    envmap::io::write_file_atomic(path, &bytes)?;
    Ok(())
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

/// Three finite numbers written `x,y,z` (spaces allowed around each), or `None`: the
/// `X,Y,Z` values of `bake --at` and `convert --rotate`, each command saying what it wants.
pub fn parse_xyz(s: &str) -> Option<glam::Vec3> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .ok()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Some(glam::Vec3::new(x, y, z)),
        _ => None,
    }
}

/// A job's duration: milliseconds under a second (a short job is not "0.0 s"), else
/// seconds.
pub fn duration(d: std::time::Duration) -> String {
    if d.as_secs_f64() < 1.0 {
        ms(d)
    } else {
        format!("{:.2} s", d.as_secs_f64())
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::duration;

    #[test]
    fn short_jobs_are_in_milliseconds_long_ones_in_seconds() {
        assert_eq!(duration(Duration::from_millis(42)), "42.0 ms");
        assert_eq!(duration(Duration::from_millis(999)), "999.0 ms");
        assert_eq!(duration(Duration::from_millis(2346)), "2.35 s");
    }
}
