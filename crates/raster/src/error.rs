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
    /// A draw whose triangles, summed over the tiles their bounding boxes touch, exceed what
    /// one draw may bin (a mesh of many large triangles at a large size).
    #[error(
        "a draw of {triangles} triangles touches {entries} triangle-tile pairs over {tiles} \
         tiles, more than the {max} one draw may bin: render at a smaller size or with fewer \
         overlapping large triangles"
    )]
    TooManyBinEntries {
        /// Triangles of the draw after clipping and culling.
        triangles: u64,
        /// Their triangle-tile pairs.
        entries: u64,
        /// Tiles of the framebuffer.
        tiles: u64,
        /// The most pairs one draw may bin ([`crate::MAX_BIN_ENTRIES`]).
        max: u64,
    },
    /// A draw whose triangles, after clipping and culling, fill more chunks of set-up
    /// triangles than a bin entry can name (billions of triangles).
    #[error(
        "a draw of {triangles} triangles (after clipping and culling) holds more than the {max} one draw may: split the mesh into several objects"
    )]
    TooManyTriangles {
        /// Triangles of the draw after clipping and culling.
        triangles: u64,
        /// The most one draw may hold, in full chunks.
        max: u64,
    },
}
