//! Recording and executing a frame: clears and draws are recorded in order, their vertex
//! work, clipping, setup and binning done at once; rasterization runs at [`Frame::flush`],
//! every tile on its own worker, each tile replaying the commands in submission order, so the
//! image is the same for any number of threads.

use glam::Vec4;
use rayon::prelude::*;

use crate::clip::ClipSet;
use crate::error::RasterError;
use crate::framebuffer::{Framebuffer, TILE, TILE_PIXELS, TileTarget};
use crate::rasterize::{
    DepthStencilConfig, Stages, raster_triangle, resolve_color, resolve_depth_stencil,
    resolve_small_depth,
};
use crate::setup::{Setup, SetupParams, Triangle, WindowVertex, setup, setup_window};
use crate::shader::{ClipVertex, Shader};
use crate::state::{DrawState, MAX_CLIP_PLANES, StencilOp, StencilState, Viewport};

/// Counts of what happened to the triangles submitted since the frame began.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Draw commands recorded.
    pub draws: u64,
    /// Triangles submitted.
    pub triangles: u64,
    /// Triangles with an index out of range or a non-finite position, skipped.
    pub invalid: u64,
    /// Triangles entirely outside a clip plane.
    pub clipped_away: u64,
    /// Triangles that crossed a clip plane and were cut.
    pub clipped: u64,
    /// Triangles removed by face culling.
    pub culled: u64,
    /// Triangles (after clipping) with no area or no pixel inside the scissor, or (one
    /// sample, a box of at most 2x2 pixels) no pixel centre inside the triangle.
    pub empty: u64,
    /// Triangles (after clipping) sent to the rasterizer.
    pub rasterized: u64,
}

impl std::ops::AddAssign for FrameStats {
    fn add_assign(&mut self, o: Self) {
        self.draws += o.draws;
        self.triangles += o.triangles;
        self.invalid += o.invalid;
        self.clipped_away += o.clipped_away;
        self.clipped += o.clipped;
        self.culled += o.culled;
        self.empty += o.empty;
        self.rasterized += o.rasterized;
    }
}

/// The most triangle-tile pairs one draw may bin, and the most a frame holds before it runs
/// what it has recorded: 2^27 entries of 4 bytes, 512 MiB. Each pair is up to a tile of
/// pixels to rasterize, so a draw near this bound is already hours of work; the bound keeps
/// a mesh of many screen-sized triangles (a few hundred thousand at 8192x8192) from asking
/// for many GB, and keeps every count of the bins within `u32`.
pub const MAX_BIN_ENTRIES: u64 = 1 << 27;

/// When the draws recorded but not yet run hold more than this many bytes of set-up
/// triangles and bins, they are run before the next draw is recorded (the image is the same:
/// commands run per tile in submission order). Without it a frame of many heavy meshes keeps
/// every triangle of every draw until it finishes: forty 8M-triangle meshes would hold 90 GB.
pub const MAX_PENDING_BYTES: u64 = 512 << 20;

/// The most memory one draw of `vertices` vertices and `triangles` triangles with varyings
/// `V` takes while it is recorded: the shaded vertices, the set-up triangles twice (the
/// parallel chunks and their concatenation) and the bins (one entry per triangle and tile it
/// touches, at least one per triangle, and their row offsets, at most 4 bytes a triangle and
/// one group's). For memory estimates made before drawing.
pub fn draw_bytes<V: crate::shader::Varyings>(vertices: u64, triangles: u64) -> u64 {
    let vertex = std::mem::size_of::<ShadedVertex<V>>() as u64;
    let triangle = std::mem::size_of::<Triangle<V>>() as u64;
    let one_group = 4 * (crate::MAX_PIXELS / u64::from(TILE * TILE) + 1);
    vertices
        .saturating_mul(vertex)
        .saturating_add(triangles.saturating_mul(2 * triangle + 8))
        .saturating_add(one_group)
}

/// A vertex out of the vertex stage: what the shader made, its clip outcode and, when that is
/// 0 (inside every plane), its window position.
struct ShadedVertex<V> {
    clip: ClipVertex<V>,
    code: u32,
    window: WindowVertex,
}

/// A recorded draw, type-erased over its shader.
trait TileJob: Sync {
    fn run(&self, tile: &mut TileTarget<'_>);
    /// The buffers besides depth the draw reads or writes.
    fn touches(&self) -> Touches;
}

/// Which of a tile's buffers besides depth a run of commands reads or writes: those it does
/// not are neither copied into the worker's tile nor back. A shadow map's depth-only frame
/// would otherwise move 16 bytes of untouched colour per texel twice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Touches {
    color: bool,
    stencil: bool,
}

impl std::ops::BitOr for Touches {
    type Output = Touches;
    fn bitor(self, o: Touches) -> Touches {
        Touches {
            color: self.color || o.color,
            stencil: self.stencil || o.stencil,
        }
    }
}

