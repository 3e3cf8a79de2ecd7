//! Shadow maps (Williams 1978, "Casting curved shadows on curved surfaces"): each light's
//! view of the scene's depth, drawn with the rasterizer, and the lookup that tells a lit
//! shader how much of a light reaches a point.
//!
//! - **Directional**: one orthographic map along the light, fitted to what the frame can
//!   show ([`fit_directional`]): in the light's frame, the box of the scene's world bounds
//!   intersected with the camera frustum's bounds (the whole scene when the frame also shows
//!   reflected worlds or dynamic cube maps, which see beyond the frustum), its depth range
//!   the whole scene's, so that occluders outside the view still cast into it; the window is
//!   snapped to whole texels so a moving camera does not make its edges crawl.
//! - **Spot**: one perspective map from the light along its axis, its field of view the
//!   outer cone's (plus the filter's border); a cone wider than 60° (a single perspective map
//!   would stretch) is drawn as a point light's cube.
//! - **Point**: a depth cube, the six 90° views of [`crate::FACE_VIEWS`] (the cube-map
//!   generation of `Renderer::bake_cube`, applied to depth). Each face is drawn with a border
//!   of as many texels as the filter reaches (its field of view widened to match), and a
//!   point is looked up in the face of its direction's major axis (the cube-map
//!   convention's table), so the filter's taps never leave the face: no seams.
//!
//! Depth is drawn by the rasterizer (a depth-only draw, no culling: shadow rays in the
//! tracer are blocked by either side of anything, mirrors included) and read back as the
//! framebuffer's NDC depth.
//!
//! **Bias** — receiver plane depth bias (Isidoro 2006, "Shadow Mapping: GPU-based Tips and
//! Techniques", GDC; the slope-scaled bias of `glPolygonOffset` made exact per tap): the
//! receiver is the plane of the triangle being shaded (its face normal, from the screen
//! derivatives of the world position), and each filter tap compares the map's texel with
//! the depth that plane has *under that texel's centre*. NDC depth is linear in the map's
//! coordinates for orthographic and perspective projections alike, so with the plane
//! `P = (n, −n·p)` and `Q = (M⁻¹)ᵀ P` (`M` the light's world-to-clip matrix) the plane's
//! depth is `d(x, y) = −(Qx·x + Qy·y + Qw)/Qz`, exact for a flat receiver at any slope: no
//! acne on a plane at grazing light, and no bias that grows with the slope to push shadows
//! away from their casters (peter-panning). The slope is clamped at 16 (86°), where the
//! light is almost gone (`N·L < 0.07`). What the plane does not cover — curved receivers,
//! the rounding of depths — the constant `bias` covers, in texels of the map (their world
//! size at the receiver, along the light's axis): 1 by default. A normal offset (moving the
//! lookup off the surface) was not used: it moves the shadow's edges by the offset too and
//! it is only an approximation of what the receiver plane gives exactly.
//!
//! **Filter** — percentage-closer filtering (Reeves, Salesin & Cook 1987) with the box of
//! bilinear comparisons ([`ShadowFilter`]): the default `pcf3` averages nine bilinearly
//! weighted lookups one texel apart, i.e. the texels of a 4x4 footprint with the separable
//! weights `[1 − f, 1, 1, f]/3` (`f` the lookup's fraction). Bilinear weighting makes the
//! result continuous as the point moves (a plain 3x3 of nearest comparisons steps by 1/9 per
//! texel crossed), and 3 texels of blur is what it takes to hide a 2048-texel map's stairs
//! at 1280x720 while costing 16 comparisons, what GPUs' hardware PCF (2x2 bilinear per fetch)
//! does in 4 fetches with `textureGather`.
//!
//! **Cost** — a quad's four lookups are projected, tested and biased in SIMD lanes
//! ([`ShadowMaps::visibility4`]) and `pcf3`'s footprint is compared a row of four texels at a
//! time. The renderer keeps a frame's maps and draws them again only when what they are
//! fitted to changes (`Renderer::shadow_maps`): the scene does not change while it renders.

use envmap::lanes::Vec3x4;
use glam::{Mat3, Mat4, Vec3, Vec4};
use raster::{
    ClipVertex, ColorMask, CullMode, DepthState, DrawState, Fragment, Frame, Framebuffer, Shader,
};
use scene::mesh::Aabb;
use scene::{Camera, Light, Mesh, Scene, ShadowFilter, ShadowSpec};

use crate::RenderError;
use crate::mirrors::PassLog;

/// The steepest receiver slope (depth change per unit across the light) the receiver-plane
/// bias extrapolates: tan 86.4°.
const MAX_SLOPE: f32 = 16.0;

/// Framebuffers the maps are drawn in, kept from one frame to the next.
pub type Pool = std::sync::Mutex<Vec<Framebuffer>>;

/// The side of the blocks a map's depths are summarised in.
const BLOCK: usize = 8;

/// A spot light whose outer cone is wider than this (degrees) casts through a cube.
const MAX_SPOT_MAP_ANGLE: f32 = 60.0;

/// Whether `filter`'s lookups first test the block summary of the depths: only `pcf5`'s 36
/// comparisons, made one by one, cost more than the test. The 16 of `pcf3` run four at a
/// time, and a surface that is in the map itself (nearly every lit one) is rarely decided by
/// the test: its own depths are stored under it, varying with its slope across the block
/// (95 % of the showroom's lookups went on to the taps).
fn summarised(filter: ShadowFilter) -> bool {
    matches!(filter, ShadowFilter::Pcf5)
}

