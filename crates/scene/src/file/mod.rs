//! The TOML scene format: reading a file into a [`Scene`], checking everything on the way.
//! The format is documented in `docs/scene-format.md`; each table's reader lists its keys.

mod objects;
pub(crate) mod reader;

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};
use toml::de::{DeTable, DeValue};

use crate::camera::{Camera, CameraAnimation};
use crate::environment::{
    BakeLayout, EnvLayout, Environment, EnvironmentBake, EnvironmentSource, Procedural,
};
use crate::error::{ErrorKind, Location, SceneError};
use crate::light::{Attenuation, Light};
use crate::mirror::{Mirror, PolygonError};
use crate::settings::{EnvmapInterp, MAX_MIRROR_DEPTH, MirrorAlgorithm, Settings};
use crate::{Scene, builtin};
use reader::{Doc, Result, Table, Value};

/// The top-level tables.
const TOP_KEYS: [&str; 6] = [
    "camera",
    "environment",
    "light",
    "object",
    "mirror",
    "settings",
];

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
    let top = Table {
        doc: &doc,
        map: root.get_ref(),
        span: 0..0,
        ctx: "the top level".to_owned(),
    };
    top.check_keys(&TOP_KEYS)?;

    let camera = match top.get("camera") {
        Some(v) => read_camera(&single_table(&v, "[camera]")?)?,
        None => Camera::default(),
    };
    let environment = match top.get("environment") {
        Some(v) => read_environment(&single_table(&v, "[environment]")?)?,
        None => Environment::default(),
    };
    let settings = match top.get("settings") {
        Some(v) => read_settings(&single_table(&v, "[settings]")?)?,
        None => Settings::default(),
    };
    let mut lights = Vec::new();
    for t in array_of_tables(&top, "light")? {
        lights.push(read_light(&t)?);
    }
    let mut loader = objects::Loader::new(&camera);
    let mut objects_out = Vec::new();
    for (i, t) in array_of_tables(&top, "object")?.iter().enumerate() {
        objects_out.extend(loader.read_object(t, i)?);
    }
    let mut mirrors = Vec::new();
    for (i, t) in array_of_tables(&top, "mirror")?.iter().enumerate() {
        mirrors.push(read_mirror(t, i)?);
    }
    Ok(Scene {
        camera,
        environment,
        lights,
        objects: objects_out,
        mirrors,
        settings,
        source: None,
    })
}

/// The most vertices a mirror polygon may have.
const MAX_MIRROR_VERTICES: usize = 1024;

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
        let name = map.get("name").and_then(|n| n.get_ref().as_str());
        let ctx = match name {
            Some(n) => format!("[[{key}]] #{} (\"{n}\")", i + 1),
            None => format!("[[{key}]] #{}", i + 1),
        };
        out.push(Table {
            doc: top.doc,
            map,
            span: item.span(),
            ctx,
        });
    }
    Ok(out)
}

fn read_camera(t: &Table) -> Result<Camera> {
    t.check_keys(&["eye", "target", "up", "fov_y", "near", "far", "animation"])?;
    let d = Camera::default();
    let eye = t.opt("eye", d.eye, |v| v.vec3())?;
    let target = t.opt("target", d.target, |v| v.vec3())?;
    let up = t.opt("up", d.up, |v| v.direction())?;
    let fov_y_degrees = t.opt("fov_y", d.fov_y_degrees, |v| {
        v.f32_where(
            |f| f > 0.0 && f < 180.0,
            "the vertical field of view is in degrees, between 0 and 180 (exclusive)",
        )
    })?;
    let near = t.opt("near", d.near, |v| v.positive())?;
    let far = t.opt("far", d.far, |v| {
        v.f32_where(|f| f > near, &format!("must be greater than near ({near})"))
    })?;
    let animation = match t.get("animation") {
        Some(v) => {
            let a = v.table()?;
            a.check_keys(&["type", "frames", "degrees"])?;
            if let Some(k) = a.get("type") {
                k.choice("animation type", &[("turntable", ())])?;
            }
            Some(CameraAnimation {
                frames: a
                    .require("frames", Some("the number of frames of the turntable"))?
                    .u32_in(1, 1_000_000)?,
                degrees: a.opt("degrees", 360.0, |v| v.f32())?,
            })
        }
        None => None,
    };
    let forward = target - eye;
    let span = t
        .key_span("eye")
        .or_else(|| t.key_span("target"))
        .unwrap_or(t.span.clone());
    if forward.length() <= 1e-6 * eye.length().max(target.length()).max(1.0) {
        return Err(t.doc.error(
            &span,
            ErrorKind::Camera {
                context: t.ctx.clone(),
                message: "eye and target are the same point, so there is no view direction"
                    .to_owned(),
            },
        ));
    }
    if forward.normalize().cross(up).length() < 1e-6 {
        let span = t.key_span("up").unwrap_or(span);
        return Err(t.doc.error(
            &span,
            ErrorKind::Camera {
                context: t.ctx.clone(),
                message:
                    "up is parallel to the view direction (target − eye); choose an up across it"
                        .to_owned(),
            },
        ));
    }
    Ok(Camera {
        eye,
        target,
        up,
        fov_y_degrees,
        near,
        far,
        animation,
    })
}

