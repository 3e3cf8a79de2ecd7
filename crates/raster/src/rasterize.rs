//! Per-tile rasterization. A triangle's pixels are visited in 8x8 blocks: each block is
//! classified against the edges at once (outside, fully inside, or partial, when each pixel
//! centre is tested), its depths computed, then the depth/stencil stage, the fragment shader
//! (in 2x2 quads) and the colour stage run over the whole block. A triangle of a few pixels
//! (a dense mesh's) is visited quad by quad instead, where that makes the same pixels
//! ([`raster_small`], and [`raster_small_msaa`] for every sample of a multisampled tile).
//!
//! The depth/stencil and colour stages are resolved once per draw into specialised block
//! functions (see [`resolve_depth_stencil`] and [`resolve_color`]): the per-pixel loops do not
//! branch on state, and there is one indirect call per stage per block, not per pixel.

use glam::{BVec4A, Vec4};

use crate::framebuffer::{TILE, TileTarget};
use crate::setup::Triangle;
use crate::shader::{Block, Quad, QuadWeights, Shader, Varyings};
use crate::state::{Blend, ColorMask, CompareFunc, StencilOp, StencilState};

/// Side of the blocks pixels are processed in; a block's coverage is one `u64`.
const BLOCK: u32 = 8;
const BLOCK_PIXELS: usize = (BLOCK * BLOCK) as usize;
/// Row stride of a tile's storage.
const STRIDE: usize = TILE as usize;

/// Depth and stencil state of a draw, as its block function reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DepthStencilConfig {
    pub stencil: StencilState,
    /// Whether any stencil operation can change a value (else the stencil is only read).
    pub stencil_writes: bool,
    /// The stencil test is on and failing it changes nothing: a region where no pixel passes
    /// can be skipped whole.
    pub stencil_rejects: bool,
}

/// Tests and updates depth and stencil for the pixels of `mask` (bit `8·row + column` of the
/// block whose top-left pixel is at storage index `base`) at depths `z` (plus `offset`, the
/// move from the pixel centres to a sample, in the multisampled variants); returns those
/// that passed.
pub(crate) type DepthStencilFn =
    fn(&DepthStencilConfig, &mut [f32], &mut [u8], usize, &[f32; BLOCK_PIXELS], f32, u64) -> u64;

/// `$each!(op)` with the comparison operator of stencil function `$func` (the reference `op`
/// the stored value, both masked), `$never` and `$always` for the two that compare nothing:
/// the one table from a [`CompareFunc`] to the stencil loops' operators.
macro_rules! by_stencil_operator {
    ($func:expr, $each:ident, never: $never:expr, always: $always:expr) => {
        match $func {
            CompareFunc::Never => $never,
            CompareFunc::Less => $each!(<),
            CompareFunc::Equal => $each!(==),
            CompareFunc::LessEqual => $each!(<=),
            CompareFunc::Greater => $each!(>),
            CompareFunc::NotEqual => $each!(!=),
            CompareFunc::GreaterEqual => $each!(>=),
            CompareFunc::Always => $always,
        }
    };
}

/// The stencil test of eight stored values (bit `c` set: value `c` passes), with the
/// comparison resolved once for the row.
#[inline(always)]
pub(crate) fn stencil_row(st: &StencilState, values: &[u8]) -> u8 {
    let reference = st.reference & st.read_mask;
    let mask = st.read_mask;
    macro_rules! row {
        ($op:tt) => {{
            let mut bits = 0u8;
            for (c, v) in values.iter().enumerate() {
                bits |= u8::from(reference $op (v & mask)) << c;
            }
            bits
        }};
    }
    by_stencil_operator!(st.func, row, never: 0, always: 0xFF)
}

/// Sets `depth[i] = value` wherever `stencil[i]` passes the stencil test: the comparison
/// resolved once, then 64 values at a time a test of their stencil alone, and only where one
/// passes a branch-free select of their depths (a mirror covers a part of the screen, and the
/// depths are four times the bytes of the stencil).
pub(crate) fn clear_depth_where(st: &StencilState, depth: &mut [f32], stencil: &[u8], value: f32) {
    let reference = st.reference & st.read_mask;
    let mask = st.read_mask;
    macro_rules! each {
        ($op:tt) => {
            for (d, v) in depth.chunks_mut(64).zip(stencil.chunks(64)) {
                let any = v.iter().fold(0u8, |acc, v| acc | u8::from(reference $op (v & mask)));
                if any == 0 {
                    continue;
                }
                for (d, v) in d.iter_mut().zip(v) {
                    *d = if reference $op (v & mask) { value } else { *d };
                }
            }
        };
    }
    by_stencil_operator!(st.func, each, never: {}, always: depth.fill(value))
}

/// Whether any of `values` passes the stencil test (32 at a time, so it vectorizes).
pub(crate) fn any_stencil_passes(st: &StencilState, values: &[u8]) -> bool {
    let reference = st.reference & st.read_mask;
    let mask = st.read_mask;
    macro_rules! any {
        ($op:tt) => {
            values.chunks(32).any(|chunk| {
                chunk
                    .iter()
                    .fold(0u8, |acc, v| acc | u8::from(reference $op (v & mask)))
                    != 0
            })
        };
    }
    by_stencil_operator!(st.func, any, never: false, always: true)
}

/// Lane masks of four coverage bits, as floats (1 where the bit is set).
const LANES: [[f32; 4]; 16] = {
    let mut t = [[0.0f32; 4]; 16];
    let mut i = 0;
    while i < 16 {
        let mut k = 0;
        while k < 4 {
            if i & (1 << k) != 0 {
                t[i][k] = 1.0;
            }
            k += 1;
        }
        i += 1;
    }
    t
};

/// The depth test `F` (the index of a [`CompareFunc`]) on four lanes.
#[inline(always)]
fn depth_test4<const F: u8>(incoming: Vec4, stored: Vec4) -> BVec4A {
    match F {
        0 => BVec4A::FALSE,
        1 => incoming.cmplt(stored),
        2 => incoming.cmpeq(stored),
        3 => incoming.cmple(stored),
        4 => incoming.cmpgt(stored),
        5 => incoming.cmpne(stored),
        6 => incoming.cmpge(stored),
        _ => BVec4A::TRUE,
    }
}

/// The depth test `F` of one row of eight: stored depths `ds`, incoming `zs` (plus `offset`
/// when `OFFSET`), for the pixels of `row_bits`; writes the passing depths when `WRITE` and
/// returns their bits. Four lanes at a time, no branches: the row's coverage is a lane mask.
#[inline(always)]
fn depth_row<const F: u8, const WRITE: bool, const OFFSET: bool>(
    ds: &mut [f32],
    zs: &[f32],
    offset: f32,
    row_bits: u8,
) -> u8 {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        depth_row8::<F, WRITE, OFFSET>(ds, zs, offset, row_bits)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    depth_row4::<F, WRITE, OFFSET>(ds, zs, offset, row_bits)
}