/// One depth view of a light: its matrices and the depths drawn.
#[derive(Clone, Debug)]
pub struct DepthView {
    /// World to the light's clip space.
    pub view_proj: Mat4,
    /// `(M⁻¹)ᵀ`: takes a world plane to the light's clip space (the receiver plane).
    plane_to_clip: Mat4,
    /// Side in texels (a cube face's, its border included).
    pub size: u32,
    /// NDC depth per texel, row-major, row 0 at the top (NDC y = +1).
    pub depth: Vec<f32>,
    /// The least and greatest depth of each [`BLOCK`]² block of texels, row-major, for a
    /// filter that reads them ([`summarised`]; else empty): a lookup whose whole footprint
    /// is nearer than a block's least depth is lit without its taps.
    blocks: Vec<(f32, f32)>,
    /// The projection: orthographic or perspective with its clip planes.
    projection: ViewProjection,
}

/// How a view projects, for the bias's world-to-depth scale.
#[derive(Clone, Copy, Debug)]
enum ViewProjection {
    /// Orthographic: one texel is `texel` world units; depth is linear over `range`.
    Ortho { texel: f32, range: f32 },
    /// Perspective: `tan_half` of the field of view, the near and far planes.
    Perspective { tan_half: f32, near: f32, far: f32 },
}

impl DepthView {
    fn new(view_proj: Mat4, size: u32, projection: ViewProjection) -> Self {
        DepthView {
            view_proj,
            plane_to_clip: view_proj.inverse().transpose(),
            size,
            depth: Vec::new(),
            blocks: Vec::new(),
            projection,
        }
    }

    /// Takes the depths drawn and, for a filter that reads them ([`summarised`]), summarises
    /// them in blocks.
    fn set_depth(&mut self, depth: Vec<f32>, filter: ShadowFilter) {
        use rayon::prelude::*;
        if !summarised(filter) {
            self.depth = depth;
            self.blocks = Vec::new();
            return;
        }
        let n = self.size as usize;
        let nb = n.div_ceil(BLOCK);
        let mut blocks = vec![(f32::INFINITY, f32::NEG_INFINITY); nb * nb];
        // Each band of BLOCK rows: the rows' least and greatest per column first (a loop
        // that vectorises), then each block's span of columns.
        blocks
            .par_chunks_mut(nb)
            .zip(depth.par_chunks(n * BLOCK))
            .for_each_init(
                || (vec![0.0f32; n], vec![0.0f32; n]),
                |(lo, hi), (out, band)| {
                    lo.fill(f32::INFINITY);
                    hi.fill(f32::NEG_INFINITY);
                    for row in band.chunks_exact(n) {
                        for ((l, h), &d) in lo.iter_mut().zip(hi.iter_mut()).zip(row) {
                            *l = l.min(d);
                            *h = h.max(d);
                        }
                    }
                    for ((b, l), h) in out.iter_mut().zip(lo.chunks(BLOCK)).zip(hi.chunks(BLOCK)) {
                        *b = (
                            l.iter().copied().fold(f32::INFINITY, f32::min),
                            h.iter().copied().fold(f32::NEG_INFINITY, f32::max),
                        );
                    }
                },
            );
        self.depth = depth;
        self.blocks = blocks;
    }

