//! `[[mirror]]`: a planar mirror, a quad or a convex polygon, with its tint.

use glam::Vec3;

use super::read_name;
use super::reader::{Result, Table};
use crate::error::{ErrorKind, SceneError};
use crate::mirror::{Mirror, PolygonError};

/// The most vertices a mirror polygon may have.
const MAX_MIRROR_VERTICES: usize = 1024;

/// One `[[mirror]]` table, the `index`-th.
pub(super) fn read(t: &Table, index: usize) -> Result<Mirror> {
    let name = read_name(t, || format!("mirror {}", index + 1))?;
    let quad = t.get("quad");
    let polygon = t.get("polygon");
    let normal = t.get("normal");
    let tint = t.get("tint");
    let tint_mode = t.get("tint_mode");
    let tint_alpha = t.get("tint_alpha");
    let opaque_color = t.get("opaque_color");
    t.finish()?;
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
    let mut mirror = match (quad, polygon) {
        (Some(_), Some(p)) => {
            return Err(p.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: "`quad` and `polygon` both give the mirror's shape; keep one".to_owned(),
            }));
        }
        (Some(q), None) => {
            let qt = q.table()?;
            let c = qt.opt("center", Vec3::ZERO, |v| v.vec3())?;
            let u = qt.want("u", Some("half the first edge, [x, y, z]"));
            let v = qt.want("v", Some("half the second edge, [x, y, z]"));
            qt.finish()?;
            let (u, v) = (u.get()?.vec3()?, v.get()?.vec3()?);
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
    if let Some(v) = normal {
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
    if let Some(v) = tint {
        mirror.tint = v.color()?;
    }
    if let Some(v) = tint_mode {
        mirror.tint_mode = v.vocab()?;
    }
    if let Some(v) = tint_alpha {
        if mirror.tint_mode != crate::mirror::TintMode::Blend {
            return Err(v.error(ErrorKind::Conflict {
                context: t.ctx.clone(),
                message: "`tint_alpha` is the opacity of the lecture's blend; add \
                          `tint_mode = \"blend\"` or drop it (the default multiplies the \
                          reflection by the tint)"
                    .to_owned(),
            }));
        }
        mirror.tint_alpha = v.f32_where(|a| (0.0..=1.0).contains(&a), "an opacity from 0 to 1")?;
    }
    if let Some(v) = opaque_color {
        mirror.opaque_color = v.color()?;
    }
    Ok(mirror)
}
