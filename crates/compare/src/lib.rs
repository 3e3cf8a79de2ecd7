//! Image comparison for speculum: how far a rasterized image is from the ray-traced truth.
//!
//! - [`Metrics`]: PSNR, RMSE, maximum absolute error and the share of pixels whose error
//!   exceeds a threshold, over a whole image or over a [mask](Metrics::of_rgb8_masked).
//! - [`ErrorMap`]: the per-pixel error, and its [heatmap](ErrorMap::heatmap) through the
//!   perceptual [`colormap::inferno`] colormap.
//! - [`SurfaceReport`]: a rasterized image against the trace surface by surface, and what
//!   environment mapping misses in the scene (`speculum compare`'s report).
//! - [`psnr`], [`mse`], [`max_abs`] of plain value buffers and [`env_error`] of an
//!   environment: the project's one implementation of these figures, which every test uses.
//!
//! **Every metric is computed on sRGB-encoded 8-bit values scaled to [0, 1]**, i.e. on what
//! the PNG files hold: linear images ([`image::Rgb32FImage`], as the renderers produce them)
//! are first encoded exactly as `envmap::io::save_image` writes them (clamp to [0, 1], sRGB
//! transfer function, correctly rounded to 8 bits). So the numbers of an in-memory comparison
//! are the numbers `speculum diff` prints for the written files, and an error of 0.05 means
//! 0.05 of the display's range (about 13 of 255 levels), whatever the brightness. Comparing
//! encoded values also weighs errors roughly as the eye does (sRGB is close to perceptually
//! uniform), where linear values would make every dark-region error negligible.

pub mod colormap;
mod error;
mod heatmap;
mod metrics;
mod report;
mod values;

pub use error::CompareError;
pub use heatmap::{DEFAULT_HEATMAP_SCALE, ErrorMap};
pub use metrics::{DEFAULT_THRESHOLD, Metrics, srgb8};
pub use report::{EnvMapped, MirrorNote, PbrRow, SurfaceReport, SurfaceRow, Technique};
pub use values::{Value, env_error, max_abs, mse, psnr, save_for_inspection};
