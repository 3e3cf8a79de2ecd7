//! Surface materials, as the rasterizer and the tracer render them.
//!
//! Three kinds: [`Phong`] (lit diffuse + specular, optionally a checker), [`MirrorMaterial`]
//! (chrome: the environment seen in the reflection vector) and [`Glass`] (the environment
//! seen through the refraction vector, blended with the reflection by Fresnel). Planar mirrors
//! are not materials: they are [`crate::Mirror`]s, rendered by the stencil or reflect-first
//! algorithms.

use glam::Vec3;

pub use crate::pbr::Pbr;

use crate::optics;

/// A surface material.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lit with the Phong model.
    Phong(Phong),
    /// Env-mapped perfect mirror (chrome).
    Mirror(MirrorMaterial),
    /// Env-mapped refraction (glass, water, diamond...).
    Glass(Glass),
    /// glTF's physically based metallic-roughness material, lit by the lights and the
    /// environment's image-based lighting (see [`crate::pbr`]).
    Pbr(Box<Pbr>),
}

impl Default for Material {
    fn default() -> Self {
        Material::Phong(Phong::default())
    }
}

impl Material {
    /// The material's kind as the scene file names it: `phong`, `mirror`, `glass` or `pbr`.
    pub fn kind(&self) -> &'static str {
        match self {
            Material::Phong(_) => "phong",
            Material::Mirror(_) => "mirror",
            Material::Glass(_) => "glass",
            Material::Pbr(_) => "pbr",
        }
    }

    /// Whether the material is env-mapped (a mirror or glass: the environment looked up
    /// along one direction per pixel). A [`Pbr`] material is lit by the environment's
    /// image-based lighting instead.
    pub fn uses_environment(&self) -> bool {
        matches!(self, Material::Mirror(_) | Material::Glass(_))
    }
}

/// The Phong model, as `docs/bench-scenes.md` evaluates it per pixel in world space, summed over
/// the lights (colour `c_l`, direction `L` toward the light, `V` toward the eye, `N` the unit
/// normal):
///
/// `kd * (ambient + Σ c_l max(N·L, 0)) + specular * Σ c_l max(R·V, 0)^shininess`,
/// `R = reflect(−L, N)`, the specular term 0 where `N·L <= 0`; no clamp before the output
/// store. `kd` is [`Phong::color`], or the checker's colour at the point when there is one.
#[derive(Clone, Debug, PartialEq)]
pub struct Phong {
    /// Diffuse colour `kd` (linear RGB).
    pub color: Vec3,
    /// Ambient term, a fraction of `kd` (0.15).
    pub ambient: f32,
    /// Specular coefficient `ks`, white (0.35).
    pub specular: f32,
    /// Specular exponent (32).
    pub shininess: f32,
    /// A checker pattern replacing `color`, when set.
    pub checker: Option<Checker>,
}

impl Default for Phong {
    fn default() -> Self {
        Phong {
            color: Vec3::splat(0.8),
            ambient: 0.15,
            specular: 0.35,
            shininess: 32.0,
            checker: None,
        }
    }
}

impl Phong {
    /// The specular lobe `max(R·V, 0)^shininess` for `r_dot_v = R·V`. Whole exponents (the
    /// usual 32 or 64) are raised by repeated squaring: exact enough, and far cheaper per
    /// pixel than `powf`.
    #[inline]
    pub fn specular_lobe(&self, r_dot_v: f32) -> f32 {
        let x = r_dot_v.max(0.0);
        let n = self.shininess;
        if (0.0..=1024.0).contains(&n) && n.fract() == 0.0 {
            // Binary exponentiation, inline: `powi` with an exponent known only at run time
            // is a call into the compiler's runtime library, per pixel.
            let mut e = n as u32;
            let (mut base, mut acc) = (x, if e & 1 != 0 { x } else { 1.0 });
            e >>= 1;
            while e != 0 {
                base *= base;
                if e & 1 != 0 {
                    acc *= base;
                }
                e >>= 1;
            }
            acc
        } else {
            x.powf(n)
        }
    }

