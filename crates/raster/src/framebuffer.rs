//! The framebuffer: linear RGBA colour, f32 depth and 8-bit stencil, stored tile by tile so
//! each worker thread owns contiguous memory while it rasterizes a tile.

use glam::Vec4;

use crate::error::RasterError;

/// Side of a square tile in pixels. Tiles are the unit of binning and of parallel work.
pub const TILE: u32 = 64;
/// Pixels per tile.
pub(crate) const TILE_PIXELS: usize = (TILE * TILE) as usize;

/// Largest framebuffer side accepted.
pub const MAX_SIDE: u32 = 16384;
/// Largest framebuffer pixel count accepted (8192², about 1.4 GB of buffers).
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// Colour, depth and stencil buffers of one size.
///
/// Colour is linear RGBA in f32, depth f32 (NDC z: 0 near, 1 far with glam's projection),
/// stencil u8. Memory is tile-major; use the accessors, which take `(x, y)` with `y` down
/// from the top row.
#[derive(Clone)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    tiles_x: u32,
    tiles_y: u32,
    pub(crate) color: Vec<Vec4>,
    pub(crate) depth: Vec<f32>,
    pub(crate) stencil: Vec<u8>,
    /// The largest stencil value each pixel held at a [`crate::Frame::note_stencil`] since
    /// the stencil was last cleared.
    pub(crate) stencil_noted: Vec<u8>,
}

impl std::fmt::Debug for Framebuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Framebuffer({}x{})", self.width, self.height)
    }
}

/// Checks a framebuffer size against the supported limits before anything is allocated.
pub fn check_size(width: u32, height: u32) -> Result<(), RasterError> {
    if width == 0
        || height == 0
        || width > MAX_SIDE
        || height > MAX_SIDE
        || u64::from(width) * u64::from(height) > MAX_PIXELS
    {
        return Err(RasterError::InvalidSize {
            width,
            height,
            max_side: MAX_SIDE,
            max_pixels: MAX_PIXELS,
        });
    }
    Ok(())
}

impl Framebuffer {
    /// A framebuffer cleared to transparent black, depth 1.0 and stencil 0.
    pub fn new(width: u32, height: u32) -> Result<Self, RasterError> {
        check_size(width, height)?;
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let n = (tiles_x * tiles_y) as usize * TILE_PIXELS;
        Ok(Framebuffer {
            width,
            height,
            tiles_x,
            tiles_y,
            color: vec![Vec4::ZERO; n],
            depth: vec![1.0; n],
            stencil: vec![0; n],
            stencil_noted: vec![0; n],
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Tiles across and down.
    pub fn tiles(&self) -> (u32, u32) {
        (self.tiles_x, self.tiles_y)
    }

    #[inline]
    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{}",
            self.width,
            self.height
        );
        let tile = (y / TILE) * self.tiles_x + x / TILE;
        tile as usize * TILE_PIXELS + ((y % TILE) * TILE + x % TILE) as usize
    }

    /// The colour of pixel `(x, y)`.
    pub fn color(&self, x: u32, y: u32) -> Vec4 {
        self.color[self.index(x, y)]
    }

    /// The depth of pixel `(x, y)`.
    pub fn depth(&self, x: u32, y: u32) -> f32 {
        self.depth[self.index(x, y)]
    }

    /// The stencil value of pixel `(x, y)`.
    pub fn stencil(&self, x: u32, y: u32) -> u8 {
        self.stencil[self.index(x, y)]
    }

    /// Sets the colour of pixel `(x, y)`.
    pub fn set_color(&mut self, x: u32, y: u32, value: Vec4) {
        let i = self.index(x, y);
        self.color[i] = value;
    }

    /// Sets the depth of pixel `(x, y)`.
    pub fn set_depth(&mut self, x: u32, y: u32, value: f32) {
        let i = self.index(x, y);
        self.depth[i] = value;
    }

    /// Sets the stencil value of pixel `(x, y)`.
    pub fn set_stencil(&mut self, x: u32, y: u32, value: u8) {
        let i = self.index(x, y);
        self.stencil[i] = value;
    }

    /// Visits every pixel in row-major order with its tile-major storage index.
    fn row_major<T: Copy>(&self, data: &[T]) -> Vec<T> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        for y in 0..self.height {
            for tx in 0..self.tiles_x {
                let tile = ((y / TILE) * self.tiles_x + tx) as usize * TILE_PIXELS;
                let row = tile + ((y % TILE) * TILE) as usize;
                let cols = (self.width - tx * TILE).min(TILE) as usize;
                out.extend_from_slice(&data[row..row + cols]);
            }
        }
        out
    }

    /// The colour buffer in row-major order, row 0 at the top.
    pub fn color_buffer(&self) -> Vec<Vec4> {
        self.row_major(&self.color)
    }

    /// The depth buffer in row-major order, row 0 at the top.
    pub fn depth_buffer(&self) -> Vec<f32> {
        self.row_major(&self.depth)
    }

    /// The stencil buffer in row-major order, row 0 at the top.
    pub fn stencil_buffer(&self) -> Vec<u8> {
        self.row_major(&self.stencil)
    }

    /// Splits the buffers into per-tile targets for parallel rasterization.
    pub(crate) fn tile_targets(&mut self) -> Vec<TileTarget<'_>> {
        let (w, h, tx) = (self.width, self.height, self.tiles_x);
        self.color
            .chunks_exact_mut(TILE_PIXELS)
            .zip(self.depth.chunks_exact_mut(TILE_PIXELS))
            .zip(self.stencil.chunks_exact_mut(TILE_PIXELS))
            .zip(self.stencil_noted.chunks_exact_mut(TILE_PIXELS))
            .enumerate()
            .map(|(i, (((color, depth), stencil), stencil_noted))| {
                let i = i as u32;
                let x0 = (i % tx) * TILE;
                let y0 = (i / tx) * TILE;
                TileTarget {
                    index: i as usize,
                    x0,
                    y0,
                    x1: (x0 + TILE).min(w),
                    y1: (y0 + TILE).min(h),
                    color,
                    depth,
                    stencil,
                    stencil_noted,
                }
            })
            .collect()
    }
}

/// One tile's buffers, owned by one worker while a frame executes.
pub(crate) struct TileTarget<'a> {
    /// Index of the tile in row-major tile order.
    pub index: usize,
    /// Left column of the tile.
    pub x0: u32,
    /// Top row of the tile.
    pub y0: u32,
    /// One past the last column inside the framebuffer.
    pub x1: u32,
    /// One past the last row inside the framebuffer.
    pub y1: u32,
    /// `TILE × TILE` colours, row-major within the tile.
    pub color: &'a mut [Vec4],
    /// Depths, same layout.
    pub depth: &'a mut [f32],
    /// Stencil values, same layout.
    pub stencil: &'a mut [u8],
    /// The largest stencil values noted, same layout.
    pub stencil_noted: &'a mut [u8],
}
