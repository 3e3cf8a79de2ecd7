//! Work split across machines (docs/farm.md): turntable slices fill one folder with the
//! files of one run, byte for byte; `--skip-existing` resumes a job without rewriting what
//! it finished; the scripts in scripts/farm slice a turntable and a batch of conversions so
//! that every piece is done exactly once and a rerun redoes nothing.

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{names, ok, speculum};

const SIZE: &str = "64x48";

fn turntable(n: u32, extra: &[&str], out: &Path) -> String {
    common::turntable(SIZE, n, extra, out)
}

/// `what` of every file in `dir`, by name.
fn per_file<T>(dir: &Path, what: impl Fn(&Path) -> T) -> BTreeMap<String, T> {
    names(dir)
        .into_iter()
        .map(|n| {
            let v = what(&dir.join(&n));
            (n, v)
        })
        .collect()
}

/// Every file in `dir` and its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    per_file(dir, |p| std::fs::read(p).unwrap())
}

/// What tells a file rewritten from one left alone: a rewrite renames a new file into place,
/// so the inode changes (and the modification time).
fn stamp(path: &Path) -> (u64, std::time::SystemTime) {
    let m = std::fs::metadata(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    #[cfg(unix)]
    let ino = std::os::unix::fs::MetadataExt::ino(&m);
    #[cfg(not(unix))]
    let ino = 0;
    (ino, m.modified().unwrap())
}

fn stamps(dir: &Path) -> BTreeMap<String, (u64, std::time::SystemTime)> {
    per_file(dir, stamp)
}

#[test]
fn slices_on_several_machines_make_the_files_of_one_run_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    turntable(7, &[], &one);
    // Three uneven slices into one folder, as three machines of a job array would write it.
    let sliced = tmp.path().join("sliced");
    for slice in ["4..", "0..3", "3..=3"] {
        turntable(7, &["--frames", slice], &sliced);
    }
    let (a, b) = (contents(&one), contents(&sliced));
    assert_eq!(a.len(), 7);
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same frame names"
    );
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{name} differs between the slices and one run"
        );
    }
}

#[test]
fn skip_existing_renders_only_the_missing_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("frames");
    turntable(6, &["--frames", "0..4"], &dir);
    let first = contents(&dir);
    let before = stamps(&dir);
    // A job that died after 4 of 6 frames, run again whole: the 4 are left, 2 are rendered.
    let said = turntable(6, &["--skip-existing"], &dir);
    assert!(
        said.contains("4 of the 6 frames 0..6 are already in"),
        "{said}"
    );
    assert!(said.contains("wrote 2 frames"), "{said}");
    let after = stamps(&dir);
    assert_eq!(after.len(), 6);
    for (name, s) in &before {
        assert_eq!(&after[name], s, "{name} was rewritten");
    }
    // Run again: nothing is rewritten.
    let said = turntable(6, &["--skip-existing"], &dir);
    assert!(
        said.contains("6 of the 6 frames 0..6 are already in")
            && said.contains("nothing to render"),
        "{said}"
    );
    assert!(!said.contains("wrote"), "{said}");
    assert_eq!(stamps(&dir), after);
    // A deleted frame is rendered again, the same bytes, and only it.
    std::fs::remove_file(dir.join("frame_0002.png")).unwrap();
    let said = turntable(6, &["--skip-existing"], &dir);
    assert!(said.contains("wrote 1 frame ("), "{said}");
    let again = stamps(&dir);
    for (name, s) in &after {
        if name != "frame_0002.png" {
            assert_eq!(&again[name], s, "{name} was rewritten");
        }
    }
    assert_eq!(contents(&dir)["frame_0002.png"], first["frame_0002.png"]);
    // Without the flag every frame is rewritten (the check above can see a rewrite).
    turntable(6, &[], &dir);
    let rewritten = stamps(&dir);
    for (name, s) in &again {
        assert_ne!(&rewritten[name], s, "{name} was not rewritten");
    }
}

