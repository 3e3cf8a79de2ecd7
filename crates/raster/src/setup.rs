//! Triangle setup: perspective divide, viewport transform, snapping to a fixed-point grid,
//! culling, and the edge and interpolation equations the rasterizer evaluates per pixel.

use glam::Vec4;

use crate::shader::{ClipVertex, Varyings};
use crate::state::{CullMode, Viewport, Winding};

/// Sub-pixel precision: vertices snap to 1/256 of a pixel, as GPUs do (8 bits), so edge
/// functions are exact integers and the fill rule holds exactly.
pub(crate) const SUBPIXEL_BITS: u32 = 8;
const SUBPIXEL: f64 = (1 << SUBPIXEL_BITS) as f64;
const HALF: i64 = 1 << (SUBPIXEL_BITS - 1);

/// A triangle ready to rasterize.
///
/// Edge `k` (opposite vertex `k`) is `E_k(x, y) = a[k]·x + b[k]·y + c[k]` at the centre of
/// pixel `(x, y)`; the pixel is covered when all three are `>= 0`. The top-left fill rule is
/// folded into `c` (edges that are not top or left need `E > 0`, i.e. `E − 1 >= 0`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Triangle<V> {
    pub a: [i64; 3],
    pub b: [i64; 3],
    pub c: [i64; 3],
    /// Covered pixels lie in `x0..x1`, `y0..y1` (already clamped to the scissor).
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
    /// Interpolation is relative to vertex 0, in pixels.
    pub origin: [f32; 2],
    /// Screen-space barycentric of vertex 1: `l1[0]·dx + l1[1]·dy`.
    pub l1: [f32; 2],
    /// Screen-space barycentric of vertex 2.
    pub l2: [f32; 2],
    /// Depth at vertex 0 and its differences to vertices 1 and 2.
    pub z: [f32; 3],
    /// `1/w` at the three vertices.
    pub inv_w: [f32; 3],
    /// Varyings at vertex 0 and differences to vertices 1 and 2.
    pub v0: V,
    pub d1: V,
    pub d2: V,
    pub front_facing: bool,
    /// All three `w` equal: screen-space interpolation is already perspective-correct.
    pub affine: bool,
}

/// What setup decided about a triangle.
pub(crate) enum Setup<V> {
    /// Rasterize it.
    Ready(Triangle<V>),
    /// Removed by face culling.
    Culled,
    /// Zero area after snapping, or no pixel centre inside the scissor (or, for a triangle
    /// whose box is at most 2x2 pixels, none inside the triangle).
    Empty,
}

/// Per-draw constants of setup.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SetupParams {
    pub viewport: Viewport,
    /// Half-open pixel bounds: scissor ∩ framebuffer.
    pub bounds: (u32, u32, u32, u32),
    pub cull: CullMode,
    pub front_face: Winding,
    /// The framebuffer has several samples per pixel: a pixel is a candidate when any point
    /// of it may be covered, not only its centre.
    pub multisampled: bool,
}

/// A vertex in window coordinates: its position snapped to the sub-pixel grid, its depth and
/// `1/w`. The vertex stage makes one per vertex inside every clip plane, so a vertex shared
/// by several triangles is divided and snapped once, not once per triangle.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WindowVertex {
    x: i64,
    y: i64,
    z: f32,
    inv_w: f32,
}

impl WindowVertex {
    /// The perspective divide, the viewport transform and the snap of clip-space `p`
    /// (`w > 0`).
    #[inline]
    pub(crate) fn new(p: Vec4, vp: &Viewport) -> Self {
        let inv_w = 1.0 / p.w;
        let nx = f64::from(p.x) * f64::from(inv_w);
        let ny = f64::from(p.y) * f64::from(inv_w);
        let wx = f64::from(vp.x) + (nx + 1.0) * 0.5 * f64::from(vp.width);
        let wy = f64::from(vp.y) + (1.0 - ny) * 0.5 * f64::from(vp.height);
        WindowVertex {
            x: (wx * SUBPIXEL).round() as i64,
            y: (wy * SUBPIXEL).round() as i64,
            z: p.z * inv_w,
            inv_w,
        }
    }
}

/// Edge a→b is top-left when, in this winding (interior where edge functions are positive,
/// y down), it runs upward (a left edge) or exactly horizontally to the right (a top edge).
#[inline]
fn is_top_left(dx: i64, dy: i64) -> bool {
    dy < 0 || (dy == 0 && dx > 0)
}

/// Sets up a clipped triangle (all `w > 0`).
pub(crate) fn setup<V: Varyings>(tri: &[ClipVertex<V>; 3], params: &SetupParams) -> Setup<V> {
    let vp = &params.viewport;
    setup_window(
        tri.each_ref().map(|v| WindowVertex::new(v.position, vp)),
        tri.each_ref().map(|v| &v.varyings),
        params,
    )
}

