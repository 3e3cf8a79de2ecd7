//! Per-tile rasterization: 8x8 blocks classified against the edges, then 2x2 quads,
//! perspective-correct interpolation, early or late depth/stencil tests, shading, blending.
//!
//! The depth/stencil and colour stages are resolved once per draw into specialised quad
//! functions (see [`resolve_depth_stencil`] and [`resolve_color`]), so the per-pixel loop does
//! not branch on state.

use glam::{BVec4A, Vec4};

use crate::framebuffer::{TILE, TileTarget};
use crate::setup::Triangle;
use crate::shader::{Quad, Shader, Varyings};
use crate::state::{Blend, ColorMask, CompareFunc, StencilState};

/// Offsets of the four pixels of a quad within a tile's row-major storage.
const QUAD_OFFSETS: [usize; 4] = [0, 1, TILE as usize, TILE as usize + 1];
/// Side of the blocks classified as a whole before quads are visited.
const BLOCK: u32 = 8;

/// Depth and stencil state of a draw, as its quad function reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DepthStencilConfig {
    pub stencil: StencilState,
}

/// Tests and updates depth and stencil for the pixels of `mask`; returns those that passed.
pub(crate) type DepthStencilFn =
    fn(&DepthStencilConfig, &mut [f32], &mut [u8], usize, &[f32; 4], u8) -> u8;

#[inline(always)]
fn depth_test<const F: u8>(incoming: f32, stored: f32) -> bool {
    match F {
        0 => false,
        1 => incoming < stored,
        2 => incoming == stored,
        3 => incoming <= stored,
        4 => incoming > stored,
        5 => incoming != stored,
        6 => incoming >= stored,
        _ => true,
    }
}

fn depth_stencil_quad<const F: u8, const WRITE: bool, const STENCIL: bool>(
    cfg: &DepthStencilConfig,
    depth: &mut [f32],
    stencil: &mut [u8],
    base: usize,
    z: &[f32; 4],
    mask: u8,
) -> u8 {
    let mut pass = 0;
    for (i, off) in QUAD_OFFSETS.iter().enumerate() {
        if mask & (1 << i) == 0 {
            continue;
        }
        let idx = base + off;
        if STENCIL {
            let st = &cfg.stencil;
            let s = stencil[idx];
            if !st.test(s) {
                stencil[idx] = st.update(st.fail, s);
                continue;
            }
            if !depth_test::<F>(z[i], depth[idx]) {
                stencil[idx] = st.update(st.depth_fail, s);
                continue;
            }
            stencil[idx] = st.update(st.pass, s);
        } else if !depth_test::<F>(z[i], depth[idx]) {
            continue;
        }
        if WRITE {
            depth[idx] = z[i];
        }
        pass |= 1 << i;
    }
    pass
}

/// The specialised depth/stencil quad function for a state.
pub(crate) fn resolve_depth_stencil(
    func: CompareFunc,
    write: bool,
    stencil: bool,
) -> DepthStencilFn {
    macro_rules! pick {
        ($f:literal) => {
            match (write, stencil) {
                (false, false) => depth_stencil_quad::<$f, false, false>,
                (true, false) => depth_stencil_quad::<$f, true, false>,
                (false, true) => depth_stencil_quad::<$f, false, true>,
                (true, true) => depth_stencil_quad::<$f, true, true>,
            }
        };
    }
    match func {
        CompareFunc::Never => pick!(0),
        CompareFunc::Less => pick!(1),
        CompareFunc::Equal => pick!(2),
        CompareFunc::LessEqual => pick!(3),
        CompareFunc::Greater => pick!(4),
        CompareFunc::NotEqual => pick!(5),
        CompareFunc::GreaterEqual => pick!(6),
        CompareFunc::Always => pick!(7),
    }
}

/// Colour state of a draw, as its quad function reads it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ColorConfig {
    pub blend: Blend,
    pub mask: BVec4A,
}

