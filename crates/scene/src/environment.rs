//! What the world at infinity looks like, described, not decoded: an env-map file (any layout
//! the `envmap` crate reads), the built-in HDRI, a procedural sky, or one colour; and which
//! environment each env-mapped object reflects (the scene's, a dynamic cube map, a sphere map).
//!
//! [`crate::SceneEnvironment`] decodes files with the `envmap` crate; the procedural
//! environments are plain functions of direction (evaluated by the envmap crate), so the
//! rasterizer, the baker and the tracer evaluate exactly the same world.

use std::path::PathBuf;

use envmap::Layout;
use glam::{Mat3, Quat, Vec3};

use crate::error::FileOrigin;

/// The scene's environment as the scene file describes it: the sky drawn behind everything
/// and the world that chrome and glass reflect and refract (unless an object has its own, see
/// [`ObjectEnvironment`]). Named a spec so that it is not confused with the sampling trait
/// `envmap::Environment`; [`crate::SceneEnvironment`] is this spec loaded, ready to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentSpec {
    /// Where its radiance comes from.
    pub source: EnvironmentSource,
    /// Exposure in stops: radiance is multiplied by `2^exposure` ([`EnvironmentSpec::scale`]).
    pub exposure: f32,
    /// Rotates the environment in the world: the radiance arriving from world direction `d`
    /// is the map's radiance in direction `rotation.inverse() * d`.
    pub rotation: Quat,
    /// Bake it to a texture before use (as the benchmark does: a 512² 8-bit cube map), or
    /// sample the source directly when `None`.
    pub bake: Option<EnvironmentBake>,
    /// Filter it for image-based lighting (`ibl = { size, levels, samples }`): computed on
    /// demand by [`crate::SceneEnvironment::ibl`], cached on disk.
    pub ibl: Option<IblSpec>,
    /// How its map is held in memory (`texels = "f16"`): the map file or bake once its mip
    /// levels are built, and every map the rasterizer resamples from it. A procedural
    /// source has no texels; dynamic cube maps and probes are drawn in f32.
    pub texels: envmap::Texels,
}

/// `[environment] ibl = { size, levels, samples }`: what `speculum ibl` makes from the
/// environment (see `envmap::ibl`), for physically based shading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct IblSpec {
    /// Face edge of the specular chain's level 0 (default 256).
    pub size: u32,
    /// Levels of the chain, 1 to log2(size) + 1 (default: all).
    pub levels: u32,
    /// Importance samples per texel (default 1024).
    pub samples: u32,
}

impl Default for IblSpec {
    fn default() -> Self {
        let size = envmap::ibl::DEFAULT_SIZE;
        IblSpec {
            size,
            levels: envmap::ibl::specular::max_levels(size),
            samples: envmap::ibl::DEFAULT_SAMPLES,
        }
    }
}

impl IblSpec {
    /// The options `envmap::ibl::compute` takes (default irradiance and DFG sizes).
    pub fn options(&self) -> envmap::ibl::IblOptions {
        let mut o = envmap::ibl::IblOptions::new(self.size, self.samples);
        o.specular.levels = self.levels;
        o
    }
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        EnvironmentSpec {
            source: EnvironmentSource::Procedural(Procedural::Sky),
            exposure: 0.0,
            rotation: Quat::IDENTITY,
            bake: None,
            ibl: None,
            texels: envmap::Texels::F32,
        }
    }
}

impl EnvironmentSpec {
    /// The radiance multiplier `2^exposure`.
    pub fn scale(&self) -> f32 {
        self.exposure.exp2()
    }

    /// The direction to look up in the source for world direction `d`.
    pub fn source_direction(&self, d: Vec3) -> Vec3 {
        source_lookup(self.rotation) * d
    }
}

/// [`EnvironmentSpec::rotation`] of `rotate = [x, y, z]`: Euler angles in degrees about the
/// fixed world axes, x first, then y, then z, as an object's `rotate`
/// ([`crate::object::euler_xyz_degrees`]; docs/scene-format.md, "Transform"). `speculum
/// convert --rotate x,y,z` means the same.
pub fn rotation_from_degrees(xyz: Vec3) -> Quat {
    Quat::from_mat3(&crate::object::euler_xyz_degrees(xyz))
}

/// The matrix taking a world direction to the direction looked up in the source of an
/// environment turned by `rotation`: `rotation⁻¹`.
pub fn source_lookup(rotation: Quat) -> Mat3 {
    Mat3::from_quat(rotation.inverse())
}

/// Where an environment's radiance comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentSource {
    /// An image file (or, for [`Layout::Faces`], a folder of six faces), its path
    /// resolved against the scene file's folder.
    File {
        /// The resolved path.
        path: PathBuf,
        /// The layout, when the file says it; `None` lets the envmap crate infer it (aspect
        /// ratio, OpenEXR `envmap` attribute).
        layout: Option<Layout>,
        /// Where the scene file names it (`None` for a spec built in code), so that a map
        /// that fails to decode is reported at that line.
        origin: Option<FileOrigin>,
    },
    /// An image compiled into the binary (see [`BuiltinEnvironment`]).
    Builtin(BuiltinEnvironment),
    /// An analytic environment.
    Procedural(Procedural),
    /// The same radiance from every direction.
    Color(Vec3),
}

