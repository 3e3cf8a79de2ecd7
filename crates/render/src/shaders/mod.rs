//! The programmable stages of every technique, one shader per file: lit surfaces (Phong and
//! physically based), the sky, env-mapped chrome and glass, flat colour for mirror passes.

mod envmapped;
mod flat;
mod pbr;
mod phong;
mod sky;

pub(crate) use envmapped::VertexLookup;
pub use envmapped::{Coordinates, EnvMappedShader, Optics, PerPixel, PerVertex, exit_direction};
pub use flat::FlatShader;
pub use pbr::{PbrShader, ShaderIbl};
pub use phong::PhongShader;
pub use sky::SkyShader;

use envmap::lanes::Vec3x4;
use glam::{Mat3, Mat4, Vec3, Vec4};
use scene::Light;

/// The lights of a world, shared by its draws.
pub type Lights = std::sync::Arc<[ShaderLight]>;

/// A light as a shader uses it, already in the coordinates of the world being drawn.
#[derive(Clone, Copy, Debug)]
pub enum ShaderLight {
    /// Unit direction toward the light, and colour.
    Directional(Vec3, Vec3),
    /// Position, colour and attenuation `(constant, linear, quadratic)`.
    Point(Vec3, Vec3, Vec3),
    /// A point light in a cone: position, colour, attenuation, and the cone's unit axis
    /// with the cosines of its inner and outer half-angles ([`scene::light::spot_falloff`]).
    Spot(Vec3, Vec3, Vec3, Vec3, f32, f32),
}

impl ShaderLight {
    /// The scene's light seen through the mirror transform `x`: the light is part of the
    /// mirrored world (docs/bench-scenes.md: `mat3(X) L`).
    pub fn from_scene(light: &Light, x: Mat4) -> Self {
        match light {
            Light::Directional { direction, color } => {
                ShaderLight::Directional((Mat3::from_mat4(x) * *direction).normalize(), *color)
            }
            Light::Point {
                position,
                color,
                attenuation,
            } => ShaderLight::Point(
                x.transform_point3(*position),
                *color,
                Vec3::new(
                    attenuation.constant,
                    attenuation.linear,
                    attenuation.quadratic,
                ),
            ),
            Light::Spot {
                position,
                axis,
                color,
                attenuation,
                cos_inner,
                cos_outer,
            } => ShaderLight::Spot(
                x.transform_point3(*position),
                *color,
                Vec3::new(
                    attenuation.constant,
                    attenuation.linear,
                    attenuation.quadratic,
                ),
                (Mat3::from_mat4(x) * *axis).normalize(),
                *cos_inner,
                *cos_outer,
            ),
        }
    }

    /// Unit vector from `p` toward the light, and the colour arriving there.
    #[inline]
    pub fn incident(&self, p: Vec3) -> (Vec3, Vec3) {
        match *self {
            ShaderLight::Directional(d, c) => (d, c),
            ShaderLight::Point(pos, c, att) => {
                let d = pos - p;
                let dist = d.length();
                let f = 1.0 / (att.x + att.y * dist + att.z * dist * dist).max(1e-12);
                (d / dist.max(1e-20), c * f)
            }
            ShaderLight::Spot(pos, c, att, axis, cos_inner, cos_outer) => {
                let d = pos - p;
                let dist = d.length();
                let f = 1.0 / (att.x + att.y * dist + att.z * dist * dist).max(1e-12);
                let l = d / dist.max(1e-20);
                let cone = scene::light::spot_falloff(-l.dot(axis), cos_inner, cos_outer);
                (l, c * (f * cone))
            }
        }
    }
}

impl ShaderLight {
    /// [`ShaderLight::incident`] at four points in SIMD lanes: unit vectors toward the light
    /// and the colours arriving there.
    #[inline(always)]
    pub fn incident4(&self, p: &Vec3x4) -> (Vec3x4, Vec3x4) {
        match *self {
            ShaderLight::Directional(d, c) => (Vec3x4::splat(d), Vec3x4::splat(c)),
            ShaderLight::Point(pos, c, att) => {
                let d = Vec3x4::splat(pos) - *p;
                let dist = d.dot(d).sqrt();
                let f = Vec4::ONE
                    / (Vec4::splat(att.x) + att.y * dist + att.z * dist * dist)
                        .max(Vec4::splat(1e-12));
                (
                    d.scale(Vec4::ONE / dist.max(Vec4::splat(1e-20))),
                    Vec3x4::splat(c).scale(f),
                )
            }
            ShaderLight::Spot(pos, c, att, axis, cos_inner, cos_outer) => {
                let d = Vec3x4::splat(pos) - *p;
                let dist = d.dot(d).sqrt();
                let f = Vec4::ONE
                    / (Vec4::splat(att.x) + att.y * dist + att.z * dist * dist)
                        .max(Vec4::splat(1e-12));
                let l = d.scale(Vec4::ONE / dist.max(Vec4::splat(1e-20)));
                // The cone as the scalar path computes it, lane by lane.
                let cos = (-l.dot(Vec3x4::splat(axis))).to_array();
                let cone = Vec4::from_array(
                    cos.map(|c| scene::light::spot_falloff(c, cos_inner, cos_outer)),
                );
                (l, Vec3x4::splat(c).scale(f * cone))
            }
        }
    }
}

/// The world-to-clip matrix and the eye every shader of a view shares.
#[derive(Clone, Copy, Debug)]
pub struct ViewUniforms {
    /// Projection times view.
    pub view_proj: Mat4,
    /// The (real) eye position: it does not move when a mirrored world is drawn.
    pub eye: Vec3,
}

/// Where a mirror transform puts an object: its model matrix and the matrix for normals.
#[derive(Clone, Copy, Debug)]
pub struct ModelUniforms {
    /// Object to (possibly mirrored) world.
    pub model: Mat4,
    /// `inverse(mat3(model))ᵀ`: keeps normals perpendicular under non-uniform scale.
    pub normal: Mat3,
}

impl ModelUniforms {
    /// The uniforms of model matrix `m`.
    pub fn new(m: Mat4) -> Self {
        ModelUniforms {
            model: m,
            normal: Mat3::from_mat4(m).inverse().transpose(),
        }
    }
}

/// Full-screen triangle corner `i` at NDC depth `z` (w = 1).
pub(crate) fn fullscreen_corner(i: u32, z: f32) -> Vec4 {
    match i {
        0 => Vec4::new(-1.0, -1.0, z, 1.0),
        1 => Vec4::new(3.0, -1.0, z, 1.0),
        _ => Vec4::new(-1.0, 3.0, z, 1.0),
    }
}
