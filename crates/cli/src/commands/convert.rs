//! `speculum convert`: a thin front over `envmap`'s loading, conversion and writing.

use crate::out::{errln, outln};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use envmap::io::{FaceNames, Format, SaveOptions};
use envmap::{ConvertOptions, Environment, Layout, Progress, Sampling, Transformed};
use glam::{Mat3, Vec3};

use crate::vocab_arg::names;

/// Arguments of `speculum convert`.
#[derive(clap::Args)]
#[command(
    after_help = "Layouts: see --from and --to (`--help`); every name has the aliases scene files \
accept (cube-cross for hcross, sphere-map for sphere, latlong for equirect, ...).\n\
--size is the cube face edge, the panorama width, the sphere/octahedral edge, or one \
paraboloid hemisphere's edge. Default: about the input's resolution.\n\
Examples:\n  speculum convert data/cubemaps/humus_bridge2 bridge.hdr --to equirect\n  \
speculum convert data/hdri/studio.hdr faces/ --size 256\n  \
speculum convert data/hdri/sunset.hdr ball.png --to sphere --view 1,0,0 --exposure -1"
)]
pub struct Args {
    /// Input: an image file (PNG, JPEG, .hdr, .exr) or a folder of six face files.
    pub input: PathBuf,
    /// Output: an image file (format from its extension) or, for `--to faces`, a folder. PNG
    /// and JPEG clip radiance above 1 (no tone mapping yet; --exposure scales first).
    pub output: PathBuf,
    /// Layout of the input [default: OpenEXR `envmap` attribute, else the aspect ratio].
    #[arg(long, value_name = "LAYOUT", value_parser = names::<Layout>())]
    pub from: Option<Layout>,
    /// Layout of the output [default: `faces` for a folder, else the input's layout].
    #[arg(long, value_name = "LAYOUT", value_parser = names::<Layout>())]
    pub to: Option<Layout>,
    /// Output size (see below) [default: the input's resolution].
    #[arg(long, value_name = "N")]
    pub size: Option<u32>,
    /// Exposure in stops: values are scaled by 2^EV before writing.
    #[arg(
        long,
        value_name = "EV",
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_parser = parse_exposure
    )]
    pub exposure: f32,
    /// Direction the camera of a sphere map looks along (world space; default 0,0,-1).
    /// Applies to a sphere-map output, and to a sphere-map input.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub view: Option<String>,
    /// How the input is resampled: `area` filters over each output texel (no aliasing when
    /// downsizing), `bilinear` and `nearest` take one lookup per texel.
    #[arg(long, value_name = "FILTER", default_value = "area", value_parser = names::<Sampling>())]
    pub filter: Sampling,
    /// File names of a `faces` output: px (px nx ..), posx (posx negx ..) or right
    /// (right left top bottom front back).
    #[arg(long, value_name = "SCHEME", default_value = "px")]
    pub face_names: String,
    /// File format of a `faces` output.
    #[arg(long, value_name = "EXT", default_value = "png")]
    pub face_format: String,
    /// Mirror the environment in x: turns a left-handed (photographed) cube map into one
    /// that reads the right way round in speculum's right-handed world, or back.
    #[arg(long)]
    pub mirror_x: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let from = args.from;
    let sampling = args.filter;
    let face_names = FaceNames::parse(&args.face_names).with_context(|| {
        format!(
            "unknown face-name scheme {:?} (use px, posx or right)",
            args.face_names
        )
    })?;
    let face_format = Format::from_extension(&args.face_format).with_context(|| {
        format!(
            "unknown face format {:?} (use png, jpg, hdr or exr)",
            args.face_format
        )
    })?;
    let view = args
        .view
        .as_deref()
        .map(parse_view)
        .transpose()?
        .unwrap_or(Mat3::IDENTITY);

    // What the input decodes to is checked from its headers before it is read.
    let input_bytes = envmap::io::map_bytes(envmap::io::envmap_pixels(&args.input)?);
    budget::check(&format!("reading {}", args.input.display()), input_bytes)?;
    let mut loaded = envmap::io::load_envmap(&args.input, from, args.view.as_ref().map(|_| view))?;
    if loaded.clamped > 0 && !args.quiet {
        errln!(
            "warning: {}: {} negative or non-finite values set to 0 (radiance cannot be negative)",
            args.input.display(),
            loaded.clamped
        );
    }
    let to = match args.to {
        Some(layout) => layout,
        None if args.output.extension().is_none() || args.output.is_dir() => Layout::Faces,
        None if loaded.layout == Layout::Faces => Layout::HCross,
        None => loaded.layout,
    };
    let size = args
        .size
        .unwrap_or_else(|| envmap::equivalent_size(loaded.map.cube_equivalent(), to.projection()));
    let mut job = budget::Estimate::new();
    job.add(
        format!("the map read from {}", args.input.display()),
        input_bytes,
    )
    .add(
        format!("the {to} written"),
        // Texels, and the image encoded from them.
        envmap::texel_count(to.projection(), size) * (16 + 12),
    );
    job.check(&format!("converting {}", args.input.display()))?;
    let loaded_in = start.elapsed();
    if sampling == Sampling::Area {
        loaded.map.build_mips();
    }

    let bar = ProgressBar::new(args.quiet);
    let conv = ConvertOptions {
        sampling,
        view,
        progress: &bar,
        ..ConvertOptions::default()
    };
    let save = SaveOptions {
        exposure: args.exposure,
        face_names,
        face_format,
        ..SaveOptions::default()
    };
    let mirrored;
    let src: &dyn Environment = if args.mirror_x {
        mirrored = Transformed::mirror_x(loaded.map.as_env());
        &mirrored
    } else {
        loaded.map.as_env()
    };
    check_faces_target(&args.output, to)?;
    let written = envmap::io::write_envmap(src, &args.output, to, size, &conv, &save)?;
    bar.finish();

    if !args.quiet {
        let convention = |exr: bool| {
            if exr {
                ", OpenEXR envmap convention"
            } else {
                ""
            }
        };
        let dims = match &loaded.map {
            envmap::EnvMapImage::Cube(c) => format!("6 faces {0}x{0}", c.size()),
            other => {
                let (w, h) = other.dimensions();
                format!("{w}x{h}")
            }
        };
        outln!(
            "read  {} ({}{}, {dims}) in {:.2} s",
            args.input.display(),
            loaded.layout,
            convention(loaded.openexr_convention),
            loaded_in.as_secs_f64()
        )?;
        let (w, h) = (written.width, written.height);
        let what = if to == Layout::Faces {
            format!("6 faces {w}x{h}")
        } else {
            format!("{w}x{h}")
        };
        let target = match written.files.as_slice() {
            [one] => one.display().to_string(),
            _ => args.output.display().to_string(),
        };
        outln!(
            "wrote {target} ({to}{}, {what}) in {:.2} s total",
            convention(written.openexr_convention),
            start.elapsed().as_secs_f64()
        )?;
    }
    Ok(())
}

