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

impl vocab::Vocabulary for MirrorAlgorithm {
    const CONCEPT: &'static str = "mirror algorithm";
    const ALL: &'static [Self] = &[MirrorAlgorithm::Stencil, MirrorAlgorithm::ReflectFirst];

    fn name(self) -> &'static str {
        match self {
            MirrorAlgorithm::Stencil => "stencil",
            MirrorAlgorithm::ReflectFirst => "reflect-first",
        }
    }

    fn description(self) -> &'static str {
        match self {
            MirrorAlgorithm::Stencil => {
                "normal first, then each mirror through the stencil buffer (several and recursive)"
            }
            MirrorAlgorithm::ReflectFirst => {
                "reflected world first, z-buffer only (the lecture's failing method)"
            }
        }
    }
}
vocab::display_and_from_str!(MirrorAlgorithm);

impl vocab::Vocabulary for EnvmapInterp {
    const CONCEPT: &'static str = "env-map interpolation";
    const ALL: &'static [Self] = &[EnvmapInterp::Pixel, EnvmapInterp::Vertex];

    fn name(self) -> &'static str {
        match self {
            EnvmapInterp::Pixel => "pixel",
            EnvmapInterp::Vertex => "vertex",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            EnvmapInterp::Pixel => &["per-pixel"],
            EnvmapInterp::Vertex => &["per-vertex"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            EnvmapInterp::Pixel => "per pixel (correct)",
            EnvmapInterp::Vertex => "per vertex, interpolated (the lecture's artefact)",
        }
    }
}
vocab::display_and_from_str!(EnvmapInterp);

/// The projection a frame holds the scene's environment in: as loaded, or resampled into
/// one of the envmap crate's projections (`[settings] projection`, `--projection`). Its names are
/// `as-loaded` and the projections' own, so `--projection`, the viewer's key and every help
/// text list the same values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EnvProjection(pub Option<envmap::Projection>);

impl vocab::Vocabulary for EnvProjection {
    const CONCEPT: &'static str = "projection";
    const ALL: &'static [Self] = &{
        // `as-loaded`, then every projection of the envmap crate's list.
        let mut all = [EnvProjection(None); envmap::Projection::ALL.len() + 1];
        let mut i = 0;
        while i < envmap::Projection::ALL.len() {
            all[i + 1] = EnvProjection(Some(envmap::Projection::ALL[i]));
            i += 1;
        }
        all
    };

    fn name(self) -> &'static str {
        self.0.map_or("as-loaded", vocab::Vocabulary::name)
    }

    fn aliases(self) -> &'static [&'static str] {
        self.0
            .map_or(&["loaded", "source"], vocab::Vocabulary::aliases)
    }

    fn description(self) -> &'static str {
        self.0.map_or(
            "the environment as the scene loads it",
            vocab::Vocabulary::description,
        )
    }
}
vocab::display_and_from_str!(EnvProjection);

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
    /// Shadows from the lights, in both renderers: shadow rays in the tracer, each light's
    /// shadow map ([`crate::Scene::light_shadow`]) in the rasterizer (off).
    pub shadows: bool,
    /// Maximum ray depth (bounces) in the ray tracer (8).
    pub trace_depth: u32,
    /// The projection the rasterizer holds the scene's environment in. `None`: what samples
    /// fastest, a cube map with mip levels, when the environment is a map file in another
    /// projection (as GPUs hold environments); a cube-map file, a bake or a procedural sky
    /// as loaded.
    pub projection: Option<EnvProjection>,
    /// The resolution of that projection as a cube map's face edge (the others get the
    /// equivalent size); `None` keeps the source's resolution (512 for a procedural sky).
    pub projection_size: Option<u32>,
    /// The most lookups the rasterizer's anisotropic filter spreads along a stretched
    /// footprint (GL's `TEXTURE_MAX_ANISOTROPY`, 1 to 16; 1 is plain trilinear): 16.
    pub anisotropy: u32,
    /// Samples per pixel of the rasterizer's framebuffer (`msaa`, 1, 2, 4 or 8; `--msaa`
    /// overrides it): 1, no multisampling, so that a picture is the pixel centres the
    /// tracer's one sample sees unless antialiasing is asked for.
    pub msaa: samples::SampleCount,
    /// The tone mapper of the scene's pictures (8-bit outputs and the viewer; `--tonemap`
    /// overrides it). `None`: [`crate::Scene::tone_map`]'s default, `pbr-neutral` when the scene
    /// has a `pbr` material, else `none`.
    pub tone_map: Option<tonemap::ToneMap>,
    /// The camera's exposure in stops: the scene's pictures are scaled by `2^exposure`
    /// before the tone mapper (`--exposure` overrides it): 0. Unlike `[environment]
    /// exposure` it scales everything the camera sees, lights included.
    pub exposure: f32,
}