    /// The least and greatest depth over texels `i0 ..= i1`, `j0 ..= j1` (clamped to the
    /// map), from the blocks that cover them.
    #[inline]
    fn range(&self, i0: i32, j0: i32, i1: i32, j1: i32) -> (f32, f32) {
        let last = self.size as i32 - 1;
        let nb = self.size.div_ceil(BLOCK as u32) as usize;
        let b = |t: i32| t.clamp(0, last) as usize / BLOCK;
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for by in b(j0)..=b(j1) {
            for bx in b(i0)..=b(i1) {
                let (l, h) = self.blocks[by * nb + bx];
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        (lo, hi)
    }

    /// The NDC depth one texel's world size along the light's axis makes at NDC depth `d`:
    /// the unit of the bias and of the slope clamp.
    #[inline]
    fn texel_depth(&self, d: f32) -> f32 {
        match self.projection {
            ViewProjection::Ortho { texel, range } => texel / range,
            ViewProjection::Perspective {
                tan_half,
                near,
                far,
            } => {
                // glam's right-handed directx perspective: d = far/(far − near) − near·far/((far − near) Z),
                // so Z = near·far/(far − d (far − near)) and ∂d/∂Z = near·far/((far − near) Z²);
                // a texel is 2 Z tan_half / size wide at Z.
                let z = near * far / (far - d * (far - near)).max(1e-20);
                2.0 * tan_half / self.size as f32 * near * far / ((far - near) * z)
            }
        }
    }

    /// How much of the light reaches world point `p` on a receiver with face normal `n`
    /// (any sign): 1 lit, 0 in shadow, between on a filtered edge.
    #[inline]
    fn visibility(&self, p: Vec3, n: Vec3, spec: &ShadowSpec) -> f32 {
        self.visibility_q(p, self.clip_plane(n.extend(-n.dot(p))), spec)
    }

    /// The world plane `plane` in this view's clip space: `(M⁻¹)ᵀ plane`.
    #[inline]
    fn clip_plane(&self, plane: Vec4) -> Vec4 {
        self.plane_to_clip * plane
    }

    /// [`DepthView::visibility`] with the receiver's plane already in clip space.
    #[inline]
    fn visibility_q(&self, p: Vec3, q: Vec4, spec: &ShadowSpec) -> f32 {
        let clip = self.view_proj * p.extend(1.0);
        if clip.w <= 0.0 {
            return 1.0;
        }
        let ndc = clip.truncate() / clip.w;
        if !(0.0..=1.0).contains(&ndc.z) {
            // Outside the depth range nothing was drawn in front of it.
            return 1.0;
        }
        let size = self.size as f32;
        // Map coordinates in texels: x right, y down (row 0 is NDC y = +1).
        let u = (ndc.x + 1.0) * 0.5 * size;
        let v = (1.0 - ndc.y) * 0.5 * size;
        if !(0.0..size).contains(&u) || !(0.0..size).contains(&v) {
            return 1.0;
        }
        let unit = self.texel_depth(ndc.z);
        // The receiver's depth's slope per texel (y flips).
        let max = MAX_SLOPE * unit;
        let (gx, gy) = if q.z.abs() > 1e-30 {
            let per_texel = 2.0 / size;
            (
                (-q.x / q.z * per_texel).clamp(-max, max),
                (q.y / q.z * per_texel).clamp(-max, max),
            )
        } else {
            (0.0, 0.0)
        };
        let receiver = ndc.z - spec.bias * unit;
        self.filtered(spec.filter, u, v, receiver, gx, gy)
    }

    /// [`DepthView::pcf`] with the filter's box.
    #[inline(always)]
    fn filtered(
        &self,
        filter: ShadowFilter,
        u: f32,
        v: f32,
        receiver: f32,
        gx: f32,
        gy: f32,
    ) -> f32 {
        match filter {
            ShadowFilter::Hard => self.pcf::<0, 1>(u, v, receiver, gx, gy),
            ShadowFilter::Bilinear => self.pcf::<1, 2>(u, v, receiver, gx, gy),
            ShadowFilter::Pcf3 => self.pcf::<3, 4>(u, v, receiver, gx, gy),
            ShadowFilter::Pcf5 => self.pcf::<5, 6>(u, v, receiver, gx, gy),
        }
    }

    /// [`DepthView::visibility_q`] at the four points of `p`'s lanes where `mask` has a bit
    /// (1 elsewhere): the projection, the tests and the bias in SIMD lanes, the filter's
    /// taps lane by lane.
    #[inline]
    fn visibility_q4(&self, p: &Vec3x4, q: Vec4, spec: &ShadowSpec, mask: u8) -> [f32; 4] {
        let m = &self.view_proj;
        // Row `c` of `M · (p, 1)`, in the order glam's `Mat4 * Vec4` sums.
        let row = |c: usize| {
            p.x * m.x_axis[c] + p.y * m.y_axis[c] + p.z * m.z_axis[c] + Vec4::splat(m.w_axis[c])
        };
        let (cx, cy, cz, cw) = (row(0), row(1), row(2), row(3));
        let (nx, ny, nz) = (cx / cw, cy / cw, cz / cw);
        let size = self.size as f32;
        let (zero, sizes) = (Vec4::ZERO, Vec4::splat(size));
        let u = (nx + 1.0) * 0.5 * size;
        let v = (Vec4::ONE - ny) * 0.5 * size;
        // NaN fails every comparison: such a lane is lit, as in the scalar lookup.
        let inside = cw.cmpgt(zero)
            & nz.cmpge(zero)
            & nz.cmple(Vec4::ONE)
            & u.cmpge(zero)
            & u.cmplt(sizes)
            & v.cmpge(zero)
            & v.cmplt(sizes);
        let mut out = [1.0; 4];
        let live = inside.bitmask() as u8 & mask;
        if live == 0 {
            return out;
        }
        let unit = self.texel_depth4(nz);
        let max = unit * MAX_SLOPE;
        let (gx, gy) = if q.z.abs() > 1e-30 {
            let per_texel = 2.0 / size;
            (
                Vec4::splat(-q.x / q.z * per_texel).max(-max).min(max),
                Vec4::splat(q.y / q.z * per_texel).max(-max).min(max),
            )
        } else {
            (zero, zero)
        };
        let receiver = nz - spec.bias * unit;
        if spec.filter == ShadowFilter::Pcf3 {
            return self.pcf3_lanes(u, v, receiver, gx, gy, live);
        }
        for (i, o) in out.iter_mut().enumerate() {
            if live & (1 << i) != 0 {
                *o = self.filtered(spec.filter, u[i], v[i], receiver[i], gx[i], gy[i]);
            }
        }
        out
    }

    /// [`DepthView::pcf`] for `pcf3` at the lanes of `live`: the footprint, its weights and
    /// the receiver's depth at its first texel in lanes, then each lane's taps; a lane whose
    /// footprint crosses the map's edge takes the scalar path.
    #[inline(always)]
    fn pcf3_lanes(
        &self,
        u: Vec4,
        v: Vec4,
        receiver: Vec4,
        gx: Vec4,
        gy: Vec4,
        live: u8,
    ) -> [f32; 4] {
        let half = Vec4::splat(0.5);
        let (bu, bv) = ((u - half).floor(), (v - half).floor());
        let (fu, fv) = (u - half - bu, v - half - bv);
        // The footprint's first texel: one before the bilinear lookup's (`pcf`'s `back`).
        let (i0, j0) = (bu - Vec4::ONE, bv - Vec4::ONE);
        let r0 = receiver + gx * (i0 + half - u) + gy * (j0 + half - v);
        let last = Vec4::splat(self.size as f32 - 3.0);
        let inside = (i0.cmpge(Vec4::ZERO) & j0.cmpge(Vec4::ZERO) & i0.cmplt(last) & j0.cmplt(last))
            .bitmask() as u8;
        let mut out = [1.0; 4];
        for (k, o) in out.iter_mut().enumerate() {
            if live & (1 << k) == 0 {
                continue;
            }
            *o = if inside & (1 << k) != 0 {
                let wx = [1.0 - fu[k], 1.0, 1.0, fu[k]];
                let wy = [1.0 - fv[k], 1.0, 1.0, fv[k]];
                self.taps4(
                    i0[k] as usize,
                    j0[k] as usize,
                    r0[k],
                    gx[k],
                    gy[k],
                    &wx,
                    &wy,
                ) / 9.0
            } else {
                self.pcf::<3, 4>(u[k], v[k], receiver[k], gx[k], gy[k])
            }
        }
        out
    }

    /// [`DepthView::texel_depth`] in lanes.
    #[inline(always)]
    fn texel_depth4(&self, d: Vec4) -> Vec4 {
        match self.projection {
            ViewProjection::Ortho { texel, range } => Vec4::splat(texel / range),
            ViewProjection::Perspective {
                tan_half,
                near,
                far,
            } => {
                let z = near * far / (Vec4::splat(far) - d * (far - near)).max(Vec4::splat(1e-20));
                Vec4::splat(2.0 * tan_half / self.size as f32 * near * far) / (z * (far - near))
            }
        }
    }

    /// The filtered comparison at map point `(u, v)` (texels) of a receiver at NDC depth
    /// `receiver` (bias applied) whose depth changes by `gx`, `gy` per texel: `W` the
    /// filter's box width (0: the nearest texel alone), `N = max(W + 1, 1)` the texels of its
    /// footprint along each axis. Texels `base − (W − 1)/2 ..= base + (W + 1)/2`
    /// (`base = ⌊u − ½⌋`) weighted `[1 − f, 1, …, 1, f]/W`: the box of `W` bilinear lookups
    /// one texel apart. Texels outside the map are lit.
    #[inline(always)]
    fn pcf<const W: usize, const N: usize>(
        &self,
        u: f32,
        v: f32,
        receiver: f32,
        gx: f32,
        gy: f32,
    ) -> f32 {
        let n = self.size as i32;
        let (i0, j0, wx, wy) = if W == 0 {
            let mut one = [0.0; N];
            one[0] = 1.0;
            (u as i32, v as i32, one, one)
        } else {
            let (bu, bv) = ((u - 0.5).floor(), (v - 0.5).floor());
            let (fu, fv) = (u - 0.5 - bu, v - 0.5 - bv);
            let weights = |f: f32| -> [f32; N] {
                std::array::from_fn(|k| {
                    if k == 0 {
                        1.0 - f
                    } else if k == W {
                        f
                    } else {
                        1.0
                    }
                })
            };
            let back = (W as i32 - 1) / 2;
            (bu as i32 - back, bv as i32 - back, weights(fu), weights(fv))
        };
        let last = N as i32 - 1;
        // The receiver's depth under the footprint's first texel centre.
        let r0 = receiver + gx * (i0 as f32 + 0.5 - u) + gy * (j0 as f32 + 0.5 - v);
        let inside = i0 >= 0 && j0 >= 0 && i0 + last < n && j0 + last < n;
        if N > 4 && !self.blocks.is_empty() {
            // The receiver's depths under the footprint against the least and greatest
            // depth stored around it decide a lookup wholly lit or wholly shadowed without
            // its taps ([`summarised`]).
            let spread = (gx.abs() + gy.abs()) * N as f32;
            let (lo, hi) = self.range(i0, j0, i0 + last, j0 + last);
            if r0 + spread <= lo {
                return 1.0;
            }
            if inside && hi < 1.0 && r0 - spread > hi {
                return 0.0;
            }
        }
        if inside && N == 4 {
            return self.taps4(i0 as usize, j0 as usize, r0, gx, gy, &wx, &wy) / (W * W) as f32;
        }
        let gxs: [f32; N] = std::array::from_fn(|a| gx * a as f32);
        let mut sum = 0.0;
        if inside {
            let stride = n as usize;
            let base = j0 as usize * stride + i0 as usize;
            for (b, wyb) in wy.iter().enumerate() {
                let row: &[f32; N] = self.depth[base + b * stride..][..N]
                    .try_into()
                    .expect("N texels");
                let rb = r0 + gy * b as f32;
                let mut acc = 0.0;
                for a in 0..N {
                    // A receiver continued past the far plane meets the clear depth 1: lit.
                    acc += if row[a] >= (rb + gxs[a]).min(1.0) {
                        wx[a]
                    } else {
                        0.0
                    };
                }
                sum += wyb * acc;
            }
        } else {
            for (b, wyb) in wy.iter().enumerate() {
                let j = j0 + b as i32;
                let rb = r0 + gy * b as f32;
                let mut acc = 0.0;
                for a in 0..N {
                    let i = i0 + a as i32;
                    let lit = i < 0
                        || j < 0
                        || i >= n
                        || j >= n
                        || self.depth[(j * n + i) as usize] >= (rb + gxs[a]).min(1.0);
                    acc += if lit { wx[a] } else { 0.0 };
                }
                sum += wyb * acc;
            }
        }
        if W == 0 { sum } else { sum / (W * W) as f32 }
    }
}

impl DepthView {
    /// The comparisons of a 4x4 footprint inside the map whose first texel is `(i0, j0)`,
    /// weighted `wx` along rows and `wy` down columns, four texels of a row at once: the
    /// default `pcf3` filter's taps, which nearly every lookup of a surface that is itself in
    /// the map runs (its stored depths are its own, so no block summary decides them).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn taps4<const N: usize>(
        &self,
        i0: usize,
        j0: usize,
        r0: f32,
        gx: f32,
        gy: f32,
        wx: &[f32; N],
        wy: &[f32; N],
    ) -> f32 {
        debug_assert_eq!(N, 4);
        let stride = self.size as usize;
        let base = j0 * stride + i0;
        let wx = Vec4::new(wx[0], wx[1], wx[2], wx[3]);
        let cols = Vec4::new(0.0, gx, 2.0 * gx, 3.0 * gx);
        let mut acc = Vec4::ZERO;
        for (b, &wyb) in wy.iter().enumerate() {
            let row = Vec4::from_slice(&self.depth[base + b * stride..][..4]);
            // A receiver continued past the far plane meets the clear depth 1: lit.
            let r = (Vec4::splat(r0 + gy * b as f32) + cols).min(Vec4::ONE);
            acc += Vec4::select(row.cmpge(r), wx, Vec4::ZERO) * wyb;
        }
        acc.element_sum()
    }
}

/// One light's shadow map.
#[derive(Clone, Debug)]
pub enum LightMap {
    /// One view (a directional or spot light).
    Single(DepthView),
    /// Six views from `position` in the order of [`crate::FACE_VIEWS`] (a point light, a
    /// wide spot light).
    Cube {
        /// Where the light is.
        position: Vec3,
        /// The faces.
        faces: Box<[DepthView; 6]>,
    },
}

/// The shadow maps of a frame, by light (`None` for a light that casts none).
#[derive(Clone, Debug, Default)]
pub struct ShadowMaps {
    /// Each light's map and its settings.
    pub lights: Vec<Option<(LightMap, ShadowSpec)>>,
}

/// The cube face a direction falls in: the major axis (ties z over y over x, the cube-map
/// convention), in the order +X −X +Y −Y +Z −Z.
#[inline]
fn cube_face(d: Vec3) -> usize {
    let a = d.abs();
    if a.z >= a.x && a.z >= a.y {
        if d.z >= 0.0 { 4 } else { 5 }
    } else if a.y >= a.x {
        if d.y >= 0.0 { 2 } else { 3 }
    } else if d.x >= 0.0 {
        0
    } else {
        1
    }
}

impl ShadowMaps {
    /// How much of light `index` reaches real-world point `p` on a receiver of face normal
    /// `n`: 1 where the light has no map.
    #[inline]
    pub fn visibility(&self, index: usize, p: Vec3, n: Vec3) -> f32 {
        match self.lights.get(index) {
            Some(Some((LightMap::Single(view), spec))) => view.visibility(p, n, spec),
            Some(Some((LightMap::Cube { position, faces }, spec))) => {
                faces[cube_face(p - *position)].visibility(p, n, spec)
            }
            _ => 1.0,
        }
    }