/// [`depth_row`] in AVX's eight lanes: one load, test and select for the row. The same
/// predicates as [`depth_test4`]'s (SSE's `cmplt` is `LT_OS`, `cmpneq` `NEQ_UQ`, `cmpge` and
/// `cmpgt` the swapped `LE`/`LT`: false on NaN), so the same bits and depths.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[inline(always)]
fn depth_row8<const F: u8, const WRITE: bool, const OFFSET: bool>(
    ds: &mut [f32],
    zs: &[f32],
    offset: f32,
    row_bits: u8,
) -> u8 {
    use std::arch::x86_64::*;
    let (ds, zs) = (&mut ds[..8], &zs[..8]);
    // SAFETY: AVX2 is enabled at compile time; both slices hold eight f32 (checked above), so
    // the unaligned loads and the store stay inside them.
    unsafe {
        let mut zv = _mm256_loadu_ps(zs.as_ptr());
        if OFFSET {
            zv = _mm256_add_ps(zv, _mm256_set1_ps(offset));
        }
        let dv = _mm256_loadu_ps(ds.as_ptr());
        let test = match F {
            0 => _mm256_setzero_ps(),
            1 => _mm256_cmp_ps::<_CMP_LT_OS>(zv, dv),
            2 => _mm256_cmp_ps::<_CMP_EQ_OQ>(zv, dv),
            3 => _mm256_cmp_ps::<_CMP_LE_OS>(zv, dv),
            4 => _mm256_cmp_ps::<_CMP_GT_OS>(zv, dv),
            5 => _mm256_cmp_ps::<_CMP_NEQ_UQ>(zv, dv),
            6 => _mm256_cmp_ps::<_CMP_GE_OS>(zv, dv),
            _ => _mm256_castsi256_ps(_mm256_set1_epi32(-1)),
        };
        let lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let picked = _mm256_and_si256(_mm256_set1_epi32(i32::from(row_bits)), lane_bits);
        let covered = _mm256_castsi256_ps(_mm256_cmpeq_epi32(picked, lane_bits));
        let test = _mm256_and_ps(test, covered);
        if WRITE {
            _mm256_storeu_ps(ds.as_mut_ptr(), _mm256_blendv_ps(dv, zv, test));
        }
        _mm256_movemask_ps(test) as u8
    }
}

/// [`depth_row`] in two four-lane halves.
#[cfg_attr(all(target_arch = "x86_64", target_feature = "avx2"), allow(dead_code))]
#[inline(always)]
fn depth_row4<const F: u8, const WRITE: bool, const OFFSET: bool>(
    ds: &mut [f32],
    zs: &[f32],
    offset: f32,
    row_bits: u8,
) -> u8 {
    let mut bits = 0u8;
    for half in 0..2 {
        let mut zv = Vec4::from_slice(&zs[half * 4..half * 4 + 4]);
        if OFFSET {
            zv += Vec4::splat(offset);
        }
        let dv = Vec4::from_slice(&ds[half * 4..half * 4 + 4]);
        let covered = LANES[usize::from(row_bits >> (4 * half)) & 0xF];
        let test = depth_test4::<F>(zv, dv) & Vec4::from_array(covered).cmpgt(Vec4::ZERO);
        if WRITE {
            Vec4::select(test, zv, dv).write_to_slice(&mut ds[half * 4..half * 4 + 4]);
        }
        bits |= (test.bitmask() as u8) << (half * 4);
    }
    bits
}

/// `st.update(op, v)` of each of eight stored values `values[c]` whose bit `c` of `bits` is
/// set, the others kept: the operation resolved once for the row, then a branch-free select
/// per value, which vectorizes.
#[inline(always)]
fn update_row(st: &StencilState, op: StencilOp, values: &mut [u8], bits: u8) {
    // Keep leaves every value as it is, under any write mask.
    if bits == 0 || op == StencilOp::Keep {
        return;
    }
    // `$op` a constant, so that `apply`'s match folds away inside the loop.
    macro_rules! each {
        ($op:expr) => {
            for (c, v) in values.iter_mut().enumerate() {
                let updated = st.update($op, *v);
                *v = if bits >> c & 1 != 0 { updated } else { *v };
            }
        };
    }
    match op {
        StencilOp::Keep => {}
        StencilOp::Zero => each!(StencilOp::Zero),
        StencilOp::Replace => each!(StencilOp::Replace),
        StencilOp::IncrClamp => each!(StencilOp::IncrClamp),
        StencilOp::DecrClamp => each!(StencilOp::DecrClamp),
        StencilOp::Invert => each!(StencilOp::Invert),
        StencilOp::IncrWrap => each!(StencilOp::IncrWrap),
        StencilOp::DecrWrap => each!(StencilOp::DecrWrap),
    }
}

fn depth_stencil_block<const F: u8, const WRITE: bool, const STENCIL: bool, const OFFSET: bool>(
    cfg: &DepthStencilConfig,
    depth: &mut [f32],
    stencil: &mut [u8],
    base: usize,
    z: &[f32; BLOCK_PIXELS],
    offset: f32,
    mask: u64,
) -> u64 {
    let mut pass = 0u64;
    for r in 0..BLOCK as usize {
        let mut row_bits = (mask >> (r * 8)) as u8;
        if row_bits == 0 {
            continue;
        }
        let at = base + r * STRIDE;
        let zs = &z[r * 8..r * 8 + 8];
        if STENCIL {
            let st = &cfg.stencil;
            let ss = &mut stencil[at..at + 8];
            // The stencil test of the whole row first: most rows of a mirror pass fail it
            // entirely, and then nothing else is read.
            let passed = stencil_row(st, ss) & row_bits;
            if cfg.stencil_writes {
                update_row(st, st.fail, ss, row_bits & !passed);
            }
            row_bits = passed;
            if row_bits == 0 {
                continue;
            }
            // The depth test of the pixels that passed the stencil.
            let bits = depth_row::<F, WRITE, OFFSET>(&mut depth[at..at + 8], zs, offset, row_bits);
            if cfg.stencil_writes {
                update_row(st, st.pass, ss, bits);
                update_row(st, st.depth_fail, ss, row_bits & !bits);
            }
            pass |= u64::from(bits) << (r * 8);
        } else {
            let bits = depth_row::<F, WRITE, OFFSET>(&mut depth[at..at + 8], zs, offset, row_bits);
            pass |= u64::from(bits) << (r * 8);
        }
    }
    pass
}

/// `$pick!(F)` with the const-generic code `F` of compare function `$func` (the codes
/// `depth_test4` reads): the one table from a draw's [`CompareFunc`] to its specialised
/// functions.
macro_rules! by_compare_func {
    ($func:expr, $pick:ident) => {
        match $func {
            CompareFunc::Never => $pick!(0),
            CompareFunc::Less => $pick!(1),
            CompareFunc::Equal => $pick!(2),
            CompareFunc::LessEqual => $pick!(3),
            CompareFunc::Greater => $pick!(4),
            CompareFunc::NotEqual => $pick!(5),
            CompareFunc::GreaterEqual => $pick!(6),
            CompareFunc::Always => $pick!(7),
        }
    };
}

