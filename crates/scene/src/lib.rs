//! Scenes for speculum: what to render, described — cameras, environments, lights, objects
//! (meshes, transforms, materials) and planar mirrors — read from TOML scene files
//! (`docs/scene-format.md`), with built-in primitives, Wavefront OBJ and glTF meshes, and a
//! built-in default scene.
//!
//! Material textures live here too ([`texture`]: GL's sampling, mip chains and level of
//! detail; [`pbr_textured`]: a pbr material's textures applied at a point, and its normal
//! map), read from glTF files with the meshes.
//!
//! This crate describes; it does not rasterize or trace. Environment maps are named (a
//! resolved path, the embedded HDRI's bytes, or a procedural function) and loaded here with
//! the envmap crate ([`SceneEnvironment`]), so that the rasterizer and the ray tracer sample
//! the same world without one depending on the other. Of the other speculum crates it
//! depends on envmap and on vocab (the one list of names per concept) only.
//!
//! ```
//! let scene = scene::from_str(
//!     r#"
//!     [camera]
//!     eye = [0, 0.6, 3.2]
//!
//!     [[object]]
//!     mesh = { primitive = "uv-sphere", segments = 128, rings = 64 }
//!     material = { type = "mirror" }
//!     "#,
//!     "example.toml",
//!     std::path::Path::new("."),
//! )?;
//! assert_eq!(scene.objects[0].mesh.triangle_count(), 16128);
//! # Ok::<(), scene::SceneError>(())
//! ```
//!
//! Conventions (docs/conventions.md): right-handed world, +y up, the camera looks down −z; linear RGB;
//! front faces counter-clockwise; column vectors (`p' = M p`).

pub mod builtin;
pub mod camera;
pub mod default;
pub mod environment;
pub mod error;
mod file;
pub mod ibl_cache;
pub mod light;
pub mod material;
pub mod memory;
pub mod mesh;
pub mod mirror;
pub mod object;
pub mod optics;
pub mod pbr;
pub mod pbr_textured;
pub mod probe;
pub mod scene_environment;
pub mod settings;
mod summary;
pub mod texture;

use std::path::{Path, PathBuf};

pub use camera::{Camera, CameraAnimation};
pub use default::{DEFAULT_SCENE_TOML, default_scene};
pub use environment::{
    BakeLayout, BuiltinEnvironment, EnvironmentBake, EnvironmentSource, EnvironmentSpec, IblSpec,
    ObjectEnvironment, Procedural, SphereMapSource, SphereMapView,
};
pub use error::{ErrorKind, FileOrigin, Location, MeshError, SceneError};
pub use light::{Attenuation, Light, ShadowFilter, ShadowSpec};
pub use material::{
    Checker, Glass, Interfaces, Ior, Material, MirrorMaterial, MirrorShading, Pbr, Phong,
};
pub use mesh::{Aabb, Mesh};
pub use mirror::{Mirror, TintMode};
pub use object::Object;
pub use pbr::{PbrSample, PbrTextures, Volume};
pub use pbr_textured::PbrPoint;
pub use probe::{Probe, ProbeRefresh, ProbeShape};
pub use scene_environment::{EnvironmentError, IblProvenance, MapShape, SceneEnvironment};
pub use settings::{
    EnvProjection, EnvmapInterp, ImageSizeError, MirrorAlgorithm, Settings, check_image_size,
};
pub use texture::{TexCoords, TexCoords4, Texture, TextureRef, TextureSampler, TextureTransform};

/// Everything to render: a camera, the environment at infinity, lights, objects and planar
/// mirrors, and settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// The world at infinity (sky and what chrome and glass see).
    pub environment: EnvironmentSpec,
    /// Lights for the Phong materials.
    pub lights: Vec<Light>,
    /// Each light's shadow map in the rasterizer, by index of `lights`: `None` where the
    /// light casts no shadow (`shadow = false`); a light past the end of this list has
    /// [`ShadowSpec::default_for`] (see [`Scene::light_shadow`]).
    pub light_shadows: Vec<Option<ShadowSpec>>,
    /// The objects, in file order (a glTF file gives one object per primitive).
    pub objects: Vec<Object>,
    /// The planar mirrors, in file order.
    pub mirrors: Vec<Mirror>,
    /// The reflection probes, in file order.
    pub probes: Vec<Probe>,
    /// Rendering settings.
    pub settings: Settings,
    /// The file it was read from (`None` for the default scene and text).
    pub source: Option<PathBuf>,
    /// What reading simplified, one line each, without repeats (a glTF material drawn
    /// approximately, a texture not read): the command line prints them as warnings.
    pub warnings: Vec<String>,
}

impl Scene {
    /// Reads and checks a scene file (see [`load`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        load(path)
    }

    /// How messages name the scene: its file, or "the default scene".
    pub fn display_name(&self) -> String {
        self.source.as_ref().map_or_else(
            || "the default scene".to_owned(),
            |p| p.display().to_string(),
        )
    }

    /// The shadow map of light `index` (`None`: it casts none): its `shadow` key, else the
    /// defaults for its type.
    pub fn light_shadow(&self, index: usize) -> Option<ShadowSpec> {
        match self.light_shadows.get(index) {
            Some(spec) => *spec,
            None => self.lights.get(index).map(ShadowSpec::default_for),
        }
    }

    /// Total triangles over all objects.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// The reflection probes object `index` looks up (indices into [`Scene::probes`]): a
    /// mirror, glass or `pbr` object that sees the scene's environment (not a dynamic cube
    /// map or a sphere map of its own) uses every probe whose influence volume may meet its
    /// bounds, weighing each per shaded point ([`Probe::weight`]).
    pub fn probes_of(&self, index: usize) -> Vec<usize> {
        let Some(object) = self.objects.get(index) else {
            return Vec::new();
        };
        let looks_up =
            object.material.uses_environment() || matches!(object.material, Material::Pbr(_));
        if !looks_up || object.environment != ObjectEnvironment::Scene {
            return Vec::new();
        }
        let bounds = object.world_bounds();
        (0..self.probes.len())
            .filter(|&k| self.probes[k].influence.may_meet(&bounds))
            .collect()
    }

    /// The objects left out of probe `probe`'s capture: those that look it up
    /// ([`Scene::probes_of`]). Each would reflect a picture of itself taken from the
    /// capture point, which no surface of it sees (a convex mirror never sees itself), so a
    /// probe holds everything but its users, as a dynamic cube map holds everything but
    /// its object.
    pub fn hidden_from_probe(&self, probe: usize) -> Vec<usize> {
        (0..self.objects.len())
            .filter(|&i| self.probes_of(i).contains(&probe))
            .collect()
    }

    /// A human-readable summary: camera, environment, objects with triangle counts and
    /// materials, lights, mirrors and settings (what `speculum scene check` prints).
    pub fn summary(&self) -> String {
        summary::summary(self)
    }
}

/// Reads and checks a scene file. Relative paths in it (meshes, environment maps) resolve
/// against the file's folder. Every error names the file, line, column and key.
pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    file::load(path.as_ref())
}

/// Reads and checks scene text. `name` names it in error messages; relative paths resolve
/// against `base_dir`.
pub fn from_str(text: &str, name: &str, base_dir: &Path) -> Result<Scene, SceneError> {
    file::parse(text, name, base_dir)
}