/// Triangle indices per tile, in submission order: one list per group of [`GROUP_CHUNKS`]
/// consecutive chunks, binned in parallel; a tile's triangles are its rows of every group, in
/// group order.
struct Bins {
    groups: Vec<BinGroup>,
}

/// The bins of one group of chunks (compressed rows: tile `i`'s entries are
/// `items[offsets[i]..offsets[i + 1]]`).
struct BinGroup {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Bins {
    /// The entries of tile `i`, in submission order.
    fn tile(&self, i: usize) -> impl Iterator<Item = u32> + '_ {
        self.groups.iter().flat_map(move |g| {
            let (lo, hi) = (g.offsets[i] as usize, g.offsets[i + 1] as usize);
            g.items[lo..hi].iter().copied()
        })
    }

    /// Whether tile `i` has no entry.
    fn tile_is_empty(&self, i: usize) -> bool {
        self.groups.iter().all(|g| g.offsets[i] == g.offsets[i + 1])
    }
}

/// Chunks binned together: 16,384 submitted triangles, so a group's row offsets (4 bytes a
/// tile, at most 16,384 tiles in a framebuffer of [`crate::MAX_PIXELS`]) add at most 4 bytes
/// a triangle, and a 1.3 M-triangle draw bins in 80 parallel pieces.
const GROUP_CHUNKS: usize = 64;

/// Triangles set up per chunk of a draw: at most this many to a chunk.
const CHUNK: usize = 256;

/// The most chunks one draw may hold: a bin entry is `chunk · CHUNK + place` in a `u32`.
const MAX_CHUNKS: usize = (u32::MAX as usize + 1) / CHUNK;

/// The triangle a bin entry names: chunk `entry / CHUNK`, place `entry % CHUNK`.
#[inline]
fn binned<V>(chunks: &[Vec<Triangle<V>>], entry: u32) -> &Triangle<V> {
    &chunks[entry as usize / CHUNK][entry as usize % CHUNK]
}

struct DrawJob<S: Shader> {
    stages: Stages<S>,
    /// The set-up triangles in submission order, in chunks of at most [`CHUNK`].
    triangles: Vec<Vec<Triangle<S::Varyings>>>,
    bins: Bins,
    touches: Touches,
}

impl<S: Shader> TileJob for DrawJob<S> {
    fn run(&self, tile: &mut TileTarget<'_>) {
        if self.bins.tile_is_empty(tile.index) {
            return;
        }
        // Hierarchical stencil rejection: when no pixel of the tile can pass the stencil
        // test and failing changes nothing, none of the draw's triangles can touch the tile.
        // Mirror passes draw whole worlds where a few tiles hold the mirror's pixels.
        if self.stages.ds_config.stencil_rejects
            && !crate::rasterize::any_stencil_passes(&self.stages.ds_config.stencil, tile.stencil)
        {
            return;
        }
        let mut scratch: crate::rasterize::BlockColors = [Vec4::ZERO; 64];
        for t in self.bins.tile(tile.index) {
            raster_triangle(binned(&self.triangles, t), &self.stages, tile, &mut scratch);
        }
    }

    fn touches(&self) -> Touches {
        self.touches
    }
}

enum Command<'a> {
    Clear {
        color: Option<Vec4>,
        depth: Option<f32>,
        stencil: Option<u8>,
    },
    ClearDepthWhere {
        value: f32,
        stencil: StencilState,
    },
    Draw(Box<dyn TileJob + 'a>),
    /// `noted = max(noted, stencil)`.
    NoteStencil,
    /// `stencil = noted`.
    StencilFromNoted,
}

impl Command<'_> {
    /// The buffers besides depth this command reads or writes.
    fn touches(&self) -> Touches {
        match self {
            Command::Clear { color, stencil, .. } => Touches {
                color: color.is_some(),
                stencil: stencil.is_some(),
            },
            Command::ClearDepthWhere { .. } | Command::NoteStencil | Command::StencilFromNoted => {
                Touches {
                    color: false,
                    stencil: true,
                }
            }
            Command::Draw(job) => job.touches(),
        }
    }

    fn run(&self, tile: &mut TileTarget<'_>) {
        match self {
            Command::Clear {
                color,
                depth,
                stencil,
            } => {
                if let Some(c) = color {
                    if tile.uniform.is_empty() {
                        tile.color.fill(*c);
                    } else {
                        // Multisampled: every pixel one colour, held in plane 0.
                        tile.color[..TILE_PIXELS].fill(*c);
                        tile.uniform.fill(u64::MAX);
                    }
                }
                if let Some(d) = depth {
                    tile.depth.fill(*d);
                }
                if let Some(s) = stencil {
                    tile.stencil.fill(*s);
                    tile.stencil_noted.fill(*s);
                }
            }
            Command::ClearDepthWhere { value, stencil } => {
                crate::rasterize::clear_depth_where(stencil, tile.depth, tile.stencil, *value);
            }
            Command::Draw(job) => job.run(tile),
            Command::NoteStencil => {
                for (n, s) in tile.stencil_noted.iter_mut().zip(tile.stencil.iter()) {
                    *n = (*n).max(*s);
                }
            }
            Command::StencilFromNoted => tile.stencil.copy_from_slice(tile.stencil_noted),
        }
    }
}

