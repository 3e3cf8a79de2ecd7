//! `speculum convert`: a thin front over `envmap`'s loading, conversion and writing.

use crate::out::{errln, outln};
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use envmap::io::{FaceNames, Format, SaveOptions};
use envmap::{ConvertOptions, Environment, Layout, Progress, Sampling, Transformed};
use glam::{Mat3, Vec3};

use crate::common::{Size, duration};
use crate::flags::{ExposureArg, QuietArg, image_output_help};
use crate::progress::{Bar, Units};
use crate::vocab_arg::names;

/// Arguments of `speculum convert`.
#[derive(clap::Args)]
#[command(
    after_help = "Layouts: see --from and --to (`--help`); every name has the aliases scene files \
accept (cube-cross for hcross, sphere-map for sphere, latlong for equirect, ...). \
openexr-latlong and openexr-cube are OpenEXR's conventions (centre +z, pixel centres on the \
seams): an .exr file with OpenEXR's envmap attribute is read in them and sampled through \
their own formulas (never resampled on reading); other files in them need --from.\n\
--size WxH is the size of the image written (of each face for `faces`) and must fit the \
layout: 4:3 for hcross (1024x768: faces of 256), 2:1 for equirect (W x W/2 rounded up), 2:1 \
for paraboloid, square for sphere and octahedral, 6:1 and 1:6 for the strips. Default: the \
input's resolution kept: the same size into the same projection; otherwise through the cube face edge n of equal resolution, ceil(W/pi) for a \
W-wide panorama (a face-centre texel then spans the panorama's equator texel) and ceil(s/2) \
for a sphere, octahedral or paraboloid map of edge s, which becomes a 4n panorama or a 2n \
sphere, octahedral or paraboloid map. Into its own projection and convention at its own size \
(any cube packing into any other), with no --rotate, --mirror-x or new --view, the map is \
copied, not resampled.\n\
Examples:\n  speculum convert data/cubemaps/humus_bridge2 bridge.exr --to equirect --size 4096x2048\n  \
speculum convert data/hdri/studio.hdr faces/ --size 256x256\n  \
speculum convert data/hdri/sunset.hdr ball.png --to sphere --view 1,0,0 --exposure -1\n  \
speculum convert data/hdri/studio.hdr turned.hdr --rotate 0,90,0\n  \
speculum convert data/openexr_envmaps/StageEnvCube.exr stage.exr --to openexr-latlong"
)]
pub struct Args {
    /// Input: an image file (PNG, JPEG, .hdr, .exr), a KTX2 cube map (its level 0) or a folder
    /// of six face files.
    pub input: PathBuf,
    #[arg(help = image_output_help("Output: an image file, or for `--to faces` a folder"))]
    pub output: PathBuf,
    /// Layout of the input [default: OpenEXR `envmap` attribute, else the aspect ratio].
    /// A file with the attribute stays in OpenEXR's convention under `equirect` or `vstrip`;
    /// a PNG, JPEG or .hdr in OpenEXR's convention needs `openexr-latlong` or `openexr-cube`.
    #[arg(long, value_name = "LAYOUT", value_parser = names::<Layout>())]
    pub from: Option<Layout>,
    /// Layout of the output [default: `faces` for a folder, else the input's layout, whose
    /// OpenEXR convention is kept only into an .exr file (elsewhere: equirect or vstrip)].
    #[arg(long, value_name = "LAYOUT", value_parser = names::<Layout>())]
    pub to: Option<Layout>,
    /// Size of the image written, WIDTHxHEIGHT (see below) [default: keeps the input's
    /// resolution].
    #[arg(long, value_name = "WxH", value_parser = Size::parse_unchecked)]
    pub size: Option<Size>,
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
    /// File format of a `faces` output, an extension (png, jpg, hdr, exr: as for OUTPUT).
    #[arg(long, value_name = "EXT", default_value = "png")]
    pub face_format: String,
    /// Mirror the environment in x: turns a left-handed (photographed) cube map into one
    /// that reads the right way round in speculum's right-handed world, or back.
    #[arg(long)]
    pub mirror_x: bool,
    /// Turn the environment by Euler angles in degrees about the fixed world axes, x first,
    /// then y, then z: exactly a scene's `[environment] rotate = [X, Y, Z]` (0,90,0 turns
    /// +z toward +x). Part of the one resampling; after --mirror-x.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_rotate)]
    pub rotate: Option<Vec3>,
    /// Cut a sphere-map input that is not square (a mirror-ball photo) to its centred
    /// square; without it such an input is refused.
    #[arg(long)]
    pub crop: bool,
    #[command(flatten)]
    pub exposure: ExposureArg,
    #[command(flatten)]
    pub quiet: QuietArg,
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
            "unknown face format {:?} (use one of {})",
            args.face_format,
            Format::list()
        )
    })?;
    let view = args
        .view
        .as_deref()
        .map(parse_view)
        .transpose()?
        .unwrap_or(Mat3::IDENTITY);

    // What the input decodes to is checked from its headers before it is read.
    let quiet = args.quiet.quiet;
    let bar = Bar::spinner(
        quiet,
        "converting",
        Units::Percent,
        &format!("reading {}", args.input.display()),
    );
    let input_bytes = envmap::io::map_bytes(envmap::io::envmap_pixels(&args.input)?);
    budget::check(&format!("reading {}", args.input.display()), input_bytes)?;
    let load = envmap::io::LoadOptions {
        from,
        view: args.view.as_ref().map(|_| view),
        crop: args.crop,
    };
    let mut loaded = envmap::io::load_envmap_with(&args.input, &load)?;
    anyhow::ensure!(
        !args.crop || loaded.map.projection() == envmap::Projection::Sphere,
        "{}: --crop cuts a sphere-map input to its centred square, but this was read as {}; \
         drop --crop (or name the layout with --from sphere)",
        args.input.display(),
        loaded.layout
    );
    if let Some((w, h)) = loaded.cropped_from
        && !quiet
    {
        let (s, _) = loaded.map.dimensions();
        bar.suspend(|| {
            errln!(
                "note: {}: {w}x{h} cropped to its centred {s}x{s} square (--crop)",
                args.input.display()
            );
        });
    }
    if loaded.clamped > 0 && !quiet {
        bar.suspend(|| crate::common::warn_clamped(&[(args.input.clone(), loaded.clamped)]));
    }
    let to = match args.to {
        Some(layout) => layout,
        None if args.output.extension().is_none() || args.output.is_dir() => Layout::Faces,
        None if loaded.layout == Layout::Faces => Layout::HCross,
        None if loaded.layout.is_openexr() && !is_exr(&args.output) => {
            loaded.layout.speculum_counterpart()
        }
        None => loaded.layout,
    };
    let size = match args.size {
        Some(size) => size_param(to, size)?,
        None => loaded.map.size_keeping_resolution(to.projection()),
    };
    let turn = args.rotate.map(|xyz| {
        scene::environment::source_lookup(scene::environment::rotation_from_degrees(xyz))
    });
    // Into its own projection and convention at its own size, untransformed: the texels
    // are the answer, and resampling them would only blur.
    let copy = turn.is_none()
        && !args.mirror_x
        && to.projection() == loaded.map.projection()
        && to.is_openexr() == loaded.map.is_openexr()
        && size == loaded.map.size()
        && (to.projection() != envmap::Projection::Sphere || args.view.is_none());
    let mut job = budget::Estimate::new();
    job.add(
        format!("the map read from {}", args.input.display()),
        input_bytes,
    )
    .add(
        format!("the {to} written"),
        envmap::io::written_map_bytes(to, size),
    );
    job.check(&format!("converting {}", args.input.display()))?;
    let loaded_in = start.elapsed();
    if sampling == Sampling::Area && !copy {
        bar.phase("building mip levels");
        loaded.map.build_mips();
    }

    let conv = ConvertOptions {
        sampling,
        view,
        progress: &bar,
        ..ConvertOptions::default()
    };
    let save = SaveOptions {
        exposure: args.exposure.exposure,
        face_names,
        face_format,
        ..SaveOptions::default()
    };
    // One matrix for the one resampling: mirror the map in its own frame, then turn it in
    // the world (output direction d looks up mirror · turn⁻¹ · d).
    let mirror = if args.mirror_x {
        Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0))
    } else {
        Mat3::IDENTITY
    };
    let matrix = mirror * turn.unwrap_or(Mat3::IDENTITY);
    let transformed;
    let src: &dyn Environment = if matrix == Mat3::IDENTITY {
        loaded.map.as_env()
    } else {
        transformed = Transformed::new(loaded.map.as_env(), matrix);
        &transformed
    };
    check_faces_target(&args.output, to)?;
    let written = if copy {
        envmap::io::save_envmap(&args.output, &loaded.map, to, &save)?
    } else {
        envmap::io::write_envmap(src, &args.output, to, size, &conv, &save)?
    };
    bar.finish();

    if !quiet {
        let convention = |exr: bool| {
            if exr {
                ", OpenEXR envmap convention"
            } else {
                ""
            }
        };
        let dims = match &loaded.map {
            envmap::EnvMapImage::Cube(c) => format!("6 faces {0}x{0}", c.size()),
            envmap::EnvMapImage::ExrCube(c) => format!("6 faces {0}x{0}", c.size()),
            other => {
                let (w, h) = other.dimensions();
                format!("{w}x{h}")
            }
        };
        outln!(
            "read  {} ({}{}, {dims}) in {}",
            args.input.display(),
            loaded.layout,
            convention(loaded.openexr_convention),
            duration(loaded_in)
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
            "wrote {target} ({to}{}, {what}) in {} total",
            convention(written.openexr_convention),
            duration(start.elapsed())
        )?;
    }
    Ok(())
}

