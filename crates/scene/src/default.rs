//! The built-in default scene: a small showroom (a checker floor, a chrome sphere, a glass
//! ball, the Utah teapot and a mirror) under the embedded studio HDRI.
//!
//! It is kept as scene-file text ([`DEFAULT_SCENE_TOML`]) and parsed at run time, so
//! `speculum scene --print-default` prints exactly what the binary renders, and the printed
//! file works from any folder (it refers only to built-in data).

use std::path::Path;

use crate::Scene;

/// The default scene as a scene file.
pub const DEFAULT_SCENE_TOML: &str = include_str!("default.toml");

/// The name the default scene has in messages.
pub const DEFAULT_SCENE_NAME: &str = "<default scene>";

/// The default scene, parsed.
pub fn default_scene() -> Scene {
    crate::from_str(DEFAULT_SCENE_TOML, DEFAULT_SCENE_NAME, Path::new("."))
        .expect("the built-in default scene is valid (tested)")
}
