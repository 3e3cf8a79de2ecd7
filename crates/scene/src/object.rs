//! Objects: a mesh placed in the world with a material.

use std::sync::Arc;

use glam::{DMat3, DMat4, Mat3, Mat4, Vec3};

use crate::environment::ObjectEnvironment;
use crate::material::Material;
use crate::mesh::{Aabb, Mesh};

/// A mesh placed in the world with a material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Its name (from the file, or `object N`).
    pub name: String,
    /// The mesh in object space; objects using the same mesh share it.
    pub mesh: Arc<Mesh>,
    /// Object to world: `T · R · S` (translate, rotate, scale), see [`trs`], or a matrix given
    /// in the file.
    pub transform: Mat4,
    /// Its material.
    pub material: Material,
    /// Which environment it reflects or refracts (mirror and glass only).
    pub environment: ObjectEnvironment,
}

impl Object {
    /// The inverse transpose of the transform's 3x3 part, which maps normals.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.transform).inverse().transpose()
    }

    /// The world-space bounding box (of the object-space box's corners).
    pub fn world_bounds(&self) -> Aabb {
        self.mesh.bounds().transformed(self.transform)
    }

    /// The world-space centre of its bounding box: where a dynamic cube map is rendered from.
    pub fn center(&self) -> Vec3 {
        self.transform.transform_point3(self.mesh.bounds().center())
    }
}

/// Rotation from Euler angles in degrees, about the fixed world axes x first, then y, then z:
/// `R = Rz(z) · Ry(y) · Rx(x)` with the right-handed `Rx`, `Ry`, `Rz` (positive angles turn
/// counter-clockwise looking down the axis toward the origin;
/// `Ry(a) = [[cos a, 0, sin a], [0, 1, 0], [−sin a, 0, cos a]]` as in `docs/bench-scenes.md`).
/// Computed in f64 and rounded once, as the benchmark's reference builds its matrices.
pub fn euler_xyz_degrees(degrees: Vec3) -> Mat3 {
    let r = degrees.as_dvec3() * (std::f64::consts::PI / 180.0);
    (DMat3::from_rotation_z(r.z) * DMat3::from_rotation_y(r.y) * DMat3::from_rotation_x(r.x))
        .as_mat3()
}

/// Rotation by `degrees` about `axis` (right-handed; the axis need not be unit length, and a
/// zero axis gives no rotation).
pub fn axis_angle_degrees(axis: Vec3, degrees: f32) -> Mat3 {
    match axis.as_dvec3().try_normalize() {
        Some(a) => DMat3::from_axis_angle(a, (degrees as f64).to_radians()).as_mat3(),
        None => Mat3::IDENTITY,
    }
}

/// `T(translate) · R(rotation) · S(scale)`: scale first, then rotate, then translate
/// (multiplied in f64, rounded once).
pub fn trs(translate: Vec3, rotation: Mat3, scale: Vec3) -> Mat4 {
    let t = DMat4::from_translation(translate.as_dvec3());
    let r = DMat4::from_mat3(rotation.as_dmat3());
    let s = DMat4::from_scale(scale.as_dvec3());
    (t * r * s).as_mat4()
}
