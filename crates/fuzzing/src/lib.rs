//! The bodies of speculum's fuzz targets: each `pub fn NAME(data: &[u8])` feeds arbitrary
//! bytes through the real entry points of one reader and returns. An `Err` from the reader
//! is a correct answer to a bad input; a panic, an abort, a hang or a huge allocation is a
//! bug. `fuzz/fuzz_targets/NAME.rs` calls `NAME` under libFuzzer (nightly, `cargo fuzz`);
//! `tests/corpus.rs` calls it on every committed corpus and regression file on stable, so
//! `cargo test --workspace` keeps every input ever found harmless.
//!
//! Inputs that would legitimately take long (an image whose header claims millions of
//! pixels, a scene naming files outside its folder) are skipped, so that a target runs
//! thousands of inputs a second. `docs/fuzzing.md` lists what each target covers.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use envmap::io::{Format, SaveOptions};
use envmap::{ConvertOptions, EnvMapImage, Layout, Projection, Sampling};
use scene::mesh::obj::Normals;

/// A target's body: bytes in, a panic on a bug.
pub type Target = fn(&[u8]);

/// Every target, by name, as `fuzz/fuzz_targets/NAME.rs` and `fuzz/corpus/NAME/` name it.
pub const TARGETS: [(&str, Target); 7] = [
    ("scene", scene),
    ("obj", obj),
    ("gltf", gltf),
    ("image", image),
    ("layout", layout),
    ("convert", convert),
    ("ktx2", ktx2),
];

/// The most pixels an image may claim for [`image`](fn@image) to decode it (512 x 512).
pub const MAX_DECODE_PIXELS: u64 = 1 << 18;
/// The most pixels an image may claim for [`convert`] (and for [`image`](fn@image)'s reading in
/// every layout): 128 x 128.
pub const MAX_CONVERT_PIXELS: u64 = 1 << 14;

/// Scene text (`scene::from_str`), then its summary and, when cheap, its environment and
/// sphere maps loaded. Relative file references resolve in a folder holding a tiny OBJ, a
/// glTF, two PNG maps and a folder of faces (see [`fixtures`]); text that could name a
/// file outside that folder (a `/`, a `..`, a `\u` escape) is skipped.
pub fn scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.contains('/') || text.contains("..") || text.contains("\\u") || text.contains("\\U") {
        return;
    }
    if heavy_tessellation(text) {
        return;
    }
    let dir = fixtures();
    let Ok(scene) = scene::from_str(text, "fuzz.toml", dir) else {
        return;
    };
    let _ = scene.summary();
    // What a front end checks first: the scene's memory estimate (reads map headers).
    let _ = scene::memory::estimate(&scene);
    let small_bake = scene.environment.bake.as_ref().is_none_or(|b| b.size <= 32);
    let builtin = matches!(
        scene.environment.source,
        scene::EnvironmentSource::Builtin(_)
    );
    if small_bake && !builtin {
        let _ = scene::SceneEnvironment::load(&scene.environment);
    }
    for object in &scene.objects {
        if let scene::ObjectEnvironment::SphereMap(scene::SphereMapSource::File { path, origin }) =
            &object.environment
        {
            let _ = scene::scene_environment::load_sphere_map(
                path,
                glam::Mat3::IDENTITY,
                origin.as_ref(),
            );
        }
    }
}

/// Whether scene text asks for a primitive finer than a fuzzing run affords: `segments`,
/// `rings` or `sides` above 512 or `subdivisions` above 5 (an icosphere of 8 subdivisions
/// is 1.3 million triangles: within the format's limits, and seconds to build).
fn heavy_tessellation(text: &str) -> bool {
    [
        ("segments", 512),
        ("rings", 512),
        ("sides", 512),
        ("subdivisions", 5),
    ]
    .iter()
    .any(|&(key, max)| {
        text.match_indices(key).any(|(i, _)| {
            let rest = text[i + key.len()..].trim_start_matches([' ', '\t', '=', '"', '\'']);
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            // A number too long for u64 is refused by the reader without work.
            digits.parse::<u64>().is_ok_and(|v| v > max)
        })
    })
}

/// Wavefront OBJ text (`scene::mesh::obj::parse_str`, as a file's bytes are read: lossy
/// UTF-8) with each normals mode; every mesh it returns must pass `Mesh::validate`.
pub fn obj(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for normals in [Normals::Auto, Normals::Smooth, Normals::Flat] {
        if let Ok(mesh) = scene::mesh::obj::parse_str(&text, normals) {
            check_mesh(&mesh, "OBJ");
        }
    }
}