/// An environment image compiled into the binary: encoded bytes for the envmap crate to
/// decode, as if read from a file called `file_name`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuiltinEnvironment {
    /// The name scene files use (`builtin = "studio"`).
    pub name: &'static str,
    /// A file name whose extension says the format (`.exr`).
    pub file_name: &'static str,
    /// The file's bytes.
    pub bytes: &'static [u8],
    /// Its layout.
    pub layout: Layout,
    /// Where it comes from and its licence.
    pub credit: &'static str,
}

/// An analytic environment. [`crate::SceneEnvironment`] evaluates it with the `envmap` crate's
/// `procedural` module (one implementation for the rasterizer, the baker and the tracer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Procedural {
    /// A clear-day sky: zenith blue blending to a bright horizon, a brown ground below.
    Sky,
    /// The benchmark scenes' analytic environment (`docs/bench-scenes.md`) `env(d)`: sky and ground gradients with a
    /// 12 x 6 lat-long checker whose odd cells carry the direction's colour.
    BenchChecker,
    /// `0.5 + 0.5 d` for the unit direction `d`: smooth, no edges, a different colour in
    /// every direction (+x reddish, +y greenish, +z bluish), so a mirrored, rotated or wrongly
    /// interpolated lookup shows at once.
    Directions,
}

impl vocab::Vocabulary for Procedural {
    const CONCEPT: &'static str = "procedural environment";
    const ALL: &'static [Self] = &[
        Procedural::Sky,
        Procedural::BenchChecker,
        Procedural::Directions,
    ];

    fn name(self) -> &'static str {
        match self {
            Procedural::Sky => "sky",
            Procedural::BenchChecker => "bench-checker",
            Procedural::Directions => "directions",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Procedural::Sky => "a clear-day sky over a brown ground",
            Procedural::BenchChecker => {
                "the benchmark scenes' analytic sky with a lat-long checker (docs/bench-scenes.md)"
            }
            Procedural::Directions => "0.5 + 0.5·d for each direction d: smooth, no edges",
        }
    }
}
vocab::display_and_from_str!(Procedural);

/// Baking an environment into a texture, quantized like a GPU texture would be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvironmentBake {
    /// The texture's layout.
    pub layout: BakeLayout,
    /// Face edge (cube) or height (equirect, width twice that) in texels.
    pub size: u32,
    /// Store each channel with this many bits, as `round((2^bits − 1) c)` after clamping to
    /// [0, 1] (8: an RGBA8 texture); `None` keeps f32.
    pub quantize: Option<u32>,
}

/// Texture layouts an environment can be baked into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BakeLayout {
    /// A cube map (OpenGL face order and orientation); texel centres at `(i + 0.5) / size`.
    Cube,
    /// An equirectangular panorama of `2 size x size`.
    Equirect,
}

impl vocab::Vocabulary for BakeLayout {
    const CONCEPT: &'static str = "bake layout";
    const ALL: &'static [Self] = &[BakeLayout::Cube, BakeLayout::Equirect];

    fn name(self) -> &'static str {
        match self {
            BakeLayout::Cube => "cube",
            BakeLayout::Equirect => "equirect",
        }
    }

    fn description(self) -> &'static str {
        match self {
            BakeLayout::Cube => "a cube map, texel centres at (i + 0.5)/size",
            BakeLayout::Equirect => "an equirectangular panorama of 2·size x size",
        }
    }
}
vocab::display_and_from_str!(BakeLayout);

/// Which environment an env-mapped (mirror or glass) object looks up.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ObjectEnvironment {
    /// The scene's environment.
    #[default]
    Scene,
    /// A cube map rendered from the object's centre (6 views of 90°, the object itself
    /// hidden), so it reflects the other objects: the lecture's "cube map generation".
    DynamicCube {
        /// Face edge in texels.
        size: u32,
        /// Re-render it every frame (`true`), or once at the first frame.
        refresh: bool,
        /// A parallax proxy to look it up through, as a [`crate::Probe`]'s (`None`: the
        /// map at infinity, the lecture's lookup).
        proxy: Option<crate::probe::ProbeShape>,
    },
    /// A sphere map (for [`crate::MirrorShading::SphereMap`]).
    SphereMap(SphereMapSource),
}

/// Where an object's sphere map comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum SphereMapSource {
    /// An image file in the GL_SPHERE_MAP convention (row 0 is the top, `v = 1`).
    File {
        /// Resolved against the scene folder.
        path: PathBuf,
        /// Where the scene file names it (`None` for a spec built in code).
        origin: Option<FileOrigin>,
    },
    /// Baked from the scene environment's source (the analytic function itself for a
    /// procedural one, as `docs/bench-scenes.md` does: texel `(i, j)` has `nx = 2s − 1`,
    /// `ny = 2t − 1` scaled onto the unit disc outside it, `R_eye = (2 nz nx, 2 nz ny,
    /// 2 nz² − 1)`, `R_world = transpose(mat3(V)) R_eye`).
    Baked {
        /// The view it is made for.
        view: SphereMapView,
        /// Edge in texels.
        size: u32,
        /// Bits per channel, as for [`EnvironmentBake::quantize`].
        quantize: Option<u32>,
    },
}

/// The view a sphere map is made for (a sphere map is only right for that view).
#[derive(Clone, Debug, PartialEq)]
pub enum SphereMapView {
    /// Made once for a fixed camera (the scene camera when the file says `view = "camera"`):
    /// other views show the lecture's artefact.
    Fixed {
        /// Eye of the view.
        eye: Vec3,
        /// Target of the view.
        target: Vec3,
        /// Up of the view.
        up: Vec3,
    },
    /// Re-made for every view rendered (each turntable frame): always right, and costly.
    PerView,
}