/// Blends and writes the colours of the pixels of `mask`.
pub(crate) type ColorFn = fn(&ColorConfig, &mut [Vec4], usize, &[Vec4; 4], u8);

fn color_quad<const BLEND: bool, const MASKED: bool>(
    cfg: &ColorConfig,
    color: &mut [Vec4],
    base: usize,
    src: &[Vec4; 4],
    mask: u8,
) {
    for (i, off) in QUAD_OFFSETS.iter().enumerate() {
        if mask & (1 << i) == 0 {
            continue;
        }
        let idx = base + off;
        let dst = color[idx];
        let mut c = if BLEND {
            cfg.blend.apply(src[i], dst)
        } else {
            src[i]
        };
        if MASKED {
            c = Vec4::select(cfg.mask, c, dst);
        }
        color[idx] = c;
    }
}

/// The specialised colour quad function for a state; `None` when no channel is written.
pub(crate) fn resolve_color(
    blend: Option<Blend>,
    mask: ColorMask,
) -> Option<(ColorFn, ColorConfig)> {
    if !mask.any() {
        return None;
    }
    let masked = mask != ColorMask::ALL;
    let f: ColorFn = match (blend.is_some(), masked) {
        (false, false) => color_quad::<false, false>,
        (true, false) => color_quad::<true, false>,
        (false, true) => color_quad::<false, true>,
        (true, true) => color_quad::<true, true>,
    };
    let m = mask.as_vec4();
    Some((
        f,
        ColorConfig {
            blend: blend.unwrap_or(Blend::ALPHA_OVER),
            mask: BVec4A::new(m.x > 0.0, m.y > 0.0, m.z > 0.0, m.w > 0.0),
        },
    ))
}

/// Everything the tile loop needs about a draw besides its triangles.
pub(crate) struct Stages<'a, S: Shader> {
    pub shader: &'a S,
    pub depth_stencil: DepthStencilFn,
    pub ds_config: DepthStencilConfig,
    /// `None`: colour writes are off.
    pub color: Option<(ColorFn, ColorConfig)>,
}

/// Rasterizes one triangle into one tile.
pub(crate) fn raster_triangle<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<'_, S>,
    tile: &mut TileTarget<'_>,
) {
    let x0 = tri.x0.max(tile.x0);
    let x1 = tri.x1.min(tile.x1);
    let y0 = tri.y0.max(tile.y0);
    let y1 = tri.y1.min(tile.y1);
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    // Blocks are aligned to the tile's 8-pixel grid, quads to its 2-pixel grid.
    let bx0 = x0 & !(BLOCK - 1);
    let by0 = y0 & !(BLOCK - 1);
    let mut by = by0;
    while by < y1 {
        let mut bx = bx0;
        while bx < x1 {
            raster_block(tri, stages, tile, bx, by, (x0, y0, x1, y1));
            bx += BLOCK;
        }
        by += BLOCK;
    }
}

#[inline(always)]
fn edge_at(tri: &Triangle<impl Varyings>, k: usize, x: u32, y: u32) -> i64 {
    tri.a[k] * i64::from(x) + tri.b[k] * i64::from(y) + tri.c[k]
}