/// A rotation: `[x, y, z]` Euler degrees (x first, then y, then z, fixed axes) or
/// `{ axis = [x, y, z], degrees = a }`.
pub(crate) fn read_rotation(v: &Value) -> Result<glam::Mat3> {
    if v.is_table() {
        let t = v.table()?;
        t.check_keys(&["axis", "degrees"])?;
        let axis = t
            .require("axis", Some("the rotation axis [x, y, z]"))?
            .direction()?;
        let degrees = t.require("degrees", Some("the angle in degrees"))?.f32()?;
        return Ok(crate::object::axis_angle_degrees(axis, degrees));
    }
    if !v.is_array() {
        return Err(v.wrong("[x, y, z] angles in degrees, or { axis = [x, y, z], degrees = a }"));
    }
    Ok(crate::object::euler_xyz_degrees(v.vec3()?))
}

fn read_environment(t: &Table) -> Result<Environment> {
    t.check_keys(&[
        "file",
        "builtin",
        "procedural",
        "color",
        "layout",
        "exposure",
        "rotate",
        "bake",
    ])?;
    // In file order, so a conflict points at the second one written.
    let mut sources: Vec<&str> = ["file", "builtin", "procedural", "color"]
        .into_iter()
        .filter(|k| t.has(k))
        .collect();
    sources.sort_by_key(|k| t.key_span(k).map_or(0, |s| s.start));
    if sources.len() > 1 {
        let span = t.key_span(sources[1]).unwrap_or(t.span.clone());
        return Err(t.doc.error(
            &span,
            ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: format!(
                    "`{}` and `{}` both say what the environment is; keep one",
                    sources[0], sources[1]
                ),
            },
        ));
    }
    let layout_names: Vec<(&str, EnvLayout)> = EnvLayout::NAMES.to_vec();
    let source = match sources.first().copied() {
        Some("file") => {
            let v = t.get("file").expect("present");
            let path = t.doc.resolve(v.str()?);
            if !path.exists() {
                return Err(v.error(ErrorKind::EnvironmentFileMissing {
                    key: "file".to_owned(),
                    context: t.ctx.clone(),
                    path,
                }));
            }
            let layout = match t.get("layout") {
                Some(l) => Some(l.choice("layout", &layout_names)?),
                None => None,
            };
            EnvironmentSource::File { path, layout }
        }
        Some("builtin") => {
            let v = t.get("builtin").expect("present");
            let names: Vec<(&str, crate::environment::BuiltinEnvironment)> =
                builtin::ENVIRONMENTS.iter().map(|e| (e.name, *e)).collect();
            EnvironmentSource::Builtin(v.choice("built-in environment", &names)?)
        }
        Some("procedural") => {
            let v = t.get("procedural").expect("present");
            EnvironmentSource::Procedural(v.choice("procedural environment", &Procedural::NAMES)?)
        }
        Some(_) => EnvironmentSource::Color(t.get("color").expect("present").color()?),
        None => {
            return Err(t.error(ErrorKind::MissingKey {
                key: "file".to_owned(),
                context: t.ctx.clone(),
                hint: Some("give one of `file`, `builtin`, `procedural` or `color`".to_owned()),
            }));
        }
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
    let exposure = t.opt("exposure", 0.0, |v| v.f32())?;
    let rotation = t.opt("rotate", Quat::IDENTITY, |v| {
        read_rotation(v).map(|m| Quat::from_mat3(&m))
    })?;
    let bake = match t.get("bake") {
        Some(v) => Some(read_bake(&v.table()?)?),
        None => None,
    };
    Ok(Environment {
        source,
        exposure,
        rotation,
        bake,
    })
}