    /// [`ShadowMaps::visibility`] at the four points of a quad of one triangle, whose plane
    /// (real world) is `plane`, where `mask` has a bit (1 elsewhere): the plane is taken
    /// to the light's clip space once, and the points are projected in SIMD lanes (lane by
    /// lane where a cube's faces differ among them).
    #[inline]
    pub fn visibility4(&self, index: usize, p: &Vec3x4, plane: Vec4, mask: u8) -> [f32; 4] {
        match self.lights.get(index) {
            Some(Some((LightMap::Single(view), spec))) => {
                view.visibility_q4(p, view.clip_plane(plane), spec, mask)
            }
            Some(Some((LightMap::Cube { position, faces }, spec))) => {
                let points = p.to_array();
                let face: [usize; 4] = std::array::from_fn(|i| cube_face(points[i] - *position));
                let first = face[(mask.trailing_zeros() as usize).min(3)];
                if (0..4).all(|i| mask & (1 << i) == 0 || face[i] == first) {
                    let view = &faces[first];
                    return view.visibility_q4(p, view.clip_plane(plane), spec, mask);
                }
                let mut out = [1.0; 4];
                for (i, o) in out.iter_mut().enumerate() {
                    if mask & (1 << i) != 0 {
                        let view = &faces[face[i]];
                        *o = view.visibility_q(points[i], view.clip_plane(plane), spec);
                    }
                }
                out
            }
            _ => [1.0; 4],
        }
    }

