//! Every scene under `scenes/` (the examples and the benchmark scenes) loads and renders:
//! a small frame, every pixel finite, and more than 2% of it other than the background.

use std::path::{Path, PathBuf};

use raster::Framebuffer;
use render::{FrameOptions, Renderer};

fn scene_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            scene_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
}

#[test]
fn every_scene_renders() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut files = Vec::new();
    scene_files(&root, &mut files);
    files.sort();
    assert!(files.len() >= 15, "only {} scene files", files.len());
    for path in &files {
        let s = scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        let renderer = Renderer::new(&s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut fb = Framebuffer::new(96, 54).unwrap();
        renderer
            .render(&mut fb, &s.camera, &FrameOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let colors = fb.color_buffer();
        assert!(
            colors.iter().all(|c| c.is_finite()),
            "{}: non-finite pixels",
            path.display()
        );
        let background = s.settings.background_color.extend(1.0);
        let drawn = colors.iter().filter(|&&c| c != background).count();
        assert!(
            drawn > colors.len() / 50,
            "{}: only {drawn} pixels drawn",
            path.display()
        );
    }
}

#[test]
fn the_scene_formats_size_limit_is_the_rasterizers() {
    // A scene file's `size` is refused when the framebuffer would be: the limits agree.
    assert_eq!(scene::settings::MAX_IMAGE_PIXELS, raster::MAX_PIXELS);
}