/// The specialised depth/stencil block function for a state; `offset`: the variant that
/// moves the depths to a sample (multisampling).
pub(crate) fn resolve_depth_stencil(
    func: CompareFunc,
    write: bool,
    stencil: bool,
    offset: bool,
) -> DepthStencilFn {
    macro_rules! pick {
        ($f:literal) => {
            match (write, stencil, offset) {
                (false, false, false) => depth_stencil_block::<$f, false, false, false>,
                (true, false, false) => depth_stencil_block::<$f, true, false, false>,
                (false, true, false) => depth_stencil_block::<$f, false, true, false>,
                (true, true, false) => depth_stencil_block::<$f, true, true, false>,
                (false, false, true) => depth_stencil_block::<$f, false, false, true>,
                (true, false, true) => depth_stencil_block::<$f, true, false, true>,
                (false, true, true) => depth_stencil_block::<$f, false, true, true>,
                (true, true, true) => depth_stencil_block::<$f, true, true, true>,
            }
        };
    }
    by_compare_func!(func, pick)
}

/// Tests and updates depth for the pixels of `mask` (bit 0 top-left, 1 top-right,
/// 2 bottom-left, 3 bottom-right) of the quad whose top-left pixel is at storage index `at`,
/// at depths `z` (plus `offset`, the move from the pixel centres to a sample, in the
/// `OFFSET` instances, which [`depth_quad_samples`] calls; the one-sample ones ignore it);
/// returns those that passed. [`DepthStencilFn`] for one quad of a draw without a stencil
/// test.
pub(crate) type DepthQuadFn = fn(&mut [f32], usize, [f32; 4], f32, u8) -> u8;

fn depth_quad<const F: u8, const WRITE: bool, const OFFSET: bool>(
    depth: &mut [f32],
    at: usize,
    z: [f32; 4],
    offset: f32,
    mask: u8,
) -> u8 {
    let at = [at, at + 1, at + STRIDE, at + STRIDE + 1];
    let stored = Vec4::from_array(at.map(|i| depth[i]));
    let mut zv = Vec4::from_array(z);
    // The same lane operations as `depth_row`.
    if OFFSET {
        zv += Vec4::splat(offset);
    }
    let covered = Vec4::from_array(LANES[usize::from(mask & 0xF)]).cmpgt(Vec4::ZERO);
    let test = depth_test4::<F>(zv, stored) & covered;
    if WRITE {
        let v = Vec4::select(test, zv, stored).to_array();
        for (i, v) in at.into_iter().zip(v) {
            depth[i] = v;
        }
    }
    test.bitmask() as u8
}

/// [`DepthQuadFn`] at every sample of a multisampled quad in one call: sample `s`'s depths
/// are plane `s` of `depth` (`plane` values each), tested at `z` moved by `offsets[s]` for the
/// lanes of `covers[s]`; each sample's passing lanes go to `pass[s]`, and their union is
/// returned. One call a quad, not one a sample (an indirect call each); the same operations.
pub(crate) type DepthSamplesFn =
    fn(&mut [f32], usize, usize, [f32; 4], &[f32], &[u8], &mut [u8; 8]) -> u8;

fn depth_quad_samples<const F: u8, const WRITE: bool>(
    depth: &mut [f32],
    plane: usize,
    at: usize,
    z: [f32; 4],
    offsets: &[f32],
    covers: &[u8],
    pass: &mut [u8; 8],
) -> u8 {
    let mut live = 0;
    for (((d, &offset), &cover), p) in depth
        .chunks_exact_mut(plane)
        .zip(offsets)
        .zip(covers)
        .zip(pass.iter_mut())
    {
        // A sample no lane covers keeps its depths (the test would pass none).
        *p = if cover == 0 {
            0
        } else {
            depth_quad::<F, WRITE, true>(d, at, z, offset, cover)
        };
        live |= *p;
    }
    live
}

/// The depth test of a small triangle's quads, specialised for a draw without a stencil test.
#[derive(Clone, Copy)]
pub(crate) enum SmallDepth {
    /// One sample a pixel: [`raster_small`].
    One(DepthQuadFn),
    /// Several: [`raster_small_msaa`].
    Samples(DepthSamplesFn),
}

/// The specialised small-triangle depth test of a draw without a stencil test: its
/// per-sample variant where the framebuffer is `multisampled`.
pub(crate) fn resolve_small_depth(
    func: CompareFunc,
    write: bool,
    multisampled: bool,
) -> SmallDepth {
    macro_rules! pick {
        ($f:literal) => {
            match (write, multisampled) {
                (false, false) => SmallDepth::One(depth_quad::<$f, false, false>),
                (true, false) => SmallDepth::One(depth_quad::<$f, true, false>),
                (false, true) => SmallDepth::Samples(depth_quad_samples::<$f, false>),
                (true, true) => SmallDepth::Samples(depth_quad_samples::<$f, true>),
            }
        };
    }
    by_compare_func!(func, pick)
}

/// Colour state of a draw, as its block function reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ColorConfig {
    pub blend: Blend,
    pub mask: BVec4A,
    /// No blending and every channel written: colours are simply stored.
    pub plain: bool,
}

/// Blends and writes the colours of the pixels of `mask` (block layout as above).
pub(crate) type ColorFn = fn(&ColorConfig, &mut [Vec4], usize, &[Vec4; BLOCK_PIXELS], u64);

fn color_block<const BLEND: bool, const MASKED: bool>(
    cfg: &ColorConfig,
    color: &mut [Vec4],
    base: usize,
    src: &[Vec4; BLOCK_PIXELS],
    mask: u64,
) {
    for r in 0..BLOCK as usize {
        let row_bits = (mask >> (r * 8)) as u8;
        if row_bits == 0 {
            continue;
        }
        let at = base + r * STRIDE;
        let dst = &mut color[at..at + 8];
        let s = &src[r * 8..r * 8 + 8];
        if !BLEND && !MASKED && row_bits == 0xFF {
            dst.copy_from_slice(s);
            continue;
        }
        for c in 0..8 {
            let mut v = if BLEND {
                cfg.blend.apply(s[c], dst[c])
            } else {
                s[c]
            };
            if MASKED {
                v = Vec4::select(cfg.mask, v, dst[c]);
            }
            // Branch-free: partial rows' coverage is too irregular to predict.
            dst[c] = Vec4::select(BVec4A::splat(row_bits & (1 << c) != 0), v, dst[c]);
        }
    }
}

/// The specialised colour block function for a state; `None` when no channel is written.
pub(crate) fn resolve_color(
    blend: Option<Blend>,
    mask: ColorMask,
) -> Option<(ColorFn, ColorConfig)> {
    if !mask.any() {
        return None;
    }
    let masked = mask != ColorMask::ALL;
    let f: ColorFn = match (blend.is_some(), masked) {
        (false, false) => color_block::<false, false>,
        (true, false) => color_block::<true, false>,
        (false, true) => color_block::<false, true>,
        (true, true) => color_block::<true, true>,
    };
    Some((
        f,
        ColorConfig {
            blend: blend.unwrap_or(Blend::ALPHA_OVER),
            mask: BVec4A::new(mask.r, mask.g, mask.b, mask.a),
            plain: blend.is_none() && !masked,
        },
    ))
}

