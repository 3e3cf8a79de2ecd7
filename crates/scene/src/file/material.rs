//! `material` of `[[object]]`: Phong, mirror, glass or pbr, and the Phong checker.

use glam::Vec3;
use toml::de::DeValue;

use super::reader::{Result, Table, Value};
use crate::material::{
    Checker, Glass, Interfaces, Ior, Material, MirrorMaterial, MirrorShading, Pbr, Phong,
};
use crate::optics;
use crate::pbr::Volume;

/// A `material` table.
pub(super) fn read(v: &Value) -> Result<Material> {
    let t = v.table()?;
    let kind = t.opt("type", "phong", |v| {
        v.choice(
            "material type",
            &[
                ("phong", "phong"),
                ("mirror", "mirror"),
                ("glass", "glass"),
                ("pbr", "pbr"),
            ],
        )
    })?;
    let material = match kind {
        "phong" => Material::Phong(read_phong(&t)?),
        "mirror" => Material::Mirror(read_mirror(&t)?),
        "pbr" => Material::Pbr(Box::new(read_pbr(&t)?)),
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

/// `type = "pbr"`: glTF's metallic-roughness factors (no textures in scene files: those
/// come with glTF models).
fn read_pbr(t: &Table) -> Result<Pbr> {
    let d = Pbr::default();
    let unit = |v: &Value| v.f32_where(|x| (0.0..=1.0).contains(&x), "a number from 0 to 1");
    let emissive: Vec3 = t.opt("emissive", d.emissive, |v| v.color())?;
    let strength = t.opt("emissive_strength", 1.0, |v| v.non_negative())?;
    let volume = t.opt("volume", None, |v| read_volume(&v.table()?).map(Some))?;
    Ok(Pbr {
        base_color: t.opt("base_color", d.base_color, |v| v.color())?,
        metallic: t.opt("metallic", d.metallic, unit)?,
        roughness: t.opt("roughness", d.roughness, unit)?,
        emissive: emissive * strength,
        ior: t.opt("ior", d.ior, |v| {
            v.f32_where(|n| n >= 1.0, "an index of refraction of at least 1")
        })?,
        occlusion_strength: d.occlusion_strength,
        normal_scale: d.normal_scale,
        transmission: t.opt("transmission", d.transmission, unit)?,
        volume,
        energy_compensation: t.opt("energy_compensation", d.energy_compensation, |v| v.bool())?,
        textures: d.textures,
    })
}

/// `volume = { thickness, attenuation_color, attenuation_distance }` (`KHR_materials_volume`).
fn read_volume(t: &Table) -> Result<Volume> {
    let volume = Volume {
        thickness: t.opt("thickness", 1.0, |v| v.non_negative())?,
        attenuation_color: t.opt("attenuation_color", Vec3::ONE, |v| v.color())?,
        attenuation_distance: t.opt("attenuation_distance", f32::INFINITY, |v| v.positive())?,
    };
    t.finish()?;
    Ok(volume)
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
