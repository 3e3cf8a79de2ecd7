//! The TOML scene format: reading a file into a [`Scene`], checking everything on the way.
//! The format is documented in `docs/scene-format.md`; each of its sections has its reader
//! here, and this module walks the top level. Every reader takes its keys from the table as
//! it reads them ([`reader::Table`]), so the keys a table knows are written once.
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

mod camera;
mod environment;
mod light;
mod material;
mod mesh;
mod mirror;
mod object;
mod object_environment;
mod probe;
pub(crate) mod reader;
mod settings;
mod transform;

use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

use crate::Scene;
use crate::camera::Camera;
use crate::environment::EnvironmentSpec;
use crate::error::{ErrorKind, Location, SceneError};
use crate::settings::Settings;
use reader::{Doc, Result, Table, Value};

/// Reads and checks a scene file. Relative paths in it resolve against its folder.
pub fn load(path: &Path) -> std::result::Result<Scene, SceneError> {
    let file = path.display().to_string();
    // A scene file is text of a few kilobytes; 64 MiB leaves room for generated ones.
    let text = envmap::io::read_file(path, 64 << 20)
        .and_then(|b| {
            String::from_utf8(b)
                .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
        })
        .map_err(|source| {
            SceneError::new(
                Location {
                    file: file.clone(),
                    line: None,
                    column: None,
                    source_line: None,
                },
                ErrorKind::Read { source },
            )
        })?;
    let base = path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let base = if base.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        base
    };
    let mut scene = parse(&text, &file, &base)?;
    scene.source = Some(path.to_path_buf());
    Ok(scene)
}

/// Reads and checks scene text. `name` names it in messages; relative paths resolve against
/// `base_dir`.
pub fn parse(text: &str, name: &str, base_dir: &Path) -> std::result::Result<Scene, SceneError> {
    let doc = Doc {
        src: text,
        file: name.to_owned(),
        base_dir: base_dir.to_path_buf(),
    };
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let mut message = e.message().to_owned();
        if message == "duplicate key" {
            // Name it: the span is the key written the second time.
            message = format!("duplicate key `{}`", text.get(span.clone()).unwrap_or("?"));
        }
        doc.error(&span, ErrorKind::Syntax { message })
    })?;
    let top = Table::new(&doc, root.get_ref(), 0..0, "the top level".to_owned());
    // Every table is taken before any is read, so a misspelt table is reported first.
    let camera = top.get("camera");
    let environment = top.get("environment");
    let lights = array_of_tables(&top, "light")?;
    let objects = array_of_tables(&top, "object")?;
    let mirrors = array_of_tables(&top, "mirror")?;
    let probes = array_of_tables(&top, "probe")?;
    let settings = top.get("settings");
    top.finish()?;

    let camera = match camera {
        Some(v) => camera::read(&single_table(&v, "[camera]")?)?,
        None => Camera::default(),
    };
    let environment = match environment {
        Some(v) => environment::read(&single_table(&v, "[environment]")?)?,
        None => EnvironmentSpec::default(),
    };
    let settings = match settings {
        Some(v) => settings::read(&single_table(&v, "[settings]")?)?,
        None => Settings::default(),
    };
    let (lights, light_shadows) = lights
        .iter()
        .map(light::read)
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .unzip();
    let mut loader = object::Loader::new(&camera);
    let mut objects_out = Vec::new();
    for (i, t) in objects.iter().enumerate() {
        objects_out.extend(loader.read(t, i)?);
    }
    let mirrors = mirrors
        .iter()
        .enumerate()
        .map(|(i, t)| mirror::read(t, i))
        .collect::<Result<Vec<_>>>()?;
    let probe_tables = probes;
    let probe_list = probe_tables
        .iter()
        .enumerate()
        .map(|(i, t)| probe::read(t, i))
        .collect::<Result<Vec<_>>>()?;
    // `speculum bake --probe NAME` picks a probe by name.
    for (i, p) in probe_list.iter().enumerate() {
        if probe_list.iter().take(i).any(|q| q.name == p.name) {
            let t = probe_tables.get(i).expect("one table per probe");
            return Err(t.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: format!(
                    "another [[probe]] is named \"{}\" too; give each probe its own name",
                    crate::error::printable(&p.name)
                ),
            }));
        }
    }
    let warnings = loader.warnings;
    Ok(Scene {
        camera,
        environment,
        lights,
        light_shadows,
        objects: objects_out,
        mirrors,
        probes: probe_list,
        settings,
        source: None,
        warnings,
    })
}

/// A top-level table written `[name]` (not `[[name]]`).
fn single_table<'a, 's>(v: &Value<'a, 's>, ctx: &str) -> Result<Table<'a, 's>> {
    if v.is_array() {
        return Err(v.wrong(&format!("one table, written {ctx}")));
    }
    v.table_named(ctx.to_owned())
}

/// The tables of `[[name]]`, named `[[name]] #k ("its name")` in messages.
fn array_of_tables<'a, 's>(top: &Table<'a, 's>, key: &str) -> Result<Vec<Table<'a, 's>>> {
    let Some(v) = top.get(key) else {
        return Ok(Vec::new());
    };
    let expected = format!("an array of tables, written [[{key}]]");
    let DeValue::Array(items) = v.v.get_ref() else {
        return Err(v.wrong(&expected));
    };
    let mut out = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let DeValue::Table(map) = item.get_ref() else {
            return Err(v.wrong(&expected));
        };
        // A `name` that is not a string is refused when the table's reader takes it
        // ([`read_name`]); until then the table is named by position only.
        let name = map.get("name").and_then(|n| n.get_ref().as_str());
        let ctx = match name {
            Some(n) => format!("[[{key}]] #{} (\"{}\")", i + 1, crate::error::printable(n)),
            None => format!("[[{key}]] #{}", i + 1),
        };
        out.push(Table::new(top.doc, map, item.span(), ctx));
    }
    Ok(out)
}

/// The `name` of a `[[light]]`, `[[object]]` or `[[mirror]]`: a string, or `default` when
/// not given.
fn read_name(t: &Table, default: impl FnOnce() -> String) -> Result<String> {
    match t.get("name") {
        Some(v) => v.str().map(str::to_owned),
        None => Ok(default()),
    }
}