/// Everything the tile loop needs about a draw besides its triangles.
pub(crate) struct Stages<S: Shader> {
    pub shader: S,
    pub depth_stencil: DepthStencilFn,
    pub ds_config: DepthStencilConfig,
    /// The depth test of one quad, for small triangles ([`raster_small`], or
    /// [`raster_small_msaa`] where the framebuffer is multisampled); `None` where they take
    /// the block path too (a stencil test).
    pub small_depth: Option<SmallDepth>,
    /// `None`: colour writes are off.
    pub color: Option<(ColorFn, ColorConfig)>,
}

/// Colours of a block's shaded pixels, kept across blocks; only the entries of the pixels
/// being written are ever read.
pub(crate) type BlockColors = [Vec4; BLOCK_PIXELS];

/// Rasterizes one triangle into one tile; `scratch` is reused across calls.
pub(crate) fn raster_triangle<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    tile: &mut TileTarget<'_>,
    scratch: &mut BlockColors,
) {
    let x0 = tri.x0.max(tile.x0);
    let x1 = tri.x1.min(tile.x1);
    let y0 = tri.y0.max(tile.y0);
    let y1 = tri.y1.min(tile.y1);
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    let pattern = tile.samples.grid_positions();
    if x1 - x0 <= SMALL
        && y1 - y0 <= SMALL
        && !tri.affine
        && !S::MAY_DISCARD
        && let Some(small_depth) = stages.small_depth
        && stages.color.as_ref().is_none_or(|(_, c)| c.plain)
    {
        match small_depth {
            SmallDepth::One(f) => raster_small(tri, stages, tile, (x0, y0, x1, y1), f),
            SmallDepth::Samples(f) => {
                raster_small_msaa(tri, stages, tile, (x0, y0, x1, y1), f, pattern)
            }
        }
        return;
    }
    // Blocks are aligned to the tile's 8-pixel grid (tiles are multiples of 8).
    let mut by = y0 & !(BLOCK - 1);
    while by < y1 {
        let rows = span_mask(by, y0, y1);
        let mut bx = x0 & !(BLOCK - 1);
        while bx < x1 {
            let cols = span_mask(bx, x0, x1);
            let bounds = block_mask(rows, cols);
            if pattern.len() == 1 {
                raster_block(tri, stages, tile, (bx, by), bounds, scratch);
            } else {
                raster_block_msaa(tri, stages, tile, (bx, by), bounds, scratch, pattern);
            }
            bx += BLOCK;
        }
        by += BLOCK;
    }
}

/// The widest and tallest a triangle's box (in a tile) may be for [`raster_small`]: 6x6
/// pixels, up to 4x4 quads where the box starts on an odd column or row.
const SMALL: u32 = 6;

/// [`raster_block`] for a triangle of a few pixels (a dense mesh's), quad by quad over its
/// box (`x0..x1`, `y0..y1`): a block's fixed costs (its coverage and depth plane of 64
/// pixels, its depth pass, the scan of its 16 quads) are paid for a pixel or two otherwise.
/// Taken only where the block path would test depth early and store the shaded colours as
/// they are, and not for affine triangles (whose blocks a shader may shade whole), so every
/// pixel comes out as the block path makes it: depths from the same plane and operations.
#[inline(always)]
fn raster_small<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    tile: &mut TileTarget<'_>,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    depth_quad: DepthQuadFn,
) {
    let (dzdx, dzdy) = depth_slopes(tri);
    let centres = quad_centres(tri);
    each_small_quad(tri, (x0, y0, x1, y1), |qx, qy, e, in_box| {
        let mask = inside4(e, &centres) & in_box;
        if mask == 0 {
            return;
        }
        let z = small_depths(tri, (qx, qy), dzdx, dzdy);
        let at = ((qy - tile.y0) as usize) * STRIDE + (qx - tile.x0) as usize;
        let live = depth_quad(tile.depth, at, z, 0.0, mask);
        if live != 0 && stages.color.is_some() {
            let (out, _) = shade_quad(tri, stages, (qx, qy), live, z, None);
            for (i, off) in [0, 1, STRIDE, STRIDE + 1].into_iter().enumerate() {
                let dst = &mut tile.color[at + off];
                *dst = Vec4::select(BVec4A::splat(live & (1 << i) != 0), out[i], *dst);
            }
        }
    });
}

/// The edge functions' offsets from a quad's top-left pixel centre to its four centres, per
/// edge, lanes innermost (lane `i` is pixel `(i % 2, i / 2)`), so that each edge's four lanes
/// are one vector.
#[inline(always)]
fn quad_centres(tri: &Triangle<impl Varyings>) -> [[i64; 4]; 3] {
    let (a, b) = (tri.a, tri.b);
    let mut centres = [[0i64; 4]; 3];
    for (k, lanes) in centres.iter_mut().enumerate() {
        *lanes = [0, a[k], b[k], a[k] + b[k]];
    }
    centres
}

/// Calls `f(qx, qy, e, in_box)` for each quad of a small triangle's box (`x0..x1`,
/// `y0..y1`), row by row: `e`, the edge functions at the quad's top-left pixel centre
/// (stepped from quad to quad, not evaluated anew), and `in_box`, the quad's pixels inside
/// the box.
#[inline(always)]
fn each_small_quad<V: Varyings>(
    tri: &Triangle<V>,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    mut f: impl FnMut(u32, u32, &[i64; 3], u8),
) {
    let (a, b) = (tri.a, tri.b);
    let mut qy = y0 & !1;
    let mut row = [0i64; 3];
    for (k, r) in row.iter_mut().enumerate() {
        *r = edge_at(tri, k, x0 & !1, qy);
    }
    while qy < y1 {
        // The quad's pixels inside the box: its rows here, its columns below.
        let rows = (u8::from(qy >= y0) * 0b0011) | (u8::from(qy + 1 < y1) * 0b1100);
        let mut e = row;
        let mut qx = x0 & !1;
        while qx < x1 {
            let cols = (u8::from(qx >= x0) * 0b0101) | (u8::from(qx + 1 < x1) * 0b1010);
            f(qx, qy, &e, rows & cols);
            for k in 0..3 {
                e[k] += 2 * a[k];
            }
            qx += 2;
        }
        for k in 0..3 {
            row[k] += 2 * b[k];
        }
        qy += 2;
    }
}

/// The most quads a small triangle's box holds: 4x4 (6 pixels starting on an odd column).
const SMALL_QUADS: usize = ((SMALL as usize + 2) / 2) * ((SMALL as usize + 2) / 2);

/// A quad of a small triangle between the multisampled depth pass and the colour pass.
#[derive(Clone, Copy, Default)]
struct SmallQuad {
    qx: u32,
    qy: u32,
    z: [f32; 4],
    /// Per sample, the lanes covered.
    cover: [u8; 8],
    /// Per sample, the lanes that passed the depth test.
    pass: [u8; 8],
    /// The lanes whose centre is covered.
    centre: u8,
    /// The lanes that any sample of passed (to shade).
    live: u8,
}

