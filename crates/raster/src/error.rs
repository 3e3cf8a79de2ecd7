//! Errors of the rasterizer.

/// What can go wrong when setting up rasterization.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum RasterError {
    /// A framebuffer size of zero, or larger than the supported maximum.
    #[error(
        "invalid framebuffer size {width}x{height}: each side must be 1..={max_side} and the \
         total at most {max_pixels} pixels"
    )]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side supported.
        max_side: u32,
        /// Largest pixel count supported.
        max_pixels: u64,
    },
    /// More user clip planes than the pipeline supports.
    #[error("{0} user clip planes given, at most {max} are supported", max = crate::MAX_CLIP_PLANES)]
    TooManyClipPlanes(usize),
}
