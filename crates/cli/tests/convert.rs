//! `speculum convert`'s rotation, crop and conventions, checked against analytic remaps, a
//! scene's own `rotate` and the shapes of the files written.

use crate::common;

use std::path::Path;

use common::{fails, ok, speculum};
use envmap::io::{SaveOptions, load_envmap, load_image, write_envmap};
use envmap::metrics::fibonacci_direction;
use envmap::procedural::DirectionColor;
use envmap::{ConvertOptions, EnvMapImage, Environment, Face, Layout};
use glam::Vec3;

/// A 256x128 panorama of `0.5 + 0.5 d` (f32 `.exr`, our convention) at `path`.
fn direction_panorama(path: &Path) {
    write_envmap(
        &DirectionColor,
        path,
        Layout::Equirect,
        256,
        &ConvertOptions::bilinear(),
        &SaveOptions::default(),
    )
    .unwrap();
}

/// The direction a texel of a direction map holds.
fn decoded(c: Vec3) -> Vec3 {
    (2.0 * c - Vec3::ONE).normalize()
}

#[test]
fn rotating_90_degrees_about_y_is_the_analytic_remap() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("dirs.exr");
    direction_panorama(&src);
    let out = dir.path().join("turned.exr");
    let mut c = speculum();
    c.args(["convert", "-q", "--to", "hcross", "--size", "192x144"])
        .args(["--filter", "bilinear", "--rotate", "0,90,0"])
        .arg(&src)
        .arg(&out);
    ok(c);
    let EnvMapImage::Cube(cube) = load_envmap(&out, None, None).unwrap().map else {
        panic!("not a cube map");
    };
    // R = Ry(90°) turns +z toward +x; the output at texel direction t shows the source's
    // R⁻¹ t = (−t.z, t.y, t.x).
    let (mut worst, mut worst_wrong) = (0.0f32, f32::INFINITY);
    for face in Face::ALL {
        for j in 0..48 {
            for i in 0..48 {
                let t = cube.texel_direction(face, i as f32 + 0.5, j as f32 + 0.5);
                let want = Vec3::new(-t.z, t.y, t.x);
                let got = decoded(cube.texel(face, i, j));
                worst = worst.max((got - want).length());
                // The opposite turn would put (t.z, t.y, −t.x) there.
                let wrong = Vec3::new(t.z, t.y, -t.x);
                if (wrong - want).length() > 0.5 {
                    worst_wrong = worst_wrong.min((got - wrong).length());
                }
            }
        }
    }
    eprintln!("rotate 0,90,0: worst {worst}, opposite turn {worst_wrong}");
    // measured 3.8e-5 (one bilinear lookup in a 256-wide panorama of directions); the
    // opposite turn is 0.51 away where it differs most weakly
    assert!(worst < 5e-5, "texel directions off by {worst}");
    assert!(
        worst_wrong > 0.45,
        "the opposite turn matches within {worst_wrong}"
    );

    // Two angles are not a rotation: refused, saying what is wanted, and nothing written.
    let bad = dir.path().join("bad.exr");
    let run = speculum()
        .args(["convert", "--rotate", "0,90"])
        .arg(&src)
        .arg(&bad)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success() && said.contains("three finite angles"),
        "{said}"
    );
    assert!(!bad.exists());
}

/// A scene whose environment is `env` turned by `rotate` (a TOML array, or nothing), seen
/// by a 64x48 camera with a chrome ball, so both camera rays and reflections see it.
fn scene_text(env: &Path, rotate: Option<&str>) -> String {
    let rotate = rotate.map_or(String::new(), |r| format!("rotate = {r}\n"));
    format!(
        "[camera]\neye = [0.4, 0.9, 3.0]\ntarget = [0, 0, 0]\nfov_y = 70\n\n\
         [environment]\nfile = {env:?}\n{rotate}\n\
         [[object]]\nmesh = {{ primitive = \"uv-sphere\" }}\nmaterial = {{ type = \"mirror\" }}\n\n\
         [settings]\nsize = [64, 48]\n"
    )
}

