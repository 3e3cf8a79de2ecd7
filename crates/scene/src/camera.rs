//! The camera: a perspective look-at camera, and an orbit around its target for turntables.
//!
//! Conventions (docs/conventions.md): right-handed world, +y up, the camera looks down its −z axis;
//! glam's right-handed look-at and [0, 1]-depth perspective (`Mat4::look_at_rh` and
//! `Mat4::perspective_rh` before glam 0.34), which equal `gluLookAt` and `gluPerspective` up
//! to the depth range.

use glam::{Mat4, Quat, Vec3};

/// A perspective camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Where the camera is.
    pub eye: Vec3,
    /// The point it looks at.
    pub target: Vec3,
    /// The up direction (need not be perpendicular to the view direction, nor unit length).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_degrees: f32,
    /// Distance to the near clip plane (> 0).
    pub near: f32,
    /// Distance to the far clip plane (> near).
    pub far: f32,
    /// A turntable path, for animations.
    pub animation: Option<CameraAnimation>,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0,
            animation: None,
        }
    }
}

/// A camera path: the eye orbits the target about the up axis through the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraAnimation {
    /// Number of frames in the path (>= 1).
    pub frames: u32,
    /// Total angle turned over the path, in degrees (360: a full turn; frame `frames` would
    /// equal frame 0, so it is not part of the path). Positive turns counter-clockwise seen
    /// from above (right-handed about `up`).
    pub degrees: f32,
}

impl Camera {
    /// The world-to-view matrix: right-handed look-at (`glam::camera::rh::view::look_at_mat4`,
    /// glam 0.33's `Mat4::look_at_rh`), equal to `gluLookAt(eye, target, up)`.
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// The view-to-clip matrix for a width / height `aspect`: right-handed perspective with
    /// depth in [0, 1] (near → 0, far → 1), y up (`glam::camera::rh::proj::directx::perspective`,
    /// glam 0.33's `Mat4::perspective_rh`).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(
            self.fov_y_degrees.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }

    /// `projection(aspect) * view()`.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// The unit view direction, from the eye to the target.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize_or_zero()
    }

    /// The camera orbited about the axis through the target along `up` by `angle_radians`
    /// (counter-clockwise seen from the up side): the eye turns, target and up stay.
    pub fn orbit(&self, angle_radians: f32) -> Camera {
        let axis = self.up.normalize_or(Vec3::Y);
        let q = Quat::from_axis_angle(axis, angle_radians);
        Camera {
            eye: self.target + q * (self.eye - self.target),
            ..self.clone()
        }
    }

    /// Frame `i` of `n` of a full turn: [`Camera::orbit`] by `2 pi i / n` (`n = 0` counts
    /// as 1).
    pub fn turntable_frame(&self, i: u32, n: u32) -> Camera {
        self.orbit(std::f32::consts::TAU * i as f32 / n.max(1) as f32)
    }

    /// Number of frames of the camera's path: `animation.frames`, or 1 without one.
    pub fn frame_count(&self) -> u32 {
        self.animation.map_or(1, |a| a.frames.max(1))
    }

    /// Frame `i` of the camera's path ([`CameraAnimation`]): the orbit by
    /// `degrees * i / frames`; the camera itself without an animation.
    pub fn frame(&self, i: u32) -> Camera {
        match self.animation {
            Some(a) => self.orbit((a.degrees * i as f32 / a.frames.max(1) as f32).to_radians()),
            None => self.clone(),
        }
    }
}
