//! The corpus of broken scene files under `tests/broken/`: each gives its own error kind, at
//! its line and column, naming the key; none panics. Then mutated scene text, to show that no
//! input panics the loader.

use std::path::{Path, PathBuf};

use scene::{ErrorKind, MeshError, SceneError};

fn broken(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/broken")
        .join(name)
}

/// Loads a broken file; checks the error's position and that its message starts with
/// `file:line:col: ` and contains `words`.
fn expect_error(name: &str, line: usize, column: usize, words: &[&str]) -> SceneError {
    let path = broken(name);
    let err = match scene::load(&path) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e,
    };
    assert_eq!(
        (err.line(), err.column()),
        (Some(line), Some(column)),
        "{name}: {err}"
    );
    let message = err.to_string();
    let prefix = format!("{}:{line}:{column}: ", path.display());
    assert!(
        message.starts_with(&prefix),
        "{name}: {message:?} should start with {prefix:?}"
    );
    for w in words {
        assert!(
            message.contains(w),
            "{name}: {message:?} should mention {w:?}"
        );
    }
    // The excerpt shows the offending line with a caret under the column.
    let excerpt = err.excerpt().expect("an excerpt");
    let caret_line = excerpt.lines().nth(1).expect("two lines");
    assert_eq!(
        caret_line.find('^'),
        Some(line.to_string().len() + 3 + column - 1),
        "{name}:\n{excerpt}"
    );
    err
}

#[test]
fn bad_toml_is_a_syntax_error() {
    let e = expect_error(
        "bad-toml.toml",
        2,
        8,
        &["TOML syntax error", "unclosed table"],
    );
    assert!(matches!(e.kind(), ErrorKind::Syntax { .. }));
    let e = expect_error("duplicate-key.toml", 3, 1, &["duplicate key `fov_y`"]);
    assert!(matches!(e.kind(), ErrorKind::Syntax { .. }));
}

#[test]
fn unknown_keys_name_the_key_the_table_and_a_suggestion() {
    let e = expect_error(
        "unknown-key.toml",
        4,
        30,
        &[
            "unknown key `colour`",
            "`material` of [[object]] #1 (\"ball\")",
        ],
    );
    match e.kind() {
        ErrorKind::UnknownKey {
            key,
            suggestion,
            expected,
            ..
        } => {
            assert_eq!(key, "colour");
            assert_eq!(suggestion.as_deref(), Some("color"));
            // Only the keys of a Phong material are listed.
            assert_eq!(
                expected,
                &[
                    "type",
                    "color",
                    "ambient",
                    "specular",
                    "shininess",
                    "checker"
                ]
            );
        }
        k => panic!("{k:?}"),
    }
    let e = expect_error(
        "unknown-table.toml",
        4,
        3,
        &[
            "unknown key `lights` in the top level",
            "did you mean `light`",
        ],
    );
    assert!(matches!(e.kind(), ErrorKind::UnknownKey { key, .. } if key == "lights"));
    let e = expect_error(
        "not-applicable.toml",
        2,
        29,
        &["`rings` does not apply to primitive \"box\""],
    );
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, allowed, .. } if key == "rings" && allowed.contains(&"size".to_string()))
    );
}

#[test]
fn missing_files_name_the_resolved_path() {
    let e = expect_error(
        "missing-mesh-file.toml",
        3,
        17,
        &["mesh file not found", "statue.obj"],
    );
    match e.kind() {
        ErrorKind::MeshFileMissing { key, path, .. } => {
            assert_eq!(key, "file");
            // Resolved against the scene file's folder, not the working directory.
            assert_eq!(path, &broken("meshes/statue.obj"));
        }
        k => panic!("{k:?}"),
    }
    let e = expect_error(
        "missing-environment-file.toml",
        2,
        8,
        &["environment map not found"],
    );
    assert!(
        matches!(e.kind(), ErrorKind::EnvironmentFileMissing { path, .. } if path == &broken("hdri/nowhere.exr"))
    );
    let e = expect_error(
        "broken-obj.toml",
        3,
        17,
        &[
            "invalid OBJ",
            "line 4",
            "refers to position 7, but the file declares 3",
        ],
    );
    assert!(matches!(
        e.kind(),
        ErrorKind::Mesh {
            source: MeshError::Obj { .. },
            ..
        }
    ));
    let e = expect_error(
        "missing-mesh.toml",
        1,
        1,
        &["missing key `mesh`", "[[object]] #1 (\"nothing\")"],
    );
    assert!(matches!(e.kind(), ErrorKind::MissingKey { key, .. } if key == "mesh"));
}

