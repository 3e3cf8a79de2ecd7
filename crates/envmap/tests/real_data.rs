//! Tests on the real data of `data/` (see its README): the Humus cube, the Poly Haven
//! panoramas and ILM's OpenEXR environment maps.

use std::path::{Path, PathBuf};

use compare::psnr;
use envmap::io::load_envmap;
use envmap::metrics::fibonacci_direction;
use envmap::{ConvertOptions, CubeMap, EnvMapImage, Environment, Equirect, Layout, Transformed};
use glam::{Mat3, Vec3};

fn data(rel: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data")).join(rel)
}

fn load(rel: &str) -> EnvMapImage {
    load_envmap(&data(rel), None, None)
        .unwrap_or_else(|e| panic!("{e}"))
        .map
}

/// The displayed (sRGB-encoded, clamped) values of a linear RGB buffer, for PSNR of 8-bit
/// content in the domain it was stored in.
fn display(raw: &[f32]) -> Vec<f32> {
    raw.iter()
        .map(|&v| envmap::io::srgb::linear_to_srgb(v))
        .collect()
}

/// Reinhard tone mapping then sRGB: PSNR of HDR content as it would be viewed, with the
/// sun's thousands compressed into [0, 1) instead of dominating the error.
fn tonemapped(raw: &[f32]) -> Vec<f32> {
    raw.iter()
        .map(|&v| envmap::io::srgb::linear_to_srgb(v.max(0.0) / (1.0 + v.max(0.0))))
        .collect()
}

fn cube_raw(c: &CubeMap) -> Vec<f32> {
    c.faces().iter().flat_map(|f| f.as_raw().clone()).collect()
}

fn median(mut v: Vec<f32>) -> f32 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Median over `n` directions of |a − b| / (|b| + eps) on luminance.
fn median_relative_difference(a: &dyn Environment, b: &dyn Environment, n: usize) -> f32 {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    median(
        (0..n)
            .map(|k| {
                let d = fibonacci_direction(k, n);
                let (x, y) = (lum(a.sample(d)), lum(b.sample(d)));
                (x - y).abs() / (y.abs() + 1e-3)
            })
            .collect(),
    )
}

#[test]
fn humus_cube_to_equirect_and_back_keeps_40_db() {
    let EnvMapImage::Cube(cube) = load("cubemaps/humus_bridge2") else {
        panic!("a face folder loads as a cube map")
    };
    assert_eq!(cube.size(), 1024);
    let opts = ConvertOptions::bilinear();
    // Equal resolution: a 1024² cube holds 6.3 Mtexels, its 4096x2048 panorama 8.4.
    let eq = Equirect::from_env_with(&cube, 4096, 2048, &opts).unwrap();
    let back = CubeMap::from_env_with(&eq, 1024, &opts).unwrap();
    let p = psnr(&display(&cube_raw(&back)), &display(&cube_raw(&cube)), 1.0);
    eprintln!("humus cube -> equirect 4096x2048 -> cube 1024: {p:.2} dB (sRGB domain)");
    // measured 42.41 dB; 41 dB allows 1.38x the squared error of today's round trip
    assert!(p >= 41.0, "round trip PSNR {p:.2} dB");
}