/// `x,y,z` -> the world-to-eye rotation of a camera looking that way (up +y).
fn parse_view(s: &str) -> anyhow::Result<Mat3> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--view {s:?}: expected three numbers x,y,z"))?;
    anyhow::ensure!(v.len() == 3, "--view {s:?}: expected three numbers x,y,z");
    Ok(envmap::view_rotation(Vec3::new(v[0], v[1], v[2]), Vec3::Y)?)
}

/// The library's progress callback shown as an indicatif bar (for conversions of more than
/// a million texels; indicatif hides it when stderr is not a terminal).
struct ProgressBar {
    bar: Option<indicatif::ProgressBar>,
}

impl ProgressBar {
    fn new(quiet: bool) -> Self {
        let bar = (!quiet).then(|| {
            let b = indicatif::ProgressBar::hidden();
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} converting [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self { bar }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Progress for ProgressBar {
    fn start(&self, total: u64) {
        if let Some(b) = &self.bar {
            if total >= 1_000_000 && b.is_hidden() {
                b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            }
            b.inc_length(total);
        }
    }

    fn advance(&self, n: u64) {
        if let Some(b) = &self.bar {
            b.inc(n);
        }
    }
}

/// Parses `--exposure`: a finite number of stops within ±64 (2^64 already turns any HDR
/// value into infinity or zero).
fn parse_exposure(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(ev) if ev.is_finite() && ev.abs() <= 64.0 => Ok(ev),
        Ok(_) => Err(format!(
            "an exposure is a number of stops from -64 to 64, got {s}"
        )),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// Refuses a `faces` output onto something that is not a folder before any work is done:
/// six files go into a folder, and the operating system's "File exists" would not say so.
pub(crate) fn check_faces_target(output: &std::path::Path, to: Layout) -> anyhow::Result<()> {
    if to == Layout::Faces
        && let Ok(meta) = std::fs::metadata(output)
        && !meta.is_dir()
    {
        anyhow::bail!(
            "{}: exists and is not a folder; the faces layout writes six files into a \
             folder: name a new or existing folder, or give a file layout with --to \
             (e.g. --to hcross)",
            output.display()
        );
    }
    Ok(())
}
