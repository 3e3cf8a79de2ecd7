//! Rendering settings a scene file may choose; the command line overrides them.

use glam::Vec3;

/// Which planar-mirror algorithm the rasterizer uses (the lecture's two).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MirrorAlgorithm {
    /// Normal first, then per mirror: mark it in the stencil, clear depth there, draw the
    /// reflected world where the stencil matches, tint. Handles several and recursive mirrors.
    #[default]
    Stencil,
    /// Reflected world first, then the mirror's depth, then the real world (z-buffer only).
    /// Its failures (reflections leaking outside the mirror, no mirrors in mirrors) show.
    ReflectFirst,
}

/// Where env-map lookup coordinates are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvmapInterp {
    /// Per pixel, from the interpolated normal and eye vector: correct.
    #[default]
    Pixel,
    /// Per vertex, the coordinates interpolated across triangles: the lecture's sphere-map
    /// interpolation artefact.
    Vertex,
}

/// Rendering settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Planar-mirror algorithm (stencil).
    pub mirrors: MirrorAlgorithm,
    /// Mirror recursion depth: reflections of reflections up to this many levels; at the cut
    /// a mirror is drawn opaque in its `opaque_color` (3; at most 255, the 8-bit stencil's
    /// limit).
    pub mirror_depth: u32,
    /// Env-map coordinates per pixel or per vertex (pixel).
    pub envmap_interp: EnvmapInterp,
    /// Draw the environment behind the scene (true), or clear to `background_color`.
    pub background: bool,
    /// The clear colour where nothing is drawn and the background is off (black, as the
    /// benchmark clears).
    pub background_color: Vec3,
    /// Default image size (width, height); `None` leaves it to the command line (which
    /// defaults to 1280 x 720).
    pub size: Option<(u32, u32)>,
    /// Shadows from the lights, in the ray tracer (off: the rasterizer has none).
    pub shadows: bool,
    /// Maximum ray depth (bounces) in the ray tracer (8).
    pub trace_depth: u32,
}

/// The most pixels [`Settings::size`] may have: the rasterizer's limit (`raster::MAX_PIXELS`,
/// which a render test checks this equals).
pub const MAX_IMAGE_PIXELS: u64 = 8192 * 8192;

/// The largest [`Settings::mirror_depth`]: the stencil is 8 bits.
pub const MAX_MIRROR_DEPTH: u32 = 255;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            mirrors: MirrorAlgorithm::Stencil,
            mirror_depth: 3,
            envmap_interp: EnvmapInterp::Pixel,
            background: true,
            background_color: Vec3::ZERO,
            size: None,
            shadows: false,
            trace_depth: 8,
        }
    }
}
