//! The flags several subcommands share, each written once and flattened into every command
//! where it makes sense (`#[command(flatten)]`), so that a name means one thing everywhere:
//! the technique choices of every command that renders a scene, `--tonemap` and
//! `--exposure` of every command that makes a picture of one, `--exposure` of the commands
//! that write environment maps, and `-q/--quiet`.

use envmap::{Filter, Texels};
use raster::SampleCount;
use render::{EnvProjection, FrameOptions};
use scene::{EnvmapInterp, MirrorAlgorithm, Scene};
use tonemap::{Look, ToneMap};

use crate::vocab_arg::names;

/// The choices of technique every command that renders a scene shares; each overrides the
/// scene file. The ray tracer takes what describes the world (`--ior`, `--mirror-depth`);
/// the others choose how the rasterizer approximates it, so `trace` accepts them (one
/// command line serves `render`, `trace` and `compare`) and its picture does not change.
#[derive(clap::Args, Clone, Debug, Default)]
#[command(next_help_heading = "Technique (each overrides the scene file)")]
pub struct TechniqueArgs {
    /// Planar-mirror algorithm of the rasterizer (the tracer reflects exactly).
    #[arg(long, value_name = "ALGORITHM", value_parser = names::<MirrorAlgorithm>())]
    pub mirrors: Option<MirrorAlgorithm>,
    /// Mirror recursion depth (0 draws mirrors as plain surfaces; at most 255); the tracer
    /// stops reflecting in planar mirrors at the same depth.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=255))]
    pub mirror_depth: Option<u32>,
    /// Where the rasterizer computes env-map coordinates.
    #[arg(long, value_name = "WHERE", value_parser = names::<EnvmapInterp>())]
    pub envmap_interp: Option<EnvmapInterp>,
    /// How the rasterizer filters environment lookups [default: trilinear]; the tracer
    /// samples the finest level bilinearly.
    #[arg(long, value_name = "FILTER", value_parser = names::<Filter>())]
    pub envmap_filter: Option<Filter>,
    /// The most lookups the rasterizer's anisotropic filter averages along a stretched
    /// footprint (GL's TEXTURE_MAX_ANISOTROPY), 1 (off: plain trilinear) to 16 [default:
    /// `anisotropy` in [settings], else 16].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=16))]
    pub anisotropy: Option<u32>,
    /// Hold the scene's environment in this projection for the rasterizer (resampled once
    /// from its source; a sphere map is re-made for each view), to compare projections
    /// [default: `projection` in [settings], else a map file as a cube map with mip levels,
    /// what samples fastest (a cube-map file, a bake or a procedural sky as loaded)].
    #[arg(long, value_name = "PROJECTION", value_parser = names::<EnvProjection>())]
    pub projection: Option<EnvProjection>,
    /// Resolution of that projection as a cube map's face edge; the other projections get
    /// the equivalent size [default: `projection_size` in [settings], else the power of two
    /// nearest the edge that keeps the map's resolution (⌈W/π⌉ for a panorama W texels wide:
    /// 256 for 1024), at most 2048; 512 for a procedural sky].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub projection_size: Option<u32>,
    /// How the scene's environment map is held in memory: the map file or bake once its mip
    /// levels are built, and every map resampled from it, for both renderers [default:
    /// `texels` in [environment], else f32]. f16 halves its memory and traffic, rounding
    /// each value to within 2^-11 of itself (3e-8 below 6e-5).
    #[arg(long, value_name = "FORMAT", value_parser = names::<Texels>())]
    pub texels: Option<Texels>,
    /// Give every glass material this index of refraction: a number (1.33) or a name
    /// (vacuum, air, water, glass, plastic, diamond).
    #[arg(long, value_name = "IOR", value_parser = parse_ior)]
    pub ior: Option<IorChoice>,
    /// Multisample antialiasing: samples per pixel of the rasterizer, 1 (off), 2, 4 or 8,
    /// at the standard positions (coverage, depth and stencil per sample, shading once per
    /// pixel, resolved in linear light before the tone map) [default: `msaa` in [settings],
    /// else 1]. `compare` traces the same positions; `trace` takes `--spp` instead, and
    /// `bake`'s cube and sphere maps are drawn at 1 sample.
    #[arg(long, value_name = "N", value_parser = names::<SampleCount>())]
    pub msaa: Option<SampleCount>,
    /// Shadows from the lights, in both renderers: the rasterizer's shadow maps (each
    /// light's `shadow = { size, bias, filter }`), the tracer's shadow rays [default:
    /// `shadows` in [settings], else off].
    #[arg(long, overrides_with = "no_shadows")]
    pub shadows: bool,
    /// No shadows, whatever the scene's `shadows` setting says.
    #[arg(long, overrides_with = "shadows")]
    pub no_shadows: bool,
}