/// Sets up a triangle from its vertices in window coordinates and their varyings.
#[inline]
pub(crate) fn setup_window<V: Varyings>(
    mut v: [WindowVertex; 3],
    mut varyings: [&V; 3],
    params: &SetupParams,
) -> Setup<V> {
    let area = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
    if area == 0 {
        return Setup::Empty;
    }
    // In window coordinates (y down) a negative area is counter-clockwise in NDC (y up).
    let ccw = area < 0;
    let front_facing = ccw == (params.front_face == Winding::CounterClockwise);
    match params.cull {
        CullMode::Back if !front_facing => return Setup::Culled,
        CullMode::Front if front_facing => return Setup::Culled,
        _ => {}
    }
    // Make the interior positive for every edge function.
    let area = if ccw {
        v.swap(1, 2);
        varyings.swap(1, 2);
        -area
    } else {
        area
    };

    let (bx0, by0, bx1, by1) = params.bounds;
    let xmin = v[0].x.min(v[1].x).min(v[2].x);
    let xmax = v[0].x.max(v[1].x).max(v[2].x);
    let ymin = v[0].y.min(v[1].y).min(v[2].y);
    let ymax = v[0].y.max(v[1].y).max(v[2].y);
    // Pixel x is a candidate when its centre 256x + 128 lies within [xmin, xmax]; with
    // several samples, when any point of it within half a pixel of the centre does.
    let pad = if params.multisampled { HALF } else { 0 };
    let px0 = (xmin - HALF - pad + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS;
    let px1 = ((xmax - HALF + pad) >> SUBPIXEL_BITS) + 1;
    let py0 = (ymin - HALF - pad + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS;
    let py1 = ((ymax - HALF + pad) >> SUBPIXEL_BITS) + 1;
    let x0 = px0.max(i64::from(bx0));
    let x1 = px1.min(i64::from(bx1));
    let y0 = py0.max(i64::from(by0));
    let y1 = py1.min(i64::from(by1));
    if x0 >= x1 || y0 >= y1 {
        return Setup::Empty;
    }

    let mut a = [0i64; 3];
    let mut b = [0i64; 3];
    let mut c = [0i64; 3];
    for k in 0..3 {
        let (p, q) = (&v[(k + 1) % 3], &v[(k + 2) % 3]);
        let dx = q.x - p.x;
        let dy = q.y - p.y;
        // E(P) = dx·(Py − py) − dy·(Px − px) at P = (256x + 128, 256y + 128).
        a[k] = -dy << SUBPIXEL_BITS;
        b[k] = dx << SUBPIXEL_BITS;
        c[k] = dx * (HALF - p.y) - dy * (HALF - p.x) - i64::from(!is_top_left(dx, dy));
    }
    // A triangle of a pixel or less (most of a dense mesh's) often covers no pixel centre
    // though its box holds one: its box's few centres are tested now, so such a triangle is
    // never stored, binned or rasterized. With several samples any point may be covered.
    if !params.multisampled && x1 - x0 <= 2 && y1 - y0 <= 2 {
        let covers = |x: i64, y: i64| (0..3).all(|k| a[k] * x + b[k] * y + c[k] >= 0);
        if !(y0..y1).any(|y| (x0..x1).any(|x| covers(x, y))) {
            return Setup::Empty;
        }
    }

    // Screen-space barycentrics of vertices 1 and 2, relative to vertex 0 (in pixels).
    let inv_area = SUBPIXEL / area as f64;
    let l1 = [
        (-(v[0].y - v[2].y) as f64 * inv_area) as f32,
        ((v[0].x - v[2].x) as f64 * inv_area) as f32,
    ];
    let l2 = [
        (-(v[1].y - v[0].y) as f64 * inv_area) as f32,
        ((v[1].x - v[0].x) as f64 * inv_area) as f32,
    ];
    let origin = [
        (v[0].x as f64 / SUBPIXEL) as f32,
        (v[0].y as f64 / SUBPIXEL) as f32,
    ];
    Setup::Ready(Triangle {
        a,
        b,
        c,
        x0: x0 as u32,
        y0: y0 as u32,
        x1: x1 as u32,
        y1: y1 as u32,
        origin,
        l1,
        l2,
        z: [v[0].z, v[1].z - v[0].z, v[2].z - v[0].z],
        inv_w: [v[0].inv_w, v[1].inv_w, v[2].inv_w],
        v0: *varyings[0],
        d1: varyings[1].sub(*varyings[0]),
        d2: varyings[2].sub(*varyings[0]),
        front_facing,
        affine: v[0].inv_w == v[1].inv_w && v[1].inv_w == v[2].inv_w,
    })
}