    /// Whether any light has a map.
    pub fn any(&self) -> bool {
        self.lights.iter().any(Option::is_some)
    }

    /// The world size of one texel of light `index`'s map at `p` (across the light): what
    /// "within a texel" means for its shadows. `None` without a map.
    pub fn texel_size(&self, index: usize, p: Vec3) -> Option<f32> {
        let (map, _) = self.lights.get(index)?.as_ref()?;
        let view = match map {
            LightMap::Single(v) => v,
            LightMap::Cube { position, faces } => &faces[cube_face(p - *position)],
        };
        Some(match view.projection {
            ViewProjection::Ortho { texel, .. } => texel,
            ViewProjection::Perspective { tan_half, .. } => {
                let clip = view.view_proj * p.extend(1.0);
                2.0 * clip.w * tan_half / view.size as f32
            }
        })
    }

    /// Bytes the maps of `scene` take while a frame is drawn: each view's depths, its
    /// blocks, and a one-sample framebuffer of each side drawn (kept between frames).
    pub fn estimate_bytes(scene: &Scene) -> u64 {
        let (mut bytes, mut sides) = (0u64, Vec::new());
        for (i, light) in scene.lights.iter().enumerate() {
            let Some(spec) = scene.light_shadow(i) else {
                continue;
            };
            let (side, views) = view_layout(light, &spec);
            let blocks = u64::from(side.div_ceil(BLOCK as u32)).pow(2) * 8;
            bytes += u64::from(views) * (u64::from(side) * u64::from(side) * 4 + blocks);
            if !sides.contains(&side) {
                sides.push(side);
                bytes += raster::framebuffer_bytes(side, side, raster::SampleCount::X1);
            }
        }
        bytes
    }

