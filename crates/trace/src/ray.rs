//! Rays: an origin, a unit direction and the interval of distances that counts as a hit.

use glam::Vec3;

/// A ray `origin + t · dir` for `t` in `[t_min, t_max]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where it starts.
    pub origin: Vec3,
    /// Its direction, unit length.
    pub dir: Vec3,
    /// The nearest distance that counts as a hit.
    pub t_min: f32,
    /// The farthest distance that counts as a hit (`f32::INFINITY` for unbounded rays).
    pub t_max: f32,
}

impl Ray {
    /// An unbounded ray from `origin` along `dir` (normalized here; a zero or non-finite
    /// direction becomes +z, so a bad input never poisons a whole image with NaN).
    pub fn new(origin: Vec3, dir: Vec3) -> Ray {
        Ray {
            origin,
            dir: dir.normalize_or(Vec3::Z),
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// The same ray limited to `[t_min, t_max]`.
    pub fn with_range(self, t_min: f32, t_max: f32) -> Ray {
        Ray {
            t_min,
            t_max,
            ..self
        }
    }

    /// The point at distance `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}
