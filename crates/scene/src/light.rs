//! Lights for the Phong and physically based materials: directional (the sun, at infinity),
//! point and spot lights.

use glam::Vec3;

/// A light. Colours are linear RGB already multiplied by the file's `intensity`.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Light from a direction, the same everywhere.
    Directional {
        /// Unit vector pointing TOWARD the light (`L` of the Phong model).
        direction: Vec3,
        /// Its colour times intensity.
        color: Vec3,
    },
    /// Light from a point.
    Point {
        /// Where the light is.
        position: Vec3,
        /// Its colour times intensity.
        color: Vec3,
        /// How it fades with distance (none by default).
        attenuation: Attenuation,
    },
    /// A point light limited to a cone (glTF `KHR_lights_punctual`'s spot light).
    Spot {
        /// Where the light is.
        position: Vec3,
        /// Unit vector the cone's axis points along (away from the light).
        axis: Vec3,
        /// Its colour times intensity.
        color: Vec3,
        /// How it fades with distance (none by default).
        attenuation: Attenuation,
        /// Cosine of the half-angle inside which the light is full.
        cos_inner: f32,
        /// Cosine of the half-angle outside which there is none.
        cos_outer: f32,
    },
}

/// The spot light's falloff between its cones, as `KHR_lights_punctual` recommends:
/// `t = clamp((cos θ − cos_outer) / (cos_inner − cos_outer), 0, 1)`, then `t²`
/// (`cos θ` between the axis and the direction from the light to the point).
#[inline]
pub fn spot_falloff(cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer).max(1e-4)).clamp(0.0, 1.0);
    t * t
}

/// OpenGL's fixed-function attenuation `1 / (constant + linear d + quadratic d²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// Constant term (1).
    pub constant: f32,
    /// Linear term (0).
    pub linear: f32,
    /// Quadratic term (0; 1 with constant 0 is the physical inverse square).
    pub quadratic: f32,
}

impl Default for Attenuation {
    fn default() -> Self {
        Attenuation {
            constant: 1.0,
            linear: 0.0,
            quadratic: 0.0,
        }
    }
}

impl Attenuation {
    /// The factor at distance `d` (the denominator floored at a tiny positive value).
    pub fn factor(&self, d: f32) -> f32 {
        1.0 / (self.constant + self.linear * d + self.quadratic * d * d).max(1e-12)
    }
}

impl Light {
    /// The light's colour (times intensity).
    pub fn color(&self) -> Vec3 {
        match self {
            Light::Directional { color, .. }
            | Light::Point { color, .. }
            | Light::Spot { color, .. } => *color,
        }
    }

    /// The unit vector from `p` toward the light and the light's colour arriving at `p`
    /// (attenuated for a point light).
    pub fn incident(&self, p: Vec3) -> (Vec3, Vec3) {
        match self {
            Light::Directional { direction, color } => (*direction, *color),
            Light::Point {
                position,
                color,
                attenuation,
            } => {
                let d = *position - p;
                let dist = d.length();
                (d.normalize_or(Vec3::Y), *color * attenuation.factor(dist))
            }
            Light::Spot {
                position,
                axis,
                color,
                attenuation,
                cos_inner,
                cos_outer,
            } => {
                let d = *position - p;
                let dist = d.length();
                let l = d.normalize_or(Vec3::Y);
                let cone = spot_falloff(-l.dot(*axis), *cos_inner, *cos_outer);
                (l, *color * (attenuation.factor(dist) * cone))
            }
        }
    }

    /// How far the light is from `p` (infinite for a directional light): where a shadow
    /// ray toward it ends.
    pub fn distance(&self, p: Vec3) -> f32 {
        match self {
            Light::Directional { .. } => f32::INFINITY,
            Light::Point { position, .. } | Light::Spot { position, .. } => {
                (*position - p).length()
            }
        }
    }
}