/// A frame being recorded into a framebuffer.
///
/// ```
/// use raster::{ClipVertex, DrawState, Fragment, Framebuffer, Frame, Shader};
/// use glam::{Vec3, Vec4};
///
/// struct Flat;
/// impl Shader for Flat {
///     type Varyings = Vec3;
///     fn vertex(&self, i: u32) -> ClipVertex<Vec3> {
///         let p = [[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]][i as usize];
///         ClipVertex { position: Vec4::new(p[0], p[1], 0.5, 1.0), varyings: Vec3::X }
///     }
///     fn fragment(&self, f: &Fragment<Vec3>) -> Option<Vec4> {
///         Some(f.varyings.extend(1.0))
///     }
/// }
///
/// let mut fb = Framebuffer::new(8, 8).unwrap();
/// let mut frame = Frame::new(&mut fb);
/// frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
/// frame.draw(&DrawState::default(), &Flat, 3, &[[0, 1, 2]]).unwrap();
/// frame.finish();
/// assert_eq!(fb.color(3, 3), Vec4::new(1.0, 0.0, 0.0, 1.0));
/// ```
#[must_use = "a frame draws nothing until it is flushed or finished"]
pub struct Frame<'a> {
    fb: &'a mut Framebuffer,
    commands: Vec<Command<'a>>,
    stats: FrameStats,
    /// Bin entries held by the recorded draws.
    pending_entries: u64,
    /// When recorded draws hold more entries than this, they are run before the next one is
    /// recorded ([`MAX_BIN_ENTRIES`]; smaller in tests).
    entry_budget: u64,
    /// Bytes of triangles and bins held by the recorded draws.
    pending_bytes: u64,
    /// When recorded draws hold more bytes than this, they are run before the next one is
    /// recorded ([`MAX_PENDING_BYTES`]; smaller in tests).
    byte_budget: u64,
}

impl<'a> Frame<'a> {
    /// Starts recording into `fb`. Nothing is cleared implicitly.
    pub fn new(fb: &'a mut Framebuffer) -> Self {
        Frame {
            fb,
            commands: Vec::new(),
            stats: FrameStats::default(),
            pending_entries: 0,
            entry_budget: MAX_BIN_ENTRIES,
            pending_bytes: 0,
            byte_budget: MAX_PENDING_BYTES,
        }
    }

    /// Clears whichever buffers are given a value (the whole framebuffer).
    pub fn clear(&mut self, color: Option<Vec4>, depth: Option<f32>, stencil: Option<u8>) {
        self.commands.push(Command::Clear {
            color,
            depth,
            stencil,
        });
    }

    /// Sets depth to `value` where the stencil test passes: the lecture's "clear the depth
    /// buffer with the stencil active". Stencil values are not changed.
    pub fn clear_depth_where(&mut self, value: f32, stencil: StencilState) {
        self.commands.push(Command::ClearDepthWhere {
            value,
            stencil: StencilState {
                fail: StencilOp::Keep,
                depth_fail: StencilOp::Keep,
                pass: StencilOp::Keep,
                ..stencil
            },
        });
    }

    /// Notes each pixel's stencil value: per pixel, the largest value noted since the
    /// stencil was last cleared is kept aside, for [`Frame::stencil_from_notes`]. The
    /// mirror passes note the level each pixel reached before the tint pass puts it back.
    pub fn note_stencil(&mut self) {
        self.commands.push(Command::NoteStencil);
    }

    /// Sets the stencil to the largest value noted at each pixel (see
    /// [`Frame::note_stencil`]; a cleared stencil's notes are the clear value).
    pub fn stencil_from_notes(&mut self) {
        self.commands.push(Command::StencilFromNoted);
    }