fn read_bake(t: &Table) -> Result<EnvironmentBake> {
    t.check_keys(&["layout", "size", "quantize"])?;
    Ok(EnvironmentBake {
        layout: t.opt("layout", BakeLayout::Cube, |v| {
            v.choice(
                "bake layout",
                &[
                    ("cube", BakeLayout::Cube),
                    ("equirect", BakeLayout::Equirect),
                ],
            )
        })?,
        size: t.opt("size", 512, |v| v.u32_in(1, 8192))?,
        quantize: t.opt("quantize", None, |v| v.u32_in(1, 16).map(Some))?,
    })
}

fn read_light(t: &Table) -> Result<Light> {
    const ALL: [&str; 7] = [
        "name",
        "type",
        "direction",
        "position",
        "color",
        "intensity",
        "attenuation",
    ];
    t.check_keys(&ALL)?;
    let kind = t
        .require("type", Some("\"directional\" or \"point\""))?
        .choice("light type", &[("directional", true), ("point", false)])?;
    if kind {
        t.check_applicable(
            &["name", "type", "direction", "color", "intensity"],
            "a directional light",
        )?;
    } else {
        t.check_applicable(
            &[
                "name",
                "type",
                "position",
                "color",
                "intensity",
                "attenuation",
            ],
            "a point light",
        )?;
    }
    let color = t.opt("color", Vec3::ONE, |v| v.color())?
        * t.opt("intensity", 1.0, |v| v.non_negative())?;
    if kind {
        Ok(Light::Directional {
            direction: t
                .require(
                    "direction",
                    Some("the direction TOWARD the light, [x, y, z]"),
                )?
                .direction()?,
            color,
        })
    } else {
        let attenuation = match t.get("attenuation") {
            Some(v) => {
                let [constant, linear, quadratic] =
                    v.numbers::<3>("[constant, linear, quadratic]")?;
                if constant.min(linear).min(quadratic) < 0.0 || constant + linear + quadratic <= 0.0
                {
                    return Err(v.out_of_range(
                        format!("[{constant}, {linear}, {quadratic}]"),
                        "the terms must be 0 or more and not all 0",
                    ));
                }
                Attenuation {
                    constant,
                    linear,
                    quadratic,
                }
            }
            None => Attenuation::default(),
        };
        Ok(Light::Point {
            position: t
                .require("position", Some("where the light is, [x, y, z]"))?
                .vec3()?,
            color,
            attenuation,
        })
    }
}