    /// Draws the maps of `scene`'s lights with `mirrors` (the mirrors' polygons, which block
    /// light as the tracer's shadow rays find), fitted to `view` (the camera and its aspect
    /// ratio) or, with `None`, to the whole scene. Each map is handed to `log` as a pass
    /// (`shadow-lightN`, a point light's faces `shadow-lightN-px` …).
    pub fn build(
        scene: &Scene,
        mirrors: &[Mesh],
        view: Option<(&Camera, f32)>,
        log: &mut PassLog<'_>,
        pool: &Pool,
    ) -> Result<Self, RenderError> {
        let bounds = scene_bounds(scene, mirrors);
        let mut lights = Vec::with_capacity(scene.lights.len());
        for (index, light) in scene.lights.iter().enumerate() {
            let (Some(spec), Some(bounds)) = (scene.light_shadow(index), bounds) else {
                lights.push(None);
                continue;
            };
            let reach = spec.filter.reach();
            let single = format!("shadow-light{index}");
            let map = match *light {
                Light::Directional { direction, .. } => {
                    let mut v = fit_directional(direction, &bounds, view, spec.size, reach);
                    draw_depth(scene, mirrors, &mut v, spec.filter, log, &single, pool)?;
                    LightMap::Single(v)
                }
                Light::Spot {
                    position,
                    axis,
                    cos_outer,
                    ..
                } if cos_outer.acos().to_degrees() <= MAX_SPOT_MAP_ANGLE => {
                    let tan_half =
                        cos_outer.acos().tan() * spec.size as f32 / (spec.size - 2 * reach) as f32;
                    let mut v = perspective_view(
                        position,
                        axis,
                        up_for(axis),
                        tan_half,
                        spec.size,
                        &bounds,
                    );
                    draw_depth(scene, mirrors, &mut v, spec.filter, log, &single, pool)?;
                    LightMap::Single(v)
                }
                Light::Point { position, .. } | Light::Spot { position, .. } => {
                    // The face's `size` texels span 90°; `reach` more on each side.
                    let side = spec.size + 2 * reach;
                    let tan_half = side as f32 / spec.size as f32;
                    let mut faces = Vec::with_capacity(6);
                    for (k, (forward, up)) in crate::FACE_VIEWS.iter().enumerate() {
                        let mut v =
                            perspective_view(position, *forward, *up, tan_half, side, &bounds);
                        let face = envmap::Face::from_index(k).short_name();
                        let name = format!("shadow-light{index}-{face}");
                        draw_depth(scene, mirrors, &mut v, spec.filter, log, &name, pool)?;
                        faces.push(v);
                    }
                    let faces: [DepthView; 6] = faces.try_into().expect("six faces");
                    LightMap::Cube {
                        position,
                        faces: Box::new(faces),
                    }
                }
            };
            lights.push(Some((map, spec)));
        }
        Ok(ShadowMaps { lights })
    }
}

/// The side of each view and how many views a light's map has.
fn view_layout(light: &Light, spec: &ShadowSpec) -> (u32, u32) {
    let cube = match light {
        Light::Directional { .. } => false,
        Light::Spot { cos_outer, .. } => cos_outer.acos().to_degrees() > MAX_SPOT_MAP_ANGLE,
        Light::Point { .. } => true,
    };
    if cube {
        (spec.size + 2 * spec.filter.reach(), 6)
    } else {
        (spec.size, 1)
    }
}

/// The box around everything that casts shadows: the objects and the mirrors.
fn scene_bounds(scene: &Scene, mirrors: &[Mesh]) -> Option<Aabb> {
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for o in &scene.objects {
        let b = o.world_bounds();
        min = min.min(b.min);
        max = max.max(b.max);
    }
    for p in mirrors.iter().flat_map(|m| m.positions.iter()) {
        min = min.min(*p);
        max = max.max(*p);
    }
    (min.cmple(max).all() && min.is_finite() && max.is_finite()).then_some(Aabb { min, max })
}

/// An up vector not parallel to `forward`.
fn up_for(forward: Vec3) -> Vec3 {
    if forward.y.abs() < 0.99 {
        Vec3::Y
    } else {
        Vec3::Z
    }
}

fn corners(b: &Aabb) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        )
    })
}

/// A perspective view from `eye` along `forward` with `tan_half` of its (square) field of
/// view, its depth range covering `bounds`.
fn perspective_view(
    eye: Vec3,
    forward: Vec3,
    up: Vec3,
    tan_half: f32,
    size: u32,
    bounds: &Aabb,
) -> DepthView {
    let far_point = corners(bounds)
        .iter()
        .map(|c| (*c - eye).length())
        .fold(0.0f32, f32::max);
    let far = (far_point * 1.01).max(1e-3);
    // The nearest occluder is at least the distance to the box (0 inside it); a near plane
    // a thousandth of the far keeps 24 bits of NDC depth ample at the far end.
    let outside = (eye - eye.clamp(bounds.min, bounds.max)).length();
    let near = (outside * 0.9).max(far * 1e-3);
    let view = glam::camera::rh::view::look_at_mat4(eye, eye + forward, up);
    let proj = glam::camera::rh::proj::directx::perspective(2.0 * tan_half.atan(), 1.0, near, far);
    DepthView::new(
        proj * view,
        size,
        ViewProjection::Perspective {
            tan_half,
            near,
            far,
        },
    )
}

/// The orthographic view of a directional light (`toward` the light) fitted to what the
/// frame shows (see the module documentation), `reach` texels of border for the filter.
pub fn fit_directional(
    toward: Vec3,
    bounds: &Aabb,
    view: Option<(&Camera, f32)>,
    size: u32,
    reach: u32,
) -> DepthView {
    let dir = toward.normalize_or(Vec3::Y);
    let light_view = glam::camera::rh::view::look_at_mat4(Vec3::ZERO, -dir, up_for(dir));
    // The receivers: the scene's box, cut to the frustum's box when given.
    let mut receivers = *bounds;
    if let Some((camera, aspect)) = view {
        let inv = camera.view_projection(aspect).inverse();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for i in 0..8 {
            let ndc = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { 0.0 } else { 1.0 },
            );
            let p = inv.project_point3(ndc);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let (min, max) = (receivers.min.max(lo), receivers.max.min(hi));
        if min.cmple(max).all() {
            receivers = Aabb { min, max };
        }
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for c in corners(&receivers) {
        let q = light_view.transform_point3(c);
        lo = lo.min(q);
        hi = hi.max(q);
    }
    // Depth: the whole scene (view space looks down −z).
    let (mut zlo, mut zhi) = (f32::INFINITY, f32::NEG_INFINITY);
    for c in corners(bounds) {
        let z = light_view.transform_point3(c).z;
        zlo = zlo.min(z);
        zhi = zhi.max(z);
    }
    let margin = 0.01 * (zhi - zlo) + 1e-3;
    let (near, far) = (-zhi - margin, -zlo + margin);
    // Square texels over the larger side, `reach` of them outside the receivers.
    let extent = (hi.x - lo.x).max(hi.y - lo.y).max(1e-4);
    let texel = extent / (size - 2 * reach) as f32;
    let half = 0.5 * texel * size as f32;
    // The window's centre on the texel grid: a camera moving by less than a texel moves no
    // edge.
    let snap = |c: f32| (c / texel).round() * texel;
    let (cx, cy) = (snap(0.5 * (lo.x + hi.x)), snap(0.5 * (lo.y + hi.y)));
    let proj = glam::camera::rh::proj::directx::orthographic(
        cx - half,
        cx + half,
        cy - half,
        cy + half,
        near,
        far,
    );
    DepthView::new(
        proj * light_view,
        size,
        ViewProjection::Ortho {
            texel,
            range: far - near,
        },
    )
}

/// Depth only: world positions through the light's matrix, nothing written but depth.
struct DepthShader<'a> {
    positions: &'a [Vec3],
    clip_from_object: Mat4,
}