    /// Records a draw of indexed triangles, taking the shader (pass `&shader` to keep it):
    /// runs the vertex stage on `vertex_count` vertices,
    /// clips, culls and sets up the triangles and bins them into tiles. Triangles with an
    /// index out of range or a non-finite position are skipped (and counted in the stats).
    ///
    /// A draw whose triangles touch more than [`MAX_BIN_ENTRIES`] triangle-tile pairs is
    /// refused ([`RasterError::TooManyBinEntries`]) before its bins are allocated; when the
    /// draws recorded so far hold that many, they are run first (the image is the same).
    pub fn draw<S: Shader + 'a>(
        &mut self,
        state: &DrawState,
        shader: S,
        vertex_count: u32,
        triangles: &[[u32; 3]],
    ) -> Result<(), RasterError> {
        if state.clip_planes.len() > MAX_CLIP_PLANES {
            return Err(RasterError::TooManyClipPlanes(state.clip_planes.len()));
        }
        let clip = ClipSet::new(state.depth_clip, &state.clip_planes);

        let (w, h) = (self.fb.width(), self.fb.height());
        let viewport = state.viewport.unwrap_or(Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
        });
        // Vertex stage, in parallel; each vertex keeps its clip outcode and, inside every
        // plane, its window position.
        let vertices: Vec<ShadedVertex<S::Varyings>> = (0..vertex_count)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let clip_vertex = shader.vertex(i);
                let code = clip.outcode(clip_vertex.position);
                let window = if code == 0 {
                    WindowVertex::new(clip_vertex.position, &viewport)
                } else {
                    WindowVertex::default()
                };
                ShadedVertex {
                    clip: clip_vertex,
                    code,
                    window,
                }
            })
            .collect();

        let (sx0, sy0, sx1, sy1) = state.scissor.map_or((0, 0, w, h), |r| r.bounds());
        let multisampled = self.fb.samples() != samples::SampleCount::X1;
        let params = SetupParams {
            viewport,
            bounds: (sx0.min(w), sy0.min(h), sx1.min(w), sy1.min(h)),
            cull: state.cull,
            front_face: state.front_face,
            multisampled,
        };

        // Primitive assembly, clipping and setup, in parallel chunks kept in order. Each
        // triangle's tile range is taken while its chunk is in the cache, into one list with
        // a place for each submitted triangle: binning and its count read those 8 bytes three
        // times, not a cache line of each triangle. (A list per chunk would be thousands of
        // small blocks among the triangles', which the allocator could not reuse for them.)
        let mut flat: Vec<TileRange> = vec![[0; 4]; triangles.len()];
        let chunks: Vec<(Vec<Triangle<S::Varyings>>, FrameStats)> = triangles
            .par_chunks(CHUNK)
            .zip(flat.par_chunks_mut(CHUNK))
            .map(|(chunk, ranges)| {
                let mut out = Vec::with_capacity(chunk.len());
                let mut stats = FrameStats::default();
                for idx in chunk {
                    assemble(&vertices, idx, &clip, &params, &mut out, &mut stats);
                }
                // Only clipping makes more triangles than came in: then the ranges are
                // taken below.
                if out.len() <= ranges.len() {
                    for (r, t) in ranges.iter_mut().zip(&out) {
                        *r = tile_range(t);
                    }
                }
                (out, stats)
            })
            .collect();
        // The chunks are kept as they are (not copied into one list, which for a dense mesh
        // is a few hundred MB written again each draw), each at most CHUNK triangles: a bin
        // entry names a chunk and a place in it. Only clipping can make a chunk longer.
        let mut tris: Vec<Vec<Triangle<S::Varyings>>> = Vec::with_capacity(chunks.len());
        // Where each kept chunk's ranges are: its input chunk's place in `flat`, or (a chunk
        // that clipping made longer) the list of `grown` at that index.
        let mut places: Vec<(bool, usize)> = Vec::with_capacity(chunks.len());
        let mut grown: Vec<Vec<TileRange>> = Vec::new();
        let mut stats = FrameStats {
            draws: 1,
            triangles: triangles.len() as u64,
            ..FrameStats::default()
        };
        for (i, (mut t, s)) in chunks.into_iter().enumerate() {
            stats += s;
            stats.rasterized += t.len() as u64;
            if t.len() <= CHUNK.min(triangles.len() - i * CHUNK) {
                if !t.is_empty() {
                    places.push((true, i * CHUNK));
                    tris.push(t);
                }
                continue;
            }
            while !t.is_empty() {
                let rest = t.split_off(t.len().min(CHUNK));
                places.push((false, grown.len()));
                grown.push(t.iter().map(tile_range).collect());
                tris.push(t);
                t = rest;
            }
        }
        self.stats += stats;
        if tris.is_empty() {
            return Ok(());
        }
        if tris.len() > MAX_CHUNKS {
            return Err(RasterError::TooManyTriangles {
                triangles: stats.rasterized,
                max: (MAX_CHUNKS * CHUNK) as u64,
            });
        }

        let tiles = self.fb.tiles();
        let ranges: Vec<&[TileRange]> = places
            .iter()
            .zip(&tris)
            .map(|(&(in_flat, at), t)| {
                if in_flat {
                    &flat[at..at + t.len()]
                } else {
                    &grown[at][..]
                }
            })
            .collect();
        let entries = bin_entries(&ranges);
        if entries > MAX_BIN_ENTRIES {
            return Err(RasterError::TooManyBinEntries {
                triangles: stats.rasterized,
                entries,
                tiles: u64::from(tiles.0) * u64::from(tiles.1),
                max: MAX_BIN_ENTRIES,
            });
        }
        // Commands run per tile in submission order, so running the recorded ones now draws
        // the same image; it bounds what the frame's bins hold at once.
        let groups = tris.len().div_ceil(GROUP_CHUNKS) as u64;
        let offsets = 4 * groups * (u64::from(tiles.0) * u64::from(tiles.1) + 1);
        let bytes = stats.rasterized * std::mem::size_of::<Triangle<S::Varyings>>() as u64
            + 4 * entries
            + offsets;
        if self.pending_entries + entries > self.entry_budget
            || self.pending_bytes + bytes > self.byte_budget
        {
            self.flush();
        }
        self.pending_entries += entries;
        self.pending_bytes += bytes;
        let bins = bin(&ranges, tiles);
        drop(ranges);
        drop((flat, grown));
        let (depth_func, depth_write) = (state.depth.func, state.depth.write);
        let stencil = state.stencil;
        let stages = Stages {
            shader,
            depth_stencil: resolve_depth_stencil(
                depth_func,
                depth_write,
                stencil.is_some(),
                multisampled,
            ),
            ds_config: DepthStencilConfig {
                stencil: stencil.unwrap_or_else(|| {
                    StencilState::new(crate::CompareFunc::Always, 0, StencilOp::Keep)
                }),
                stencil_rejects: stencil
                    .is_some_and(|s| s.fail == StencilOp::Keep || s.write_mask == 0),
                stencil_writes: stencil.is_some_and(|s| {
                    s.write_mask != 0
                        && [s.fail, s.depth_fail, s.pass]
                            .iter()
                            .any(|&op| op != StencilOp::Keep)
                }),
            },
            small_depth: stencil
                .is_none()
                .then(|| resolve_small_depth(depth_func, depth_write, multisampled)),
            color: resolve_color(state.blend, state.color_mask),
        };
        let touches = Touches {
            color: stages.color.is_some(),
            stencil: stencil.is_some(),
        };
        self.commands.push(Command::Draw(Box::new(DrawJob {
            stages,
            triangles: tris,
            bins,
            touches,
        })));
        Ok(())
    }

    /// Records a draw of non-indexed triangles: vertices `(0, 1, 2), (3, 4, 5), …`.
    pub fn draw_arrays<S: Shader + 'a>(
        &mut self,
        state: &DrawState,
        shader: S,
        vertex_count: u32,
    ) -> Result<(), RasterError> {
        let tris: Vec<[u32; 3]> = (0..vertex_count / 3)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect();
        self.draw(state, shader, vertex_count, &tris)
    }

    /// Executes everything recorded so far, so the framebuffer can be read.
    pub fn flush(&mut self) {
        self.run(false);
    }

    /// Runs the recorded commands; `resolve`: and resolves each multisampled tile in place
    /// as it is written back (see [`Frame::finish_resolved`]).
    fn run(&mut self, resolve: bool) {
        if self.commands.is_empty() {
            return;
        }
        let commands = std::mem::take(&mut self.commands);
        self.pending_entries = 0;
        self.pending_bytes = 0;
        let samples = self.fb.samples().count() as usize;
        let resolve = resolve && samples > 1;
        let mut touches = commands
            .iter()
            .fold(Touches::default(), |t, c| t | c.touches());
        // Resolving reads every sample's colour; a multisampled framebuffer resolved in
        // place holds plane 0 alone, and each of its buffers must be spread to every plane.
        if resolve || (samples > 1 && self.fb.resolved) {
            touches = Touches {
                color: true,
                stencil: true,
            };
        }
        let mut tiles = self.fb.tile_targets();
        tiles.par_iter_mut().for_each_init(
            || LocalTile::new(TILE_PIXELS * samples),
            |local, tile| local.run(&commands, tile, resolve, touches),
        );
        drop(tiles);
        self.fb.resolved = resolve;
    }

    /// The framebuffer as of the last flush.
    pub fn framebuffer(&self) -> &Framebuffer {
        self.fb
    }

    /// Counts of the triangles recorded so far.
    pub fn stats(&self) -> FrameStats {
        self.stats
    }

    /// Executes what is left and ends the frame, returning its statistics.
    pub fn finish(mut self) -> FrameStats {
        self.flush();
        self.stats
    }

    /// [`Frame::finish`], resolving a multisampled framebuffer in place, tile by tile while
    /// each is in the cache: each pixel keeps its resolved colour and sample 0's depth and
    /// stencil, and only those are written back (a quarter of the memory traffic at 4x),
    /// after which every sample of the pixel reads as them. A later frame that does not
    /// begin by clearing starts from those values in every sample. For the last frame of an
    /// image; the same as `finish` for one sample.
    pub fn finish_resolved(mut self) -> FrameStats {
        self.run(true);
        self.stats
    }
}

