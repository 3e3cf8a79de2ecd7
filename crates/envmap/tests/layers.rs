//! The crate's modules are layered: a module may use only modules of lower layers, so there
//! is no import cycle. This test reads the sources, collects every `crate::` and `super::`
//! path each module's code names (comments and `#[cfg(test)] mod tests` blocks aside: tests
//! may use anything), and fails on any path into the same or a higher layer.

use std::collections::BTreeMap;
use std::path::Path;

/// The crate's layers, bottom-up. Modules in one layer are independent of each other.
const LAYERS: &[&[&str]] = &[
    &["error", "progress", "math", "lanes", "filter", "texels"],
    &["texture"],
    &["environment"],
    &["resample"],
    &["projection"],
    &["image_map"],
    &["cube", "equirect", "sphere", "octahedral", "paraboloid"],
    &["cube_equirect", "openexr"],
    &["convert"],
    &["layout"],
    &["io"],
    &["procedural"],
    &["metrics"],
    &["ibl"],
];

/// The layers inside `texture/`, bottom-up (its `mod.rs` only re-exports, above them all).
const TEXTURE_LAYERS: &[&[&str]] = &[&["alloc"], &["image"], &["border", "kernel"], &["mips"]];

fn layer_of(layers: &[&[&str]], module: &str) -> Option<usize> {
    layers.iter().position(|l| l.contains(&module))
}

/// The code of a source file without comments and without its test module.
fn code_of(src: &str) -> String {
    let src = match src.find("#[cfg(test)]\nmod ") {
        Some(k) => &src[..k],
        None => src,
    };
    src.lines()
        .map(|l| match l.find("//") {
            Some(k) => &l[..k],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first segment of every path that starts with `prefix` (`crate::` or `super::`),
/// each name of a `prefix{a, b::c}` group included.
fn targets(code: &str, prefix: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(k) = rest.find(prefix) {
        // Only a whole path segment (not `my_crate::`).
        let before = rest[..k].chars().last();
        rest = &rest[k + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').expect("closed use group");
            for item in group[..end].split(',') {
                let name = ident(item.trim());
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    out
}

/// `(module, file code)` of every source file: `cube` for `src/cube.rs`, `texture` for
/// `src/texture/mod.rs`, `texture::kernel` for `src/texture/kernel.rs`.
fn modules() -> BTreeMap<String, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut visit = |path: &Path, parent: Option<&str>| {
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        let name = match (parent, stem.as_str()) {
            (None, s) => s.to_string(),
            (Some(p), "mod") => p.to_string(),
            (Some(p), s) => format!("{p}::{s}"),
        };
        let text = std::fs::read_to_string(path).unwrap();
        out.insert(name, code_of(&text));
    };
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            let dir = path.file_name().unwrap().to_str().unwrap().to_string();
            for sub in std::fs::read_dir(&path).unwrap() {
                visit(&sub.unwrap().path(), Some(&dir));
            }
        } else if path.file_name().unwrap() != "lib.rs" {
            visit(&path, None);
        }
    }
    out
}

/// Every use of a module of the same or a higher layer, as "a -> b".
fn violations(modules: &BTreeMap<String, String>) -> Vec<String> {
    let mut bad = Vec::new();
    for (name, code) in modules {
        let (top, sub) = match name.split_once("::") {
            Some((t, s)) => (t, Some(s)),
            None => (name.as_str(), None),
        };
        let Some(own) = layer_of(LAYERS, top) else {
            bad.push(format!("{name} is in no layer"));
            continue;
        };
        for target in targets(code, "crate::") {
            if target == top {
                continue; // a path into its own folder: checked below
            }
            match layer_of(LAYERS, &target) {
                Some(l) if l < own => {}
                Some(_) => bad.push(format!("{name} -> {target}")),
                // Not a module: an item re-exported by lib.rs, which hides its layer.
                None => bad.push(format!("{name} -> crate::{target} (name the module)")),
            }
        }
        // Inside a folder: `super::x` from a submodule is its sibling `x`.
        if let (Some(sub), "texture") = (sub, top) {
            let own = layer_of(TEXTURE_LAYERS, sub).expect("texture submodule in a layer");
            for target in targets(code, "super::") {
                match layer_of(TEXTURE_LAYERS, &target) {
                    Some(l) if l < own => {}
                    _ => bad.push(format!("{name} -> texture::{target}")),
                }
            }
        }
    }
    bad
}

#[test]
fn every_module_uses_only_lower_layers() {
    let modules = modules();
    // Every source file was found and placed (a new module must be given a layer).
    assert!(modules.len() >= 25, "found only {:?}", modules.keys());
    let bad = violations(&modules);
    assert!(
        bad.is_empty(),
        "imports into the same or a higher layer: {bad:#?}"
    );
}

#[test]
fn the_check_finds_a_back_edge() {
    // The same check on the sources with one import added from a low layer to a high one,
    // one between modules of the same layer, and one through a root re-export.
    let mut modules = modules();
    modules
        .get_mut("texture::image")
        .unwrap()
        .push_str("\nuse crate::convert::EnvMapImage;\nuse super::mips::Mips;\n");
    modules
        .get_mut("cube")
        .unwrap()
        .push_str("\nuse crate::{equirect::Equirect, Filter};\n");
    let bad = violations(&modules);
    for edge in [
        "texture::image -> convert",
        "texture::image -> texture::mips",
        "cube -> equirect",
        "cube -> crate::Filter (name the module)",
    ] {
        assert!(bad.iter().any(|b| b == edge), "{edge} not found in {bad:?}");
    }
    assert_eq!(bad.len(), 4, "{bad:?}");
}