#[test]
fn rotate_turns_the_map_as_a_scenes_environment_rotate_does() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("dirs.exr");
    direction_panorama(&src);
    let angles = [20.0f32, 90.0, -35.0];
    let convert = |flag: &str, name: &str| {
        let out = dir.path().join(name);
        let mut c = speculum();
        c.args(["convert", "-q", "--filter", "bilinear", "--rotate", flag])
            .arg(&src)
            .arg(&out);
        ok(c);
        out
    };
    let turned = convert("20,90,-35", "turned.exr");
    let wrong = convert("-20,-90,35", "wrong.exr");

    // What the rasterizer and the tracer sample: the scene's environment, its rotate applied.
    let text = scene_text(&src, Some("[20, 90, -35]"));
    let scene = scene::from_str(&text, "turned.toml", dir.path()).unwrap();
    let env = scene::SceneEnvironment::load(&scene.environment).unwrap();
    let out = load_envmap(&turned, None, None).unwrap().map;
    let bad = load_envmap(&wrong, None, None).unwrap().map;
    let (mut worst, mut worst_bad) = (0.0f32, 0.0f32);
    for k in 0..4000 {
        let d = fibonacci_direction(k, 4000);
        let want = env.sample(d);
        worst = worst.max((out.as_env().sample(d) - want).abs().max_element());
        worst_bad = worst_bad.max((bad.as_env().sample(d) - want).abs().max_element());
    }
    eprintln!("convert --rotate vs scene rotate: {worst}, inverse {worst_bad}");
    // measured 9.7e-5: two bilinear lookups of a 256-wide direction panorama against one;
    // the inverse turn 1.0
    assert!(
        worst < 1.3e-4,
        "convert --rotate vs the scene's rotate: {worst}"
    );
    assert!(
        worst_bad > 0.5,
        "the inverse turn agrees within {worst_bad}"
    );
    assert_eq!(
        scene.environment.rotation,
        scene::environment::rotation_from_degrees(Vec3::from(angles)),
        "the scene reads `rotate` as convert --rotate does"
    );

    // The same through the tracer: the turned scene vs the pre-turned map unturned.
    let trace = |text: String, name: &str| {
        let scene_path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&scene_path, text).unwrap();
        let picture = dir.path().join(format!("{name}.exr"));
        let mut c = speculum();
        c.args(["trace", "-q", "-o"]).arg(&picture).arg(&scene_path);
        ok(c);
        load_image(&picture).unwrap()
    };
    let a = trace(text, "scene_turned");
    let b = trace(scene_text(&turned, None), "map_turned");
    let c = trace(scene_text(&wrong, None), "map_wrong");
    let diff = |x: &image::Rgb32FImage, y: &image::Rgb32FImage| {
        compare::max_abs(x.as_raw().as_slice(), y.as_raw().as_slice())
    };
    let (good, bad) = (diff(&a, &b), diff(&a, &c));
    eprintln!("traced: {good}, inverse {bad}");
    // measured 1.0e-4 (the converted map's one extra bilinear lookup); the inverse turn 1.0
    assert!(
        good < 1.4e-4,
        "traced: turned scene vs turned map differ by {good}"
    );
    assert!(bad > 0.5, "traced: the inverse turn differs only by {bad}");
}