/// [`raster_small`] for a multisampled tile: what [`raster_block_msaa`] makes of the
/// triangle, quad by quad: coverage and depth at each of the `pattern`'s samples, the
/// shader once per pixel that any sample of keeps (centroid sampling decided per 8x8
/// block, as there), its colour to each sample that passed, the blocks' uniform masks
/// kept as there. Every depth and colour bit equals the block path's.
#[inline(never)]
fn raster_small_msaa<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    tile: &mut TileTarget<'_>,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    depth_samples: DepthSamplesFn,
    pattern: &[(i8, i8)],
) {
    let n = pattern.len();
    let (dzdx, dzdy) = depth_slopes(tri);
    let sixteenth = 1.0 / samples::GRID as f32;
    // Each lane's offsets from the quad's top-left centre to each of its samples (the sample
    // offsets move the edge functions exactly, as in `coverage_at`), and
    // `raster_block_msaa`'s move of the centre depth to each sample.
    let (a, b) = (tri.a, tri.b);
    let centres = quad_centres(tri);
    let mut at_sample = [[[0i64; 4]; 3]; 8];
    let mut z_offset = [0f32; 8];
    for ((&(ox, oy), moved), dz) in pattern.iter().zip(&mut at_sample).zip(&mut z_offset) {
        for ((lanes, centre), k) in moved.iter_mut().zip(&centres).zip(0..3) {
            let by = (a[k] >> 4) * i64::from(ox) + (b[k] >> 4) * i64::from(oy);
            *lanes = centre.map(|c| c + by);
        }
        *dz = dzdx * (f32::from(ox) * sixteenth) + dzdy * (f32::from(oy) * sixteenth);
    }
    let plane = TILE as usize * TILE as usize;
    let mut quads = [SmallQuad::default(); SMALL_QUADS];
    let mut count = 0;
    // Whether an 8x8 block (of the at most 2x2 the box touches) shades any pixel away from
    // its centre: then `raster_block_msaa` gives every quad of it its lanes' own points.
    let mut off_centre = [false; 4];
    let block_of = |qx: u32, qy: u32| ((qx - (x0 & !7)) / 8 + 2 * ((qy - (y0 & !7)) / 8)) as usize;

    each_small_quad(tri, (x0, y0, x1, y1), |qx, qy, e, in_box| {
        // Filled in place: the next free slot, kept only if a sample passes.
        let q = &mut quads[count];
        *q = SmallQuad {
            qx,
            qy,
            ..SmallQuad::default()
        };
        let (mut any, mut all) = (0u8, 0xFu8);
        for (cover, at) in q.cover.iter_mut().zip(&at_sample).take(n) {
            *cover = inside4(e, at) & in_box;
            any |= *cover;
            all &= *cover;
        }
        if any == 0 {
            return;
        }
        // As in `raster_block_msaa`: a pixel whose samples are all covered has its centre
        // covered; the others' centres are tested.
        q.centre = all | (inside4(e, &centres) & any);
        q.z = small_depths(tri, (qx, qy), dzdx, dzdy);
        let at = ((qy - tile.y0) as usize) * STRIDE + (qx - tile.x0) as usize;
        q.live = depth_samples(
            tile.depth,
            plane,
            at,
            q.z,
            &z_offset[..n],
            &q.cover[..n],
            &mut q.pass,
        );
        if q.live != 0 {
            off_centre[block_of(qx, qy)] |= q.live & !q.centre != 0;
            count += 1;
        }
    });
    if stages.color.is_none() {
        return;
    }

    for q in &quads[..count] {
        let (qx, qy) = (q.qx, q.qy);
        let mut centroid = None;
        if off_centre[block_of(qx, qy)] {
            let mut ox = Vec4::new(0.0, 1.0, 0.0, 1.0).to_array();
            let mut oy = Vec4::new(0.0, 0.0, 1.0, 1.0).to_array();
            for i in 0..4 {
                if (q.live & !q.centre) >> i & 1 == 0 {
                    continue;
                }
                if let Some(s) = (0..n).find(|&s| q.cover[s] >> i & 1 != 0) {
                    ox[i] += f32::from(pattern[s].0) * sixteenth;
                    oy[i] += f32::from(pattern[s].1) * sixteenth;
                }
            }
            centroid = Some((Vec4::from_array(ox), Vec4::from_array(oy)));
        }
        let (out, _) = shade_quad(tri, stages, (qx, qy), q.live, q.z, centroid);
        let all = q.pass[..n].iter().fold(q.live, |m, &p| m & p);
        let (rx, ry) = (qx - tile.x0, qy - tile.y0);
        let block = (ry / BLOCK * (TILE / BLOCK) + rx / BLOCK) as usize;
        let at = ry as usize * STRIDE + rx as usize;
        for (i, off) in [0, 1, STRIDE, STRIDE + 1].into_iter().enumerate() {
            if q.live >> i & 1 == 0 {
                continue;
            }
            let bit =
                1u64 << ((ry % BLOCK + (i as u32 >> 1)) * BLOCK + rx % BLOCK + (i as u32 & 1));
            if all >> i & 1 != 0 {
                // Written on every sample (a plain store): once, in plane 0, and uniform.
                tile.color[at + off] = out[i];
                tile.uniform[block] |= bit;
                continue;
            }
            if tile.uniform[block] & bit != 0 {
                // Written on some samples only: the pixel's colour goes to every plane first.
                let c = tile.color[at + off];
                for s in 1..n {
                    tile.color[s * plane + at + off] = c;
                }
                tile.uniform[block] &= !bit;
            }
            for s in 0..n {
                if q.pass[s] >> i & 1 != 0 {
                    tile.color[s * plane + at + off] = out[i];
                }
            }
        }
    }
}

/// The lanes (bit `i`) at which the edge functions `e[k] + d[k][i]` are all non-negative:
/// inside the triangle. The sign bit of their OR, four lanes at once.
#[inline(always)]
fn inside4(e: &[i64; 3], d: &[[i64; 4]; 3]) -> u8 {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: AVX2 is enabled at compile time; the loads read the four i64 of each lane
    // array (32 bytes each, unaligned loads).
    unsafe {
        use std::arch::x86_64::*;
        let edge = |k: usize| {
            let lanes = _mm256_loadu_si256(d[k].as_ptr().cast::<__m256i>());
            _mm256_add_epi64(_mm256_set1_epi64x(e[k]), lanes)
        };
        let v = _mm256_or_si256(_mm256_or_si256(edge(0), edge(1)), edge(2));
        !(_mm256_movemask_pd(_mm256_castsi256_pd(v)) as u8) & 0xF
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        let mut bits = 0u8;
        for (i, ((d0, d1), d2)) in d[0].iter().zip(&d[1]).zip(&d[2]).enumerate() {
            let v = (e[0] + d0) | (e[1] + d1) | (e[2] + d2);
            bits |= u8::from(v >= 0) << i;
        }
        bits
    }
}