impl Shader for DepthShader<'_> {
    type Varyings = ();

    #[inline]
    fn vertex(&self, i: u32) -> ClipVertex<()> {
        ClipVertex {
            position: self.clip_from_object * self.positions[i as usize].extend(1.0),
            varyings: (),
        }
    }

    #[inline]
    fn fragment(&self, _: &Fragment<()>) -> Option<Vec4> {
        Some(Vec4::ZERO)
    }
}

/// Draws the scene's depth into `view` (summarised for `filter`) and logs it as pass `name`.
fn draw_depth(
    scene: &Scene,
    mirrors: &[Mesh],
    view: &mut DepthView,
    filter: ShadowFilter,
    log: &mut PassLog<'_>,
    name: &str,
    pool: &Pool,
) -> Result<(), RenderError> {
    // Framebuffers are kept between frames: a 2048² one is 92 MB, and only its depth is
    // touched (the colour is neither cleared nor written), so reusing it saves the page
    // faults of a fresh one.
    let reused = {
        let mut pool = pool.lock().unwrap_or_else(|p| p.into_inner());
        let at = pool
            .iter()
            .position(|f| f.width() == view.size && f.height() == view.size);
        at.map(|i| pool.swap_remove(i))
    };
    let mut fb = match reused {
        Some(fb) => fb,
        None => Framebuffer::new(view.size, view.size)?,
    };
    let state = DrawState {
        depth: DepthState::LESS,
        color_mask: ColorMask::NONE,
        cull: CullMode::None,
        ..DrawState::default()
    };
    {
        let mut frame = Frame::new(&mut fb);
        frame.clear(None, Some(1.0), None);
        for o in &scene.objects {
            let shader = DepthShader {
                positions: &o.mesh.positions,
                clip_from_object: view.view_proj * o.transform,
            };
            frame.draw(
                &state,
                shader,
                o.mesh.positions.len() as u32,
                &o.mesh.triangles,
            )?;
        }
        for m in mirrors {
            let shader = DepthShader {
                positions: &m.positions,
                clip_from_object: view.view_proj,
            };
            frame.draw(&state, shader, m.positions.len() as u32, &m.triangles)?;
        }
        frame.finish();
    }
    log.image(&fb, name);
    view.set_depth(fb.depth_buffer(), filter);
    pool.lock().unwrap_or_else(|p| p.into_inner()).push(fb);
    Ok(())
}

/// What a lit shader needs to look its lights' shadows up: the maps, and the way back from
/// the world being drawn to the real one (a point drawn at `X·p` in a reflected world is the
/// real point `p`, lit as it is there).
#[derive(Clone, Copy)]
pub struct ShadowLookup<'a> {
    /// The frame's maps.
    pub maps: &'a ShadowMaps,
    /// `X⁻¹`: drawn world to real world.
    pub real_from_drawn: Mat4,
}