/// Whether `path` names an OpenEXR file (by its extension, as the writer picks formats).
fn is_exr(path: &std::path::Path) -> bool {
    Format::from_path(path).ok() == Some(Format::Exr)
}

/// Parses `--rotate`: three finite angles in degrees, `x,y,z`.
fn parse_rotate(s: &str) -> Result<Vec3, String> {
    crate::common::parse_xyz(s).ok_or_else(|| {
        format!("{s:?}: expected three finite angles in degrees x,y,z (e.g. 0,90,0)")
    })
}

/// `x,y,z` -> the world-to-eye rotation of a camera looking that way (up +y).
fn parse_view(s: &str) -> anyhow::Result<Mat3> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--view {s:?}: expected three numbers x,y,z"))?;
    let [x, y, z] = v[..] else {
        anyhow::bail!("--view {s:?}: expected three numbers x,y,z");
    };
    Ok(envmap::view_rotation(Vec3::new(x, y, z), Vec3::Y)?)
}

/// The size parameter of `layout` whose image is `size`, or an error naming the sizes that
/// fit near it.
fn size_param(layout: Layout, size: Size) -> anyhow::Result<u32> {
    if let Some(n) = layout.size_for_image(size.width, size.height) {
        return Ok(n);
    }
    // The size that fits with the width asked for (or just under it).
    let (w, h) = layout.image_size((size.width / layout.image_size(1).0).max(1));
    anyhow::bail!(
        "--size {size}: a {layout} image is {} (e.g. {w}x{h}){}",
        layout.aspect_words(),
        if layout == Layout::Faces {
            " and --size is each face's"
        } else {
            ""
        }
    )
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
