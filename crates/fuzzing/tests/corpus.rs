//! Every fuzz target on every committed input, on stable Rust: the seed corpus
//! (`fuzz/corpus/NAME/`) and every crash the fuzzers found, minimized and kept
//! (`fuzz/regressions/NAME/`). A target panics on a bug, so a reader change that makes an
//! old crash come back fails here without nightly or libFuzzer.

use std::path::{Path, PathBuf};

fn folder(kind: &str, target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(kind)
        .join(target)
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.expect("a readable folder").path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    v.sort();
    v
}

/// Runs `target` on each file, naming the file of a panic.
fn run_all(name: &str, target: fuzzing::Target, inputs: &[PathBuf]) {
    for path in inputs {
        let data = std::fs::read(path).expect("a readable input");
        if std::panic::catch_unwind(|| target(&data)).is_err() {
            panic!("fuzz target `{name}` panicked on {}", path.display());
        }
    }
}

#[test]
fn every_target_has_a_seed_corpus_and_survives_it() {
    for (name, target) in fuzzing::TARGETS {
        let seeds = files(&folder("corpus", name));
        // A target whose corpus went missing would pass vacuously.
        assert!(
            seeds.len() >= 5,
            "fuzz/corpus/{name} has {} files; rebuild it with fuzz/make-corpus.sh",
            seeds.len()
        );
        run_all(name, target, &seeds);
    }
}

#[test]
fn every_saved_crash_stays_fixed() {
    for (name, target) in fuzzing::TARGETS {
        run_all(name, target, &files(&folder("regressions", name)));
    }
}

#[test]
fn every_target_file_is_listed() {
    // fuzz/fuzz_targets/NAME.rs and fuzzing::TARGETS name the same targets, so none is
    // left out of this test or of the fuzzing run.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/fuzz_targets");
    let mut on_disk: Vec<String> = files(&dir)
        .iter()
        .filter_map(|p| Some(p.file_stem()?.to_str()?.to_owned()))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = fuzzing::TARGETS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    listed.sort();
    assert_eq!(on_disk, listed);
}

#[test]
fn the_image_seeds_are_small_enough_to_be_decoded() {
    // The targets skip images claiming many pixels; seeds they skip would test nothing.
    let seeds = files(&folder("corpus", "convert"));
    let small = seeds
        .iter()
        .filter(|p| {
            let data = std::fs::read(p).expect("a readable input");
            envmap::io::decode_image_meta(&data, p).is_ok()
                && fuzzing::claimed_pixels(&data).is_some_and(|n| n <= fuzzing::MAX_CONVERT_PIXELS)
        })
        .count();
    assert!(
        small >= 20,
        "only {small} of {} seeds decode within the size cap",
        seeds.len()
    );
}
