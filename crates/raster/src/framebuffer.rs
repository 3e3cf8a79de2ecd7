//! The framebuffer: linear RGBA colour, f32 depth and 8-bit stencil, stored tile by tile so
//! each worker thread owns contiguous memory while it rasterizes a tile. A multisampled
//! framebuffer holds colour, depth and stencil per sample: within a tile, one plane per
//! sample (sample `s` of the tile's pixel `p` at `s · TILE² + p`), so every per-pixel stage
//! runs on a sample's plane as on a one-sample tile.

use glam::Vec4;
use samples::SampleCount;

use crate::error::RasterError;

/// Side of a square tile in pixels. Tiles are the unit of binning and of parallel work.
pub const TILE: u32 = 64;
/// Pixels per tile.
pub(crate) const TILE_PIXELS: usize = (TILE * TILE) as usize;

/// Largest framebuffer side accepted.
pub const MAX_SIDE: u32 = 16384;
/// Largest framebuffer pixel count accepted (8192², about 1.4 GB of buffers).
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// Colour, depth and stencil buffers of one size and sample count.
///
/// Colour is linear RGBA in f32, depth f32 (NDC z: 0 near, 1 far with glam's projection),
/// stencil u8, each per sample. Memory is tile-major; use the accessors, which take `(x, y)`
/// with `y` down from the top row. A pixel's colour is the resolve of its samples (their
/// mean, a box filter in linear light); its depth and stencil are sample 0's.
#[derive(Clone)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    tiles_x: u32,
    tiles_y: u32,
    samples: SampleCount,
    /// The samples have been resolved in place ([`crate::Frame::finish_resolved`]): plane
    /// 0 of each tile holds the pixels' resolved colours and sample 0's depth and stencil,
    /// and every sample reads as that.
    pub(crate) resolved: bool,
    pub(crate) color: Vec<Vec4>,
    pub(crate) depth: Vec<f32>,
    pub(crate) stencil: Vec<u8>,
    /// The largest stencil value each pixel held at a [`crate::Frame::note_stencil`] since
    /// the stencil was last cleared.
    pub(crate) stencil_noted: Vec<u8>,
}

impl std::fmt::Debug for Framebuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Framebuffer({}x{}, {} samples)",
            self.width,
            self.height,
            self.samples.count()
        )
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

/// Bytes a `width` x `height` framebuffer of `samples` takes (tiles are whole, so the edges
/// are rounded up to a tile): colour, depth, stencil and the stencil notes per sample.
pub fn framebuffer_bytes(width: u32, height: u32, samples: SampleCount) -> u64 {
    let tiles = u64::from(width.div_ceil(TILE)) * u64::from(height.div_ceil(TILE));
    let per_sample = (std::mem::size_of::<Vec4>() + 4 + 1 + 1) as u64;
    tiles * TILE_PIXELS as u64 * u64::from(samples.count()) * per_sample
}

impl Framebuffer {
    /// A one-sample framebuffer cleared to transparent black, depth 1.0 and stencil 0.
    pub fn new(width: u32, height: u32) -> Result<Self, RasterError> {
        Self::with_samples(width, height, SampleCount::X1)
    }

    /// A framebuffer of `samples` per pixel, cleared to transparent black, depth 1.0 and
    /// stencil 0.
    pub fn with_samples(
        width: u32,
        height: u32,
        samples: SampleCount,
    ) -> Result<Self, RasterError> {
        check_size(width, height)?;
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let n = (tiles_x * tiles_y) as usize * TILE_PIXELS * samples.count() as usize;
        Ok(Framebuffer {
            width,
            height,
            tiles_x,
            tiles_y,
            samples,
            resolved: false,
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

    /// Samples per pixel.
    pub fn samples(&self) -> SampleCount {
        self.samples
    }

    /// Storage elements of one tile: a plane of `TILE²` per sample.
    fn tile_len(&self) -> usize {
        TILE_PIXELS * self.samples.count() as usize
    }

    /// Where sample 0 of pixel `(x, y)` is stored; sample `s` is `s · TILE²` further.
    #[inline]
    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{}",
            self.width,
            self.height
        );
        let tile = (y / TILE) * self.tiles_x + x / TILE;
        tile as usize * self.tile_len() + ((y % TILE) * TILE + x % TILE) as usize
    }

    /// The storage indices of every sample of pixel `(x, y)`.
    fn sample_indices(&self, x: u32, y: u32) -> impl Iterator<Item = usize> + use<> {
        let i = self.index(x, y);
        (0..self.samples.count() as usize).map(move |s| i + s * TILE_PIXELS)
    }

    /// Where sample `s` of pixel `(x, y)` is stored (plane 0 once resolved in place).
    fn sample_index(&self, x: u32, y: u32, s: usize) -> usize {
        assert!(
            s < self.samples.count() as usize,
            "sample {s} of a {}-sample framebuffer",
            self.samples.count()
        );
        let s = if self.resolved { 0 } else { s };
        self.index(x, y) + s * TILE_PIXELS
    }

    /// The colour of pixel `(x, y)`: its samples resolved (their mean).
    pub fn color(&self, x: u32, y: u32) -> Vec4 {
        let i = self.index(x, y);
        self.resolve(i)
    }

    /// The mean of the samples of the pixel whose sample 0 is at `i`; a one-sample pixel's
    /// colour exactly.
    #[inline]
    fn resolve(&self, i: usize) -> Vec4 {
        let n = self.samples.count() as usize;
        if n == 1 || self.resolved {
            return self.color[i];
        }
        resolve_samples(&self.color, i, n)
    }

    /// The colour of sample `s` of pixel `(x, y)`.
    pub fn color_sample(&self, x: u32, y: u32, s: usize) -> Vec4 {
        self.color[self.sample_index(x, y, s)]
    }

    /// The depth of pixel `(x, y)` (its sample 0).
    pub fn depth(&self, x: u32, y: u32) -> f32 {
        self.depth[self.index(x, y)]
    }

    /// The depth of sample `s` of pixel `(x, y)`.
    pub fn depth_sample(&self, x: u32, y: u32, s: usize) -> f32 {
        self.depth[self.sample_index(x, y, s)]
    }

    /// The stencil value of pixel `(x, y)` (its sample 0).
    pub fn stencil(&self, x: u32, y: u32) -> u8 {
        self.stencil[self.index(x, y)]
    }

    /// The stencil value of sample `s` of pixel `(x, y)`.
    pub fn stencil_sample(&self, x: u32, y: u32, s: usize) -> u8 {
        self.stencil[self.sample_index(x, y, s)]
    }

    /// Sets the colour of every sample of pixel `(x, y)`.
    pub fn set_color(&mut self, x: u32, y: u32, value: Vec4) {
        for i in self.sample_indices(x, y) {
            self.color[i] = value;
        }
    }

    /// Sets the depth of every sample of pixel `(x, y)`.
    pub fn set_depth(&mut self, x: u32, y: u32, value: f32) {
        for i in self.sample_indices(x, y) {
            self.depth[i] = value;
        }
    }

    /// Sets the stencil value of every sample of pixel `(x, y)`.
    pub fn set_stencil(&mut self, x: u32, y: u32, value: u8) {
        for i in self.sample_indices(x, y) {
            self.stencil[i] = value;
        }
    }

    /// Every pixel in row-major order, `at` taking the storage index of its sample 0.
    fn row_major<T>(&self, at: impl Fn(usize) -> T) -> Vec<T> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        self.row_spans(|span| out.extend(span.map(&at)));
        out
    }