#[test]
fn wrong_types_say_what_was_expected_and_found() {
    let e = expect_error(
        "wrong-type.toml",
        3,
        9,
        &[
            "key `fov_y` in [camera]",
            "expected a number",
            "the string \"45\"",
        ],
    );
    assert!(matches!(e.kind(), ErrorKind::WrongType { key, .. } if key == "fov_y"));
    let e = expect_error(
        "wrong-length.toml",
        2,
        7,
        &["array of 3 numbers", "an array of 2 values"],
    );
    assert!(matches!(e.kind(), ErrorKind::WrongType { key, .. } if key == "eye"));
    let e = expect_error("object-not-array.toml", 1, 1, &["written [[object]]"]);
    assert!(matches!(e.kind(), ErrorKind::WrongType { key, .. } if key == "object"));
}

#[test]
fn non_finite_numbers_are_rejected_where_they_are() {
    // The column is the NaN itself, inside the array.
    let e = expect_error(
        "nan.toml",
        3,
        17,
        &["`translate`", "nan is not a finite number"],
    );
    assert!(
        matches!(e.kind(), ErrorKind::NotFinite { key, value, .. } if key == "translate" && value == "nan")
    );
    let e = expect_error("inf.toml", 4, 13, &["`intensity`", "inf"]);
    assert!(matches!(e.kind(), ErrorKind::NotFinite { key, .. } if key == "intensity"));
}

#[test]
fn zero_length_directions_are_rejected() {
    let e = expect_error(
        "zero-normal.toml",
        3,
        10,
        &["`normal` in [[mirror]] #1", "zero length"],
    );
    assert!(matches!(e.kind(), ErrorKind::ZeroLength { key, .. } if key == "normal"));
    let e = expect_error("zero-up.toml", 3, 6, &["`up` in [camera]"]);
    assert!(matches!(e.kind(), ErrorKind::ZeroLength { key, .. } if key == "up"));
}

#[test]
fn out_of_range_values_say_the_range() {
    let e = expect_error(
        "negative-fov.toml",
        3,
        9,
        &["-45 is out of range", "between 0 and 180"],
    );
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, value, .. } if key == "fov_y" && value == "-45")
    );
    let e = expect_error("far-before-near.toml", 3, 7, &["greater than near (10)"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "far"));
    let e = expect_error("mirror-depth-too-deep.toml", 2, 16, &["from 0 to 255"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "mirror_depth"));
    let e = expect_error("ior-below-one.toml", 3, 36, &["at least 1"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "ior"));
    let e = expect_error("zero-scale.toml", 3, 9, &["scale of 0"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "scale"));
    let e = expect_error("negative-color.toml", 3, 22, &["0 or more"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "color"));
    let e = expect_error("anisotropy-too-high.toml", 2, 14, &["from 1 to 16"]);
    assert!(matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "anisotropy"));
    let e = expect_error(
        "bad-projection-name.toml",
        2,
        14,
        &["did you mean `cube`", "as-loaded, cube, equirect"],
    );
    assert!(matches!(e.kind(), ErrorKind::UnknownName { value, .. } if value == "cubemapp"));
}

#[test]
fn unknown_names_list_the_choices() {
    let e = expect_error(
        "unknown-primitive.toml",
        2,
        22,
        &["unknown primitive `shpere`", "uv-sphere", "teapot"],
    );
    assert!(matches!(e.kind(), ErrorKind::UnknownName { value, .. } if value == "shpere"));
    let e = expect_error(
        "bad-ior-name.toml",
        3,
        36,
        &[
            "did you mean `diamond`",
            "vacuum, air, water, glass, plastic, diamond",
        ],
    );
    assert!(
        matches!(e.kind(), ErrorKind::UnknownName { suggestion: Some(s), .. } if s == "diamond")
    );
    let e = expect_error(
        "unknown-material-type.toml",
        3,
        21,
        &["unknown material type `metal`", "phong, mirror, glass"],
    );
    assert!(matches!(e.kind(), ErrorKind::UnknownName { key, .. } if key == "type"));
}

