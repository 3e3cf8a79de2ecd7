//! `[[light]]`: a directional, point or spot light.

use glam::Vec3;

use super::read_name;
use super::reader::{Result, Table};
use crate::light::{Attenuation, Light};

/// One `[[light]]` table.
pub(super) fn read(t: &Table) -> Result<Light> {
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
