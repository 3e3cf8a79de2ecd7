//! Bad input: every failure is an error naming the file, never a panic, and never leaves a
//! half-written output behind.

use std::path::Path;

use envmap::io::{SaveOptions, load_envmap, write_envmap};
use envmap::procedural::DirectionColor;
use envmap::{ConvertOptions, EnvMapError, Layout};
use image::{Rgb, RgbImage};

fn face(n: u32) -> RgbImage {
    RgbImage::from_pixel(n, n, Rgb([120, 80, 40]))
}

fn write_faces(dir: &Path, sizes: [(u32, u32); 6], names: [&str; 6]) {
    std::fs::create_dir_all(dir).unwrap();
    for (name, (w, h)) in names.iter().zip(sizes) {
        RgbImage::from_pixel(w, h, Rgb([1, 2, 3]))
            .save(dir.join(format!("{name}.png")))
            .unwrap();
    }
}

fn message(r: envmap::Result<envmap::io::LoadedEnvMap>) -> String {
    match r {
        Ok(l) => panic!("loaded as {}", l.layout),
        Err(e) => e.to_string(),
    }
}

const PX: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

#[test]
fn face_folders_with_a_missing_a_non_square_or_a_mismatched_face() {
    let tmp = tempfile::tempdir().unwrap();
    let ok = [(8, 8); 6];

    let missing = tmp.path().join("missing");
    write_faces(&missing, ok, PX);
    std::fs::remove_file(missing.join("ny.png")).unwrap();
    let m = message(load_envmap(&missing, None, None));
    assert!(
        m.contains("missing") && m.contains("-Y") && m.contains("ny."),
        "{m}"
    );

    let skew = tmp.path().join("skew");
    let mut sizes = ok;
    sizes[4] = (8, 9);
    write_faces(&skew, sizes, PX);
    let m = message(load_envmap(&skew, None, None));
    assert!(
        m.contains("pz.png") && m.contains("8x9") && m.contains("square"),
        "{m}"
    );

    let odd = tmp.path().join("odd");
    let mut sizes = ok;
    sizes[2] = (16, 16);
    write_faces(
        &odd,
        sizes,
        ["posx", "negx", "posy", "negy", "posz", "negz"],
    );
    let m = message(load_envmap(&odd, None, None));
    assert!(
        m.contains("posy.png") && m.contains("16x16") && m.contains("8x8"),
        "{m}"
    );

    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let m = message(load_envmap(&empty, None, None));
    assert!(m.contains("empty") && m.contains("+X"), "{m}");

    // The LearnOpenGL names load too.
    let words = tmp.path().join("words");
    write_faces(
        &words,
        ok,
        ["right", "left", "top", "bottom", "front", "back"],
    );
    assert_eq!(
        load_envmap(&words, None, None).unwrap().layout,
        Layout::Faces
    );
}

#[test]
fn crosses_with_the_wrong_aspect_and_unknown_aspects_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("cross.png");
    RgbImage::new(40, 31).save(&p).unwrap();
    let m = message(load_envmap(&p, Some(Layout::HCross), None));
    assert!(
        m.contains("cross.png") && m.contains("4:3") && m.contains("40x31"),
        "{m}"
    );
    let m = message(load_envmap(&p, None, None));
    assert!(m.contains("cross.png") && m.contains("--from"), "{m}");
    let m = message(load_envmap(&p, Some(Layout::VStrip), None));
    assert!(m.contains("1:6"), "{m}");
    let square = tmp.path().join("sq.png");
    face(16).save(&square).unwrap();
    let m = message(load_envmap(&square, Some(Layout::Paraboloid), None));
    assert!(m.contains("sq.png") && m.contains("2:1"), "{m}");
}

#[test]
fn unknown_layout_names_list_the_known_ones() {
    let e = Layout::parse("cubemap").unwrap_err();
    assert!(matches!(e, EnvMapError::UnknownLayout { .. }));
    let m = e.to_string();
    assert!(m.contains("cubemap") && m.contains("octahedral"), "{m}");
}

#[test]
fn truncated_and_corrupt_maps_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("pano.hdr");
    write_envmap(
        &DirectionColor,
        &good,
        Layout::Equirect,
        64,
        &ConvertOptions::bilinear(),
        &SaveOptions::default(),
    )
    .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = tmp.path().join("pano_cut.hdr");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let m = message(load_envmap(&cut, None, None));
    assert!(m.contains("pano_cut.hdr"), "{m}");
    let exr = tmp.path().join("pano.exr");
    write_envmap(
        &DirectionColor,
        &exr,
        Layout::Equirect,
        64,
        &ConvertOptions::bilinear(),
        &SaveOptions::default(),
    )
    .unwrap();
    let bytes = std::fs::read(&exr).unwrap();
    let cut = tmp.path().join("pano_cut.exr");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let m = message(load_envmap(&cut, None, None));
    assert!(m.contains("pano_cut.exr"), "{m}");
    let junk = tmp.path().join("junk.jpg");
    std::fs::write(&junk, b"\xff\xd8\xff\xe0 definitely not a jpeg").unwrap();
    let m = message(load_envmap(&junk, None, None));
    assert!(m.contains("junk.jpg"), "{m}");
}

