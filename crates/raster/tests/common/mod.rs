//! Shaders and helpers shared by the raster tests.
#![allow(dead_code)]

use glam::{Vec2, Vec4};
use raster::{ClipVertex, Fragment, Shader};

/// A deterministic pseudo-random sequence (SplitMix64) in `[0, 1)`.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Vertices given directly in clip space, each with an RGBA colour interpolated across.
pub struct Colored {
    pub positions: Vec<Vec4>,
    pub colors: Vec<Vec4>,
}

impl Colored {
    /// All vertices one colour.
    pub fn flat(positions: Vec<Vec4>, color: Vec4) -> Self {
        let colors = vec![color; positions.len()];
        Colored { positions, colors }
    }
}

impl Shader for Colored {
    type Varyings = Vec4;
    fn vertex(&self, i: u32) -> ClipVertex<Vec4> {
        ClipVertex {
            position: self.positions[i as usize],
            varyings: self.colors[i as usize],
        }
    }
    fn fragment(&self, f: &Fragment<Vec4>) -> Option<Vec4> {
        Some(f.varyings)
    }
}

/// Pixel `(x, y)` corner of a `w × h` framebuffer in NDC (x right, y up).
pub fn ndc(x: f32, y: f32, w: u32, h: u32) -> Vec2 {
    Vec2::new(2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32)
}

/// Clip-space position of window point `(x, y)` at depth `z` (w = 1).
pub fn at(x: f32, y: f32, z: f32, w: u32, h: u32) -> Vec4 {
    let p = ndc(x, y, w, h);
    Vec4::new(p.x, p.y, z, 1.0)
}

/// Two triangles covering the window rectangle `[x0, x1] × [y0, y1]`, counter-clockwise in
/// NDC, at depth `z`.
pub fn rect(x0: f32, y0: f32, x1: f32, y1: f32, z: f32, w: u32, h: u32) -> Vec<Vec4> {
    let (a, b, c, d) = (
        at(x0, y1, z, w, h),
        at(x1, y1, z, w, h),
        at(x1, y0, z, w, h),
        at(x0, y0, z, w, h),
    );
    vec![a, b, c, a, c, d]
}

/// A full-screen triangle at depth `z`.
pub fn fullscreen(z: f32) -> Vec<Vec4> {
    vec![
        Vec4::new(-1.0, -1.0, z, 1.0),
        Vec4::new(3.0, -1.0, z, 1.0),
        Vec4::new(-1.0, 3.0, z, 1.0),
    ]
}

/// Indices `(0,1,2), (3,4,5), …` for `n` vertices.
pub fn list(n: usize) -> Vec<[u32; 3]> {
    (0..n as u32 / 3)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect()
}