impl ShadowLookup<'_> {
    /// How much of light `index` reaches the drawn point `p` of a triangle whose edges
    /// (drawn world) include `e1` and `e2` (the screen derivatives of the position), `n` its
    /// shading normal, used where the edges are degenerate.
    #[inline]
    pub fn visibility(&self, index: usize, p: Vec3, e1: Vec3, e2: Vec3, n: Vec3) -> f32 {
        let face = e1.cross(e2);
        let face = if face.length_squared() > 1e-24 {
            face
        } else {
            n
        };
        let real = self.real_from_drawn.transform_point3(p);
        let normal = Mat3::from_mat4(self.real_from_drawn) * face;
        self.maps.visibility(index, real, normal)
    }

    /// [`ShadowLookup::visibility`] at the four drawn points `p` of a quad of one triangle
    /// (its edges the lanes' differences) where `mask` has a bit; `n` a shading normal for a
    /// degenerate quad.
    #[inline]
    pub fn visibility4(&self, index: usize, p: &Vec3x4, n: Vec3, mask: u8) -> [f32; 4] {
        let [p0, p1, p2, _] = p.to_array();
        let face = (p1 - p0).cross(p2 - p0);
        let face = if face.length_squared() > 1e-24 {
            face
        } else {
            n
        };
        let x = self.real_from_drawn;
        let linear = Mat3::from_mat4(x);
        let t = x.w_axis.truncate();
        let moved = p.transform(&linear);
        let real = Vec3x4 {
            x: moved.x + t.x,
            y: moved.y + t.y,
            z: moved.z + t.z,
        };
        let normal = linear * face;
        let real0 = Vec3::new(real.x.x, real.y.x, real.z.x);
        let plane = normal.extend(-normal.dot(real0));
        self.maps.visibility4(index, &real, plane, mask)
    }

    /// Whether light `index` has a map (when not, its light is not looked up).
    #[inline]
    pub fn casts(&self, index: usize) -> bool {
        matches!(self.maps.lights.get(index), Some(Some(_)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_follow_the_cube_convention() {
        assert_eq!(cube_face(Vec3::new(0.3, 0.2, 0.8)), 4);
        assert_eq!(cube_face(Vec3::new(-0.9, 0.2, 0.1)), 1);
        assert_eq!(cube_face(Vec3::new(0.1, -0.9, 0.1)), 3);
        // Ties: z over y over x.
        assert_eq!(cube_face(Vec3::new(1.0, 1.0, 1.0)), 4);
        assert_eq!(cube_face(Vec3::new(1.0, 1.0, 0.0)), 2);
        // Each face's view looks along its axis.
        for (k, (forward, _)) in crate::FACE_VIEWS.iter().enumerate() {
            assert_eq!(cube_face(*forward), k);
        }
    }

    #[test]
    fn the_filter_weights_sum_to_one() {
        // A map of all-far depths lights every point fully, whatever the filter.
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let mut v = fit_directional(Vec3::Y, &b, None, 64, 3);
        // Unsummarised: every filter runs its taps.
        v.set_depth(vec![1.0; 64 * 64], ShadowFilter::Hard);
        for filter in [
            ShadowFilter::Hard,
            ShadowFilter::Bilinear,
            ShadowFilter::Pcf3,
            ShadowFilter::Pcf5,
        ] {
            let spec = ShadowSpec {
                size: 64,
                bias: 1.0,
                filter,
            };
            let lit = v.visibility(Vec3::new(0.137, 0.0, -0.42), Vec3::Y, &spec);
            assert!((lit - 1.0).abs() < 1e-6, "{filter}: {lit}");
        }
    }

    /// A small deterministic generator for the lane tests (no dependency for a few numbers).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn point(&mut self, r: f32) -> Vec3 {
            Vec3::new(self.next(), self.next(), self.next()) * 2.0 * r - r
        }
    }

    /// Depths of a `size`² view: a slanted plane from `lo` to `hi` with raised steps of
    /// `step`, so that lookups come out lit, shadowed and in between.
    fn stepped(size: usize, lo: f32, hi: f32, step: f32) -> Vec<f32> {
        (0..size * size)
            .map(|i| {
                let (x, y) = (i % size, i / size);
                let raised = if (x / 7 + y / 5) % 3 == 0 { step } else { 0.0 };
                lo + (hi - lo) * x as f32 / size as f32 - raised
            })
            .collect()
    }

    /// The four points' lane lookups against the scalar one, each filter, `views` the maps.
    fn check_lanes(maps: &ShadowMaps, rng: &mut Lcg, radius: f32) -> [usize; 3] {
        // [lit, shadowed, between] among the lanes compared.
        let mut seen = [0; 3];
        for _ in 0..3000 {
            // A quad's points near one another (mostly one cube face), sometimes far apart.
            let centre = rng.point(radius);
            let spread = if rng.next() < 0.8 { 0.05 } else { radius };
            let n = rng.point(1.0).normalize_or(Vec3::Y);
            // On one plane through the centre, as a triangle's quad is.
            let p: [Vec3; 4] = std::array::from_fn(|_| {
                let q = centre + rng.point(spread);
                q - n * n.dot(q - centre)
            });
            let plane = n.extend(-n.dot(centre));
            let mask = (rng.next() * 16.0) as u8 | 1;
            let lanes = maps.visibility4(0, &Vec3x4::from_array(p), plane, mask);
            for i in 0..4 {
                if mask & (1 << i) == 0 {
                    assert_eq!(lanes[i], 1.0);
                    continue;
                }
                let scalar = maps.visibility(0, p[i], n);
                assert!(
                    (lanes[i] - scalar).abs() < 1e-5,
                    "{:?} at {}: lanes {} scalar {scalar}",
                    maps.lights[0].as_ref().map(|l| l.1.filter),
                    p[i],
                    lanes[i]
                );
                seen[if scalar >= 1.0 {
                    0
                } else if scalar <= 0.0 {
                    1
                } else {
                    2
                }] += 1;
            }
        }
        seen
    }

    /// Whether the lanes compared were lit, shadowed and (filtered) in between often enough.
    fn meaningful(filter: ShadowFilter, [lit, shadowed, between]: [usize; 3]) -> bool {
        lit > 200 && shadowed > 200 && (filter == ShadowFilter::Hard || between > 200)
    }

    const FILTERS: [ShadowFilter; 4] = [
        ShadowFilter::Hard,
        ShadowFilter::Bilinear,
        ShadowFilter::Pcf3,
        ShadowFilter::Pcf5,
    ];

    #[test]
    fn the_lanes_agree_with_the_scalar_lookup() {
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let mut rng = Lcg(7);
        for filter in FILTERS {
            let spec = ShadowSpec {
                size: 64,
                bias: 1.0,
                filter,
            };
            // A directional light's map; points beyond its edges included.
            let mut v = fit_directional(Vec3::new(0.3, 1.0, 0.2), &b, None, 64, filter.reach());
            v.set_depth(stepped(64, 0.45, 0.75, 0.25), filter);
            let maps = ShadowMaps {
                lights: vec![Some((LightMap::Single(v), spec))],
            };
            let seen = check_lanes(&maps, &mut rng, 1.3);
            println!("{filter}, directional: lit/shadowed/between {seen:?}");
            assert!(meaningful(filter, seen), "{filter}: {seen:?}");
            // A point light's cube: quads across its faces' edges take the lane-by-lane path.
            let side = 64 + 2 * filter.reach();
            let faces: Vec<DepthView> = crate::FACE_VIEWS
                .iter()
                .map(|(forward, up)| {
                    let mut v =
                        perspective_view(Vec3::ZERO, *forward, *up, side as f32 / 64.0, side, &b);
                    // Distances along the face's axis from 0.2 to 0.9 with steps of 0.3 taken
                    // to the view's NDC depth.
                    let ViewProjection::Perspective { near, far, .. } = v.projection else {
                        unreachable!("a cube face is a perspective view")
                    };
                    let ndc = |z: f32| far / (far - near) - near * far / ((far - near) * z);
                    let depth = stepped(side as usize, 0.2, 0.9, 0.3);
                    v.set_depth(depth.into_iter().map(ndc).collect(), filter);
                    v
                })
                .collect();
            let maps = ShadowMaps {
                lights: vec![Some((
                    LightMap::Cube {
                        position: Vec3::ZERO,
                        faces: Box::new(faces.try_into().expect("six")),
                    },
                    spec,
                ))],
            };
            let seen = check_lanes(&maps, &mut rng, 0.8);
            println!("{filter}, point: lit/shadowed/between {seen:?}");
            assert!(meaningful(filter, seen), "{filter}: {seen:?}");
        }
    }
}