#[test]
fn failed_writes_leave_no_output_and_keep_what_was_there() {
    let tmp = tempfile::tempdir().unwrap();
    let opts = ConvertOptions::bilinear();
    // An extension we cannot write: nothing is created.
    let bad = tmp.path().join("out.tiff");
    let e = write_envmap(
        &DirectionColor,
        &bad,
        Layout::Equirect,
        32,
        &opts,
        &SaveOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("out.tiff"), "{e}");
    assert!(!bad.exists());
    // A folder that does not exist: an error naming it, no stray temporary files.
    let nowhere = tmp.path().join("no/such/dir/out.png");
    let e = write_envmap(
        &DirectionColor,
        &nowhere,
        Layout::Equirect,
        32,
        &opts,
        &SaveOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("out.png"), "{e}");
    // A successful write replaces the old file whole and leaves no temporary behind.
    let out = tmp.path().join("pano.png");
    std::fs::write(&out, b"old").unwrap();
    write_envmap(
        &DirectionColor,
        &out,
        Layout::Equirect,
        32,
        &opts,
        &SaveOptions::default(),
    )
    .unwrap();
    assert!(image::open(&out).is_ok());
    let names: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["pano.png"], "{names:?}");
    // A zero size is refused before anything is written.
    let e = write_envmap(
        &DirectionColor,
        &out,
        Layout::HCross,
        0,
        &opts,
        &SaveOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, EnvMapError::InvalidArgument(_)));
}

#[test]
fn absurd_sizes_are_refused_before_anything_is_allocated() {
    use envmap::{CubeMap, DualParaboloid, Equirect, Octahedral, SphereMap};
    let env = DirectionColor;
    let huge = 200_000;
    let errors = [
        CubeMap::new(huge).map(|_| ()),
        Equirect::new(2 * huge, huge).map(|_| ()),
        SphereMap::from_env(&env, huge, glam::Mat3::IDENTITY).map(|_| ()),
        Octahedral::from_env(&env, huge).map(|_| ()),
        DualParaboloid::from_env(&env, huge).map(|_| ()),
    ];
    for (e, what) in errors.into_iter().zip([
        "a cube map",
        "an equirectangular map",
        "a sphere map",
        "an octahedral map",
        "a dual-paraboloid map",
    ]) {
        let msg = e.expect_err(what).to_string();
        assert!(
            msg.contains(what) && msg.contains("GiB") && msg.contains("limit"),
            "{what}: {msg}"
        );
    }
    // Writers too, in every layout, OpenEXR's own convention included; and nothing written.
    let tmp = tempfile::tempdir().unwrap();
    for (name, layout) in [
        ("cross.exr", Layout::HCross),
        ("pano.exr", Layout::Equirect),
        ("pano.hdr", Layout::Equirect),
        ("ball.png", Layout::Sphere),
    ] {
        let path = tmp.path().join(name);
        let r = write_envmap(
            &env,
            &path,
            layout,
            huge,
            &ConvertOptions::bilinear(),
            &SaveOptions::default(),
        );
        let msg = r.map(|_| ()).expect_err(name).to_string();
        assert!(msg.contains("GiB"), "{name}: {msg}");
        assert!(!path.exists(), "{name} was written");
    }
    // Sizes that fit are not refused by the check.
    assert!(CubeMap::new(1024).is_ok());
}

#[test]
fn an_openexr_header_claiming_a_huge_image_is_refused_before_decoding() {
    // An 8 KB file (a small OpenEXR image whose data window was edited) claiming
    // 100000 x 100000 pixels: the decoder would allocate 120 GB for it.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/claims_100000x100000.exr");
    let m = message(load_envmap(&path, None, None));
    assert!(
        m.contains("claims_100000x100000.exr") && m.contains("100000x100000 pixels"),
        "{m}"
    );
    let e = envmap::io::load_image(&path)
        .expect_err("huge header")
        .to_string();
    assert!(e.contains("100000x100000"), "{e}");
}

#[cfg(unix)]
#[test]
fn devices_are_not_read_as_maps() {
    // `/dev/zero` would be read until memory runs out.
    let e = match load_envmap(Path::new("/dev/zero"), Some(Layout::Equirect), None) {
        Ok(_) => panic!("/dev/zero loaded"),
        Err(e) => e,
    };
    let reason = std::error::Error::source(&e).map(|s| s.to_string());
    assert!(e.to_string().contains("/dev/zero"), "{e}");
    assert!(
        reason
            .as_deref()
            .is_some_and(|r| r.contains("not a regular file")),
        "{e}: {reason:?}"
    );
}
