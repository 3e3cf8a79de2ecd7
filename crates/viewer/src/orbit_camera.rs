//! The orbit camera: orbit, pan and zoom about the target, editing a [`scene::Camera`].

use glam::{Quat, Vec3};
use scene::Camera;

/// Radians of orbit per pixel dragged.
pub const ORBIT_RADIANS_PER_PIXEL: f32 = 0.01;
/// Distance factor per wheel step (one line): 10 % closer.
pub const ZOOM_PER_STEP: f32 = 0.9;
/// The eye stays this far from the horizon of the target (degrees), so the view never
/// looks straight along `up`, where a look-at camera has no defined orientation.
pub const MAX_ELEVATION_DEGREES: f32 = 89.0;

/// An orbit camera: the eye turns about the target (left drag), target and eye move together
/// (pan), the eye moves along the view line (zoom). It edits a [`scene::Camera`] in place,
/// so the untouched camera is exactly the scene's.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitCamera {
    home: Camera,
    camera: Camera,
}

impl OrbitCamera {
    /// A controller starting at (and resetting to) `home`.
    pub fn new(home: Camera) -> OrbitCamera {
        OrbitCamera {
            camera: home.clone(),
            home,
        }
    }

    /// The current camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The camera it resets to.
    pub fn home(&self) -> &Camera {
        &self.home
    }

    /// Back to the scene's camera.
    pub fn reset(&mut self) {
        self.camera = self.home.clone();
    }

    /// Replaces the current camera (a turntable position frozen by the user).
    pub fn set(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Distance from the eye to the target.
    pub fn distance(&self) -> f32 {
        (self.camera.eye - self.camera.target).length()
    }

    /// The eye's angle above the plane through the target perpendicular to `up`, in radians.
    pub fn elevation(&self) -> f32 {
        let up = self.camera.up.normalize_or(Vec3::Y);
        let o = (self.camera.eye - self.camera.target).normalize_or_zero();
        o.dot(up).clamp(-1.0, 1.0).asin()
    }

    /// Turns the eye about the target: `yaw` about `up` (positive: counter-clockwise seen
    /// from above, as [`Camera::orbit`]), then `pitch` up (positive raises the eye), the
    /// elevation clamped to ±[`MAX_ELEVATION_DEGREES`].
    pub fn orbit(&mut self, yaw: f32, pitch: f32) {
        if yaw != 0.0 {
            self.camera = self.camera.orbit(yaw);
        }
        if pitch != 0.0 {
            let limit = MAX_ELEVATION_DEGREES.to_radians();
            let now = self.elevation();
            let delta = (now + pitch).clamp(-limit, limit) - now;
            let up = self.camera.up.normalize_or(Vec3::Y);
            let offset = self.camera.eye - self.camera.target;
            // o x up turns o toward up for a positive angle (right-handed).
            let axis = offset
                .cross(up)
                .try_normalize()
                .unwrap_or_else(|| up.any_orthonormal_vector());
            self.camera.eye = self.camera.target + Quat::from_axis_angle(axis, delta) * offset;
        }
    }

    /// Moves eye and target together by `(dx, dy)` pixels of a view `viewport_height`
    /// pixels tall, so that points at the target's depth follow the cursor: right and down
    /// on the screen move the scene right and down.
    pub fn pan(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        let c = &self.camera;
        let forward = c.forward();
        let Some(right) = forward.cross(c.up).try_normalize() else {
            return;
        };
        let screen_up = right.cross(forward);
        let world_per_pixel = 2.0 * self.distance() * (c.fov_y_degrees.to_radians() * 0.5).tan()
            / viewport_height.max(1.0);
        let shift = (-dx * right + dy * screen_up) * world_per_pixel;
        self.camera.eye += shift;
        self.camera.target += shift;
    }

    /// The range of eye-to-target distances zoom keeps to: not through the near plane nor
    /// the target, not beyond half the far plane, and within 1/50 .. 50 times the scene's.
    pub fn distance_range(&self) -> (f32, f32) {
        let home = (self.home.eye - self.home.target).length().max(1e-6);
        let lo = (0.02 * home).max(2.0 * self.home.near);
        let hi = (50.0 * home).min(0.5 * self.home.far).max(lo);
        (lo, hi)
    }

    /// Moves the eye along the view line: `steps` > 0 closer (×[`ZOOM_PER_STEP`] per step),
    /// < 0 farther, clamped to [`OrbitCamera::distance_range`].
    pub fn zoom(&mut self, steps: f32) {
        let d = self.distance();
        if d <= 0.0 || !steps.is_finite() {
            return;
        }
        let (lo, hi) = self.distance_range();
        let new = (d * ZOOM_PER_STEP.powf(steps)).clamp(lo, hi);
        let c = &mut self.camera;
        c.eye = c.target + (c.eye - c.target) * (new / d);
    }
}