#[test]
fn studio_equirect_to_cube_and_back_keeps_40_db() {
    let EnvMapImage::Equirect(eq) = load("hdri/studio.hdr") else {
        panic!("a 2:1 .hdr loads as a panorama")
    };
    assert_eq!((eq.width(), eq.height()), (1024, 512));
    let opts = ConvertOptions::bilinear();
    // Equal resolution: faces of W/π = 326 texels, whose centre texels subtend the angle of
    // a panorama texel at the equator (2/n = 2π/W); everywhere else a face is finer. (The
    // common W/4 = 256 is 1.27x coarser at face centres: 38.4 dB here.)
    let cube = CubeMap::from_env_with(&eq, 326, &opts).unwrap();
    let back = Equirect::from_env_with(&cube, 1024, 512, &opts).unwrap();
    let (a, b) = (back.to_image(), eq.to_image());
    let p = psnr(&tonemapped(a.as_raw()), &tonemapped(b.as_raw()), 1.0);
    eprintln!("studio equirect 1024x512 -> cube 326 -> equirect: {p:.2} dB (tone-mapped)");
    assert!(p >= 40.0, "round trip PSNR {p:.2} dB");
    // Twice the resolution in between leaves only the bilinear blur of the way back.
    let cube = CubeMap::from_env_with(&eq, 652, &opts).unwrap();
    let back = Equirect::from_env_with(&cube, 1024, 512, &opts).unwrap();
    let p2 = psnr(
        &tonemapped(back.to_image().as_raw()),
        &tonemapped(b.as_raw()),
        1.0,
    );
    eprintln!("studio equirect 1024x512 -> cube 652 -> equirect: {p2:.2} dB (tone-mapped)");
    assert!(p2 >= 43.0 && p2 > p, "round trip PSNR {p2:.2} dB");
}

#[test]
fn stage_cube_and_latlong_agree_through_our_lookups_and_a_mirror_breaks_them() {
    let cube = load("openexr_envmaps/StageEnvCube.exr");
    let latlong = load("openexr_envmaps/StageEnvLatLong.exr");
    assert!(
        matches!(cube, EnvMapImage::ExrCube(_)),
        "envmap=cube loads as OpenEXR's cube map"
    );
    assert!(
        matches!(latlong, EnvMapImage::ExrLatLong(_)),
        "envmap=latlong as OpenEXR's panorama"
    );
    let (c, l) = (cube.as_env(), latlong.as_env());
    let same = median_relative_difference(c, l, 4000);
    let mz = Transformed::new(c, Mat3::from_diagonal(Vec3::new(1.0, 1.0, -1.0)));
    let mx = Transformed::new(c, Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)));
    let (dz, dx) = (
        median_relative_difference(&mz, l, 4000),
        median_relative_difference(&mx, l, 4000),
    );
    eprintln!(
        "StageEnv cube vs latlong: median rel. diff {same:.4}; z mirrored {dz:.3}, x mirrored {dx:.3}"
    );
    // The data README measured 0.9% (same) against 62% and 68% (mirrored); we measure 0.44%,
    // and 0.6% allows 1.4x that.
    assert!(same < 0.006, "cube and latlong disagree: {same}");
    assert!(
        dz > 0.3 && dx > 0.3,
        "a mirrored lookup should disagree: {dz}, {dx}"
    );
}

/// Mean luminance along the great-circle arc from `from` towards `to`, at 1.5°..6°.
fn arc_luminance(env: &dyn Environment, from: Vec3, to: Vec3) -> f32 {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let steps = 19;
    (0..steps)
        .map(|k| {
            let a = (1.5 + 4.5 * k as f32 / (steps - 1) as f32).to_radians();
            lum(env.sample(from * a.cos() + to * a.sin()))
        })
        .sum::<f32>()
        / steps as f32
}

