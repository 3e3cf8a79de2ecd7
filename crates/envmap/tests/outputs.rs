//! What a write may replace (regular files; symlinks written through; folders and devices
//! refused; hard links split), sets written all or none, temporary files on a signal, and
//! bad radiance clamped on reading.

use std::path::{Path, PathBuf};

use envmap::io::{FileSet, SaveOptions, load_envmap, load_envmap_bytes, write_file_atomic};
use envmap::{EnvMapImage, Layout};
use image::Rgb32FImage;

/// The names in a folder, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn refused(path: &Path) -> String {
    match write_file_atomic(path, b"new") {
        Ok(()) => panic!("{}: the write was not refused", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_folder_is_refused_and_left_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("x.png");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("inside"), b"kept").unwrap();
    let m = refused(&dir);
    assert!(m.contains("x.png: is a folder"), "{m}");
    assert_eq!(std::fs::read(dir.join("inside")).unwrap(), b"kept");
    assert_eq!(names(tmp.path()), ["x.png"]);
}

#[cfg(unix)]
#[test]
fn devices_and_pipes_are_refused() {
    use std::os::unix::fs::FileTypeExt;
    let tmp = tempfile::tempdir().unwrap();
    // A symlink to /dev/null: the write would go through it to the device.
    let null = tmp.path().join("null.png");
    std::os::unix::fs::symlink("/dev/null", &null).unwrap();
    let m = refused(&null);
    assert!(
        m.contains("null.png: is a device (through a symlink, /dev/null)"),
        "{m}"
    );
    assert!(
        std::fs::symlink_metadata(&null)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let fifo = tmp.path().join("fifo.png");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let m = refused(&fifo);
    assert!(m.contains("fifo.png: is a named pipe"), "{m}");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(names(tmp.path()), ["fifo.png", "null.png"]);
}

#[cfg(unix)]
#[test]
fn a_symlink_is_written_through_to_its_target() {
    let tmp = tempfile::tempdir().unwrap();
    let real = tmp.path().join("real.png");
    std::fs::write(&real, b"old").unwrap();
    // Two levels, relative: out.png -> mid.png -> real.png.
    let mid = tmp.path().join("mid.png");
    let out = tmp.path().join("out.png");
    std::os::unix::fs::symlink("real.png", &mid).unwrap();
    std::os::unix::fs::symlink("mid.png", &out).unwrap();
    write_file_atomic(&out, b"new").unwrap();
    assert_eq!(std::fs::read(&real).unwrap(), b"new");
    assert_eq!(
        std::fs::read_link(&out).unwrap(),
        PathBuf::from("mid.png"),
        "the symlink was replaced"
    );
    assert_eq!(std::fs::read_link(&mid).unwrap(), PathBuf::from("real.png"));
    // A dangling symlink: the file it names is created.
    let dangling = tmp.path().join("dangling.png");
    std::os::unix::fs::symlink("made.png", &dangling).unwrap();
    write_file_atomic(&dangling, b"made").unwrap();
    assert_eq!(std::fs::read(tmp.path().join("made.png")).unwrap(), b"made");
    assert_eq!(
        names(tmp.path()),
        ["dangling.png", "made.png", "mid.png", "out.png", "real.png"]
    );
}

#[test]
fn a_hard_link_is_split_its_other_name_keeps_the_old_contents() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a.png");
    let b = tmp.path().join("b.png");
    std::fs::write(&a, b"old").unwrap();
    std::fs::hard_link(&a, &b).unwrap();
    write_file_atomic(&a, b"new").unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), b"new");
    assert_eq!(std::fs::read(&b).unwrap(), b"old");
}

#[test]
fn a_long_legal_name_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    // 250 bytes: legal; a temporary name holding all of it would not be.
    let name = format!("{}.png", "n".repeat(246));
    assert_eq!(name.len(), 250);
    let p = tmp.path().join(&name);
    write_file_atomic(&p, b"ok").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"ok");
    assert_eq!(names(tmp.path()), [name]);
}

#[test]
fn a_set_with_one_bad_destination_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let files: Vec<(PathBuf, Vec<u8>)> = ["a.png", "b.png", "c.png"]
        .iter()
        .map(|n| (tmp.path().join(n), n.as_bytes().to_vec()))
        .collect();
    std::fs::write(&files[0].0, b"old a").unwrap();
    std::fs::create_dir(&files[2].0).unwrap();
    let m = envmap::io::write_all_atomic(&files)
        .unwrap_err()
        .to_string();
    assert!(m.contains("c.png: is a folder"), "{m}");
    assert_eq!(std::fs::read(&files[0].0).unwrap(), b"old a");
    assert_eq!(names(tmp.path()), ["a.png", "c.png"]);
    // A set dropped before its commit leaves nothing either.
    let mut set = FileSet::new();
    set.add_bytes(&files[1].0, b"b").unwrap();
    assert_eq!(set.len(), 1);
    drop(set);
    assert_eq!(names(tmp.path()), ["a.png", "c.png"]);
    // And the same file twice in one set is refused.
    let mut set = FileSet::new();
    set.add_bytes(&files[0].0, b"1").unwrap();
    let m = set.add_bytes(&files[0].0, b"2").unwrap_err().to_string();
    assert!(m.contains("a.png: written twice"), "{m}");
}

#[test]
fn a_face_folder_with_one_face_a_folder_keeps_every_old_face() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("faces");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("px.png"), b"old px").unwrap();
    std::fs::create_dir(out.join("nz.png")).unwrap();
    let map = EnvMapImage::Cube(
        envmap::CubeMap::from_faces(std::array::from_fn(|_| {
            Rgb32FImage::from_pixel(4, 4, image::Rgb([0.5, 0.5, 0.5]))
        }))
        .unwrap(),
    );
    let m = envmap::io::save_envmap(&out, &map, Layout::Faces, &SaveOptions::default())
        .unwrap_err()
        .to_string();
    assert!(m.contains("nz.png: is a folder"), "{m}");
    assert_eq!(std::fs::read(out.join("px.png")).unwrap(), b"old px");
    assert_eq!(names(&out), ["nz.png", "px.png"]);
}