#[test]
fn mirror_polygons_must_be_planar_convex_polygons() {
    let e = expect_error(
        "non-planar-mirror.toml",
        3,
        11,
        &["[[mirror]] #1 (\"bent\")", "not planar"],
    );
    match e.kind() {
        ErrorKind::MirrorNotPlanar {
            distance,
            tolerance,
            ..
        } => {
            assert!(*distance > 0.07 && *distance < 0.08, "{distance}");
            // The diameter: from (0, 0, 0) to (2, 2, 0.3).
            assert!(
                (*tolerance - 1e-4 * 8.09f32.sqrt()).abs() < 1e-7,
                "relative to its size: {tolerance}"
            );
        }
        k => panic!("{k:?}"),
    }
    let e = expect_error("non-convex-mirror.toml", 3, 11, &["not convex at vertex 2"]);
    assert!(matches!(
        e.kind(),
        ErrorKind::MirrorNotConvex { vertex: 2, .. }
    ));
    let e = expect_error(
        "mirror-normal-mismatch.toml",
        3,
        10,
        &["disagrees with the winding normal"],
    );
    assert!(
        matches!(e.kind(), ErrorKind::MirrorNormalMismatch { given, winding, .. } if *given == [0.0, 0.0, -1.0] && *winding == [0.0, 0.0, 1.0])
    );
    let e = expect_error(
        "too-few-vertices.toml",
        2,
        11,
        &["at least 3 vertices, found 2"],
    );
    assert!(matches!(
        e.kind(),
        ErrorKind::MirrorTooFewVertices { count: 2, .. }
    ));
    let e = expect_error("parallel-quad-mirror.toml", 2, 8, &["zero area"]);
    assert!(matches!(e.kind(), ErrorKind::MirrorDegenerate { .. }));
}

#[test]
fn conflicts_and_impossible_combinations() {
    let e = expect_error(
        "matrix-and-translate.toml",
        4,
        1,
        &["`translate` and `matrix`"],
    );
    assert!(matches!(e.kind(), ErrorKind::Conflict { .. }));
    let e = expect_error("two-environments.toml", 3, 1, &["`procedural` and `file`"]);
    assert!(matches!(e.kind(), ErrorKind::Conflict { .. }));
    let e = expect_error("singular-matrix.toml", 3, 10, &["singular"]);
    assert!(matches!(e.kind(), ErrorKind::Invalid { key, .. } if key == "matrix"));
    let e = expect_error(
        "phong-dynamic.toml",
        4,
        15,
        &["Phong material reflects no environment"],
    );
    assert!(matches!(e.kind(), ErrorKind::Incompatible { key, .. } if key == "environment"));
    let e = expect_error(
        "eye-at-target.toml",
        2,
        1,
        &["eye and target are the same point"],
    );
    assert!(matches!(e.kind(), ErrorKind::Camera { .. }));
}

#[test]
fn unreadable_files_name_the_file() {
    let e = scene::load(broken("not-utf8.toml")).expect_err("not UTF-8");
    assert!(matches!(e.kind(), ErrorKind::Read { .. }));
    assert_eq!(e.line(), None);
    assert!(
        e.to_string()
            .starts_with(&broken("not-utf8.toml").display().to_string())
    );
    let e = scene::load(broken("no-such-scene.toml")).expect_err("missing");
    assert!(matches!(e.kind(), ErrorKind::Read { .. }), "{e}");
}

#[test]
fn every_file_of_the_corpus_is_tested_and_fails() {
    let mut count = 0;
    for entry in std::fs::read_dir(broken("")).expect("corpus") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            assert!(scene::load(&path).is_err(), "{} loads", path.display());
            count += 1;
        }
    }
    assert_eq!(
        count, 42,
        "update the tests above when adding to the corpus"
    );
}

/// A 64-bit LCG (Knuth's MMIX constants): the same mutations on every run.
struct Lcg(u64);
impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) as usize) % n
    }
}

