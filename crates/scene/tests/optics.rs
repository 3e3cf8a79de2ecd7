//! The lecture's optics: reflection, refraction against Snell's law, total internal
//! reflection, GLSL equivalence, Fresnel, and the seed's table of indices.

use glam::Vec3;
use scene::Ior;
use scene::optics::{
    IOR_TABLE, critical_angle, fresnel_dielectric, ior_by_name, reflect, reflect_incident, refract,
    refract_glsl, schlick, schlick_f0,
};

/// A small deterministic generator (64-bit LCG, Knuth's MMIX constants), so the sampled
/// directions are the same on every run.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.next(), self.next(), self.next()) * 2.0 - 1.0;
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// The incident direction making angle `theta` with −n, in the x-y plane, for n = +y.
fn incident(theta: f32) -> Vec3 {
    Vec3::new(theta.sin(), -theta.cos(), 0.0)
}

#[test]
fn the_seed_table_of_indices() {
    let expect = [
        ("vacuum", 1.0),
        ("air", 1.0003),
        ("water", 1.3333),
        ("glass", 1.5),
        ("plastic", 1.5),
        ("diamond", 2.417),
    ];
    assert_eq!(IOR_TABLE, expect);
    assert_eq!(ior_by_name("Diamond"), Some(2.417));
    assert_eq!(ior_by_name("unobtainium"), None);
    assert_eq!(Ior::named("water"), Some(Ior::Scalar(1.3333)));
}

#[test]
fn reflection_mirrors_the_eye_vector_about_the_normal() {
    let mut rng = Lcg(1);
    for _ in 0..1000 {
        let n = rng.unit();
        let mut i = rng.unit();
        if i.dot(n) < 0.0 {
            i = -i; // I points from the surface toward the eye, on the normal's side
        }
        let r = reflect(n, i);
        assert!((r.length() - 1.0).abs() < 1e-5);
        // Equal angles, coplanar, on the same side.
        assert!((r.dot(n) - i.dot(n)).abs() < 1e-5);
        assert!(n.cross(i).dot(r).abs() < 1e-5);
        // R + I is along N: R = 2N(N·I) − I.
        assert!((r + i - 2.0 * n.dot(i) * n).length() < 1e-5);
        // GLSL's reflect takes the incident direction −I.
        assert!((reflect_incident(-i, n) - r).length() < 1e-6);
    }
    // Head on, the reflection comes straight back.
    assert_eq!(reflect(Vec3::Y, Vec3::Y), Vec3::Y);
}

#[test]
fn refraction_obeys_snells_law() {
    let n = Vec3::Y;
    let pairs = [
        (1.0, 1.5),
        (1.0, 1.3333),
        (1.0, 2.417),
        (1.5, 1.0),
        (1.3333, 1.5),
        (2.417, 1.0),
    ];
    for (n1, n2) in pairs {
        for k in 0..90 {
            let theta_i = (k as f32).to_radians();
            let i = incident(theta_i);
            let r = n1 / n2;
            match refract(i, n, r) {
                Some(t) => {
                    assert!(
                        (t.length() - 1.0).abs() < 1e-5,
                        "{n1}->{n2} at {k}°: |t| = {}",
                        t.length()
                    );
                    assert!(t.dot(n) < 0.0, "t goes through the surface");
                    assert!(t.z.abs() < 1e-6, "t stays in the plane of incidence");
                    let sin_t = t.cross(-n).length();
                    // n1 sin θi = n2 sin θt.
                    assert!(
                        (n1 * theta_i.sin() - n2 * sin_t).abs() < 2e-5,
                        "{n1}->{n2} at {k}°: {} vs {}",
                        n1 * theta_i.sin(),
                        n2 * sin_t
                    );
                    // It bends toward the normal going into the denser medium.
                    assert!(if n2 > n1 {
                        sin_t <= theta_i.sin() + 1e-6
                    } else {
                        sin_t >= theta_i.sin() - 1e-6
                    });
                }
                None => {
                    assert!(
                        n1 > n2,
                        "total internal reflection only from the denser side"
                    );
                    assert!(
                        r * theta_i.sin() > 1.0 - 1e-5,
                        "{n1}->{n2} at {k}°: TIR below the critical angle"
                    );
                }
            }
        }
    }
    // Head on, straight through.
    let t = refract(-Vec3::Y, Vec3::Y, 1.0 / 1.5).expect("no TIR");
    assert!((t + Vec3::Y).length() < 1e-6);
}

