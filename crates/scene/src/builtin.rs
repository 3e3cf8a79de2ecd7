//! Data compiled into the binary (from `assets/`, see its README for sources and licences):
//! the Utah teapot and a small CC0 HDRI, so the default scene needs no files.

use crate::environment::BuiltinEnvironment;
use envmap::Layout;

/// The Utah teapot as OBJ text (public domain; `assets/teapot.obj`).
pub const TEAPOT_OBJ: &str = include_str!("../../../assets/teapot.obj");

/// The Poly Haven `studio_small_03` HDRI by Greg Zaal (CC0 1.0), 512x256 equirectangular
/// OpenEXR, half-float RGB, ZIP compression (`assets/studio_512x256_zip.exr`).
pub const STUDIO: BuiltinEnvironment = BuiltinEnvironment {
    name: "studio",
    file_name: "studio_512x256_zip.exr",
    bytes: include_bytes!("../../../assets/studio_512x256_zip.exr"),
    layout: Layout::Equirect,
    credit: "Poly Haven studio_small_03 by Greg Zaal, CC0 1.0",
};

/// Every built-in environment, by the name scene files use (`builtin = "studio"`).
pub const ENVIRONMENTS: [BuiltinEnvironment; 1] = [STUDIO];

/// The built-in environment of that name.
pub fn environment(name: &str) -> Option<BuiltinEnvironment> {
    ENVIRONMENTS.iter().find(|e| e.name == name).copied()
}
