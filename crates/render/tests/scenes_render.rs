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
    // And the tracer's check (the scene crate's) refuses what the rasterizer refuses, in the
    // same words.
    assert_eq!(scene::settings::MAX_IMAGE_SIDE, raster::MAX_SIDE);
    for (w, h) in [
        (0, 10),
        (10, 0),
        (16385, 1),
        (1, 16385),
        (16384, 4097),
        (8192, 8193),
        (16384, 4096),
        (8192, 8192),
        (1, 1),
    ] {
        let ours = scene::check_image_size(w, h).map_err(|e| e.to_string());
        let raster = raster::check_size(w, h).map_err(|e| e.to_string());
        assert_eq!(ours, raster, "{w}x{h}");
    }
}

#[test]
fn every_environment_layout_name_loads_that_layout() {
    // The environment 0.5 + 0.5 d written in each layout a scene file can name, then drawn as
    // the background of a scene naming that layout: the sky matches the analytic colours.
    use envmap::io::{SaveOptions, write_envmap};
    use envmap::{ConvertOptions, Environment, Layout, procedural::DirectionColor};
    let tmp = tempfile::tempdir().unwrap();
    for (name, layout, file) in [
        ("equirect", Layout::Equirect, "env.hdr"),
        ("cube-faces", Layout::Faces, "faces"),
        ("cube-cross", Layout::HCross, "env.hdr"),
        ("cube-cross-vertical", Layout::VCross, "env.hdr"),
        ("cube-strip", Layout::VStrip, "env.hdr"),
        ("cube-strip-horizontal", Layout::HStrip, "env.hdr"),
        ("sphere-map", Layout::Sphere, "env.hdr"),
        ("octahedral", Layout::Octahedral, "env.hdr"),
        ("paraboloid", Layout::Paraboloid, "env.hdr"),
    ] {
        let dir = tmp.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(file);
        // Radiance HDR files: float data, and no OpenEXR `envmap` attribute to tell the
        // layout without the scene's name for it.
        write_envmap(
            &DirectionColor,
            &path,
            layout,
            128,
            &ConvertOptions::bilinear(),
            &SaveOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let text = format!(
            "[camera]\neye = [0, 0, 0]\ntarget = [0.3, 0.2, 1]\nfov_y = 70\n\
             [environment]\nfile = {:?}\nlayout = \"{name}\"\n\
             [settings]\nprojection = \"as-loaded\"\n",
            path.display().to_string()
        );
        let s =
            scene::from_str(&text, "layouts.toml", tmp.path()).unwrap_or_else(|e| panic!("{e}"));
        let (w, h) = (64, 48);
        let mut fb = Framebuffer::new(w, h).unwrap();
        Renderer::new(&s)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .render(&mut fb, &s.camera, &FrameOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let inv = s.camera.view_projection(w as f32 / h as f32).inverse();
        let mut worst = 0.0f32;
        for y in 0..h {
            for x in 0..w {
                let ndc = glam::Vec2::new(
                    2.0 * (x as f32 + 0.5) / w as f32 - 1.0,
                    1.0 - 2.0 * (y as f32 + 0.5) / h as f32,
                );
                let far = inv.project_point3(ndc.extend(1.0));
                let want = DirectionColor.sample(far - s.camera.eye);
                let got = fb.color(x, y).truncate();
                worst = worst.max((got - want).abs().max_element());
            }
        }
        // (The camera looks toward +z, near the centre of the sphere map made for the default
        // view along −z; toward −z its rim would be far coarser.)
        println!("{name}: largest error {worst:.4}");
        // measured 0.0091 for the octahedral map and at most 0.0040 for the others: each
        // bound allows 1.3x
        let bound = if name == "octahedral" { 0.012 } else { 0.0052 };
        assert!(worst < bound, "{name}: largest error {worst}");
    }
}