/// What every command that renders a scene and makes a picture of it takes: the technique,
/// `--tonemap`, `--exposure` and `-q`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct RenderFlags {
    #[command(flatten)]
    pub technique: TechniqueArgs,
    #[command(flatten)]
    pub look: LookArgs,
    #[command(flatten)]
    pub quiet: QuietArg,
}

/// An `--ior` value: an index, with the seed's name when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IorChoice {
    /// The name (`diamond`), or `custom` for a number.
    pub name: &'static str,
    /// The index.
    pub value: f32,
}

/// Parses `--ior`: a name from the seed's table or a finite number of at least 1.
fn parse_ior(s: &str) -> Result<IorChoice, String> {
    let key = s.trim().to_ascii_lowercase();
    if let Some(&(name, value)) = scene::optics::IOR_TABLE.iter().find(|(n, _)| *n == key) {
        return Ok(IorChoice { name, value });
    }
    let names: Vec<&str> = scene::optics::IOR_TABLE.iter().map(|(n, _)| *n).collect();
    match key.parse::<f32>() {
        Ok(value) if value.is_finite() && value >= 1.0 => Ok(IorChoice {
            name: "custom",
            value,
        }),
        Ok(_) => Err(format!(
            "an index of refraction must be a finite number of at least 1 (vacuum), got {s}"
        )),
        Err(_) => Err(format!(
            "{s:?} is neither a number nor one of {}",
            names.join(", ")
        )),
    }
}

impl TechniqueArgs {
    /// The rasterizer's frame options these choices make.
    pub fn frame_options(&self) -> FrameOptions {
        FrameOptions {
            filter: self.envmap_filter,
            anisotropy: self.anisotropy,
            mirrors: self.mirrors,
            mirror_depth: self.mirror_depth,
            envmap_interp: self.envmap_interp,
            projection: self.projection,
            projection_size: self.projection_size,
            ior: self.ior.map(|i| scene::Ior::Scalar(i.value)),
            msaa: self.msaa,
            shadows: self.shadows_choice(),
        }
    }

    /// `--shadows` (true), `--no-shadows` (false), neither (`None`: the scene's setting).
    pub fn shadows_choice(&self) -> Option<bool> {
        match (self.shadows, self.no_shadows) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        }
    }

    /// Writes how the scene's data are held (`--texels`) into the scene, before a renderer
    /// is made from it: the scene's environment is loaded in that form.
    pub fn apply_storage(&self, scene: &mut Scene) {
        if let Some(t) = self.texels {
            scene.environment.texels = t;
        }
    }

    /// Writes the choices that describe the world into the scene itself (its settings and
    /// its glass), for the ray tracer, which reads them from there.
    pub fn apply_to_scene(&self, scene: &mut Scene) {
        self.apply_storage(scene);
        if let Some(m) = self.mirrors {
            scene.settings.mirrors = m;
        }
        if let Some(d) = self.mirror_depth {
            scene.settings.mirror_depth = d;
        }
        if let Some(i) = self.envmap_interp {
            scene.settings.envmap_interp = i;
        }
        if let Some(on) = self.shadows_choice() {
            scene.settings.shadows = on;
        }
        if let Some(ior) = self.ior {
            for object in &mut scene.objects {
                if let scene::Material::Glass(g) = &mut object.material {
                    g.ior = scene::Ior::Scalar(ior.value);
                }
            }
        }
    }
}