#[inline(always)]
fn raster_block<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<'_, S>,
    tile: &mut TileTarget<'_>,
    bx: u32,
    by: u32,
    bounds: (u32, u32, u32, u32),
) {
    // Classify the block's pixel centres against each edge at once: an edge function is
    // linear, so its extremes over the block are at corners picked by the signs of a and b.
    let span = i64::from(BLOCK - 1);
    let mut full = true;
    for k in 0..3 {
        let e = edge_at(tri, k, bx, by);
        let (a, b) = (tri.a[k] * span, tri.b[k] * span);
        let max = e + a.max(0) + b.max(0);
        if max < 0 {
            return;
        }
        let min = e + a.min(0) + b.min(0);
        full &= min >= 0;
    }
    let (x0, y0, x1, y1) = bounds;
    let qy_end = (by + BLOCK).min(y1);
    let qx_end = (bx + BLOCK).min(x1);
    let mut qy = by.max(y0 & !1);
    while qy < qy_end {
        let row_mask = u8::from(qy >= y0) * 0b0011 | u8::from(qy + 1 < y1) * 0b1100;
        let mut e_row = [0i64; 3];
        if !full {
            for (k, e) in e_row.iter_mut().enumerate() {
                *e = edge_at(tri, k, bx.max(x0 & !1), qy);
            }
        }
        let mut qx = bx.max(x0 & !1);
        while qx < qx_end {
            let col_mask = u8::from(qx >= x0) * 0b0101 | u8::from(qx + 1 < x1) * 0b1010;
            let mut mask = row_mask & col_mask;
            if !full {
                let mut cover = 0b1111u8;
                for k in 0..3 {
                    let e = e_row[k];
                    let (a, b) = (tri.a[k], tri.b[k]);
                    cover &= u8::from(e >= 0)
                        | u8::from(e + a >= 0) << 1
                        | u8::from(e + b >= 0) << 2
                        | u8::from(e + a + b >= 0) << 3;
                    e_row[k] = e + 2 * a;
                }
                mask &= cover;
            }
            if mask != 0 {
                shade_quad(tri, stages, tile, qx, qy, mask);
            }
            qx += 2;
        }
        qy += 2;
    }
}

#[inline(always)]
fn shade_quad<S: Shader>(
    tri: &Triangle<S::Varyings>,
    stages: &Stages<'_, S>,
    tile: &mut TileTarget<'_>,
    qx: u32,
    qy: u32,
    mask: u8,
) {
    let base = ((qy - tile.y0) * TILE + (qx - tile.x0)) as usize;
    // Screen-space barycentrics at the four pixel centres, relative to vertex 0.
    let dx = qx as f32 + 0.5 - tri.origin[0];
    let dy = qy as f32 + 0.5 - tri.origin[1];
    let l1_00 = tri.l1[0] * dx + tri.l1[1] * dy;
    let l2_00 = tri.l2[0] * dx + tri.l2[1] * dy;
    let l1 = [
        l1_00,
        l1_00 + tri.l1[0],
        l1_00 + tri.l1[1],
        l1_00 + tri.l1[0] + tri.l1[1],
    ];
    let l2 = [
        l2_00,
        l2_00 + tri.l2[0],
        l2_00 + tri.l2[1],
        l2_00 + tri.l2[0] + tri.l2[1],
    ];
    let z: [f32; 4] = std::array::from_fn(|i| tri.z[0] + l1[i] * tri.z[1] + l2[i] * tri.z[2]);

    let early = !S::MAY_DISCARD;
    let mut live = mask;
    if early {
        live = (stages.depth_stencil)(&stages.ds_config, tile.depth, tile.stencil, base, &z, live);
        if live == 0 {
            return;
        }
        if stages.color.is_none() {
            return;
        }
    }

    // Perspective-correct barycentrics: weights λ_i / w_i renormalized.
    let varyings: [S::Varyings; 4] = std::array::from_fn(|i| {
        let q1 = l1[i] * tri.inv_w[1];
        let q2 = l2[i] * tri.inv_w[2];
        let q0 = (1.0 - l1[i] - l2[i]) * tri.inv_w[0];
        let inv = 1.0 / (q0 + q1 + q2);
        tri.v0.combine(tri.d1, q1 * inv, tri.d2, q2 * inv)
    });
    let quad = Quad {
        varyings,
        mask: live,
        x: qx,
        y: qy,
        depth: z,
        front_facing: tri.front_facing,
    };
    let mut colors = [Vec4::ZERO; 4];
    live = stages.shader.fragment_quad(&quad, &mut colors) & live;
    if !early {
        live = (stages.depth_stencil)(&stages.ds_config, tile.depth, tile.stencil, base, &z, live);
    }
    if live != 0 {
        if let Some((f, cfg)) = &stages.color {
            f(cfg, tile.color, base, &colors, live);
        }
    }
}