/// glTF JSON or binary GLB (`scene::mesh::gltf::from_slice`, embedded and `data:` buffers
/// only); every mesh it returns must pass `Mesh::validate`.
pub fn gltf(data: &[u8]) {
    if let Ok(primitives) = scene::mesh::gltf::from_slice(data, None, Normals::Auto) {
        for p in &primitives {
            check_mesh(&p.mesh, "glTF");
        }
    }
}

fn check_mesh(mesh: &scene::Mesh, what: &str) {
    if let Err(e) = mesh.validate() {
        panic!("the {what} reader returned a mesh that fails validation: {e}");
    }
    let _ = (
        mesh.bounds(),
        mesh.signed_volume(),
        mesh.boundary_edge_count(),
    );
}

/// One image file's bytes through every decoder path of `envmap::io` (the format is
/// sniffed: PNG, JPEG, Radiance HDR, OpenEXR, and the formats refused by name), then read
/// as an environment map with its layout detected, and, for small images, in every layout.
pub fn image(data: &[u8]) {
    if claimed_pixels(data).is_none_or(|p| p > MAX_DECODE_PIXELS) {
        return;
    }
    let name = Path::new("fuzz-input");
    let Ok((img, _meta)) = envmap::io::decode_image_meta(data, name) else {
        return;
    };
    let (w, h) = img.dimensions();
    let _ = Layout::detect(w, h);
    let _ = envmap::io::load_envmap_bytes(data, name, None, None);
    if u64::from(w) * u64::from(h) <= MAX_CONVERT_PIXELS {
        for layout in Layout::ALL {
            if let Ok(loaded) = envmap::io::load_envmap_bytes(data, name, Some(layout), None) {
                // A file carrying OpenEXR's envmap attribute, asked for as `equirect` or
                // `vstrip`, stays in OpenEXR's convention of that packing.
                assert!(
                    loaded.layout == layout
                        || (loaded.openexr_convention
                            && layout.openexr_counterpart() == Some(loaded.layout)),
                    "read as {} when asked for {layout}",
                    loaded.layout
                );
                assert_eq!(loaded.map.projection(), layout.projection());
            }
        }
    }
}

/// A KTX2 file (`envmap::io::ktx2::decode_ktx2_cube`, what `convert` and the scene's IBL
/// cache read): a cube map that decodes has levels that halve down from level 0, and a
/// small one encodes back (RGBA32F) to a file that decodes to the same texels.
pub fn ktx2(data: &[u8]) {
    use envmap::io::ktx2::{Ktx2Format, decode_ktx2_cube, encode_ktx2_cube};
    let path = Path::new("fuzz-input.ktx2");
    let Ok(cube) = decode_ktx2_cube(data, path) else {
        return;
    };
    let n = cube.levels[0].size();
    for (l, level) in cube.levels.iter().enumerate() {
        assert_eq!(level.size(), (n >> l).max(1), "level {l} of a {n}² cube");
    }
    if 6 * u64::from(n) * u64::from(n) > MAX_CONVERT_PIXELS {
        return;
    }
    let bytes = encode_ktx2_cube(&cube.levels, Ktx2Format::Rgba32Float, &[])
        .expect("decoded levels encode");
    let back = decode_ktx2_cube(&bytes, path).expect("our own file decodes");
    assert_eq!(back.levels.len(), cube.levels.len());
    let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    for (a, b) in cube.levels.iter().zip(&back.levels) {
        for face in envmap::Face::ALL {
            let (fa, fb) = (a.face_image(face), b.face_image(face));
            assert!(
                fa.as_raw()
                    .iter()
                    .zip(fb.as_raw())
                    .all(|(&x, &y)| same(x, y)),
                "face {} changed in the round trip",
                face.axis_name()
            );
        }
    }
}