fn read_mirror(t: &Table, index: usize) -> Result<Mirror> {
    t.check_keys(&[
        "name",
        "quad",
        "polygon",
        "normal",
        "tint",
        "tint_alpha",
        "opaque_color",
    ])?;
    let name = t.opt("name", format!("mirror {}", index + 1), |v| {
        v.str().map(str::to_owned)
    })?;
    let polygon_error = |span: &std::ops::Range<usize>, e: PolygonError| -> SceneError {
        let ctx = t.ctx.clone();
        t.doc.error(
            span,
            match e {
                PolygonError::TooFewVertices(count) => ErrorKind::MirrorTooFewVertices {
                    context: ctx,
                    count,
                },
                PolygonError::NotFinite(_) | PolygonError::Degenerate => {
                    ErrorKind::MirrorDegenerate { context: ctx }
                }
                PolygonError::NotPlanar {
                    vertex,
                    distance,
                    tolerance,
                } => ErrorKind::MirrorNotPlanar {
                    context: ctx,
                    vertex,
                    distance,
                    tolerance,
                },
                PolygonError::NotConvex { vertex } => ErrorKind::MirrorNotConvex {
                    context: ctx,
                    vertex,
                },
            },
        )
    };
    let mut mirror = match (t.get("quad"), t.get("polygon")) {
        (Some(_), Some(p)) => {
            return Err(p.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: "`quad` and `polygon` both give the mirror's shape; keep one".to_owned(),
            }));
        }
        (Some(q), None) => {
            let qt = q.table()?;
            qt.check_keys(&["center", "u", "v"])?;
            let c = qt.opt("center", Vec3::ZERO, |v| v.vec3())?;
            let u = qt
                .require("u", Some("half the first edge, [x, y, z]"))?
                .vec3()?;
            let v = qt
                .require("v", Some("half the second edge, [x, y, z]"))?
                .vec3()?;
            Mirror::quad(name, c, u, v).map_err(|e| polygon_error(&q.span(), e))?
        }
        (None, Some(p)) => {
            let items = p.array("an array of vertices [[x, y, z], ...]")?;
            // The checks compare vertices pairwise; a mirror is a flat convex polygon, and a
            // few hundred vertices already make it a smooth disc.
            if items.len() > MAX_MIRROR_VERTICES {
                return Err(p.invalid(format!(
                    "{} vertices; a mirror polygon has at most {MAX_MIRROR_VERTICES}",
                    items.len()
                )));
            }
            let mut vertices = Vec::with_capacity(items.len());
            for item in &items {
                vertices.push(item.vec3()?);
            }
            Mirror::from_polygon(name, vertices).map_err(|e| polygon_error(&p.span(), e))?
        }
        (None, None) => {
            return Err(t.error(ErrorKind::MissingKey {
                key: "quad".to_owned(),
                context: t.ctx.clone(),
                hint: Some("give the mirror's shape as `quad = { center, u, v }` or `polygon = [[x, y, z], ...]`".to_owned()),
            }));
        }
    };
    if let Some(v) = t.get("normal") {
        let given = v.direction()?;
        if given.dot(mirror.normal) < 1.0 - 1e-4 {
            return Err(v.error(ErrorKind::MirrorNormalMismatch {
                context: t.ctx.clone(),
                given: given.to_array(),
                winding: mirror.normal.to_array(),
            }));
        }
        mirror.normal = given;
    }
    mirror.tint = t.opt("tint", mirror.tint, |v| v.color())?;
    mirror.tint_alpha = t.opt("tint_alpha", mirror.tint_alpha, |v| {
        v.f32_where(|a| (0.0..=1.0).contains(&a), "an opacity from 0 to 1")
    })?;
    mirror.opaque_color = t.opt("opaque_color", mirror.opaque_color, |v| v.color())?;
    Ok(mirror)
}

fn read_settings(t: &Table) -> Result<Settings> {
    t.check_keys(&[
        "mirrors",
        "mirror_depth",
        "envmap_interp",
        "background",
        "background_color",
        "size",
        "shadows",
        "trace_depth",
    ])?;
    let d = Settings::default();
    Ok(Settings {
        mirrors: t.opt("mirrors", d.mirrors, |v| {
            v.choice(
                "mirror algorithm",
                &[
                    ("stencil", MirrorAlgorithm::Stencil),
                    ("reflect-first", MirrorAlgorithm::ReflectFirst),
                ],
            )
        })?,
        mirror_depth: t.opt("mirror_depth", d.mirror_depth, |v| {
            v.u32_in(0, MAX_MIRROR_DEPTH)
        })?,
        envmap_interp: t.opt("envmap_interp", d.envmap_interp, |v| {
            v.choice(
                "interpolation",
                &[
                    ("pixel", EnvmapInterp::Pixel),
                    ("vertex", EnvmapInterp::Vertex),
                ],
            )
        })?,
        background: t.opt("background", d.background, |v| v.bool())?,
        background_color: t.opt("background_color", d.background_color, |v| v.color())?,
        size: t.opt("size", d.size, |v| {
            let items = v.array("[width, height] in pixels")?;
            if items.len() != 2 {
                return Err(v.wrong("[width, height] in pixels"));
            }
            let (w, h) = (items[0].u32_in(1, 16384)?, items[1].u32_in(1, 16384)?);
            if u64::from(w) * u64::from(h) > crate::settings::MAX_IMAGE_PIXELS {
                return Err(v.invalid(format!(
                    "{w}x{h} is {} pixels; the rasterizer takes at most {} (8192x8192)",
                    u64::from(w) * u64::from(h),
                    crate::settings::MAX_IMAGE_PIXELS
                )));
            }
            Ok(Some((w, h)))
        })?,
        shadows: t.opt("shadows", d.shadows, |v| v.bool())?,
        trace_depth: t.opt("trace_depth", d.trace_depth, |v| v.u32_in(0, 64))?,
    })
}