/// The depths of the quad at `(qx, qy)` exactly as [`depth_plane`] gives them for the block
/// holding it: from the block's top-left centre, a row step, then a column step.
#[inline(always)]
fn small_depths(
    tri: &Triangle<impl Varyings>,
    (qx, qy): (u32, u32),
    dzdx: f32,
    dzdy: f32,
) -> [f32; 4] {
    let (bx, by) = (qx & !(BLOCK - 1), qy & !(BLOCK - 1));
    let dx0 = bx as f32 + 0.5 - tri.origin[0];
    let dy0 = by as f32 + 0.5 - tri.origin[1];
    let z00 = tri.z[0]
        + (tri.l1[0] * dx0 + tri.l1[1] * dy0) * tri.z[1]
        + (tri.l2[0] * dx0 + tri.l2[1] * dy0) * tri.z[2];
    let (r, c) = ((qy - by) as f32, (qx - bx) as f32);
    let (top, bottom) = (z00 + dzdy * r, z00 + dzdy * (r + 1.0));
    [
        top + dzdx * c,
        top + dzdx * (c + 1.0),
        bottom + dzdx * c,
        bottom + dzdx * (c + 1.0),
    ]
}

/// The depth plane's steps per pixel across and down.
#[inline(always)]
fn depth_slopes(tri: &Triangle<impl Varyings>) -> (f32, f32) {
    (
        tri.l1[0] * tri.z[1] + tri.l2[0] * tri.z[2],
        tri.l1[1] * tri.z[1] + tri.l2[1] * tri.z[2],
    )
}

/// Bits of the 8 positions from `start` that lie in `lo..hi`.
#[inline(always)]
fn span_mask(start: u32, lo: u32, hi: u32) -> u8 {
    let first = lo.saturating_sub(start).min(8);
    let end = hi.saturating_sub(start).min(8);
    let upto = |n: u32| if n >= 8 { 0xFFu8 } else { (1u8 << n) - 1 };
    upto(end) & !upto(first)
}

/// Row bit `r` spread to the whole byte `r`: `ROW_BYTES[rows]` has byte `r` all ones where
/// bit `r` of `rows` is set.
const ROW_BYTES: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut i = 0;
    while i < 256 {
        let mut r = 0;
        while r < 8 {
            if i & (1 << r) != 0 {
                t[i] |= 0xFF << (8 * r);
            }
            r += 1;
        }
        i += 1;
    }
    t
};

/// Spreads 8 row bits and 8 column bits into a block mask (bit `8·row + column`).
#[inline(always)]
fn block_mask(rows: u8, cols: u8) -> u64 {
    ROW_BYTES[rows as usize] & (u64::from(cols) * 0x0101_0101_0101_0101)
}

#[inline(always)]
fn edge_at(tri: &Triangle<impl Varyings>, k: usize, x: u32, y: u32) -> i64 {
    tri.a[k] * i64::from(x) + tri.b[k] * i64::from(y) + tri.c[k]
}

/// A triangle's depth over a block: its screen-space linear plane at each pixel centre, and
/// the plane's slopes per pixel.
struct DepthPlane {
    z: [f32; BLOCK_PIXELS],
    dzdx: f32,
    dzdy: f32,
}

#[inline(always)]
fn depth_plane(tri: &Triangle<impl Varyings>, bx: u32, by: u32) -> DepthPlane {
    let dx0 = bx as f32 + 0.5 - tri.origin[0];
    let dy0 = by as f32 + 0.5 - tri.origin[1];
    let (dzdx, dzdy) = depth_slopes(tri);
    let z00 = tri.z[0]
        + (tri.l1[0] * dx0 + tri.l1[1] * dy0) * tri.z[1]
        + (tri.l2[0] * dx0 + tri.l2[1] * dy0) * tri.z[2];
    // Row by row, eight lanes at a time (array `from_fn` closures do not always inline).
    const COLUMNS: [f32; 8] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    let mut z = [0.0f32; BLOCK_PIXELS];
    for (r, row) in z.chunks_exact_mut(8).enumerate() {
        let zr = z00 + dzdy * r as f32;
        for (zc, c) in row.iter_mut().zip(COLUMNS) {
            *zc = zr + dzdx * c;
        }
    }
    DepthPlane { z, dzdx, dzdy }
}

/// The block at `(bx, by)` of an affine triangle for [`Shader::fragment_block`]: its varyings
/// at the top-left pixel centre and their steps per pixel, the pixels of `mask`, depths `z`.
#[inline(always)]
fn affine_block<'a, V: Varyings>(
    tri: &Triangle<V>,
    (bx, by): (u32, u32),
    mask: u64,
    z: &'a [f32; BLOCK_PIXELS],
) -> Block<'a, V> {
    let dx0 = bx as f32 + 0.5 - tri.origin[0];
    let dy0 = by as f32 + 0.5 - tri.origin[1];
    let l1 = tri.l1[0] * dx0 + tri.l1[1] * dy0;
    let l2 = tri.l2[0] * dx0 + tri.l2[1] * dy0;
    let zero = V::zero();
    Block {
        origin: tri.v0.combine(tri.d1, l1, tri.d2, l2),
        ddx: zero.combine(tri.d1, tri.l1[0], tri.d2, tri.l2[0]),
        ddy: zero.combine(tri.d1, tri.l1[1], tri.d2, tri.l2[1]),
        mask,
        x: bx,
        y: by,
        depth: z,
        front_facing: tri.front_facing,
    }
}

#[inline(always)]
fn raster_block<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    tile: &mut TileTarget<'_>,
    (bx, by): (u32, u32),
    bounds: u64,
    scratch: &mut [Vec4; BLOCK_PIXELS],
) {
    // An edge function is linear, so its extremes over the block's pixel centres are at
    // corners picked by the signs of a and b.
    let span = i64::from(BLOCK - 1);
    let mut full = true;
    let mut e0 = [0i64; 3];
    for (k, e0) in e0.iter_mut().enumerate() {
        let e = edge_at(tri, k, bx, by);
        let (a, b) = (tri.a[k] * span, tri.b[k] * span);
        if e + a.max(0) + b.max(0) < 0 {
            return;
        }
        full &= e + a.min(0) + b.min(0) >= 0;
        *e0 = e;
    }
    let mut mask = bounds;
    if !full {
        // Rows outside the triangle's bounds are masked off anyway: a small triangle (a
        // dense mesh's are a pixel or two) skips most of the block.
        let rows = std::array::from_fn(|r| (bounds >> (8 * r)) as u8 != 0);
        mask &= block_coverage(e0, &column_steps(tri), tri, rows);
    }
    if mask == 0 {
        return;
    }

    let z = depth_plane(tri, bx, by).z;

    let base = ((by - tile.y0) as usize) * STRIDE + (bx - tile.x0) as usize;
    let early = !S::MAY_DISCARD;
    let mut live = mask;
    if early {
        live = (stages.depth_stencil)(
            &stages.ds_config,
            tile.depth,
            tile.stencil,
            base,
            &z,
            0.0,
            live,
        );
        if live == 0 || stages.color.is_none() {
            return;
        }
    }

    let colors = &mut *scratch;
    let mut kept = 0u64;
    // A shader that cannot discard, drawn without blending or masks: its quads are stored
    // as shaded, with no block of colours to assemble and copy.
    let direct = early && stages.color.as_ref().is_some_and(|(_, c)| c.plain);

    // An affine triangle's varyings are linear in screen space: a shader may take the whole
    // block at once from its corner value and per-pixel steps.
    if early && tri.affine {
        let block = affine_block(tri, (bx, by), live, &z);
        if stages.shader.fragment_block(&block, colors) {
            if let Some((f, cfg)) = &stages.color {
                f(cfg, tile.color, base, colors, live);
            }
            return;
        }
    }

    for qy in 0..4u32 {
        for qx in 0..4u32 {
            let p0 = (2 * qy * 8 + 2 * qx) as u64;
            let qmask = ((live >> p0) & 3 | ((live >> (p0 + 8)) & 3) << 2) as u8;
            if qmask == 0 {
                continue;
            }
            let q = shade_quad(
                tri,
                stages,
                (bx + 2 * qx, by + 2 * qy),
                qmask,
                quad_depths(&z, p0 as usize),
                None,
            );
            let (out, k) = q;
            let p0 = p0 as usize;
            if direct {
                // Straight into the tile, each pixel kept or not without a branch.
                let at = base + 2 * qy as usize * STRIDE + 2 * qx as usize;
                for (i, off) in [0, 1, STRIDE, STRIDE + 1].into_iter().enumerate() {
                    let dst = &mut tile.color[at + off];
                    *dst = Vec4::select(BVec4A::splat(qmask & (1 << i) != 0), out[i], *dst);
                }
                continue;
            }
            colors[p0] = out[0];
            colors[p0 + 1] = out[1];
            colors[p0 + 8] = out[2];
            colors[p0 + 9] = out[3];
            if S::MAY_DISCARD {
                kept |= (u64::from(k & 3) | u64::from(k >> 2) << 8) << p0;
            }
        }
    }
    // A shader that cannot discard keeps every pixel it was given.
    if S::MAY_DISCARD {
        live &= kept;
    }
    if !early {
        live = (stages.depth_stencil)(
            &stages.ds_config,
            tile.depth,
            tile.stencil,
            base,
            &z,
            0.0,
            live,
        );
    }
    if live != 0
        && !direct
        && let Some((f, cfg)) = &stages.color
    {
        f(cfg, tile.color, base, colors, live);
    }
}

