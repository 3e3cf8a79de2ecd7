//! Environment maps for speculum: every common projection, sampled by direction through
//! one trait, converted into one another, read and written in PNG, JPEG, Radiance HDR and
//! OpenEXR.
//!
//! - [`Environment`]: radiance by world-space direction, with nearest / bilinear /
//!   trilinear lookups and a level of detail computed from screen-space derivatives.
//! - Projections, one per module: [`CubeMap`] (OpenGL faces, seamless), [`SphereMap`]
//!   (the lecture's mirror ball, for one view), [`Equirect`] (lat-long, centre −z),
//!   [`Octahedral`] and [`DualParaboloid`]. Each maps direction <-> texel both ways and is
//!   built from any environment with `from_env`. The three that store one image are one
//!   generic type, [`ImageMap`], with their formulas as an [`ImageProjection`]. OpenEXR's
//!   latlong and cube conventions are maps too, [`ExrLatLong`] and [`ExrCube`], sampled by
//!   OpenEXR's own formulas (a file in them is read without resampling).
//! - [`convert()`] / [`EnvMapImage`]: any projection to any other, area-filtered when
//!   downsizing; [`Layout`] packs cube faces into crosses and strips.
//! - [`procedural`]: the benchmark's analytic environment and its exact 8-bit bakes, and a
//!   plain sky.
//! - [`io`]: image files for the whole project, atomic writes, and env-map files in every
//!   layout, OpenEXR's `envmap` convention included.
//!
//! The modules are layered; each uses only modules of lower layers (the test
//! `tests/layers.rs` checks it), bottom-up:
//!
//! 1. foundations: `error`, `progress`, [`math`], [`lanes`], `filter` ([`Filter`]), `texels`
//!    ([`Texels`]);
//! 2. `texture`: bordered images, their border rules, the lookup kernels, texel buffers,
//!    mip chains;
//! 3. `environment`: the [`Environment`] trait and [`Transformed`];
//! 4. `resample`: [`Sampling`], [`ConvertOptions`] and the fill of an image by direction;
//! 5. `projection`: the [`Projection`] enum;
//! 6. `image_map`: [`ImageMap`], the single-image map type;
//! 7. the projections: `cube`, `equirect`, `sphere`, `octahedral`, `paraboloid`;
//! 8. `cube_equirect`: the equirect <-> cube fast paths; `openexr`: OpenEXR's latlong and
//!    cube conventions as maps ([`ExrLatLong`], [`ExrCube`]), sampled by their own formulas;
//! 9. `convert`: [`EnvMapImage`], [`convert()`], [`convert_image`];
//! 10. `layout`: [`Layout`] (its names from the one [`vocab`] list), cross and strip packing;
//! 11. [`io`], files;
//! 12. [`procedural`], the analytic environments and the benchmark's bakes;
//! 13. [`metrics`], error measures over environments;
//! 14. [`ibl`], image-based lighting: the GGX-prefiltered specular chain, the diffuse
//!     irradiance and its spherical harmonics, the split-sum DFG table.
//!
//! Conventions are those of `docs/conventions.md`; the crate README documents them, the
//! layouts and what was found about the real data's orientation.

mod convert;
mod cube;
mod cube_equirect;
mod environment;
mod equirect;
mod error;
mod filter;
pub mod ibl;
mod image_map;
pub mod io;
pub mod lanes;
mod layout;
pub mod math;
pub mod metrics;
mod octahedral;
mod openexr;
mod paraboloid;
pub mod procedural;
mod progress;
mod projection;
mod resample;
mod sphere;
mod texels;
mod texture;

pub use convert::{EnvMapImage, convert, convert_image, equivalent_size, texel_count};
pub use cube::{CubeMap, Face, FaceImage, cube_coords, cube_coords_f64};
pub use environment::{Environment, Transformed};
pub use equirect::{Equirect, LatLong, equirect_direction, equirect_uv};
pub use error::{EnvMapError, Result};
pub use filter::{Filter, MAX_ANISOTROPY, Sampler};
pub use image_map::{ImageMap, ImageProjection};
pub use layout::{Layout, pack_cube, unpack_cube};
pub use octahedral::{Octahedral, Octahedron, octahedral_direction, octahedral_uv};
pub use openexr::{ExrCube, ExrLatLong, OpenExrLatLong};
pub use paraboloid::{DualParaboloid, paraboloid_direction, paraboloid_uv};
pub use progress::{CountProgress, NoProgress, Progress};
pub use projection::Projection;
pub use resample::{ConvertOptions, Sampling};
pub use sphere::{SphereMap, SphereView, sphere_direction, sphere_uv, view_rotation};
pub use texels::Texels;
pub use texture::{MAX_MAP_TEXELS, reused_texel_buffers};

#[cfg(test)]
mod testutil {
    pub(crate) use crate::metrics::fibonacci_direction as fib_dir;
}