#[test]
fn orientation_maps_put_their_printed_axes_where_our_convention_does() {
    // ILM's Orientation maps draw, at the centre of each face of the world, two short axis
    // lines towards the two other *positive* axes (e.g. at -Z towards +X and +Y), labelled
    // X, Y, Z, next to the face's own label. Along those arcs the map is dark (the black
    // line); along the arcs towards the negative axes it is white paper or blue text.
    let axes = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ];
    for file in ["OrientationLatLong.exr", "OrientationCube.exr"] {
        let map = load(&format!("openexr_envmaps/{file}"));
        let env = map.as_env();
        let mut worst_ratio = 0.0f32;
        for face in axes {
            for other in [Vec3::X, Vec3::Y, Vec3::Z] {
                if other.dot(face).abs() > 0.5 {
                    continue;
                }
                let toward = arc_luminance(env, face, other);
                let away = arc_luminance(env, face, -other);
                eprintln!("{file}: at {face} towards +{other}: {toward:.3}, towards -: {away:.3}");
                worst_ratio = worst_ratio.max(toward / away);
            }
        }
        eprintln!("{file}: worst line/no-line luminance ratio {worst_ratio:.3}");
        assert!(
            worst_ratio < 0.5,
            "{file}: axis lines not where our convention puts them"
        );
    }
    let cube = load("openexr_envmaps/OrientationCube.exr");
    let latlong = load("openexr_envmaps/OrientationLatLong.exr");
    let mirrored = Transformed::new(
        cube.as_env(),
        Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)),
    );
    let (same, mx) = (
        mean_abs_difference(cube.as_env(), latlong.as_env(), 20_000),
        mean_abs_difference(&mirrored, latlong.as_env(), 20_000),
    );
    eprintln!("Orientation cube vs latlong: mean abs difference {same:.4}, x mirrored {mx:.4}");
    assert!(
        same < 0.02 && mx > 3.0 * same,
        "Orientation cube vs latlong: {same}, mirrored {mx}"
    );
}

/// Mean over `n` directions of the absolute RGB difference (the Orientation maps are mostly
/// white paper, so a median says nothing).
fn mean_abs_difference(a: &dyn Environment, b: &dyn Environment, n: usize) -> f32 {
    (0..n)
        .map(|k| {
            let d = fibonacci_direction(k, n);
            (a.sample(d) - b.sample(d)).abs().element_sum() / 3.0
        })
        .sum::<f32>()
        / n as f32
}

#[test]
fn dwab_files_decode_to_the_same_halves_as_their_zip_copies() {
    // exr 1.74 decodes DWAB. The README's ZIP copies hold the halves OpenImageIO decodes;
    // the exr crate's DWA decoder differs from it in about 1 sample in 4000 by under 1%.
    for name in ["studio", "sunset"] {
        let dwab = envmap::io::load_image(data(&format!("hdri/{name}_512x256_dwab.exr")))
            .unwrap_or_else(|e| panic!("{e}"));
        let zip = envmap::io::load_image(data(&format!("hdri/{name}_512x256_zip.exr"))).unwrap();
        assert_eq!(dwab.dimensions(), (512, 256));
        let (mut differing, mut worst) = (0usize, 0.0f32);
        for (a, b) in dwab.as_raw().iter().zip(zip.as_raw()) {
            if a.to_bits() != b.to_bits() {
                differing += 1;
                worst = worst.max((a - b).abs() / b.abs().max(1e-4));
            }
        }
        let n = dwab.as_raw().len();
        eprintln!(
            "{name}: DWAB vs ZIP: {differing} of {n} samples differ, worst by {:.2}%",
            100.0 * worst
        );
        // measured 107 and 94 samples, worst 0.88% and 0.26%; 140 and 1.2% allow 1.3x and 1.4x
        assert!(
            differing <= 140 && worst < 0.012,
            "{name}: {differing} differ, worst {worst}"
        );
    }
}

#[test]
fn a_codec_the_decoder_lacks_is_named_in_the_error() {
    // The decoder lacks HTJ2K: patch a copy of a DWAB file's `compression` attribute to
    // HTJ2K256 (value 10) and read it.
    let mut bytes = std::fs::read(data("hdri/studio_512x256_dwab.exr")).unwrap();
    let key = b"compression\0compression\0\x01\0\0\0";
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("compression attribute")
        + key.len();
    assert_eq!(bytes[at], 9, "DWAB is compression 9");
    bytes[at] = 10;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("studio_htj2k.exr");
    std::fs::write(&path, &bytes).unwrap();
    let msg = match envmap::io::load_image(&path) {
        Ok(_) => panic!("an HTJ2K file decoded"),
        Err(e) => e.to_string(),
    };
    assert!(
        msg.contains("studio_htj2k.exr") && msg.contains("HTJ2K256"),
        "{msg}"
    );
    assert!(matches!(
        envmap::io::load_image(&path),
        Err(envmap::EnvMapError::UnsupportedCompression { .. })
    ));
}