    /// [`Phong::specular_lobe`] of four values in SIMD lanes: the same operations, so the
    /// same values.
    #[inline]
    pub fn specular_lobe4(&self, r_dot_v: glam::Vec4) -> glam::Vec4 {
        let n = self.shininess;
        if (0.0..=1024.0).contains(&n) && n.fract() == 0.0 {
            // `f32::max(x, 0)` and MAXPS agree but on NaN, where each gives 0.
            let x = glam::Vec4::select(r_dot_v.cmpgt(glam::Vec4::ZERO), r_dot_v, glam::Vec4::ZERO);
            let mut e = n as u32;
            let (mut base, mut acc) = (x, if e & 1 != 0 { x } else { glam::Vec4::ONE });
            e >>= 1;
            while e != 0 {
                base *= base;
                if e & 1 != 0 {
                    acc *= base;
                }
                e >>= 1;
            }
            acc
        } else {
            glam::Vec4::from_array(r_dot_v.to_array().map(|x| self.specular_lobe(x)))
        }
    }

    /// The diffuse colour `kd` at a point in object space.
    #[inline]
    pub fn diffuse_at(&self, object_point: Vec3) -> Vec3 {
        self.checker
            .as_ref()
            .map_or(self.color, |c| c.color_at(object_point))
    }
}

/// A checker on the object-space x, z coordinates (a floor pattern):
/// `(floor(x / size) + floor(z / size)) mod 2 == 0 ? color_a : color_b` (`docs/bench-scenes.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct Checker {
    /// Edge length of a square cell, in object units (1).
    pub size: f32,
    /// Colour of even cells (0.75, 0.75, 0.72).
    pub color_a: Vec3,
    /// Colour of odd cells (0.25, 0.25, 0.30).
    pub color_b: Vec3,
}

impl Default for Checker {
    fn default() -> Self {
        Checker {
            size: 1.0,
            color_a: Vec3::new(0.75, 0.75, 0.72),
            color_b: Vec3::new(0.25, 0.25, 0.30),
        }
    }
}

impl Checker {
    /// The checker's colour at a point in object space.
    #[inline]
    pub fn color_at(&self, p: Vec3) -> Vec3 {
        let cell = (p.x / self.size).floor() + (p.z / self.size).floor();
        if cell.rem_euclid(2.0) == 0.0 {
            self.color_a
        } else {
            self.color_b
        }
    }

    /// [`Checker::color_at`] of four points, one per lane: the same operations per lane, so
    /// the same colours. The cell index is a whole number (or ±∞, NaN), and for those
    /// `rem_euclid(2) == 0` is `cell − 2⌊cell / 2⌋ == 0` exactly.
    #[inline]
    pub fn color_at4(&self, p: &envmap::lanes::Vec3x4) -> envmap::lanes::Vec3x4 {
        use envmap::lanes::Vec3x4;
        use glam::Vec4;
        let size = Vec4::splat(self.size);
        let cell = (p.x / size).floor() + (p.z / size).floor();
        let even = (cell - (cell * 0.5).floor() * 2.0).cmpeq(Vec4::ZERO);
        Vec3x4::select(
            even,
            Vec3x4::splat(self.color_a),
            Vec3x4::splat(self.color_b),
        )
    }
}

/// How a chrome surface turns its reflection vector into an environment lookup.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MirrorShading {
    /// World-space `R = reflect(I, N)` looked up in a cube map (the scene environment or the
    /// object's dynamic cube map): `texture(cube, R)`.
    #[default]
    Reflect,
    /// Eye-space `R` looked up in a sphere map (GL_SPHERE_MAP):
    /// `m = 2 sqrt(Rx² + Ry² + (Rz + 1)²)`, `uv = R.xy / m + 1/2`. The sphere map comes from
    /// the object's environment ([`crate::ObjectEnvironment::SphereMap`]).
    SphereMap,
}

/// Env-mapped chrome: colour = `tint * env(R)`.
#[derive(Clone, Debug, PartialEq)]
pub struct MirrorMaterial {
    /// Multiplies the reflection (1, 1, 1: a perfect mirror; a metal's colour otherwise).
    pub tint: Vec3,
    /// Cube-map reflection or sphere-map lookup.
    pub shading: MirrorShading,
}

impl Default for MirrorMaterial {
    fn default() -> Self {
        MirrorMaterial {
            tint: Vec3::ONE,
            shading: MirrorShading::Reflect,
        }
    }
}

/// An index of refraction: one for all wavelengths, or one per colour channel, which
/// disperses light (each channel refracts by its own index).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ior {
    /// One index.
    Scalar(f32),
    /// Per channel (red, green, blue): dispersion.
    Rgb(Vec3),
}

impl Ior {
    /// The seed's named index (vacuum, air, water, glass, plastic, diamond), see
    /// [`optics::IOR_TABLE`].
    pub fn named(name: &str) -> Option<Ior> {
        optics::ior_by_name(name).map(Ior::Scalar)
    }