/// `--tonemap` and `--exposure`, for every command that makes a picture of a scene
/// (`render`, `trace`, `compare`, `view`); each overrides the scene's `[settings]`.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
#[command(next_help_heading = "Picture (each overrides the scene file)")]
pub struct LookArgs {
    /// Tone mapper from linear radiance to the 8-bit picture (PNG, JPEG, GIF, the window);
    /// .hdr and .exr keep linear values [default: `tonemap` in [settings], else pbr-neutral
    /// for a scene with a pbr material, none (clamp) otherwise].
    #[arg(long, value_name = "OPERATOR", value_parser = names::<ToneMap>())]
    pub tonemap: Option<ToneMap>,
    /// Exposure in stops: linear values are scaled by 2^EV before the tone mapper, in every
    /// format [default: `exposure` in [settings], else 0].
    #[arg(
        long,
        value_name = "EV",
        allow_hyphen_values = true,
        value_parser = parse_exposure
    )]
    pub exposure: Option<f32>,
}

impl LookArgs {
    /// The picture's exposure and tone mapper: the flags, else the scene's.
    pub fn look(self, scene: &Scene) -> Look {
        let default = scene.look();
        Look {
            tone_map: self.tonemap.unwrap_or(default.tone_map),
            exposure: self.exposure.unwrap_or(default.exposure),
        }
    }

    /// The save options of the scene's pictures.
    pub fn save_options(self, scene: &Scene) -> envmap::io::SaveOptions {
        let look = self.look(scene);
        envmap::io::SaveOptions {
            exposure: look.exposure,
            tone_map: look.tone_map,
            ..envmap::io::SaveOptions::default()
        }
    }
}

/// `--exposure` of the commands that write environment maps (`convert`, `bake`): a linear
/// scale, no tone mapper (the maps are radiance, read back as such).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
#[command(next_help_heading = "Options")]
pub struct ExposureArg {
    /// Exposure in stops: linear values are scaled by 2^EV before the map is written, in
    /// every format.
    #[arg(
        long,
        value_name = "EV",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_parser = parse_exposure
    )]
    pub exposure: f32,
}

impl ExposureArg {
    /// The save options with this exposure.
    pub fn save_options(self) -> envmap::io::SaveOptions {
        envmap::io::SaveOptions {
            exposure: self.exposure,
            ..envmap::io::SaveOptions::default()
        }
    }
}

/// Parses `--exposure`: a finite number of stops within ±64 (2^64 already turns any HDR
/// value into infinity or zero), the range `[settings] exposure` takes.
fn parse_exposure(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(ev) if ev.is_finite() && ev.abs() <= scene::settings::MAX_EXPOSURE => Ok(ev),
        Ok(_) => Err(format!(
            "an exposure is a number of stops from -64 to 64, got {s}"
        )),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// `-q/--quiet`, for every command that renders or writes.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
#[command(next_help_heading = "Options")]
pub struct QuietArg {
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(short, long)]
    pub quiet: bool,
}

/// The help of an image output: its format follows the extension, from the one list.
pub fn image_output_help(what: &str) -> String {
    format!(
        "{what}; the format follows the extension: {} (PNG and JPEG are 8-bit sRGB, \
         through the tone mapper where the command has --tonemap, else clamped; .hdr and .exr \
         keep radiance linear, scaled by --exposure alone)",
        envmap::io::Format::list()
    )
}

/// The value parser of a hidden old spelling whose meaning moved to another name: it refuses
/// every value and names the flag to use, so an old command line fails clearly instead of
/// meaning something else.
pub fn renamed(to: &'static str) -> impl Fn(&str) -> Result<String, String> + Clone {
    move |_| Err(format!("this flag is now {to}"))
}