#[test]
fn openexr_latlong_and_cube_written_by_us_read_back_the_same() {
    let env = envmap::procedural::DirectionColor;
    let dir = tempfile::tempdir().unwrap();
    let opts = ConvertOptions::bilinear();
    for (layout, name, at_least, at_most) in [
        (Layout::OpenExrLatLong, "ll.exr", 90.0, 1.0e-4),
        (Layout::OpenExrCube, "cube.exr", 112.0, 1.0e-5),
    ] {
        let path = dir.path().join(name);
        let w =
            envmap::io::write_envmap(&env, &path, layout, 256, &opts, &Default::default()).unwrap();
        assert!(w.openexr_convention);
        let back = load_envmap(&path, None, None).unwrap();
        assert!(back.openexr_convention && back.layout == layout);
        let (p, max) = compare::env_error(back.map.as_env(), &env, 20_000);
        eprintln!(
            "{name}: written in OpenEXR's convention and read back: {p:.1} dB, max {max:.2e}"
        );
        // measured 91.4 dB, max 7.6e-5 (ll.exr) and 113.2 dB, max 7.7e-6 (cube.exr), read
        // through OpenEXR's formulas (resampled into ours on reading they were 86.4 and 102.2
        // dB): each bound allows about 1.3-1.4x today's squared error and largest error
        assert!(p > at_least && max < at_most, "{name}: {p} dB, max {max}");
    }
}

#[test]
fn equirect_aspect_is_checked_and_layouts_are_detected() {
    let l = load_envmap(&data("openexr_envmaps/StageEnvLatLong.exr"), None, None).unwrap();
    assert_eq!(l.layout, Layout::OpenExrLatLong);
    assert!(l.openexr_convention);
    let l = load_envmap(&data("openexr_envmaps/WavyLinesCube.exr"), None, None).unwrap();
    assert_eq!(l.layout, Layout::OpenExrCube);
    // Our name of the same packing keeps the convention the attribute states.
    let named = data("openexr_envmaps/WavyLinesCube.exr");
    let l = load_envmap(&named, Some(Layout::VStrip), None).unwrap();
    assert_eq!(l.layout, Layout::OpenExrCube);
    // WavyLinesSphere is a square picture, not an envmap: detected as a sphere map.
    let l = load_envmap(&data("openexr_envmaps/WavyLinesSphere.exr"), None, None).unwrap();
    assert_eq!(l.layout, Layout::Sphere);
    // Forcing a cross onto a panorama names the file and the aspect needed.
    let e = load_envmap(&data("hdri/studio.hdr"), Some(Layout::HCross), None).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("studio.hdr") && msg.contains("4:3"), "{msg}");
}

/// `speculum diff`'s PSNR of two linear images: their 8-bit sRGB encodings, peak 255.
fn srgb8_psnr(a: &image::Rgb32FImage, b: &image::Rgb32FImage) -> f64 {
    psnr(
        compare::srgb8(a).as_raw(),
        compare::srgb8(b).as_raw(),
        255.0,
    )
}

/// The pixels of a file as stored (negative values set to 0, as reading a map does).
fn pixels(rel: &str) -> image::Rgb32FImage {
    let mut img = envmap::io::load_image(data(rel)).unwrap();
    img.pixels_mut()
        .for_each(|p| p.0 = p.0.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 }));
    img
}

