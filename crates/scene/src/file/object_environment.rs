//! `environment` of `[[object]]`: what a mirror or glass object sees (the scene's
//! environment, a dynamic cube map, or a sphere map), and whether it fits the material.

use glam::Vec3;

use super::reader::{Result, Value};
use crate::camera::Camera;
use crate::environment::{ObjectEnvironment, SphereMapSource, SphereMapView};
use crate::error::ErrorKind;
use crate::material::{Material, MirrorShading};

const ENV_KINDS: [(&str, &str); 3] = [
    ("scene", "scene"),
    ("dynamic", "dynamic"),
    ("sphere-map", "sphere-map"),
];

/// `environment = "scene" | "dynamic" | "sphere-map"` or a table with `kind`.
pub(super) fn read(v: &Value, camera: &Camera) -> Result<ObjectEnvironment> {
    let fixed_camera = || SphereMapView::Fixed {
        eye: camera.eye,
        target: camera.target,
        up: camera.up,
    };
    if v.is_str() {
        return Ok(match v.choice("environment kind", &ENV_KINDS)? {
            "scene" => ObjectEnvironment::Scene,
            "dynamic" => ObjectEnvironment::DynamicCube {
                size: 256,
                refresh: true,
                proxy: None,
            },
            _ => ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: fixed_camera(),
                size: 512,
                quantize: None,
            }),
        });
    }
    if !v.is_table() {
        return Err(v.wrong("\"scene\", \"dynamic\", \"sphere-map\", or a table with `kind`"));
    }
    let t = v.table()?;
    let kind = t
        .require("kind", Some("\"scene\", \"dynamic\" or \"sphere-map\""))?
        .choice("environment kind", &ENV_KINDS)?;
    let owner = format!("environment kind \"{kind}\"");
    match kind {
        "scene" => {
            t.finish_kind(&owner)?;
            Ok(ObjectEnvironment::Scene)
        }
        "dynamic" => {
            let env = ObjectEnvironment::DynamicCube {
                size: t.opt("size", 256, |v| v.u32_in(1, 4096))?,
                refresh: t.opt("refresh", true, |v| v.bool())?,
                proxy: t.opt("proxy", None, |v| super::probe::read_shape(v).map(Some))?,
            };
            t.finish_kind(&owner)?;
            Ok(env)
        }
        _ => {
            // Peeked first, so that a baked map does not list `file` among its keys.
            if t.peek("file").is_some() {
                let f = t.get("file").expect("present");
                t.finish_kind("a sphere map from a file")?;
                let path = t.doc.resolve(f.str()?);
                f.require_file(
                    &path,
                    "a sphere-map image: name a .png, .jpg, .hdr or .exr file",
                    false,
                )?;
                if !path.exists() {
                    return Err(f.error(ErrorKind::EnvironmentFileMissing {
                        key: "file".to_owned(),
                        context: t.ctx.clone(),
                        path,
                    }));
                }
                return Ok(ObjectEnvironment::SphereMap(SphereMapSource::File {
                    path,
                    origin: Some(f.origin()),
                }));
            }
            let view = match t.get("view") {
                None => fixed_camera(),
                Some(vv) if vv.is_str() => {
                    match vv.choice("sphere-map view", &[("camera", true), ("per-view", false)])? {
                        true => fixed_camera(),
                        false => SphereMapView::PerView,
                    }
                }
                Some(vv) => {
                    let vt = vv.table()?;
                    let eye = vt.want("eye", None);
                    let target = vt.opt("target", Vec3::ZERO, |v| v.vec3())?;
                    let up = vt.opt("up", Vec3::Y, |v| v.direction())?;
                    vt.finish()?;
                    let eye = eye.get()?.vec3()?;
                    if (target - eye).length() <= 1e-6
                        || (target - eye).normalize().cross(up).length() < 1e-6
                    {
                        return Err(vv.invalid("the view needs an eye away from the target and an up across the view direction"));
                    }
                    SphereMapView::Fixed { eye, target, up }
                }
            };
            let env = ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view,
                size: t.opt("size", 512, |v| v.u32_in(1, 4096))?,
                quantize: t.opt("quantize", None, |v| v.u32_in(1, 16).map(Some))?,
            });
            t.finish_kind("a baked sphere map")?;
            Ok(env)
        }
    }
}

/// Checks that a material and an object environment fit together; sphere-map shading without
/// an environment gets a sphere map baked for the scene camera.
pub(super) fn check(
    material: &Material,
    env: Option<ObjectEnvironment>,
    value: Option<&Value>,
    camera: &Camera,
) -> Result<ObjectEnvironment> {
    let sphere_shading =
        matches!(material, Material::Mirror(m) if m.shading == MirrorShading::SphereMap);
    let bad = |message: &str| -> Result<ObjectEnvironment> {
        Err(value
            .expect("an environment was given")
            .incompatible(message))
    };
    match env {
        None | Some(ObjectEnvironment::Scene) if sphere_shading => {
            Ok(ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                view: SphereMapView::Fixed {
                    eye: camera.eye,
                    target: camera.target,
                    up: camera.up,
                },
                size: 512,
                quantize: None,
            }))
        }
        None => Ok(ObjectEnvironment::Scene),
        Some(e) => match (material, &e) {
            (_, ObjectEnvironment::Scene) => Ok(e),
            (Material::Phong(_), _) => bad(
                "a Phong material reflects no environment; remove `environment` or use a mirror or glass material",
            ),
            (Material::Mirror(_), ObjectEnvironment::SphereMap(_)) if !sphere_shading => {
                bad("a sphere map needs `shading = \"sphere-map\"` in the mirror material")
            }
            (Material::Mirror(_), ObjectEnvironment::DynamicCube { .. }) if sphere_shading => bad(
                "`shading = \"sphere-map\"` looks up a sphere map, not a dynamic cube map; use kind = \"sphere-map\"",
            ),
            (Material::Glass(_), ObjectEnvironment::SphereMap(_)) => {
                bad("glass refracts through a cube map; use kind = \"scene\" or \"dynamic\"")
            }
            _ => Ok(e),
        },
    }
}
