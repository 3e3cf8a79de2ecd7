//! Where a pixel is sampled.
//!
//! Multisampling covers a pixel at a few fixed points. The points are the standard sample
//! locations of Direct3D 11 (`D3D11_STANDARD_MULTISAMPLE_PATTERN`, the table in the
//! Direct3D 11.3 functional specification §3.5.3.2) which Vulkan adopts as its standard
//! sample locations (`VkPhysicalDeviceLimits::standardSampleLocations`, Vulkan 1.3 §25.3)
//! and which GL implementations, Mesa's llvmpipe included, use. They are given on a 1/16
//! pixel grid, relative to the pixel centre, `y` down (image rows grow downward).
//!
//! The rasterizer covers and depth-tests at these points; the tracer shoots its first `N`
//! rays through the same points for `N` of 2, 4 or 8, so the two can be compared sample for
//! sample.

use vocab::Vocabulary;

/// Samples per pixel of a multisampled framebuffer: 1 (no antialiasing), 2, 4 or 8.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SampleCount {
    /// One sample, at the pixel centre.
    #[default]
    X1,
    /// Two samples on the diagonal.
    X2,
    /// Four samples, a rotated grid.
    X4,
    /// Eight samples.
    X8,
}

/// The 1/16-pixel grid the standard positions are given on.
pub const GRID: i32 = 16;

/// The standard positions of each count, in 1/16 pixel from the centre, `y` down.
const X1: [(i8, i8); 1] = [(0, 0)];
const X2: [(i8, i8); 2] = [(4, 4), (-4, -4)];
const X4: [(i8, i8); 4] = [(-2, -6), (6, -2), (-6, 2), (2, 6)];
const X8: [(i8, i8); 8] = [
    (1, -3),
    (-1, 3),
    (5, 1),
    (-3, -5),
    (-5, 5),
    (-7, -1),
    (3, 7),
    (7, -7),
];

impl SampleCount {
    /// The count for `n` samples per pixel, when `n` is 1, 2, 4 or 8.
    pub fn from_count(n: u32) -> Option<SampleCount> {
        match n {
            1 => Some(SampleCount::X1),
            2 => Some(SampleCount::X2),
            4 => Some(SampleCount::X4),
            8 => Some(SampleCount::X8),
            _ => None,
        }
    }

    /// Samples per pixel.
    pub fn count(self) -> u32 {
        self.grid_positions().len() as u32
    }

    /// The positions on the 1/16-pixel grid, relative to the pixel centre, `y` down, in
    /// sample order (sample `k` is the `k`-th).
    pub fn grid_positions(self) -> &'static [(i8, i8)] {
        match self {
            SampleCount::X1 => &X1,
            SampleCount::X2 => &X2,
            SampleCount::X4 => &X4,
            SampleCount::X8 => &X8,
        }
    }

    /// Sample `k`'s position within the pixel, in pixels from its top-left corner: the
    /// centre is `(0.5, 0.5)`.
    pub fn position(self, k: usize) -> (f32, f32) {
        let (x, y) = self.grid_positions()[k];
        (
            0.5 + f32::from(x) / GRID as f32,
            0.5 + f32::from(y) / GRID as f32,
        )
    }
}

impl Vocabulary for SampleCount {
    const CONCEPT: &'static str = "sample count";
    const ALL: &'static [Self] = &[
        SampleCount::X1,
        SampleCount::X2,
        SampleCount::X4,
        SampleCount::X8,
    ];

    fn name(self) -> &'static str {
        match self {
            SampleCount::X1 => "1",
            SampleCount::X2 => "2",
            SampleCount::X4 => "4",
            SampleCount::X8 => "8",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            SampleCount::X1 => &["1x", "off", "none"],
            SampleCount::X2 => &["2x"],
            SampleCount::X4 => &["4x"],
            SampleCount::X8 => &["8x"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            SampleCount::X1 => "no multisampling: one sample at the pixel centre",
            SampleCount::X2 => "2 samples per pixel (the standard pattern)",
            SampleCount::X4 => "4 samples per pixel, a rotated grid (the standard pattern)",
            SampleCount::X8 => "8 samples per pixel (the standard pattern)",
        }
    }
}

vocab::display_and_from_str!(SampleCount);

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pattern lies inside the pixel, has distinct points, and averages to the centre
    /// (the standard patterns are balanced, so a box-filtered resolve does not shift).
    #[test]
    fn patterns_are_inside_distinct_and_centred() {
        for &n in SampleCount::ALL {
            let p = n.grid_positions();
            assert!(
                p.iter()
                    .all(|&(x, y)| (-8..8).contains(&x) && (-8..8).contains(&y))
            );
            for (i, a) in p.iter().enumerate() {
                assert!(p[i + 1..].iter().all(|b| b != a), "{n}: repeated {a:?}");
            }
            let sx: i32 = p.iter().map(|&(x, _)| i32::from(x)).sum();
            let sy: i32 = p.iter().map(|&(_, y)| i32::from(y)).sum();
            assert_eq!((sx, sy), (0, 0), "{n}");
            assert_eq!(SampleCount::from_count(n.count()), Some(n));
        }
        assert_eq!(SampleCount::from_count(3), None);
        assert_eq!("4x".parse::<SampleCount>(), Ok(SampleCount::X4));
    }
}
