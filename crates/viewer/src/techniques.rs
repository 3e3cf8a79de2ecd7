//! The rendering techniques the viewer's keys switch between: env-map projection and
//! interpolation, mirror algorithm and depth, index of refraction, the tone mapper and
//! exposure, and the buffer shown.

use render::EnvProjection;
use scene::{EnvmapInterp, MirrorAlgorithm, Scene};

/// The buffer the window shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shown {
    /// The colour buffer, sRGB-encoded.
    #[default]
    Color,
    /// The depth buffer (near white, far black).
    Depth,
    /// The stencil buffer, a colour per level.
    Stencil,
}

impl Shown {
    /// The name the title bar shows.
    pub fn name(self) -> &'static str {
        match self {
            Shown::Color => "colour",
            Shown::Depth => "depth",
            Shown::Stencil => "stencil",
        }
    }

    /// The buffer `b` shows next.
    pub(crate) fn next(self) -> Shown {
        match self {
            Shown::Color => Shown::Depth,
            Shown::Depth => Shown::Stencil,
            Shown::Stencil => Shown::Color,
        }
    }
}

/// A named index of refraction from the seed's table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IorPreset {
    /// Its name (`glass`).
    pub name: &'static str,
    /// Its index.
    pub value: f32,
}

/// The IOR presets `n` cycles through after the scene's own: [`scene::optics::IOR_TABLE`]
/// without repeated values (plastic is glass's 1.5, and would look like nothing changed).
pub fn ior_presets() -> Vec<IorPreset> {
    let mut out: Vec<IorPreset> = Vec::new();
    for &(name, value) in &scene::optics::IOR_TABLE {
        if !out.iter().any(|p| p.value == value) {
            out.push(IorPreset { name, value });
        }
    }
    out
}

/// The technique choices the keys change (not the scene's `[settings]`, which they start
/// from).
#[derive(Clone, Debug, PartialEq)]
pub struct Techniques {
    /// The env-map projection (`None`: the scene's choice, else automatic: a map file as a
    /// cube map, see `render::held_projection`).
    pub projection: Option<EnvProjection>,
    /// Its resolution as a cube face edge (`None`: the renderer's default).
    pub projection_size: Option<u32>,
    /// Env-map coordinates per pixel or per vertex.
    pub interp: EnvmapInterp,
    /// The planar-mirror algorithm.
    pub mirrors: MirrorAlgorithm,
    /// Mirror recursion depth, 0 ..= 255.
    pub mirror_depth: u32,
    /// Every glass material's index, or `None` for each material's own.
    pub ior: Option<IorPreset>,
    /// The environment lookup filter (`None`: the renderer's default, trilinear).
    pub filter: Option<envmap::Filter>,
    /// The most anisotropic lookups (`None`: the scene's setting).
    pub anisotropy: Option<u32>,
    /// Samples per pixel of the framebuffer (multisample antialiasing).
    pub msaa: raster::SampleCount,
    /// Shadow maps for the lights.
    pub shadows: bool,
    /// The tone mapper of the colour shown.
    pub tone_map: tonemap::ToneMap,
    /// The exposure of the colour shown, in stops.
    pub exposure: f32,
    /// The buffer shown.
    pub shown: Shown,
    /// Whether the reflection probes' volumes are drawn over the picture.
    pub probe_volumes: bool,
}

/// How far `[` and `]` change the exposure, in stops.
pub const EXPOSURE_STEP: f32 = 0.5;

impl Techniques {
    /// The scene's own settings, the environment as loaded, colour shown.
    pub fn from_scene(scene: &Scene) -> Techniques {
        Techniques {
            projection: None,
            projection_size: None,
            interp: scene.settings.envmap_interp,
            mirrors: scene.settings.mirrors,
            mirror_depth: scene
                .settings
                .mirror_depth
                .min(scene::settings::MAX_MIRROR_DEPTH),
            ior: None,
            filter: None,
            anisotropy: None,
            msaa: scene.settings.msaa,
            shadows: scene.settings.shadows,
            tone_map: scene.tone_map(),
            exposure: scene.settings.exposure,
            shown: Shown::Color,
            probe_volumes: false,
        }
    }

    /// The exposure and tone mapper of the colour shown.
    pub fn look(&self) -> tonemap::Look {
        tonemap::Look {
            tone_map: self.tone_map,
            exposure: self.exposure,
        }
    }

    /// The frame options that draw these choices.
    pub fn frame_options(&self) -> render::FrameOptions {
        render::FrameOptions {
            projection: self.projection,
            projection_size: self.projection_size,
            envmap_interp: Some(self.interp),
            mirrors: Some(self.mirrors),
            mirror_depth: Some(self.mirror_depth),
            ior: self.ior.map(|p| scene::Ior::Scalar(p.value)),
            filter: self.filter,
            anisotropy: self.anisotropy,
            msaa: Some(self.msaa),
            shadows: Some(self.shadows),
        }
    }

    /// The choices as the title bar lists them: `cube, per-pixel, stencil depth 3, IOR
    /// glass, tone map none, colour` (`, +1 EV` after the tone map when exposed, `, 4x
    /// MSAA` after the buffer when multisampled, `, shadows` when they are on, `, probe
    /// volumes` when they are drawn).
    pub fn describe(&self) -> String {
        // The names `--projection`, `--envmap-interp`, `--mirrors` and `--tonemap` take.
        let ior = self.ior.map_or("scene's", |p| p.name);
        let exposure = if self.exposure == 0.0 {
            String::new()
        } else {
            format!(" {:+} EV", self.exposure)
        };
        let msaa = match self.msaa.count() {
            1 => String::new(),
            n => format!(", {n}x MSAA"),
        };
        let shadows = if self.shadows { ", shadows" } else { "" };
        let volumes = if self.probe_volumes {
            ", probe volumes"
        } else {
            ""
        };
        format!(
            "{}, per-{}, {} depth {}, IOR {ior}, tone map {}{exposure}, {}{msaa}{shadows}{volumes}",
            self.projection
                .map_or("auto".to_string(), |p| p.to_string()),
            self.interp,
            self.mirrors,
            self.mirror_depth,
            self.tone_map,
            self.shown.name()
        )
    }
}
