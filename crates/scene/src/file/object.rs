//! `[[object]]`: its name, and the readers of its parts (mesh, transform, material,
//! environment) put together into one object, or one per primitive of a glTF file.

use glam::Mat4;

use super::mesh::{MeshCache, MeshSource, fit_matrix};
use super::reader::{Result, Table};
use super::{material, object_environment, read_name, transform};
use crate::camera::Camera;
use crate::mesh::Aabb;
use crate::object::Object;

/// Reads objects, sharing meshes between objects that ask for the same one.
pub(super) struct Loader<'c> {
    camera: &'c Camera,
    meshes: MeshCache,
    /// What the meshes and materials read so far simplified, each line once.
    pub warnings: Vec<String>,
}

impl<'c> Loader<'c> {
    /// A loader for a scene seen by `camera` (sphere maps are baked for its view).
    pub fn new(camera: &'c Camera) -> Self {
        Loader {
            camera,
            meshes: MeshCache::default(),
            warnings: Vec::new(),
        }
    }

    /// One `[[object]]`, the `index`-th: usually one object, one per primitive for a glTF
    /// file.
    pub fn read(&mut self, t: &Table, index: usize) -> Result<Vec<Object>> {
        let name = read_name(t, || format!("object {}", index + 1))?;
        let mesh_value = t.want(
            "mesh",
            Some(
                "e.g. `mesh = { primitive = \"uv-sphere\" }` or `mesh = { file = \"model.obj\" }`",
            ),
        );
        let transform_value = transform::read(t)?;
        let material_value = t.get("material");
        let env_value = t.get("environment");
        t.finish()?;
        let (source, fit) = self.meshes.read(&mesh_value.get()?)?;
        let material = material_value.map(|v| material::read(&v)).transpose()?;
        let env = env_value
            .as_ref()
            .map(|v| object_environment::read(v, self.camera))
            .transpose()?;

        let mut out = Vec::new();
        match source {
            MeshSource::One(mesh) => {
                let fit = fit_matrix(fit, mesh.bounds());
                let material = material.unwrap_or_default();
                let environment =
                    object_environment::check(&material, env, env_value.as_ref(), self.camera)?;
                out.push(Object {
                    name,
                    mesh,
                    transform: transform_value * fit,
                    material,
                    environment,
                });
            }
            MeshSource::Gltf(prims) => {
                // Fit the whole file (all primitives as the file places them), not each part.
                let mut bounds: Option<Aabb> = None;
                for p in prims.iter() {
                    let b = p.mesh.bounds().transformed(p.transform);
                    bounds = Some(match bounds {
                        Some(a) => Aabb {
                            min: a.min.min(b.min),
                            max: a.max.max(b.max),
                        },
                        None => b,
                    });
                }
                let fit = bounds.map_or(Mat4::IDENTITY, |b| fit_matrix(fit, b));
                for p in prims.iter() {
                    // The file's material is used only where the scene file gives none, and
                    // only then are its simplifications worth a word.
                    let mut notes = p.mesh_warnings.iter().collect::<Vec<_>>();
                    if material.is_none() {
                        notes.extend(&p.material_warnings);
                    }
                    for n in notes {
                        if !self.warnings.contains(n) {
                            self.warnings.push(n.clone());
                        }
                    }
                    let material = material
                        .clone()
                        .or_else(|| p.material.clone())
                        .unwrap_or_default();
                    let environment = object_environment::check(
                        &material,
                        env.clone(),
                        env_value.as_ref(),
                        self.camera,
                    )?;
                    out.push(Object {
                        name: format!("{name}/{}", p.name),
                        mesh: p.mesh.clone(),
                        transform: transform_value * fit * p.transform,
                        material,
                        environment,
                    });
                }
            }
        }
        Ok(out)
    }
}
