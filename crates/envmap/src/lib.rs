//! Environment maps for speculum: every common projection, sampled by direction through
//! one trait, converted into one another, read and written in PNG, JPEG, Radiance HDR and
//! OpenEXR.
//!
//! - [`Environment`]: radiance by world-space direction, with nearest / bilinear /
//!   trilinear lookups and a level of detail computed from screen-space derivatives.
//! - Projections, one per module: [`CubeMap`] (OpenGL faces, seamless), [`SphereMap`]
//!   (the lecture's mirror ball, for one view), [`Equirect`] (lat-long, centre −z),
//!   [`Octahedral`] and [`DualParaboloid`]. Each maps direction <-> texel both ways and is
//!   built from any environment with `from_env`.
//! - [`convert()`] / [`EnvMapImage`]: any projection to any other, area-filtered when
//!   downsizing; [`Layout`] packs cube faces into crosses and strips.
//! - [`procedural`]: the benchmark's analytic environment and its exact 8-bit bakes, and a
//!   plain sky.
//! - [`io`]: image files for the whole project, atomic writes, and env-map files in every
//!   layout, OpenEXR's `envmap` convention included.
//!
//! Conventions are those of `DESIGN.md`; the crate README documents them, the layouts and
//! what was found about the real data's orientation.

mod convert;
mod cube;
mod environment;
mod equirect;
mod error;
mod fast;
pub mod io;
pub mod lanes;
mod layout;
pub mod math;
pub mod metrics;
mod octahedral;
mod paraboloid;
pub mod procedural;
mod progress;
mod sphere;
mod texture;

pub use convert::{ConvertOptions, EnvMapImage, Sampling, convert, convert_image, equivalent_size};
pub use cube::{CubeMap, Face, FaceImage, cube_coords, cube_coords_f64};
pub use environment::{Environment, Filter, Transformed};
pub use equirect::{Equirect, equirect_direction, equirect_uv};
pub use error::{EnvMapError, Result};
pub use layout::{LAYOUT_NAMES, Layout, Projection, pack_cube, unpack_cube};
pub use octahedral::{Octahedral, octahedral_direction, octahedral_uv};
pub use paraboloid::{DualParaboloid, paraboloid_direction, paraboloid_uv};
pub use progress::{CountProgress, NoProgress, Progress};
pub use sphere::{SphereMap, sphere_direction, sphere_uv, view_rotation};
pub use texture::MAX_MAP_TEXELS;

#[cfg(test)]
mod testutil {
    pub(crate) use crate::metrics::fibonacci_direction as fib_dir;
}
