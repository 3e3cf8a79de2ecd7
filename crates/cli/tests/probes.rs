//! `speculum bake --probe`: a probe's capture and its prefiltered set, and its refusals.

use crate::common;

use common::{fails, ok, speculum};

#[test]
fn a_probe_bakes_as_its_capture_with_its_prefiltered_set() {
    let dir = tempfile::tempdir().unwrap();
    let probe = dir.path().join("probe.hdr");
    let ibl = dir.path().join("ibl");
    let mut c = speculum();
    c.args([
        "bake",
        "--probe",
        "showroom",
        "--face-size",
        "32",
        "--to",
        "hcross",
        "-o",
    ])
    .arg(&probe)
    .arg("--ibl")
    .arg(&ibl);
    let out = ok(c);
    println!("{out}");
    // The showroom's probe is captured at the chrome sphere's centre without the sphere,
    // which is what the sphere's own dynamic cube map sees: the two bakes are one picture.
    let object = dir.path().join("object.hdr");
    let mut c = speculum();
    c.args([
        "bake",
        "--object",
        "chrome sphere",
        "--face-size",
        "32",
        "--to",
        "hcross",
        "-o",
    ])
    .arg(&object);
    ok(c);
    let a = std::fs::read(&probe).unwrap();
    let b = std::fs::read(&object).unwrap();
    assert!(a.len() > 1000);
    assert_eq!(a, b, "the probe's capture differs from the object's bake");
    // The set `speculum ibl` writes: the chain, the irradiance, SH, DFG (EXR and PNG), the
    // manifest.
    let files: Vec<_> = std::fs::read_dir(&ibl).unwrap().collect();
    assert_eq!(files.len(), 6, "{files:?}");
    assert!(ibl.join("specular.ktx2").is_file() && ibl.join("ibl.json").is_file());
}

#[test]
fn an_unknown_probe_and_a_bad_folder_are_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.hdr");
    let mut c = speculum();
    c.args(["bake", "--probe", "attic", "-o"]).arg(&out);
    let e = fails(c);
    assert!(
        e.contains("no probe named \"attic\" (probes: showroom)"),
        "{e}"
    );
    // --ibl onto a file: refused, and neither output is touched.
    let file = dir.path().join("taken");
    std::fs::write(&file, b"old").unwrap();
    std::fs::write(&out, b"old cube").unwrap();
    let mut c = speculum();
    c.args(["bake", "--probe", "showroom", "--face-size", "8", "-o"])
        .arg(&out)
        .arg("--ibl")
        .arg(&file);
    let e = fails(c);
    assert!(e.contains("is not a folder"), "{e}");
    assert_eq!(std::fs::read(&file).unwrap(), b"old");
    assert_eq!(std::fs::read(&out).unwrap(), b"old cube");
}
