//! `[environment] ibl`: parsed and checked at its keys, made on demand, cached on disk by
//! content and parameters, and read back exactly.

use std::path::Path;

use scene::ibl_cache::IblCache;
use scene::{IblProvenance, IblSpec, SceneEnvironment};

fn parse(text: &str) -> Result<scene::Scene, scene::SceneError> {
    scene::from_str(text, "test.toml", Path::new("."))
}

#[test]
fn the_key_is_read_with_defaults_and_checked_where_it_is_written() {
    let s = parse("[environment]\ncolor = [1, 1, 1]\nibl = { size = 32, samples = 64 }\n").unwrap();
    assert_eq!(
        s.environment.ibl,
        Some(IblSpec {
            size: 32,
            levels: 6,
            samples: 64
        })
    );
    let s = parse("[environment]\ncolor = [1, 1, 1]\nibl = {}\n").unwrap();
    assert_eq!(s.environment.ibl, Some(IblSpec::default()));
    assert_eq!(
        parse("[environment]\ncolor = [1, 1, 1]\n")
            .unwrap()
            .environment
            .ibl,
        None
    );
    for (text, want) in [
        ("ibl = { size = 32, levels = 7 }", "1 to 6"),
        ("ibl = { size = 0 }", "size"),
        ("ibl = { samples = 0 }", "samples"),
        ("ibl = { sise = 32 }", "sise"),
        ("ibl = 3", "ibl"),
    ] {
        let e = parse(&format!("[environment]\ncolor = [1, 1, 1]\n{text}\n")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want), "{text}: {msg}");
        assert!(
            msg.contains("test.toml:3"),
            "the error is at the key: {msg}"
        );
    }
}

#[test]
fn a_second_request_reads_the_cache_and_gets_the_same_maps() {
    let dir = tempfile::tempdir().unwrap();
    let cache = IblCache::at(dir.path().join("cache"));
    let text = "[environment]\ncolor = [0.5, 1, 2]\nibl = { size = 8, samples = 16 }\n";
    let s = parse(text).unwrap();
    let env = SceneEnvironment::load(&s.environment).unwrap();
    let (first, from) = env.ibl(&cache).unwrap().unwrap();
    let IblProvenance::Computed { cached: Ok(file) } = from else {
        panic!("first request: {from:?}");
    };
    assert!(file.is_file());
    // The same environment again: from memory.
    assert_eq!(env.ibl(&cache).unwrap().unwrap().1, IblProvenance::Memory);
    // A new load: from the file, bit for bit the same.
    let env2 = SceneEnvironment::load(&s.environment).unwrap();
    let (second, from) = env2.ibl(&cache).unwrap().unwrap();
    assert_eq!(from, IblProvenance::Cache(file.clone()));
    for (a, b) in first.specular.levels().iter().zip(second.specular.levels()) {
        assert_eq!(a.faces(), b.faces());
    }
    assert_eq!(first.irradiance.faces(), second.irradiance.faces());
    assert_eq!(first.sh, second.sh);
    assert_eq!(first.dfg, second.dfg);
    // Other parameters or other content: another file.
    let other =
        parse("[environment]\ncolor = [0.5, 1, 2]\nibl = { size = 8, samples = 8 }\n").unwrap();
    let env3 = SceneEnvironment::load(&other.environment).unwrap();
    let (_, from) = env3.ibl(&cache).unwrap().unwrap();
    assert!(
        matches!(from, IblProvenance::Computed { cached: Ok(ref f) } if *f != file),
        "{from:?}"
    );
    // A damaged file is filtered again and replaced.
    std::fs::write(&file, b"garbage").unwrap();
    let env4 = SceneEnvironment::load(&s.environment).unwrap();
    let (_, from) = env4.ibl(&cache).unwrap().unwrap();
    assert!(
        matches!(from, IblProvenance::Computed { cached: Ok(_) }),
        "{from:?}"
    );
    // No cache: filtered, nothing written.
    let env5 = SceneEnvironment::load(&s.environment).unwrap();
    let (_, from) = env5.ibl(&IblCache::disabled()).unwrap().unwrap();
    assert!(
        matches!(from, IblProvenance::Computed { cached: Err(_) }),
        "{from:?}"
    );
}