/// The coverage of the block's 64 pixel positions offset by `(ox, oy)` sixteenths of a
/// pixel from their centres (bit `8·row + column`), in the rows of `rows` (the others 0).
/// The edge functions are integers on the 1/256-pixel grid and `a`, `b` are multiples of
/// 256, so the offset moves them exactly.
/// `steps[k][c]` is `a[k]·c`: a row's eight columns are independent sums, which vectorize.
#[inline(always)]
fn coverage_at(
    tri: &Triangle<impl Varyings>,
    e0: &[i64; 3],
    steps: &[[[i64; 4]; 3]; 2],
    ox: i64,
    oy: i64,
    rows: [bool; 8],
) -> u64 {
    let start = [0, 1, 2].map(|k| e0[k] + (tri.a[k] >> 4) * ox + (tri.b[k] >> 4) * oy);
    block_coverage(start, steps, tri, rows)
}

/// Each edge's step from column 0 to column `c` of a block, `a·c`, in two halves of four
/// columns (`[h][k][c]` is edge `k` at column `4h + c`), as [`inside4`] takes lanes.
#[inline(always)]
fn column_steps(tri: &Triangle<impl Varyings>) -> [[[i64; 4]; 3]; 2] {
    std::array::from_fn(|h| {
        [0, 1, 2].map(|k| std::array::from_fn(|c| tri.a[k] * (4 * h + c) as i64))
    })
}

/// The coverage bits of a block whose edge functions are `start` at its top-left point (a
/// pixel centre, or a sample) and move by `steps` to a column ([`column_steps`]) and
/// `tri.b[k]` a row, for the rows of `rows` (the others 0): each row two [`inside4`] of four
/// columns. Exact integers, so the same bits in any order.
#[inline(always)]
fn block_coverage(
    start: [i64; 3],
    steps: &[[[i64; 4]; 3]; 2],
    tri: &Triangle<impl Varyings>,
    rows: [bool; 8],
) -> u64 {
    let mut cover = 0u64;
    for (r, &on) in rows.iter().enumerate() {
        if !on {
            continue;
        }
        let row = [0, 1, 2].map(|k| start[k] + tri.b[k] * r as i64);
        let bits = inside4(&row, &steps[0]) | inside4(&row, &steps[1]) << 4;
        cover |= u64::from(bits) << (r * 8);
    }
    cover
}