/// One worker's copy of the tile it is running: the commands run on it, where it stays in
/// the core's cache, and it is written back once at the end. A frame's first command is
/// nearly always a clear, and then the tile's old contents are never read: the framebuffer
/// (33 MB of colour at 1080p) is only streamed out, not also fetched from memory first.
struct LocalTile {
    color: Vec<Vec4>,
    depth: Vec<f32>,
    stencil: Vec<u8>,
    stencil_noted: Vec<u8>,
    /// [`TileTarget::uniform`]: one mask per 8x8 block, when multisampled.
    uniform: Vec<u64>,
}

/// 8x8 blocks in a tile.
const TILE_BLOCKS: usize = TILE_PIXELS / 64;

impl LocalTile {
    /// A copy of `len` samples (a tile's pixels times its samples).
    fn new(len: usize) -> Self {
        let multisampled = len > TILE_PIXELS;
        LocalTile {
            color: vec![Vec4::ZERO; len],
            depth: vec![0.0; len],
            stencil: vec![0; len],
            stencil_noted: vec![0; len],
            uniform: vec![0; if multisampled { TILE_BLOCKS } else { 0 }],
        }
    }

    /// Calls `f` with the index in the tile (row-major) of each pixel that is (`uniform`) or
    /// is not held in plane 0 alone, block by block: a block wholly one or the other costs
    /// one test.
    fn each_pixel(&self, uniform: bool, mut f: impl FnMut(usize)) {
        let blocks_x = TILE as usize / 8;
        for (block, &mask) in self.uniform.iter().enumerate() {
            let mut bits = if uniform { mask } else { !mask };
            let corner = (block / blocks_x) * 8 * TILE as usize + (block % blocks_x) * 8;
            while bits != 0 {
                let p = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                f(corner + (p / 8) * TILE as usize + p % 8);
            }
        }
    }