/// Layout detection and cube-packing arithmetic on any image size (8 bytes: width and
/// height, little-endian `u32`): a detected layout must accept the size it was detected
/// from, and a face size must tile the image exactly.
pub fn layout(data: &[u8]) {
    let Some((w, h)) = data.get(..8).map(|b| (u32_le(&b[..4]), u32_le(&b[4..8]))) else {
        return;
    };
    if let Some(l) = Layout::detect(w, h) {
        let fits = match l.projection() {
            Projection::Cube => l.cube_face_size(w, h).is_some(),
            p => EnvMapImage::single_image_fits(p, w, h),
        };
        assert!(fits, "{w}x{h} detected as {l}, which refuses that size");
    }
    for l in Layout::ALL {
        if let Some(n) = l.cube_face_size(w, h) {
            let cells = u64::from(w / n) * u64::from(h / n);
            assert_eq!(
                cells * u64::from(n) * u64::from(n),
                u64::from(w) * u64::from(h)
            );
            assert!(
                cells == 6 || cells == 12,
                "{l}: {w}x{h} in {cells} cells of {n}"
            );
        }
    }
}

fn u32_le(b: &[u8]) -> u32 {
    u32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

/// `speculum convert` end to end on a tiny image: decode, detect the layout, then write it
/// in every layout (each format and resampling in turn, at a size of 1 to 4 texels) with
/// `envmap::io::write_envmap` and read each output back in the layout written.
pub fn convert(data: &[u8]) {
    if claimed_pixels(data).is_none_or(|p| p > MAX_CONVERT_PIXELS) {
        return;
    }
    let Ok(mut loaded) = envmap::io::load_envmap_bytes(data, Path::new("fuzz-input"), None, None)
    else {
        return;
    };
    loaded.map.build_mips();
    let out = tempfile::tempdir().expect("a temporary folder");
    let size = 1 + (data.len() % 4) as u32;
    let formats = [Format::Png, Format::Hdr, Format::Exr, Format::Jpeg];
    for (k, layout) in Layout::ALL.into_iter().enumerate() {
        let format = formats[k % formats.len()];
        let sampling = <Sampling as vocab::Vocabulary>::ALL[k % 3];
        let path: PathBuf = if layout == Layout::Faces {
            out.path().join("faces")
        } else {
            out.path().join(format!("{k}.{}", format.extension()))
        };
        let conv = ConvertOptions {
            sampling,
            ..ConvertOptions::default()
        };
        let save = SaveOptions {
            face_format: format,
            ..SaveOptions::default()
        };
        let written =
            envmap::io::write_envmap(loaded.map.as_env(), &path, layout, size, &conv, &save)
                .unwrap_or_else(|e| panic!("writing a {size}-texel {layout} failed: {e}"));
        let back = envmap::io::load_envmap(&path, Some(layout), None)
            .unwrap_or_else(|e| panic!("reading back the {layout} just written failed: {e}"));
        assert_eq!(back.map.projection(), layout.projection());
        assert!(!written.files.is_empty());
    }
}

/// The pixels an image file's header claims (`None`: not an image header we can read, or
/// a size that does not fit in `u64`), read without decoding any pixel.
pub fn claimed_pixels(data: &[u8]) -> Option<u64> {
    if data.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(data), false).ok()?;
        return meta
            .headers
            .iter()
            .map(|h| h.layer_size.area() as u64)
            .try_fold(0u64, u64::checked_add);
    }
    let reader = ::image::ImageReader::new(Cursor::new(data))
        .with_guessed_format()
        .ok()?;
    let (w, h) = reader.into_dimensions().ok()?;
    u64::from(w).checked_mul(u64::from(h))
}

/// The folder a fuzzed scene's relative paths resolve in, made once per process: `m.obj`
/// (a triangle), `m.gltf` (the repository's `scenes/meshes/cubes.gltf`), `e.png` (an 8x4
/// equirectangular map), `s.png` (a 4x4 sphere map) and `faces/` (six 2x2 faces).
pub fn fixtures() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let p = dir.path();
        std::fs::write(
            p.join("m.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
        )
        .expect("fixture written");
        std::fs::write(
            p.join("m.gltf"),
            include_bytes!("../../../scenes/meshes/cubes.gltf"),
        )
        .expect("fixture written");
        let sky = envmap::procedural::Sky::default();
        let conv = ConvertOptions::default();
        let save = SaveOptions::default();
        for (name, layout, size) in [
            ("e.png", Layout::Equirect, 8),
            ("s.png", Layout::Sphere, 4),
            ("faces", Layout::Faces, 2),
        ] {
            envmap::io::write_envmap(&sky, &p.join(name), layout, size, &conv, &save)
                .expect("fixture written");
        }
        dir
    })
    .path()
}
