//! `[[light]]`: a directional, point or spot light.

use glam::Vec3;

use super::read_name;
use super::reader::{Result, Table, Value};
use crate::light::{Attenuation, Light, MAX_SHADOW_SIZE, ShadowSpec};

/// One `[[light]]` table: the light and its shadow map (`None`: `shadow = false`).
pub(super) fn read(t: &Table) -> Result<(Light, Option<ShadowSpec>)> {
    let mut shadow = None;
    let light = read_light(t, &mut shadow)?;
    let spec = match shadow {
        None => Some(ShadowSpec::default_for(&light)),
        Some(v) => read_shadow(&v, &light)?,
    };
    Ok((light, spec))
}

/// `shadow = true | false | { size, bias, filter }` (each key optional).
fn read_shadow(v: &Value, light: &Light) -> Result<Option<ShadowSpec>> {
    let default = ShadowSpec::default_for(light);
    if !v.is_table() {
        return match v.bool() {
            Ok(on) => Ok(on.then_some(default)),
            Err(_) => Err(v.wrong("true, false or a table { size, bias, filter }")),
        };
    }
    let t = v.table()?;
    // A point light's six faces: 4096² each is already 400 MB of depth.
    let max = match light {
        Light::Point { .. } => MAX_SHADOW_SIZE / 2,
        _ => MAX_SHADOW_SIZE,
    };
    let spec = ShadowSpec {
        size: t.opt("size", default.size, |v| v.u32_in(16, max))?,
        bias: t.opt("bias", default.bias, |v| {
            v.f32_where(
                |b| (0.0..=100.0).contains(&b),
                "a depth bias in texels of the map, from 0 to 100",
            )
        })?,
        filter: t.opt("filter", default.filter, Value::vocab)?,
    };
    t.finish()?;
    Ok(Some(spec))
}

/// The light itself.
/// The light itself; `shadow` receives its `shadow` key (taken last, before the table is
/// finished, so that messages list it after the light's own keys).
fn read_light<'a, 's>(t: &Table<'a, 's>, shadow: &mut Option<Value<'a, 's>>) -> Result<Light> {
    // Lights have no name of their own; it is checked, and names the table in messages.
    read_name(t, String::new)?;
    let kind = t
        .require("type", Some("\"directional\", \"point\" or \"spot\""))?
        .choice(
            "light type",
            &[
                ("directional", "directional"),
                ("point", "point"),
                ("spot", "spot"),
            ],
        )?;
    if kind == "directional" {
        let direction = t.want(
            "direction",
            Some("the direction TOWARD the light, [x, y, z]"),
        );
        let color = read_color(t)?;
        *shadow = t.get("shadow");
        t.finish_kind("a directional light")?;
        Ok(Light::Directional {
            direction: direction.get()?.direction()?,
            color,
        })
    } else {
        let position = t.want("position", Some("where the light is, [x, y, z]"));
        let color = read_color(t)?;
        let attenuation = read_attenuation(t)?;
        if kind == "point" {
            *shadow = t.get("shadow");
            t.finish_kind("a point light")?;
            return Ok(Light::Point {
                position: position.get()?.vec3()?,
                color,
                attenuation,
            });
        }
        let target = t.want(
            "target",
            Some("the point the spot light aims at, [x, y, z]"),
        );
        let outer = t.opt("outer_angle", 45.0, |v| {
            v.f32_where(
                |a| a > 0.0 && a <= 90.0,
                "a half-angle in degrees, more than 0 and at most 90",
            )
        })?;
        let inner_key = t.peek("inner_angle");
        let inner = t.opt("inner_angle", 0.0, |v| {
            v.f32_where(
                |a| (0.0..=90.0).contains(&a),
                "a half-angle in degrees, from 0 to 90",
            )
        })?;
        if inner >= outer
            && let Some(v) = inner_key
        {
            return Err(v.out_of_range(
                inner,
                &format!("less than outer_angle ({outer}): the light fades between the two"),
            ));
        }
        *shadow = t.get("shadow");
        t.finish_kind("a spot light")?;
        let position = position.get()?.vec3()?;
        let target_value = target.get()?;
        let aim = target_value.vec3()? - position;
        if aim.length_squared() < 1e-12 {
            return Err(target_value.invalid("the target is where the light is: aim it elsewhere"));
        }
        Ok(Light::Spot {
            position,
            axis: aim.normalize(),
            color,
            attenuation,
            cos_inner: inner.to_radians().cos(),
            cos_outer: outer.to_radians().cos(),
        })
    }
}

/// `attenuation = [constant, linear, quadratic]`.
fn read_attenuation(t: &Table) -> Result<Attenuation> {
    t.opt("attenuation", Attenuation::default(), |v| {
        let [constant, linear, quadratic] = v.numbers::<3>("[constant, linear, quadratic]")?;
        if constant.min(linear).min(quadratic) < 0.0 || constant + linear + quadratic <= 0.0 {
            return Err(v.out_of_range(
                format!("[{constant}, {linear}, {quadratic}]"),
                "the terms must be 0 or more and not all 0",
            ));
        }
        Ok(Attenuation {
            constant,
            linear,
            quadratic,
        })
    })
}

/// `color` times `intensity`.
fn read_color(t: &Table) -> Result<Vec3> {
    Ok(
        t.opt("color", Vec3::ONE, |v| v.color())?
            * t.opt("intensity", 1.0, |v| v.non_negative())?,
    )
}
