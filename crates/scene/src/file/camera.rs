//! `[camera]`: the look-at view, the perspective and the turntable animation.

use super::reader::{Result, Table};
use crate::camera::{Camera, CameraAnimation};
use crate::error::ErrorKind;

/// The `[camera]` table.
pub(super) fn read(t: &Table) -> Result<Camera> {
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
        Some(v) => Some(read_animation(&v.table()?)?),
        None => None,
    };
    t.finish()?;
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

/// `animation = { frames, degrees, type = "turntable" }`.
fn read_animation(a: &Table) -> Result<CameraAnimation> {
    if let Some(k) = a.get("type") {
        k.choice("animation type", &[("turntable", ())])?;
    }
    let frames = a.want("frames", Some("the number of frames of the turntable"));
    let degrees = a.opt("degrees", 360.0, |v| v.f32())?;
    a.finish()?;
    Ok(CameraAnimation {
        frames: frames.get()?.u32_in(1, 1_000_000)?,
        degrees,
    })
}