    /// The index per channel (the scalar repeated).
    pub fn rgb(&self) -> Vec3 {
        match *self {
            Ior::Scalar(n) => Vec3::splat(n),
            Ior::Rgb(v) => v,
        }
    }

    /// One representative index: the scalar, or the green channel's.
    pub fn mean(&self) -> f32 {
        match *self {
            Ior::Scalar(n) => n,
            Ior::Rgb(v) => v.y,
        }
    }

    /// Whether the channels differ (the glass disperses).
    pub fn is_dispersive(&self) -> bool {
        matches!(*self, Ior::Rgb(v) if v.x != v.y || v.y != v.z)
    }
}

/// How many refracting interfaces the env-mapped lookup models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interfaces {
    /// The lecture's refractive env mapping: refract once at the front surface and look the
    /// environment up along `T` (the ray "does not exit", as `docs/bench-scenes.md` refract does).
    #[default]
    Single,
    /// Refract in and out again (through a second surface: the back of the object, found by
    /// the tracer or approximated by the rasterizer), then look up.
    Double,
}

/// Env-mapped glass. The surrounding medium is vacuum (index 1), so the ratio at entry is
/// `eta = 1 / ior`. With Fresnel the colour is `tint * mix(env(T), env(R), F)` with Schlick's
/// `F = F0 + (1 − F0)(1 − cos θ)^5`, `F0 = ((1 − ior)/(1 + ior))²`; without it,
/// `tint * env(T)` (and `env(R)` on total internal reflection).
#[derive(Clone, Debug, PartialEq)]
pub struct Glass {
    /// Index of refraction (1.5).
    pub ior: Ior,
    /// Multiplies what is seen through the glass (1, 1, 1: clear).
    pub tint: Vec3,
    /// Blend in the reflection by Schlick's Fresnel (on).
    pub fresnel: bool,
    /// One refraction or two (single).
    pub interfaces: Interfaces,
}

impl Default for Glass {
    fn default() -> Self {
        Glass {
            ior: Ior::Scalar(1.5),
            tint: Vec3::ONE,
            fresnel: true,
            interfaces: Interfaces::Single,
        }
    }
}

impl Glass {
    /// Schlick's `F0` for light arriving from vacuum, per channel.
    pub fn f0(&self) -> Vec3 {
        self.ior.rgb().map(|n| optics::schlick_f0(1.0, n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checker_in_lanes_is_the_scalar_checker() {
        use envmap::lanes::Vec3x4;
        // Cell edges (exact multiples of the size, and a float either side), negative cells,
        // signed zeros, huge and non-finite coordinates, and a non-unit size.
        let mut xs = vec![
            0.0f32,
            -0.0,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        xs.extend([16_777_216.0f32, 16_777_217.0, 33_554_434.0, -16_777_218.0]);
        for k in -40..40 {
            let x = k as f32 * 0.35;
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        for size in [1.0f32, 0.35, 3.0] {
            let c = Checker {
                size,
                ..Checker::default()
            };
            let mut points = Vec::new();
            for (i, &x) in xs.iter().enumerate() {
                points.push(Vec3::new(x, 0.5, xs[(i * 7 + 3) % xs.len()]));
            }
            let mut odd = 0;
            for lanes in points.chunks_exact(4) {
                let p = [lanes[0], lanes[1], lanes[2], lanes[3]];
                let got = c.color_at4(&Vec3x4::from_array(p)).to_array();
                for (q, g) in p.iter().zip(got) {
                    let want = c.color_at(*q);
                    assert_eq!(g, want, "size {size}, point {q}");
                    odd += usize::from(want == c.color_b);
                }
            }
            assert!(
                odd > 40 && odd < points.len() - 40,
                "size {size}: {odd} odd cells"
            );
        }
    }

    #[test]
    fn specular_lobe_matches_powf() {
        for n in [0.0f32, 1.0, 2.0, 5.0, 32.0, 64.0, 100.0, 1024.0, 12.5] {
            let m = Phong {
                shininess: n,
                ..Phong::default()
            };
            for k in 0..=200 {
                let x = k as f32 / 200.0;
                let (got, want) = (m.specular_lobe(x), x.powf(n));
                assert!(
                    (got - want).abs() <= 5e-5 * want.max(1e-30) + 1e-30,
                    "{x}^{n}: {got} vs {want}"
                );
            }
            // Negative R·V gives no highlight (0^0 = 1 is GL's pow too).
            assert_eq!(m.specular_lobe(-0.5), 0.0f32.powf(n));
        }
    }
}
