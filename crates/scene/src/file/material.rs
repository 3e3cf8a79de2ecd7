//! `material` of `[[object]]`: Phong, mirror or glass, and the Phong checker.

use glam::Vec3;
use toml::de::DeValue;

use super::reader::{Result, Table, Value};
use crate::material::{
    Checker, Glass, Interfaces, Ior, Material, MirrorMaterial, MirrorShading, Phong,
};
use crate::optics;

/// A `material` table.
pub(super) fn read(v: &Value) -> Result<Material> {
    let t = v.table()?;
    let kind = t.opt("type", "phong", |v| {
        v.choice(
            "material type",
            &[("phong", "phong"), ("mirror", "mirror"), ("glass", "glass")],
        )
    })?;
    let material = match kind {
        "phong" => Material::Phong(read_phong(&t)?),
        "mirror" => Material::Mirror(read_mirror(&t)?),
        _ => Material::Glass(read_glass(&t)?),
    };
    t.finish_kind(&format!("material type \"{kind}\""))?;
    Ok(material)
}

fn read_phong(t: &Table) -> Result<Phong> {
    let d = Phong::default();
    Ok(Phong {
        color: t.opt("color", d.color, |v| v.color())?,
        ambient: t.opt("ambient", d.ambient, |v| v.non_negative())?,
        specular: t.opt("specular", d.specular, |v| v.non_negative())?,
        shininess: t.opt("shininess", d.shininess, |v| v.non_negative())?,
        checker: t.opt("checker", None, |c| read_checker(&c.table()?).map(Some))?,
    })
}

/// `checker = { size, color_a, color_b, space = "object-xz" }`.
fn read_checker(t: &Table) -> Result<Checker> {
    if let Some(s) = t.get("space") {
        s.choice("checker space", &[("object-xz", ())])?;
    }
    let d = Checker::default();
    let checker = Checker {
        size: t.opt("size", d.size, |v| v.positive())?,
        color_a: t.opt("color_a", d.color_a, |v| v.color())?,
        color_b: t.opt("color_b", d.color_b, |v| v.color())?,
    };
    t.finish()?;
    Ok(checker)
}

fn read_mirror(t: &Table) -> Result<MirrorMaterial> {
    let d = MirrorMaterial::default();
    Ok(MirrorMaterial {
        tint: t.opt("tint", d.tint, |v| v.color())?,
        shading: t.opt("shading", d.shading, |v| {
            v.choice(
                "shading",
                &[
                    ("reflect", MirrorShading::Reflect),
                    ("sphere-map", MirrorShading::SphereMap),
                ],
            )
        })?,
    })
}

fn read_glass(t: &Table) -> Result<Glass> {
    let d = Glass::default();
    Ok(Glass {
        ior: t.opt("ior", d.ior, read_ior)?,
        tint: t.opt("tint", d.tint, |v| v.color())?,
        fresnel: t.opt("fresnel", d.fresnel, |v| v.bool())?,
        interfaces: t.opt("interfaces", d.interfaces, |v| {
            v.choice(
                "interfaces",
                &[
                    ("single", Interfaces::Single),
                    ("double", Interfaces::Double),
                ],
            )
        })?,
    })
}

/// `ior = 1.5`, `ior = "diamond"` or `ior = [r, g, b]`.
fn read_ior(v: &Value) -> Result<Ior> {
    let at_least_one =
        "an index of refraction is at least 1 (vacuum); the surrounding medium is vacuum";
    if v.is_str() {
        return v
            .choice("index of refraction name", &optics::IOR_TABLE)
            .map(Ior::Scalar);
    }
    if v.is_array() {
        let [r, g, b] = v.numbers::<3>("[red, green, blue] indices")?;
        if r.min(g).min(b) < 1.0 {
            return Err(v.out_of_range(format!("[{r}, {g}, {b}]"), at_least_one));
        }
        return Ok(Ior::Rgb(Vec3::new(r, g, b)));
    }
    match v.v.get_ref() {
        DeValue::Integer(_) | DeValue::Float(_) => {
            Ok(Ior::Scalar(v.f32_where(|n| n >= 1.0, at_least_one)?))
        }
        _ => Err(v.wrong("a number (1.5), a name (\"diamond\") or [red, green, blue] indices")),
    }
}