    /// Runs `commands` on `tile` through this copy; `resolve`: writes back only plane 0, each
    /// pixel's samples resolved into its colour. Only the buffers of `touches` (and depth)
    /// are copied in and back.
    fn run(
        &mut self,
        commands: &[Command<'_>],
        tile: &mut TileTarget<'_>,
        resolve: bool,
        touches: Touches,
    ) {
        // What the leading clear sets needs no copying in.
        let (mut color, mut depth, mut stencil) = (touches.color, true, touches.stencil);
        if let Some(Command::Clear {
            color: c,
            depth: d,
            stencil: s,
        }) = commands.first()
        {
            color &= c.is_none();
            depth = d.is_none();
            stencil &= s.is_none();
        }
        // A tile resolved in place holds plane 0 only: each sample starts from it.
        fn load<T: Copy>(dst: &mut [T], src: &[T], resolved: bool) {
            if resolved {
                for plane in dst.chunks_exact_mut(TILE_PIXELS) {
                    plane.copy_from_slice(&src[..TILE_PIXELS]);
                }
            } else {
                dst.copy_from_slice(src);
            }
        }
        let resolved = tile.resolved;
        if color {
            if resolved && !self.uniform.is_empty() {
                // One colour per pixel: plane 0, every pixel uniform.
                self.color[..TILE_PIXELS].copy_from_slice(&tile.color[..TILE_PIXELS]);
                self.uniform.fill(u64::MAX);
            } else {
                load(&mut self.color, tile.color, resolved);
                self.uniform.fill(0);
            }
        }
        if depth {
            load(&mut self.depth, tile.depth, resolved);
        }
        if stencil {
            load(&mut self.stencil, tile.stencil, resolved);
            load(&mut self.stencil_noted, tile.stencil_noted, resolved);
        }
        let mut local = TileTarget {
            index: tile.index,
            x0: tile.x0,
            y0: tile.y0,
            x1: tile.x1,
            y1: tile.y1,
            samples: tile.samples,
            resolved: false,
            uniform: &mut self.uniform,
            color: &mut self.color,
            depth: &mut self.depth,
            stencil: &mut self.stencil,
            stencil_noted: &mut self.stencil_noted,
        };
        for c in commands {
            c.run(&mut local);
        }
        let n = self.color.len() / TILE_PIXELS;
        if resolve {
            let mut resolved = std::mem::take(&mut self.color);
            self.each_pixel(false, |i| {
                resolved[i] = crate::framebuffer::resolve_samples(&resolved, i, n);
            });
            self.color = resolved;
            let p = ..TILE_PIXELS;
            stream_copy(&mut tile.color[p], &self.color[p]);
            tile.depth[p].copy_from_slice(&self.depth[p]);
            if touches.stencil {
                tile.stencil[p].copy_from_slice(&self.stencil[p]);
                tile.stencil_noted[p].copy_from_slice(&self.stencil_noted[p]);
            }
            return;
        }
        tile.depth.copy_from_slice(&self.depth);
        if touches.stencil {
            tile.stencil.copy_from_slice(&self.stencil);
            tile.stencil_noted.copy_from_slice(&self.stencil_noted);
        }
        if !touches.color {
            return;
        }
        // The framebuffer holds every plane: a uniform pixel's colour goes to all of them.
        if n > 1 {
            let mut color = std::mem::take(&mut self.color);
            self.each_pixel(true, |i| {
                let c = color[i];
                for s in 1..n {
                    color[s * TILE_PIXELS + i] = c;
                }
            });
            self.color = color;
        }
        stream_copy(tile.color, &self.color);
    }
}

/// `dst = src` with non-temporal stores: the framebuffer's lines are written without first
/// being read into the cache.
fn stream_copy(dst: &mut [Vec4], src: &[Vec4]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_sfence, _mm_stream_ps};
        for (d, s) in dst.iter_mut().zip(src) {
            // SAFETY: `d` is a valid, exclusively borrowed Vec4: 16 bytes, 16-byte aligned
            // (glam's SSE Vec4 is an __m128), as `_mm_stream_ps` requires; SSE is part of
            // x86_64.
            unsafe { _mm_stream_ps((d as *mut Vec4).cast::<f32>(), __m128::from(*s)) };
        }
        // SAFETY: a store fence has no preconditions. It orders the streaming stores before
        // whatever reads the framebuffer after the parallel loop joins.
        unsafe { _mm_sfence() };
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst.copy_from_slice(src);
}