/// Run only as the child of `a_signal_removes_the_temporaries`: stages a file and waits to
/// be killed. In a normal test run (no variable set) it returns at once.
#[cfg(unix)]
#[test]
fn signal_child() {
    let Ok(dir) = std::env::var("ENVMAP_SIGNAL_CHILD_DIR") else {
        return;
    };
    envmap::io::remove_temporaries_on_signal();
    let mut set = FileSet::new();
    set.add_bytes(&Path::new(&dir).join("out.png"), b"never committed")
        .unwrap();
    println!("ready");
    std::thread::sleep(std::time::Duration::from_secs(60));
    panic!("the signal never came");
}

#[cfg(unix)]
#[test]
fn a_signal_removes_the_temporaries() {
    use std::io::BufRead;
    use std::os::unix::process::ExitStatusExt;
    for sig in [libc::SIGINT, libc::SIGTERM] {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("out.png"), b"old").unwrap();
        // The child's name as the harness knows it: this module's path less the crate's.
        let child_test = match module_path!().split_once("::") {
            Some((_, module)) => format!("{module}::signal_child"),
            None => "signal_child".to_string(),
        };
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", &child_test, "--nocapture", "--test-threads=1"])
            .env("ENVMAP_SIGNAL_CHILD_DIR", tmp.path())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
        assert!(
            lines.any(|l| l.unwrap().trim_end().ends_with("ready")),
            "the child never got ready"
        );
        assert_eq!(
            names(tmp.path()).len(),
            2,
            "no temporary file while writing"
        );
        // SAFETY: signalling our own child.
        assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(sig), "{status}");
        assert_eq!(names(tmp.path()), ["out.png"]);
        assert_eq!(std::fs::read(tmp.path().join("out.png")).unwrap(), b"old");
    }
}

/// A 4x2 equirectangular map holding one negative, one NaN and one infinite value.
fn bad_map() -> Rgb32FImage {
    let mut img = Rgb32FImage::from_pixel(4, 2, image::Rgb([0.25, 0.5, 1.0]));
    img.put_pixel(0, 0, image::Rgb([-149.0, 0.5, 1.0]));
    img.put_pixel(1, 0, image::Rgb([0.25, f32::NAN, 1.0]));
    img.put_pixel(2, 1, image::Rgb([0.25, 0.5, f32::INFINITY]));
    img
}

fn all_finite_non_negative(map: &EnvMapImage) -> bool {
    match map {
        EnvMapImage::Cube(c) => c
            .faces()
            .iter()
            .all(|f| f.as_raw().iter().all(|v| v.is_finite() && *v >= 0.0)),
        other => other
            .single_image()
            .unwrap()
            .0
            .as_raw()
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0),
    }
}

#[test]
fn negative_and_non_finite_radiance_is_clamped_on_reading() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.exr");
    envmap::io::save_image(&p, &bad_map()).unwrap();
    let loaded = load_envmap(&p, Some(Layout::Equirect), None).unwrap();
    assert_eq!(loaded.clamped, 3);
    let (img, _) = loaded.map.single_image().unwrap();
    assert_eq!(img.get_pixel(0, 0).0, [0.0, 0.5, 1.0]);
    assert_eq!(img.get_pixel(1, 0).0, [0.25, 0.0, 1.0]);
    assert_eq!(img.get_pixel(2, 1).0, [0.25, 0.5, 0.0]);
    // The same bytes from memory.
    let bytes = std::fs::read(&p).unwrap();
    let loaded = load_envmap_bytes(&bytes, &p, Some(Layout::Equirect), None).unwrap();
    assert_eq!(loaded.clamped, 3);
    // A face folder: counted over all six faces.
    let faces = tmp.path().join("faces");
    std::fs::create_dir(&faces).unwrap();
    for (i, n) in ["px", "nx", "py", "ny", "pz", "nz"].iter().enumerate() {
        let mut f = Rgb32FImage::from_pixel(2, 2, image::Rgb([0.5, 0.5, 0.5]));
        if i.is_multiple_of(2) {
            f.put_pixel(1, 1, image::Rgb([0.5, -1.0, 0.5]));
        }
        envmap::io::save_image(faces.join(format!("{n}.exr")), &f).unwrap();
    }
    let loaded = load_envmap(&faces, None, None).unwrap();
    assert_eq!(loaded.clamped, 3);
    assert!(all_finite_non_negative(&loaded.map));
    let back = envmap::io::read_faces(&faces).unwrap();
    assert_eq!(back[0].get_pixel(1, 1).0, [0.5, 0.0, 0.5]);
    // A clean file reports nothing.
    let clean = tmp.path().join("clean.exr");
    envmap::io::save_image(&clean, &Rgb32FImage::from_pixel(4, 2, image::Rgb([1.0; 3]))).unwrap();
    assert_eq!(load_envmap(&clean, None, None).unwrap().clamped, 0);
}

#[test]
fn the_built_in_studio_map_is_clean_once_read() {
    let bytes = include_bytes!("../../../assets/studio_512x256_zip.exr");
    let loaded = load_envmap_bytes(
        bytes,
        Path::new("studio_512x256_zip.exr"),
        Some(Layout::Equirect),
        None,
    )
    .unwrap();
    // The upstream resize left negative lobes around the lamps.
    assert!(loaded.clamped > 1000, "{}", loaded.clamped);
    assert!(all_finite_non_negative(&loaded.map));
}