#[test]
fn diamond_reflects_totally_at_grazing_angles() {
    // Leaving diamond (2.417) into vacuum: critical angle asin(1/2.417) = 24.44°.
    let critical = critical_angle(2.417, 1.0).expect("denser inside");
    assert!(
        (critical.to_degrees() - 24.44).abs() < 0.01,
        "{}",
        critical.to_degrees()
    );
    assert_eq!(critical_angle(1.0, 2.417), None);
    let n = Vec3::Y;
    let r = 2.417;
    assert!(refract(incident(24.0f32.to_radians()), n, r).is_some());
    for deg in [24.5f32, 30.0, 45.0, 60.0, 80.0, 89.0, 89.99] {
        assert_eq!(
            refract(incident(deg.to_radians()), n, r),
            None,
            "{deg}° must be totally reflected"
        );
        assert_eq!(refract_glsl(incident(deg.to_radians()), n, r), Vec3::ZERO);
        // ... and Fresnel reflects everything there.
        assert_eq!(fresnel_dielectric(deg.to_radians().cos(), 2.417, 1.0), 1.0);
    }
}

#[test]
fn glsl_refract_equals_the_seed_formula() {
    let mut rng = Lcg(7);
    let mut tir = 0;
    for k in 0..5000 {
        let n = rng.unit();
        let mut i = rng.unit();
        if i.dot(n) > 0.0 {
            i = -i;
        }
        let eta = [1.0 / 1.5, 1.5, 1.0 / 2.417, 2.417, 1.0003, 0.75][k % 6];
        let glsl = refract_glsl(i, n, eta);
        match refract(i, n, eta) {
            Some(t) => assert!((t - glsl).length() < 1e-5, "eta {eta}: {t} vs {glsl}"),
            None => {
                tir += 1;
                assert_eq!(glsl, Vec3::ZERO, "eta {eta}: GLSL must report TIR too");
            }
        }
    }
    assert!(
        tir > 100,
        "the sample includes total internal reflection ({tir} cases)"
    );
}

#[test]
fn schlick_fresnel_against_the_exact_equations() {
    // F0 = ((n1 − n2)/(n1 + n2))²: 0.04 for glass (docs/bench-scenes.md refract), 0.0204 for water.
    assert!((schlick_f0(1.0, 1.5) - 0.04).abs() < 1e-7);
    assert!((schlick_f0(1.0, 1.3333) - 0.020405).abs() < 1e-5);
    assert!((schlick_f0(1.0, 2.417) - 0.17196).abs() < 1e-4);
    let f0 = schlick_f0(1.0, 1.5);
    assert_eq!(schlick(1.0, f0), f0);
    assert_eq!(schlick(0.0, f0), 1.0);
    // bench: F = 0.04 + 0.96 (1 − cos)^5.
    for c in [0.1f32, 0.3, 0.5, 0.9] {
        assert!((schlick(c, 0.04) - (0.04 + 0.96 * (1.0 - c).powi(5))).abs() < 1e-7);
    }
    let mut previous = 0.0;
    for k in 0..=90 {
        let theta = (k as f32).to_radians();
        let s = schlick(theta.cos(), f0);
        assert!(s >= previous - 1e-7, "Schlick grows with the angle");
        previous = s;
        // Schlick is within 0.04 of the exact Fresnel reflectance for glass (its error peaks
        // at 0.0357 near 85°, computed in f64 over 0.1° steps).
        let exact = fresnel_dielectric(theta.cos(), 1.0, 1.5);
        assert!((s - exact).abs() < 0.04, "{k}°: Schlick {s}, exact {exact}");
    }
    // At normal incidence the exact value is F0 itself.
    assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-7);
}