#[test]
fn no_input_panics() {
    let scenes_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let texts = [
        scene::DEFAULT_SCENE_TOML.to_owned(),
        std::fs::read_to_string(scenes_dir.join("bench/mirrors2.toml")).expect("scene"),
        std::fs::read_to_string(scenes_dir.join("glass.toml")).expect("scene"),
    ];
    let alphabet: Vec<char> = "[]{}=\",.-+_#\n 0123456789abcdefinxyz".chars().collect();
    let mut rng = Lcg(42);
    let mut errors = 0;
    let mut runs = 0;
    for text in &texts {
        // Every prefix (a file cut short), at a stride.
        for cut in (0..text.len()).step_by(13) {
            if text.is_char_boundary(cut) {
                runs += 1;
                errors += scene::from_str(&text[..cut], "cut.toml", &scenes_dir).is_err() as usize;
            }
        }
        // Random single-character edits, a few at a time.
        for _ in 0..400 {
            let mut chars: Vec<char> = text.chars().collect();
            for _ in 0..1 + rng.below(3) {
                let at = rng.below(chars.len());
                chars[at] = alphabet[rng.below(alphabet.len())];
            }
            let mutated: String = chars.into_iter().collect();
            runs += 1;
            if let Err(e) = scene::from_str(&mutated, "mutated.toml", &scenes_dir) {
                errors += 1;
                // Every error has a position in the text.
                assert!(e.line().is_some(), "{e}");
            }
        }
    }
    assert!(
        errors > runs / 4,
        "mutations mostly break the file ({errors} of {runs})"
    );
}

#[test]
fn hostile_sizes_and_files_are_refused_with_their_reason() {
    // A glTF primitive naming an accessor the file lacks (the gltf crate's own validation
    // would index it and panic).
    expect_error(
        "gltf-bad-accessor.toml",
        3,
        17,
        &["POSITION", "accessor 5 does not exist"],
    );
    // Forty nodes each listing the next twice: 2^40 instances from a 1 KB file.
    expect_error(
        "gltf-node-blowup.toml",
        3,
        17,
        &["more than 100000 node instances"],
    );
    // Each count within its range, the product not.
    expect_error(
        "primitive-too-fine.toml",
        3,
        46,
        &["segments", "2500100001 vertices", "at most 4194304"],
    );
    expect_error(
        "size-too-many-pixels.toml",
        2,
        8,
        &["268435456 pixels", "8192x8192"],
    );
    // A mirror polygon with too many vertices, shown as a window of its long line.
    let ring: Vec<String> = (0..1500)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 1500.0;
            format!("[{}, {}, -2.0]", a.cos(), a.sin())
        })
        .collect();
    let text = format!("[[mirror]]\npolygon = [{}]\n", ring.join(", "));
    let err = scene::from_str(&text, "ring.toml", Path::new(".")).expect_err("1500 vertices");
    assert!(
        err.to_string()
            .contains("1500 vertices; a mirror polygon has at most 1024"),
        "{err}"
    );
    let excerpt = err.excerpt().unwrap();
    assert!(
        excerpt.lines().all(|l| l.chars().count() < 120),
        "{excerpt}"
    );
    assert_eq!(
        excerpt.lines().nth(1).unwrap().find('^'),
        Some(14),
        "{excerpt}"
    );
}

#[test]
fn numbers_beyond_what_32_bit_floats_compute_with_say_so() {
    // Finite, but 1e30 squared overflows and 1e-300 is 0 in f32: both would surface later
    // as a misleading "same point" or "zero length".
    for (text, written) in [
        ("[camera]\neye = [1e30, 1, 5]\n", "1e30"),
        ("[camera]\nnear = 1e-300\n", "1e-300"),
        (
            "[[object]]\nmesh = { primitive = \"box\" }\nscale = 1e200\n",
            "1e200",
        ),
    ] {
        let err = scene::from_str(text, "big.toml", Path::new(".")).expect_err(text);
        let msg = err.to_string();
        assert!(
            msg.contains(written) && msg.contains("between 1e-15 and 1e15"),
            "{text}: {msg}"
        );
    }
}

#[cfg(unix)]
#[test]
fn devices_and_folders_are_not_read_as_scene_files() {
    for path in ["/dev/zero", "/"] {
        let err = scene::load(Path::new(path)).expect_err(path).to_string();
        assert!(err.contains("not a regular file"), "{path}: {err}");
    }
}