#[test]
fn openexr_maps_are_read_without_resampling_and_converted_in_one_lookup() {
    // Read and written back in their own convention: the very pixels.
    let dir = tempfile::tempdir().unwrap();
    for (rel, layout) in [
        ("openexr_envmaps/StageEnvCube.exr", Layout::OpenExrCube),
        (
            "openexr_envmaps/StageEnvLatLong.exr",
            Layout::OpenExrLatLong,
        ),
    ] {
        let map = load(rel);
        let out = dir.path().join("copy.exr");
        envmap::io::save_envmap(&out, &map, layout, &Default::default()).unwrap();
        assert_eq!(envmap::io::load_image(&out).unwrap(), pixels(rel), "{rel}");
    }
    // Each into the other's convention, one bilinear lookup per pixel, against the shipped
    // file of the same stage: before, reading resampled into our grid first (31.44 dB and
    // 37.25 dB), now the conversion is the one direct lookup.
    let opts = ConvertOptions::bilinear();
    let cube = load("openexr_envmaps/StageEnvCube.exr");
    let latlong = load("openexr_envmaps/StageEnvLatLong.exr");
    let ll = envmap::ExrLatLong::render(cube.as_env(), 1000, 500, &opts);
    let c = envmap::ExrCube::render(latlong.as_env(), 256, &opts);
    let p_ll = srgb8_psnr(&ll, &pixels("openexr_envmaps/StageEnvLatLong.exr"));
    let p_c = srgb8_psnr(&c, &pixels("openexr_envmaps/StageEnvCube.exr"));
    eprintln!("StageEnv cube -> latlong {p_ll:.2} dB, latlong -> cube {p_c:.2} dB");
    // measured 33.27 dB and 41.74 dB (`speculum diff` agrees)
    assert!(p_ll > 33.0 && p_c > 41.5, "{p_ll} dB, {p_c} dB");
}

#[test]
fn an_exr_intermediate_is_a_hdr_intermediate_to_within_rounding() {
    // studio.hdr -> panorama file -> read -> cube, through an .exr and through an .hdr.
    let dir = tempfile::tempdir().unwrap();
    let opts = ConvertOptions::bilinear();
    // Resampled to 1000 columns, so that its values are not already RGBE's.
    let src = envmap::convert(
        load("hdri/studio.hdr").as_env(),
        envmap::Projection::Equirect,
        1000,
        &opts,
    )
    .unwrap();
    let n = src.size_keeping_resolution(envmap::Projection::Cube);
    let cube_of = |map: &EnvMapImage| {
        let EnvMapImage::Cube(c) =
            envmap::convert(map.as_env(), envmap::Projection::Cube, n, &opts).unwrap()
        else {
            unreachable!("a cube was asked for")
        };
        cube_raw(&c)
    };
    let direct = cube_of(&src);
    let via = |name: &str| {
        let path = dir.path().join(name);
        envmap::io::save_envmap(&path, &src, Layout::Equirect, &Default::default()).unwrap();
        cube_of(&load_envmap(&path, None, None).unwrap().map)
    };
    let (exr, hdr) = (via("studio.exr"), via("studio.hdr"));
    // The writer stores f32: the .exr intermediate is exact.
    assert_eq!(exr, direct, "an .exr intermediate changed the round trip");
    // RGBE keeps 8 bits of mantissa m for the largest channel of a texel (128 <= m < 256)
    // and the `image` crate's encoder truncates: each value is off by less than one step,
    // 2^-7 of that channel, 2^-8 on average; a bilinear blend of four such texels stays
    // within both. Against the largest channel of each output texel:
    let (mut worst, mut sum) = (0.0f64, 0.0f64);
    for (a, b) in exr.chunks_exact(3).zip(hdr.chunks_exact(3)) {
        let m = a.iter().fold(0.0f32, |m, &v| m.max(v));
        if m <= 0.0 {
            continue;
        }
        let e = a
            .iter()
            .zip(b)
            .fold(0.0f32, |e, (&x, &y)| e.max((x - y).abs()));
        worst = worst.max(f64::from(e / m));
        sum += f64::from(e / m);
    }
    let mean = sum / (exr.len() / 3) as f64;
    eprintln!("exr vs hdr intermediate: worst {worst:.2e}, mean {mean:.2e} of the texel's peak");
    // measured worst 7.70e-3 (2^-7 = 7.81e-3), mean 3.71e-3 (2^-8 = 3.91e-3)
    assert!(mean < 2.0f64.powi(-8), "mean relative difference {mean}");
    assert!(worst < 2.0f64.powi(-7), "worst relative difference {worst}");
}
