//! `[[light]]`: a directional or a point light.

use glam::Vec3;

use super::read_name;
use super::reader::{Result, Table};
use crate::light::{Attenuation, Light};

/// One `[[light]]` table.
pub(super) fn read(t: &Table) -> Result<Light> {
    // Lights have no name of their own; it is checked, and names the table in messages.
    read_name(t, String::new)?;
    let directional = t
        .require("type", Some("\"directional\" or \"point\""))?
        .choice("light type", &[("directional", true), ("point", false)])?;
    if directional {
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
        let attenuation = t.opt("attenuation", Attenuation::default(), |v| {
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
        })?;
        t.finish_kind("a point light")?;
        Ok(Light::Point {
            position: position.get()?.vec3()?,
            color,
            attenuation,
        })
    }
}

/// `color` times `intensity`.
fn read_color(t: &Table) -> Result<Vec3> {
    Ok(
        t.opt("color", Vec3::ONE, |v| v.color())?
            * t.opt("intensity", 1.0, |v| v.non_negative())?,
    )
}