/// Assembles, clips and sets up one indexed triangle.
fn assemble<V: crate::Varyings>(
    vertices: &[ShadedVertex<V>],
    idx: &[u32; 3],
    clip: &ClipSet,
    params: &SetupParams,
    out: &mut Vec<Triangle<V>>,
    stats: &mut FrameStats,
) {
    let fetch = |i: u32| vertices.get(i as usize);
    let (Some(a), Some(b), Some(c)) = (fetch(idx[0]), fetch(idx[1]), fetch(idx[2])) else {
        stats.invalid += 1;
        return;
    };
    let codes = a.code | b.code | c.code;
    if codes & (1 << 31) != 0 {
        stats.invalid += 1;
        return;
    }
    if a.code & b.code & c.code != 0 {
        stats.clipped_away += 1;
        return;
    }
    let mut push = |set_up: Setup<V>, stats: &mut FrameStats| match set_up {
        Setup::Ready(t) => out.push(t),
        Setup::Culled => stats.culled += 1,
        Setup::Empty => stats.empty += 1,
    };
    if codes == 0 {
        // Inside every plane: the vertices' own window positions.
        let varyings = [&a.clip.varyings, &b.clip.varyings, &c.clip.varyings];
        push(
            setup_window([a.window, b.window, c.window], varyings, params),
            stats,
        );
    } else {
        stats.clipped += 1;
        let mut pieces = Vec::new();
        clip.clip_triangle([a.clip, b.clip, c.clip], codes, |t| pieces.push(t));
        for t in pieces {
            push(setup(&t, params), stats);
        }
    }
}

/// The tiles a triangle's bounding box touches: first and last column, first and last row.
type TileRange = [u16; 4];

// A tile index fits the range's integers.
const _: () = assert!(crate::framebuffer::MAX_SIDE / TILE <= u16::MAX as u32);

/// A triangle's [`TileRange`].
fn tile_range<V>(t: &Triangle<V>) -> TileRange {
    [
        t.x0 / TILE,
        (t.x1 - 1) / TILE,
        t.y0 / TILE,
        (t.y1 - 1) / TILE,
    ]
    .map(|v| v as u16)
}

/// How many triangle-tile pairs [`bin`] will store, counted wide so that no sum wraps.
fn bin_entries(ranges: &[&[TileRange]]) -> u64 {
    ranges
        .par_iter()
        .map(|chunk| {
            chunk
                .iter()
                .map(|r| {
                    let [tx0, tx1, ty0, ty1] = r.map(u64::from);
                    (tx1 - tx0 + 1) * (ty1 - ty0 + 1)
                })
                .sum::<u64>()
        })
        .sum()
}