#[test]
fn skip_existing_leaves_a_written_picture_or_gif() {
    let tmp = tempfile::tempdir().unwrap();
    let (png, buffers) = (tmp.path().join("a.png"), tmp.path().join("buffers"));
    let render = |skip: bool| {
        let mut c = speculum();
        c.args(["render", "--size", SIZE, "-o"])
            .arg(&png)
            .arg("--buffers")
            .arg(&buffers);
        if skip {
            c.arg("--skip-existing");
        }
        ok(c)
    };
    render(false);
    let before = [stamp(&png), stamp(&buffers.join("depth.png"))];
    let said = render(true);
    assert!(said.contains("already written"), "{said}");
    assert_eq!([stamp(&png), stamp(&buffers.join("depth.png"))], before);
    // One of the set missing: the set is written again, whole.
    std::fs::remove_file(buffers.join("stencil.png")).unwrap();
    let said = render(true);
    assert!(said.contains("wrote"), "{said}");
    assert!(buffers.join("stencil.png").is_file());
    assert_ne!(stamp(&png), before[0]);

    let gif = tmp.path().join("anim.gif");
    turntable(3, &[], &gif);
    let was = stamp(&gif);
    let said = turntable(3, &["--skip-existing"], &gif);
    assert!(said.contains("already written"), "{said}");
    assert_eq!(stamp(&gif), was);
}

/// A script of scripts/farm, run by bash with the built binary as `SPECULUM`.
fn script(name: &str) -> Command {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scripts/farm")
        .join(name);
    let mut c = Command::new("bash");
    c.arg(path).env("SPECULUM", env!("CARGO_BIN_EXE_speculum"));
    c
}

#[test]
fn the_slice_script_renders_every_frame_once() {
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    turntable(7, &[], &one);
    let sliced = tmp.path().join("sliced");
    let mut said = Vec::new();
    for i in 0..3 {
        let mut c = script("render-slice.sh");
        c.args([&i.to_string(), "3", "7"])
            .arg(&sliced)
            .args(["--size", SIZE, "--threads", "2"]);
        said.push(ok(c));
    }
    // 7 frames in 3 slices: 0..2, 2..4, 4..7.
    for (s, slice) in said.iter().zip(["(0..2 of 7", "(2..4 of 7", "(4..7 of 7"]) {
        assert!(s.contains(slice), "{s}");
    }
    assert_eq!(contents(&sliced), contents(&one));
    // Run again, every slice is skipped; more slices than frames leaves the extra ones empty.
    let mut c = script("render-slice.sh");
    c.args(["1", "3", "7"]).arg(&sliced).args(["--size", SIZE]);
    assert!(ok(c).contains("nothing to render"));
    let mut c = script("render-slice.sh");
    c.args(["0", "4", "2"]).arg(tmp.path().join("few"));
    assert!(ok(c).contains("no frames"));
    let out = script("render-slice.sh")
        .args(["3", "3", "7"])
        .arg(&sliced)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("INDEX must be below COUNT"));
}

#[test]
fn the_convert_script_converts_each_input_once_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hdri");
    let inputs: Vec<PathBuf> = [
        "studio_512x256_dwab.exr",
        "studio_512x256_zip.exr",
        "sunset_512x256_dwab.exr",
    ]
    .iter()
    .map(|n| data.join(n))
    .collect();
    let list = tmp.path().join("maps.txt");
    let text: String = inputs
        .iter()
        .map(|p| format!("{}\n", p.display()))
        .collect();
    std::fs::write(&list, text).unwrap();
    let out = tmp.path().join("cubes");
    let run = |i: u32| {
        let mut c = script("convert-slice.sh");
        c.args([&i.to_string(), "2"])
            .arg(&list)
            .arg(&out)
            .args(["png", "--to", "hcross", "--size", "64x48"]);
        ok(c)
    };
    // Lines 0 and 2 are slice 0, line 1 slice 1.
    assert!(run(0).contains("converted 2, skipped 0"));
    assert!(run(1).contains("converted 1, skipped 0"));
    let expect = [
        "studio_512x256_dwab.png",
        "studio_512x256_zip.png",
        "sunset_512x256_dwab.png",
    ];
    assert_eq!(names(&out), expect);
    // Each is what one convert makes.
    for (input, name) in inputs.iter().zip(expect) {
        let single = tmp.path().join(name);
        let mut c = speculum();
        c.arg("convert")
            .arg(input)
            .arg(&single)
            .args(["--quiet", "--to", "hcross", "--size", "64x48"]);
        ok(c);
        assert!(
            std::fs::read(&single).unwrap() == std::fs::read(out.join(name)).unwrap(),
            "{name} differs from a single convert"
        );
    }
    // A rerun converts nothing and rewrites nothing; a deleted output is made again.
    let before = stamps(&out);
    assert!(run(0).contains("converted 0, skipped 2"));
    assert_eq!(stamps(&out), before);
    std::fs::remove_file(out.join(expect[2])).unwrap();
    assert!(run(0).contains("converted 1, skipped 1"));
    assert_eq!(stamps(&out)[expect[0]], before[expect[0]]);
    assert!(out.join(expect[2]).is_file());
}
