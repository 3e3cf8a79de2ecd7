//! Lights for the Phong and physically based materials: directional (the sun, at infinity),
//! point and spot lights, and how each casts shadows in the rasterizer ([`ShadowSpec`]).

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

/// How a shadow map is filtered when it is looked up (percentage-closer filtering, Reeves,
/// Salesin & Cook 1987: the depth comparisons are filtered, never the depths).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadowFilter {
    /// One comparison with the nearest texel: hard, aliased edges (the tracer's look).
    Hard,
    /// The four nearest comparisons, bilinearly weighted: what GPUs' hardware PCF gives
    /// (`sampler2DShadow` with linear filtering).
    Bilinear,
    /// Nine bilinear lookups one texel apart, averaged: a 4x4-texel footprint with weights
    /// `[1 − f, 1, 1, f]/3` along each axis (a 3-texel box convolved with the bilinear tent).
    #[default]
    Pcf3,
    /// Twenty-five bilinear lookups: a 6x6-texel footprint, `[1 − f, 1, 1, 1, 1, f]/5`.
    Pcf5,
}

impl ShadowFilter {
    /// The width in texels of the box the bilinear lookups are averaged over (0 for the
    /// nearest texel alone).
    pub fn box_width(self) -> u32 {
        match self {
            ShadowFilter::Hard => 0,
            ShadowFilter::Bilinear => 1,
            ShadowFilter::Pcf3 => 3,
            ShadowFilter::Pcf5 => 5,
        }
    }

    /// How far (in texels) from the looked-up point the filter reads: the border a map
    /// needs beyond what it must cover.
    pub fn reach(self) -> u32 {
        self.box_width().div_ceil(2) + 1
    }
}

impl vocab::Vocabulary for ShadowFilter {
    const CONCEPT: &'static str = "shadow filter";
    const ALL: &'static [Self] = &[
        ShadowFilter::Hard,
        ShadowFilter::Bilinear,
        ShadowFilter::Pcf3,
        ShadowFilter::Pcf5,
    ];

    fn name(self) -> &'static str {
        match self {
            ShadowFilter::Hard => "hard",
            ShadowFilter::Bilinear => "bilinear",
            ShadowFilter::Pcf3 => "pcf3",
            ShadowFilter::Pcf5 => "pcf5",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            ShadowFilter::Hard => &["none", "nearest"],
            ShadowFilter::Bilinear => &["pcf", "hardware"],
            _ => &[],
        }
    }

    fn description(self) -> &'static str {
        match self {
            ShadowFilter::Hard => "the nearest texel's comparison: hard, aliased edges",
            ShadowFilter::Bilinear => "four comparisons bilinearly weighted (hardware PCF)",
            ShadowFilter::Pcf3 => "3x3 bilinear lookups averaged (a 4x4-texel footprint)",
            ShadowFilter::Pcf5 => "5x5 bilinear lookups averaged (a 6x6-texel footprint)",
        }
    }
}
vocab::display_and_from_str!(ShadowFilter);

/// The largest shadow map side (a directional or spot light's map; a point light's face).
pub const MAX_SHADOW_SIZE: u32 = 8192;

/// A light's shadow map in the rasterizer (`shadow = { size, bias, filter }`); the tracer
/// casts exact shadow rays instead. Used when `[settings] shadows` (or `--shadows`) is on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSpec {
    /// The map's side in texels (a point light's cube: each face's).
    pub size: u32,
    /// The constant depth bias in texels of the map (their world size at the receiver): what
    /// the receiver's own plane, extrapolated under each filter tap, does not cover
    /// (curved receivers, depth rounding). 1 by default.
    pub bias: f32,
    /// The percentage-closer filter.
    pub filter: ShadowFilter,
}

impl ShadowSpec {
    /// The defaults for `light`: 1024 texels for a directional light's map (fitted to what
    /// the camera sees) and a spot light's, 512 per face of a point light's cube (six of
    /// them: 1.5 times a 1024² map); bias 1 texel; the 3x3 bilinear filter. A software
    /// rasterizer pays for every texel drawn: 2048² costs the showroom's frame about as
    /// much again as 1024² (docs/conventions.md, shadow maps).
    pub fn default_for(light: &Light) -> Self {
        let size = match light {
            Light::Directional { .. } | Light::Spot { .. } => 1024,
            Light::Point { .. } => 512,
        };
        ShadowSpec {
            size,
            bias: 1.0,
            filter: ShadowFilter::default(),
        }
    }
}