/// Sorts triangles into the tiles their bounding boxes touch, keeping submission order: each
/// group of [`GROUP_CHUNKS`] chunks on its own worker. The draw has checked [`bin_entries`]
/// against [`MAX_BIN_ENTRIES`], so every count fits a `u32`.
fn bin(ranges: &[&[TileRange]], (tiles_x, tiles_y): (u32, u32)) -> Bins {
    let n = tiles_x as usize * tiles_y as usize;
    let wide = |r: &TileRange| r.map(u32::from);
    let groups = ranges
        .par_chunks(GROUP_CHUNKS)
        .enumerate()
        .map(|(g, group)| {
            let mut offsets = vec![0u32; n + 1];
            for r in group.iter().flat_map(|c| c.iter()) {
                let [tx0, tx1, ty0, ty1] = wide(r);
                for ty in ty0..=ty1 {
                    for tx in tx0..=tx1 {
                        offsets[(ty * tiles_x + tx) as usize + 1] += 1;
                    }
                }
            }
            for i in 0..n {
                offsets[i + 1] += offsets[i];
            }
            let mut cursor = offsets.clone();
            let mut items = vec![0u32; offsets[n] as usize];
            let numbered = group.iter().enumerate().flat_map(|(c, chunk)| {
                let c = g * GROUP_CHUNKS + c;
                chunk
                    .iter()
                    .enumerate()
                    .map(move |(k, r)| ((c * CHUNK + k) as u32, r))
            });
            for (i, r) in numbered {
                let [tx0, tx1, ty0, ty1] = wide(r);
                for ty in ty0..=ty1 {
                    for tx in tx0..=tx1 {
                        let tile = (ty * tiles_x + tx) as usize;
                        items[cursor[tile] as usize] = i;
                        cursor[tile] += 1;
                    }
                }
            }
            BinGroup { offsets, items }
        })
        .collect();
    Bins { groups }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::Fragment;
    use crate::state::Blend;

    /// Overlapping translucent triangles, clip-space positions given directly.
    struct Tris(Vec<Vec4>);

    impl Shader for Tris {
        type Varyings = Vec4;
        fn vertex(&self, i: u32) -> ClipVertex<Vec4> {
            let p = self.0[i as usize];
            let c = Vec4::new(0.1 * (i % 7) as f32, 0.3, 0.05 * (i % 11) as f32, 0.5);
            ClipVertex {
                position: p,
                varyings: c,
            }
        }
        fn fragment(&self, f: &Fragment<Vec4>) -> Option<Vec4> {
            Some(f.varyings)
        }
    }

    fn render(entry_budget: u64, byte_budget: u64) -> Vec<Vec4> {
        let mut fb = Framebuffer::new(200, 130).unwrap();
        let mut frame = Frame::new(&mut fb);
        frame.entry_budget = entry_budget;
        frame.byte_budget = byte_budget;
        frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
        let state = DrawState {
            blend: Some(Blend::ALPHA_OVER),
            ..DrawState::default()
        };
        for k in 0..6 {
            let o = k as f32 * 0.2 - 0.6;
            let pos = vec![
                Vec4::new(-0.9 + o, -0.8, 0.5, 1.0),
                Vec4::new(0.7 + o, -0.5, 0.5, 1.0),
                Vec4::new(o, 0.9, 0.5, 1.0),
                Vec4::new(-1.0, 0.2 - o, 0.4, 1.0),
                Vec4::new(1.0, 0.1, 0.4, 1.0),
                Vec4::new(0.2, 1.0 + o, 0.4, 1.0),
            ];
            frame
                .draw(&state, Tris(pos), 6, &[[0, 1, 2], [3, 4, 5]])
                .unwrap();
        }
        frame.finish();
        (0..130)
            .flat_map(|y| (0..200).map(move |x| (x, y)))
            .map(|(x, y)| fb.color(x, y))
            .collect()
    }

    /// A draw of more triangles than one bin group holds blends them in submission order:
    /// the same image as the same triangles in draws small enough for one group each.
    #[test]
    fn bin_groups_keep_submission_order() {
        let n = 3 * GROUP_CHUNKS * CHUNK + 100;
        // Translucent triangles about 20 pixels across, scattered over every tile.
        let mut seed = 1u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32 * 2.0 - 1.0
        };
        let pos: Vec<Vec4> = (0..n)
            .flat_map(|_| {
                let (x, y) = (next(), next());
                [(0.0, 0.0), (0.25, 0.05), (0.1, 0.3)]
                    .map(|(dx, dy)| Vec4::new(x + dx, y + dy, 0.5, 1.0))
            })
            .collect();
        let state = DrawState {
            blend: Some(Blend::ALPHA_OVER),
            ..DrawState::default()
        };
        let render = |draw_size: usize, reversed: bool| {
            let mut fb = Framebuffer::new(200, 130).unwrap();
            let mut frame = Frame::new(&mut fb);
            frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
            for start in (0..n).step_by(draw_size) {
                let mut tris: Vec<[u32; 3]> = (start..(start + draw_size).min(n))
                    .map(|t| [3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2])
                    .collect();
                if reversed {
                    tris.reverse();
                }
                frame
                    .draw(&state, Tris(pos.clone()), pos.len() as u32, &tris)
                    .unwrap();
            }
            frame.finish();
            (0..130)
                .flat_map(|y| (0..200).map(move |x| (x, y)))
                .map(|(x, y)| fb.color(x, y))
                .collect::<Vec<_>>()
        };
        let whole = render(n, false);
        assert_eq!(whole, render(GROUP_CHUNKS * CHUNK / 4, false));
        // Blending is order dependent, so the comparison sees a change of order.
        assert_ne!(whole, render(n, true));
    }

    #[test]
    fn running_recorded_draws_early_draws_the_same_image() {
        let whole = render(MAX_BIN_ENTRIES, MAX_PENDING_BYTES);
        // A budget of one entry, or of one byte, runs every draw before the next is recorded.
        assert_eq!(whole, render(1, MAX_PENDING_BYTES));
        assert_eq!(whole, render(MAX_BIN_ENTRIES, 1));
        assert_ne!(
            whole[130 / 2 * 200 + 100],
            Vec4::ZERO,
            "something was drawn"
        );
    }
}