    /// The storage indices of the image's rows in row-major order, as the spans of
    /// consecutive indices each tile holds of a row (sample 0).
    fn row_spans(&self, mut span: impl FnMut(std::ops::Range<usize>)) {
        for y in 0..self.height {
            for tx in 0..self.tiles_x {
                let tile = ((y / TILE) * self.tiles_x + tx) as usize * self.tile_len();
                let row = tile + ((y % TILE) * TILE) as usize;
                let cols = (self.width - tx * TILE).min(TILE) as usize;
                span(row..row + cols);
            }
        }
    }

    /// The colour buffer, resolved, in row-major order, row 0 at the top.
    pub fn color_buffer(&self) -> Vec<Vec4> {
        self.row_major(|i| self.resolve(i))
    }

    /// The depth buffer (sample 0 of each pixel) in row-major order, row 0 at the top.
    pub fn depth_buffer(&self) -> Vec<f32> {
        // Copied span by span: a shadow map's depth is read back whenever it is drawn.
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        self.row_spans(|span| out.extend_from_slice(&self.depth[span]));
        out
    }

    /// The stencil buffer (sample 0 of each pixel) in row-major order, row 0 at the top.
    pub fn stencil_buffer(&self) -> Vec<u8> {
        self.row_major(|i| self.stencil[i])
    }

    /// Splits the buffers into per-tile targets for parallel rasterization.
    pub(crate) fn tile_targets(&mut self) -> Vec<TileTarget<'_>> {
        let (w, h, tx) = (self.width, self.height, self.tiles_x);
        let (len, samples, resolved) = (self.tile_len(), self.samples, self.resolved);
        self.color
            .chunks_exact_mut(len)
            .zip(self.depth.chunks_exact_mut(len))
            .zip(self.stencil.chunks_exact_mut(len))
            .zip(self.stencil_noted.chunks_exact_mut(len))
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
                    samples,
                    resolved,
                    uniform: &mut [],
                    color,
                    depth,
                    stencil,
                    stencil_noted,
                }
            })
            .collect()
    }
}

/// The mean of the `n` samples of the pixel whose sample 0 is at `color[i]` (planes of
/// `TILE²`), summed in sample order: the box-filter resolve, in linear light. The one
/// formula of both the framebuffer's accessors and the in-tile resolve, so both give the
/// same bits.
#[inline]
pub(crate) fn resolve_samples(color: &[Vec4], i: usize, n: usize) -> Vec4 {
    let sum = (1..n).fold(color[i], |acc, s| acc + color[i + s * TILE_PIXELS]);
    sum / n as f32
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
    /// Samples per pixel: the buffers hold one plane of `TILE × TILE` per sample.
    pub samples: SampleCount,
    /// Only plane 0 holds data (the framebuffer was resolved in place): every sample is
    /// that.
    pub resolved: bool,
    /// Multisampled colour, compressed as GPUs compress it: per 8x8 block of the tile (bit
    /// `8·row + column`), the pixels whose samples all hold one colour, stored in plane 0
    /// alone (the other planes are stale). Writes that cover every sample of a pixel keep
    /// it so, and a partial write expands it first. Empty for a framebuffer's own tiles
    /// (they hold every plane) and for one sample.
    pub uniform: &'a mut [u64],
    /// `TILE × TILE` colours per sample, row-major within the tile.
    pub color: &'a mut [Vec4],
    /// Depths, same layout.
    pub depth: &'a mut [f32],
    /// Stencil values, same layout.
    pub stencil: &'a mut [u8],
    /// The largest stencil values noted, same layout.
    pub stencil_noted: &'a mut [u8],
}
