//! `[environment]`: the world at infinity (a file, a built-in image, a procedural sky or a
//! colour), its exposure and rotation, and the optional bake into a texture.

use glam::Quat;

use super::reader::{Result, Table, Value};
use super::transform::read_rotation;
use crate::builtin;
use crate::environment::{
    BakeLayout, BuiltinEnvironment, EnvironmentBake, EnvironmentSource, EnvironmentSpec, IblSpec,
};
use crate::error::ErrorKind;

/// The `[environment]` table.
pub(super) fn read(t: &Table) -> Result<EnvironmentSpec> {
    // In file order, so a conflict points at the second one written.
    let mut sources: Vec<&str> = ["file", "builtin", "procedural", "color"]
        .into_iter()
        .filter(|k| t.has(k))
        .collect();
    sources.sort_by_key(|k| t.key_span(k).map_or(0, |s| s.start));
    let layout = t.get("layout");
    let exposure = t.get("exposure");
    let rotate = t.get("rotate");
    let bake = t.get("bake");
    let ibl = t.get("ibl");
    let texels = t.get("texels");
    t.finish()?;
    if let [first, second, ..] = sources[..] {
        let span = t.key_span(second).unwrap_or(t.span.clone());
        return Err(t.doc.error(
            &span,
            ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: format!(
                    "`{}` and `{}` both say what the environment is; keep one",
                    first, second
                ),
            },
        ));
    }
    let Some(&kind) = sources.first() else {
        return Err(t.error(ErrorKind::MissingKey {
            key: "file".to_owned(),
            context: t.ctx.clone(),
            hint: Some("give one of `file`, `builtin`, `procedural` or `color`".to_owned()),
        }));
    };
    let v = t.get(kind).expect("present");
    let source = match kind {
        "file" => {
            let path = t.doc.resolve(v.str()?);
            // A folder is a cube map's six faces; a device or a pipe is nothing to read.
            v.require_file(
                &path,
                "an environment map: name an image file (.png, .jpg, .hdr, .exr) or a folder \
                 of six faces",
                true,
            )?;
            if !path.exists() {
                return Err(v.error(ErrorKind::EnvironmentFileMissing {
                    key: "file".to_owned(),
                    context: t.ctx.clone(),
                    path,
                }));
            }
            let layout = layout.as_ref().map(Value::vocab).transpose()?;
            EnvironmentSource::File {
                path,
                layout,
                origin: Some(v.origin()),
            }
        }
        "builtin" => {
            let names: Vec<(&str, BuiltinEnvironment)> =
                builtin::ENVIRONMENTS.iter().map(|e| (e.name, *e)).collect();
            EnvironmentSource::Builtin(v.choice("built-in environment", &names)?)
        }
        "procedural" => EnvironmentSource::Procedural(v.vocab()?),
        _ => EnvironmentSource::Color(v.color()?),
    };
    if !matches!(source, EnvironmentSource::File { .. })
        && let Some(span) = t.key_span("layout")
    {
        return Err(t.doc.error(
            &span,
            ErrorKind::KeyNotApplicable {
                key: "layout".to_owned(),
                owner: "an environment that is not a file".to_owned(),
                context: t.ctx.clone(),
                allowed: vec!["file".into(), "layout".into()],
            },
        ));
    }
    let exposure = exposure.map_or(Ok(0.0), |v| v.f32())?;
    let rotation = rotate.map_or(Ok(Quat::IDENTITY), |v| {
        read_rotation(&v).map(|m| Quat::from_mat3(&m))
    })?;
    let bake = bake.map(|v| read_bake(&v.table()?)).transpose()?;
    let ibl = ibl
        .map(|v| read_ibl(&v.table()?, IblSpec::default()))
        .transpose()?;
    let texels = texels.as_ref().map(Value::vocab).transpose()?;
    Ok(EnvironmentSpec {
        source,
        exposure,
        rotation,
        bake,
        ibl,
        texels: texels.unwrap_or_default(),
    })
}

/// `bake = { layout, size, quantize }`.
fn read_bake(t: &Table) -> Result<EnvironmentBake> {
    let bake = EnvironmentBake {
        layout: t.opt("layout", BakeLayout::Cube, Value::vocab)?,
        size: t.opt("size", 512, |v| v.u32_in(1, 8192))?,
        quantize: t.opt("quantize", None, |v| v.u32_in(1, 16).map(Some))?,
    };
    t.finish()?;
    Ok(bake)
}

/// `ibl = { size, levels, samples }`: each key optional (`default`'s size and samples, all
/// the levels of the size), each checked where it is written.
pub(super) fn read_ibl(t: &Table, default: IblSpec) -> Result<IblSpec> {
    let size = t.opt("size", default.size, |v| v.u32_in(1, 4096))?;
    let max = envmap::ibl::specular::max_levels(size);
    let levels = t.opt("levels", max, |v| {
        let n = v.u32_in(1, 13)?;
        if n > max {
            return Err(v.out_of_range(
                n,
                &format!("1 to {max}: faces of {size} halve down to 1x1 in {max} levels"),
            ));
        }
        Ok(n)
    })?;
    let samples = t.opt("samples", default.samples, |v| v.u32_in(1, 1 << 20))?;
    t.finish()?;
    Ok(IblSpec {
        size,
        levels,
        samples,
    })
}
