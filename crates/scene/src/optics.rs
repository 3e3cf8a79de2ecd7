//! The optics of the lecture (`seed/`), shared by the rasterizer's shaders and the tracer so
//! both compute exactly the same directions and weights.
//!
//! Vector conventions (docs/conventions.md): `N` is the unit normal; in [`reflect`] `I` points from the
//! surface TOWARD the eye, as in the seed; in [`refract`] and [`reflect_incident`] `i` is the
//! incident direction, travelling TOWARD the surface (GLSL's convention).

use glam::Vec3;

/// The seed's table of refractive indices ("Snell's law" slide), names in lower case.
pub const IOR_TABLE: [(&str, f32); 6] = [
    ("vacuum", 1.0),
    ("air", 1.0003),
    ("water", 1.3333),
    ("glass", 1.5),
    ("plastic", 1.5),
    ("diamond", 2.417),
];

/// The seed's index for a name (case-insensitive), from [`IOR_TABLE`].
pub fn ior_by_name(name: &str) -> Option<f32> {
    IOR_TABLE
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|&(_, v)| v)
}

/// The seed's reflection: `R = 2N(N·I) − I`, with `I` the unit vector from the surface toward
/// the eye and `N` the unit normal. `R` points away from the surface.
pub fn reflect(n: Vec3, i_to_eye: Vec3) -> Vec3 {
    2.0 * n.dot(i_to_eye) * n - i_to_eye
}

/// GLSL's `reflect(i, n) = i − 2(n·i)n` for an incident direction `i` travelling toward the
/// surface; equal to [`reflect`]`(n, −i)`.
pub fn reflect_incident(i: Vec3, n: Vec3) -> Vec3 {
    i - 2.0 * n.dot(i) * n
}

/// The seed's refraction: `i` the unit incident direction (toward the surface), `n` the unit
/// normal on the incident side (`i·n < 0`), `r = n1/n2`; `w = −(i·n) r`,
/// `k = sqrt(1 + (w − r)(w + r))`, `t = r i + (w − k) n`. `None` when the radicand is
/// negative: total internal reflection (reflect instead).
pub fn refract(i: Vec3, n: Vec3, r: f32) -> Option<Vec3> {
    let w = -i.dot(n) * r;
    let radicand = 1.0 + (w - r) * (w + r);
    if radicand < 0.0 {
        return None;
    }
    let k = radicand.sqrt();
    Some(r * i + (w - k) * n)
}

/// GLSL's `refract(i, n, eta)` exactly as the GLSL specification writes it (the zero vector on
/// total internal reflection), for shaders ported from GLSL and to check [`refract`] against.
pub fn refract_glsl(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    if k < 0.0 {
        Vec3::ZERO
    } else {
        eta * i - (eta * d + k.sqrt()) * n
    }
}

/// Schlick's reflectance at normal incidence between media `n1` and `n2`:
/// `F0 = ((n1 − n2)/(n1 + n2))²` (C. Schlick, "An inexpensive BRDF model for physically-based
/// rendering", Computer Graphics Forum 13(3), 1994). 0.04 for vacuum to glass (1.5).
pub fn schlick_f0(n1: f32, n2: f32) -> f32 {
    let f = (n1 - n2) / (n1 + n2);
    f * f
}

/// Schlick's Fresnel approximation `F = F0 + (1 − F0)(1 − cos θ)^5`, `cos θ` the cosine of
/// the angle of incidence (clamped to [0, 1]).
pub fn schlick(cos_theta: f32, f0: f32) -> f32 {
    let m = (1.0 - cos_theta.clamp(0.0, 1.0)).powi(5);
    f0 + (1.0 - f0) * m
}

/// The exact Fresnel reflectance of unpolarized light at a smooth dielectric interface (the
/// mean of the s and p reflectances, Fresnel's equations; e.g. Pharr, Jakob and Humphreys,
/// *Physically Based Rendering*, 4th ed., section 9.3). `cos_i` is the cosine of the angle of
/// incidence, light going from `n1` into `n2`; 1 on total internal reflection. For the tracer.
pub fn fresnel_dielectric(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The critical angle (radians) for light going from `n1` into a less dense `n2`, beyond
/// which it is totally reflected: `asin(n2 / n1)`; `None` when `n2 >= n1`.
pub fn critical_angle(n1: f32, n2: f32) -> Option<f32> {
    (n2 < n1).then(|| (n2 / n1).asin())
}