/// The largest `|[settings] exposure|` (as `--exposure`): 2^64 already turns any radiance
/// into infinity or zero.
pub const MAX_EXPOSURE: f32 = 64.0;

impl crate::Scene {
    /// The tone mapper of the scene's pictures: `[settings] tonemap` when it is given, else
    /// `pbr-neutral` when any object has a `pbr` material and `none` otherwise. The
    /// default keeps the lecture's scenes (Phong, chrome and glass, compared byte for byte
    /// with OpenGL, which clamps) exactly as they were, and gives physically based scenes,
    /// whose radiance goes well above 1 under image-based lighting, the operator made for
    /// them (Khronos PBR Neutral keeps base colours as authored below 0.76).
    pub fn tone_map(&self) -> tonemap::ToneMap {
        self.settings.tone_map.unwrap_or_else(|| {
            if self
                .objects
                .iter()
                .any(|o| matches!(o.material, crate::Material::Pbr(_)))
            {
                tonemap::ToneMap::PbrNeutral
            } else {
                tonemap::ToneMap::None
            }
        })
    }

    /// The exposure and tone mapper of the scene's pictures ([`crate::Scene::tone_map`],
    /// `[settings] exposure`).
    pub fn look(&self) -> tonemap::Look {
        tonemap::Look {
            tone_map: self.tone_map(),
            exposure: self.settings.exposure,
        }
    }
}

/// The most pixels an image may have ([`Settings::size`], a render, a trace): the
/// rasterizer's limit (`raster::MAX_PIXELS`, which a render test checks this equals).
pub const MAX_IMAGE_PIXELS: u64 = 8192 * 8192;

/// The longest side an image may have: the rasterizer's limit (`raster::MAX_SIDE`, which a
/// render test checks this equals).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// An image size outside [`check_image_size`]'s limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "invalid framebuffer size {width}x{height}: each side must be 1..={MAX_IMAGE_SIDE} and the \
     total at most {MAX_IMAGE_PIXELS} pixels"
)]
pub struct ImageSizeError {
    /// Requested width.
    pub width: u32,
    /// Requested height.
    pub height: u32,
}

/// Checks an image size against the limits every renderer shares (the rasterizer's
/// framebuffer limits, with the same message as `raster::check_size`), before anything is
/// allocated: each side 1 to [`MAX_IMAGE_SIDE`], at most [`MAX_IMAGE_PIXELS`] in all.
pub fn check_image_size(width: u32, height: u32) -> Result<(), ImageSizeError> {
    if width == 0
        || height == 0
        || width > MAX_IMAGE_SIDE
        || height > MAX_IMAGE_SIDE
        || u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS
    {
        return Err(ImageSizeError { width, height });
    }
    Ok(())
}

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
            projection: None,
            projection_size: None,
            anisotropy: envmap::MAX_ANISOTROPY,
            msaa: samples::SampleCount::X1,
            tone_map: None,
            exposure: 0.0,
        }
    }
}