/// [`raster_block`] for a multisampled tile: coverage, depth and stencil at each of the
/// `pattern`'s samples (plane `s` of the tile holds sample `s`), the fragment shader once per
/// pixel that any sample of keeps (at the centre, or at a covered sample when the centre is
/// outside the triangle: centroid sampling), and its colour written to each sample that
/// passed.
#[inline(never)]
fn raster_block_msaa<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    tile: &mut TileTarget<'_>,
    (bx, by): (u32, u32),
    bounds: u64,
    scratch: &mut [Vec4; BLOCK_PIXELS],
    pattern: &[(i8, i8)],
) {
    // Samples lie within half a pixel of the centres: the block is rejected (accepted) when
    // every edge is negative (non-negative) over the centres' extremes widened by that.
    let span = i64::from(BLOCK - 1);
    let mut full = true;
    let mut e0 = [0i64; 3];
    for (k, e0) in e0.iter_mut().enumerate() {
        let e = edge_at(tri, k, bx, by);
        let (a, b) = (tri.a[k] * span, tri.b[k] * span);
        let half = (tri.a[k].abs() + tri.b[k].abs()) / 2;
        if e + a.max(0) + b.max(0) + half < 0 {
            return;
        }
        full &= e + a.min(0) + b.min(0) - half >= 0;
        *e0 = e;
    }
    let n = pattern.len();
    let mut cover = [bounds; 8];
    // Pixels whose samples are all covered have their centre covered too (each standard
    // pattern surrounds the centre, and a triangle is convex); the others' centres are
    // tested, for centroid sampling.
    let (any, centre);
    if full {
        (any, centre) = (bounds, bounds);
    } else {
        let steps = column_steps(tri);
        // As in `raster_block`: rows outside the bounds are masked off anyway.
        let rows = std::array::from_fn(|r| (bounds >> (8 * r)) as u8 != 0);
        for (c, &(ox, oy)) in cover.iter_mut().zip(pattern) {
            *c &= coverage_at(tri, &e0, &steps, i64::from(ox), i64::from(oy), rows);
        }
        let all;
        (any, all) = cover[..n]
            .iter()
            .fold((0, u64::MAX), |(o, a), &c| (o | c, a & c));
        let partial = any & !all;
        centre = if partial == 0 {
            all
        } else {
            all | (block_coverage(e0, &steps, tri, rows) & partial)
        };
    }
    if any == 0 {
        return;
    }

    // Depth: the plane at each pixel centre.
    let DepthPlane { z, dzdx, dzdy } = depth_plane(tri, bx, by);
    let sixteenth = 1.0 / samples::GRID as f32;
    // Each sample's depth is the centre's moved along the plane to the sample.
    let z_offset = |s: usize| {
        let (ox, oy) = pattern[s];
        dzdx * (f32::from(ox) * sixteenth) + dzdy * (f32::from(oy) * sixteenth)
    };

    let base = ((by - tile.y0) as usize) * STRIDE + (bx - tile.x0) as usize;
    let plane = TILE as usize * TILE as usize;
    let early = !S::MAY_DISCARD;
    let mut pass = [0u64; 8];
    let mut live = any;
    if early {
        live = 0;
        for s in 0..n {
            let (d, st) = (
                &mut tile.depth[s * plane..(s + 1) * plane],
                &mut tile.stencil[s * plane..(s + 1) * plane],
            );
            let off = z_offset(s);
            pass[s] = (stages.depth_stencil)(&stages.ds_config, d, st, base, &z, off, cover[s]);
            live |= pass[s];
        }
        if live == 0 || stages.color.is_none() {
            return;
        }
    }

    let colors = &mut *scratch;
    let mut kept = live;
    // Where every pixel to shade has its centre covered, an affine triangle's block may be
    // shaded at once, as in the one-sample path.
    let centred = live & !centre == 0;
    let mut shaded = false;
    if early && tri.affine && centred {
        let block = affine_block(tri, (bx, by), live, &z);
        shaded = stages.shader.fragment_block(&block, colors);
    }
    if !shaded {
        kept = 0;
        for qy in 0..4u32 {
            for qx in 0..4u32 {
                let p0 = (2 * qy * 8 + 2 * qx) as usize;
                let lanes = [p0, p0 + 1, p0 + 8, p0 + 9];
                let qmask = ((live >> p0) & 3 | ((live >> (p0 + 8)) & 3) << 2) as u8;
                if qmask == 0 {
                    continue;
                }
                // A lane whose centre is outside is shaded at its first covered sample.
                let mut centroid = None;
                if !centred {
                    let mut ox = Vec4::new(0.0, 1.0, 0.0, 1.0).to_array();
                    let mut oy = Vec4::new(0.0, 0.0, 1.0, 1.0).to_array();
                    for (i, &p) in lanes.iter().enumerate() {
                        if (live & !centre) >> p & 1 == 0 {
                            continue;
                        }
                        if let Some(s) = (0..n).find(|&s| cover[s] >> p & 1 != 0) {
                            ox[i] += f32::from(pattern[s].0) * sixteenth;
                            oy[i] += f32::from(pattern[s].1) * sixteenth;
                        }
                    }
                    centroid = Some((Vec4::from_array(ox), Vec4::from_array(oy)));
                }
                let (out, k) = shade_quad(
                    tri,
                    stages,
                    (bx + 2 * qx, by + 2 * qy),
                    qmask,
                    quad_depths(&z, p0),
                    centroid,
                );
                for (i, &p) in lanes.iter().enumerate() {
                    colors[p] = out[i];
                    kept |= u64::from(k >> i & 1) << p;
                }
            }
        }
    }
    if !early {
        for s in 0..n {
            let (d, st) = (
                &mut tile.depth[s * plane..(s + 1) * plane],
                &mut tile.stencil[s * plane..(s + 1) * plane],
            );
            let m = cover[s] & kept;
            let off = z_offset(s);
            pass[s] = (stages.depth_stencil)(&stages.ds_config, d, st, base, &z, off, m);
        }
    }
    if let Some((f, cfg)) = &stages.color {
        let (all, some) = pass[..n]
            .iter()
            .fold((u64::MAX, 0), |(a, o), &p| (a & p, o | p));
        let (all, some) = (all & kept, some & kept);
        let block = ((by - tile.y0) / BLOCK * (TILE / BLOCK) + (bx - tile.x0) / BLOCK) as usize;
        // A uniform pixel written on some samples only holds several colours from now on:
        // its colour goes to every plane first.
        let expand = tile.uniform[block] & some & !all;
        if expand != 0 {
            let mut bits = expand;
            while bits != 0 {
                let p = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let at = base + (p / 8) * STRIDE + p % 8;
                let c = tile.color[at];
                for s in 1..n {
                    tile.color[s * plane + at] = c;
                }
            }
            tile.uniform[block] &= !expand;
        }
        // Written on every sample: once, in plane 0, where the pixel is uniform or becomes
        // so (a plain store gives every sample the same colour).
        let whole = if cfg.plain {
            all
        } else {
            all & tile.uniform[block]
        };
        if whole != 0 {
            f(cfg, &mut tile.color[..plane], base, colors, whole);
            tile.uniform[block] |= whole;
        }
        for (s, &p) in pass[..n].iter().enumerate() {
            let m = p & kept & !whole;
            if m != 0 {
                f(
                    cfg,
                    &mut tile.color[s * plane..(s + 1) * plane],
                    base,
                    colors,
                    m,
                );
            }
        }
    }
}

/// The depths of the quad whose top-left pixel is bit `p0` of a block's.
#[inline(always)]
fn quad_depths(z: &[f32; BLOCK_PIXELS], p0: usize) -> [f32; 4] {
    [z[p0], z[p0 + 1], z[p0 + 8], z[p0 + 9]]
}

/// Interpolates the varyings of one quad (helpers included) and runs the fragment stage.
#[inline(always)]
fn shade_quad<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<S>,
    (qx, qy): (u32, u32),
    mask: u8,
    depth: [f32; 4],
    centroid: Option<(Vec4, Vec4)>,
) -> ([Vec4; 4], u8) {
    // Screen-space barycentrics at the four pixel centres, relative to vertex 0.
    let dx = qx as f32 + 0.5 - tri.origin[0];
    let dy = qy as f32 + 0.5 - tri.origin[1];
    let l1_00 = tri.l1[0] * dx + tri.l1[1] * dy;
    let l2_00 = tri.l2[0] * dx + tri.l2[1] * dy;
    let (l1, l2) = match centroid {
        None => (
            Vec4::splat(l1_00) + Vec4::new(0.0, tri.l1[0], tri.l1[1], tri.l1[0] + tri.l1[1]),
            Vec4::splat(l2_00) + Vec4::new(0.0, tri.l2[0], tri.l2[1], tri.l2[0] + tri.l2[1]),
        ),
        // Each lane at its own point: the centre, or a covered sample where the centre is
        // outside the triangle (the offsets in pixels from the quad's top-left centre).
        Some((ox, oy)) => (
            Vec4::splat(l1_00) + ox * tri.l1[0] + oy * tri.l1[1],
            Vec4::splat(l2_00) + ox * tri.l2[0] + oy * tri.l2[1],
        ),
    };
    let (b1, b2) = if tri.affine {
        (l1, l2)
    } else {
        // Perspective-correct barycentrics: the weights λ_i / w_i, renormalized.
        let q1 = l1 * tri.inv_w[1];
        let q2 = l2 * tri.inv_w[2];
        let q0 = (Vec4::ONE - l1 - l2) * tri.inv_w[0];
        let inv = Vec4::ONE / (q0 + q1 + q2);
        (q1 * inv, q2 * inv)
    };
    let quad = Quad {
        mask,
        x: qx,
        y: qy,
        depth,
        front_facing: tri.front_facing,
        weights: QuadWeights {
            base: tri.v0,
            d1: tri.d1,
            d2: tri.d2,
            w1: b1,
            w2: b2,
        },
    };
    let mut out = [Vec4::ZERO; 4];
    let kept = stages.shader.fragment_quad(&quad, &mut out) & mask;
    (out, kept)
}