#[test]
fn a_sphere_map_that_is_not_square_is_refused_or_cropped_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let photo = dir.path().join("ball.png");
    // A 1000x784 "photo": the centred 784² square is the ball, the side bands are marked red.
    image::RgbImage::from_fn(1000, 784, |x, _| {
        if (108..892).contains(&x) {
            image::Rgb([40, 90, 200])
        } else {
            image::Rgb([255, 0, 0])
        }
    })
    .save(&photo)
    .unwrap();
    let out = dir.path().join("ball_out.png");
    let mut c = speculum();
    c.args(["convert", "--from", "sphere"])
        .arg(&photo)
        .arg(&out);
    let err = fails(c);
    assert!(
        err.contains("1000x784") && err.contains("784x784") && err.contains("--crop"),
        "{err}"
    );
    assert!(
        !out.exists(),
        "a refused conversion wrote {}",
        out.display()
    );

    let mut c = speculum();
    c.args(["convert", "--from", "sphere", "--crop"])
        .arg(&photo)
        .arg(&out);
    let run = c.output().unwrap();
    assert!(run.status.success());
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(
        said.contains("1000x784 cropped to its centred 784x784"),
        "{said}"
    );
    let img = common::load(&out);
    assert_eq!(img.dimensions(), (784, 784));
    assert!(
        img.pixels().all(|p| p.0[0] < 128),
        "a side band survived the crop"
    );

    // --crop on something that is not a sphere map says so.
    let pano = dir.path().join("pano.png");
    image::RgbImage::new(64, 32).save(&pano).unwrap();
    let mut c = speculum();
    c.args(["convert", "--crop"])
        .arg(&pano)
        .arg(dir.path().join("x.png"));
    let err = fails(c);
    assert!(err.contains("--crop") && err.contains("equirect"), "{err}");
}

#[test]
fn a_png_in_openexrs_convention_is_read_right_when_named() {
    let dir = tempfile::tempdir().unwrap();
    // An 8-bit preview laid out as OpenEXR's latlong: no attribute says so.
    let preview = dir.path().join("preview.png");
    write_envmap(
        &DirectionColor,
        &preview,
        Layout::OpenExrLatLong,
        256,
        &ConvertOptions::bilinear(),
        &SaveOptions::default(),
    )
    .unwrap();
    let error_of = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut c = speculum();
        c.args(["convert", "-q", "--to", "hcross", "--size", "256x192"])
            .args(extra)
            .arg(&preview)
            .arg(&out);
        ok(c);
        let map = load_envmap(&out, None, None).unwrap().map;
        let mut worst = 0.0f32;
        for k in 0..2000 {
            let d = fibonacci_direction(k, 2000);
            worst = worst.max((decoded(map.as_env().sample(d)) - d).length());
        }
        worst
    };
    let named = error_of(&["--from", "openexr-latlong"], "named.exr");
    let guessed = error_of(&[], "guessed.exr");
    eprintln!("OpenEXR-convention PNG: named {named}, guessed {guessed}");
    // measured 0.0082: the preview's 8-bit sRGB quantization of a direction field; read in
    // our convention, 2.0
    assert!(named < 0.011, "read as OpenEXR's latlong: off by {named}");
    // Read in our convention instead, the map is half a turn round.
    assert!(guessed > 1.0, "read as ours: off by only {guessed}");
}

#[test]
fn default_sizes_keep_the_resolution_and_a_same_layout_copy_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hdri/studio.hdr");
    let cube = dir.path().join("cube.exr");
    let mut c = speculum();
    c.args(["convert", "-q", "--to", "vstrip"])
        .arg(&data)
        .arg(&cube);
    ok(c);
    // 1024 columns: ⌈1024/π⌉ = 326 texels a face.
    let EnvMapImage::Cube(map) = load_envmap(&cube, None, None).unwrap().map else {
        panic!("not a cube map");
    };
    assert_eq!(map.size(), 326);
    // Into its own layout at its own size: the texels themselves (.hdr -> f32 .exr).
    let copy = dir.path().join("copy.exr");
    let mut c = speculum();
    c.args(["convert", "-q"]).arg(&data).arg(&copy);
    ok(c);
    let pixels = |p: &Path| {
        load_envmap(p, None, None)
            .unwrap()
            .map
            .single_image()
            .unwrap()
            .0
    };
    assert_eq!(pixels(&copy), pixels(&data));
}
