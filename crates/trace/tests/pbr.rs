//! The Monte Carlo estimator of physically based surfaces against what it must converge to:
//! the white furnace (the traced radiance under a constant white sky is the BRDF's
//! directional albedo, integrated here by quadrature), the three sampling strategies on a
//! real HDRI (one mean, MIS the least noisy), a mirror-smooth metal against the mirror
//! material, transmission through thin walls and a volume, and thread-count independence.

use crate::common;

use std::f32::consts::PI;

use glam::Vec3;
use scene::PbrSample;
use trace::{PbrSampling, Ray, TraceOptions, Tracer};

/// A unit sphere at the origin of material `material` (inline TOML) under `environment`.
fn sphere(environment: &str, material: &str) -> scene::Scene {
    common::scene(&format!(
        r#"
        [environment]
        {environment}
        [camera]
        eye = [0, 0, 4]
        target = [0, 0, 0]
        fov_y = 35
        [[object]]
        name = "ball"
        mesh = {{ primitive = "uv-sphere", segments = 256, rings = 128 }}
        material = {{ type = "pbr", {material} }}
        "#
    ))
}

/// The mean of `n` estimates along `ray`, and the variance and standard error of their
/// channel mean.
fn estimate(tracer: &Tracer, ray: &Ray, options: &TraceOptions, n: u64) -> (Vec3, f64, f64) {
    let mut sum = Vec3::ZERO;
    let (mut s1, mut s2) = (0.0f64, 0.0f64);
    for k in 0..n {
        let c = tracer.radiance_sample(ray, options, k);
        sum += c;
        let y = c.element_sum() as f64 / 3.0;
        s1 += y;
        s2 += y * y;
    }
    let mean = s1 / n as f64;
    let var = (s2 / n as f64 - mean * mean).max(0.0);
    (sum / n as f32, var, (var / n as f64).sqrt())
}

/// The ray along −z through `(x, 0)`, and the cosine `μ = n·v` the tracer sees there.
fn ray_at(tracer: &Tracer, x: f32) -> (Ray, f32) {
    let ray = Ray::new(Vec3::new(x, 0.0, 5.0), Vec3::NEG_Z);
    let hit = tracer
        .scene()
        .intersect_objects(&ray)
        .expect("the ray meets the ball");
    (ray, hit.shading_normal.dot(Vec3::Z))
}

/// `∫ brdf_cos dω` over the hemisphere for `v` at cosine `mu`, by a midpoint rule in
/// (θ, φ): diffuse and specular parts.
fn albedo(s: &PbrSample, mu: f32) -> (f64, f64) {
    let n = Vec3::Z;
    let v = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let (nt, np) = (1000, 500);
    let (mut d, mut sp) = (0.0f64, 0.0f64);
    for i in 0..nt {
        let th = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
        // φ over [0, π] twice: the integrand is symmetric about the plane of v.
        for j in 0..np {
            let ph = (j as f64 + 0.5) / np as f64 * std::f64::consts::PI;
            let l = Vec3::new(
                (th.sin() * ph.cos()) as f32,
                (th.sin() * ph.sin()) as f32,
                th.cos() as f32,
            );
            let dw = 2.0
                * th.sin()
                * (std::f64::consts::FRAC_PI_2 / nt as f64)
                * (std::f64::consts::PI / np as f64);
            let (a, b) = s.brdf_cos(n, v, l);
            d += a.x as f64 * dw;
            sp += b.x as f64 * dw;
        }
    }
    (d, sp)
}

/// The white furnace: a white metal (roughness 0.3, 0.7, 1) and a white dielectric under a
/// constant white environment show their single-scattering albedo, `E(μ) < 1` for the metal
/// since single scattering loses the light that bounces between microfacets; with the
/// energy compensation on, the metal shows 1 and the dielectric `E_diff + comp · E_spec`.
/// Within 4 standard errors + 0.004 (3000 samples; measured: within 1.2 standard errors,
/// at most 0.016 off, where the standard error is 0.015).
#[test]
fn white_furnace_shows_the_directional_albedo() {
    let n = 3000;
    for (metallic, roughness) in [(1.0f32, 0.3f32), (1.0, 0.7), (1.0, 1.0), (0.0, 0.5)] {
        for compensation in [false, true] {
            let material = format!(
                "base_color = [1, 1, 1], metallic = {metallic}, roughness = {roughness}, \
                 energy_compensation = {compensation}"
            );
            let scene = sphere("color = [1, 1, 1]", &material);
            let tracer = common::tracer(&scene);
            let s = PbrSample {
                base_color: Vec3::ONE,
                metallic,
                roughness,
                ior: 1.5,
            };
            for x in [0.0f32, 0.6, 0.9] {
                let (ray, mu) = ray_at(&tracer, x);
                let (diffuse, specular) = albedo(&s, mu);
                let expected = if compensation {
                    // Filament's factor from the lobe's albedo at F = 1, by quadrature here.
                    let white = PbrSample { metallic: 1.0, ..s };
                    let e1 = albedo(&white, mu).1;
                    let f0 = s.f0().x as f64;
                    diffuse + specular * (1.0 + f0 * (1.0 / e1 - 1.0))
                } else {
                    diffuse + specular
                };
                let (mean, _, err) = estimate(&tracer, &ray, &TraceOptions::default(), n);
                let got = mean.x as f64;
                let off = (got - expected).abs();
                eprintln!(
                    "metallic {metallic} roughness {roughness} comp {compensation} μ {mu:.3}: \
                     traced {got:.4} ± {err:.4}, quadrature {expected:.4} (off {off:.4})"
                );
                assert!(
                    off < 4.0 * err + 4e-3,
                    "metallic {metallic} roughness {roughness} compensation {compensation} \
                     μ {mu}: traced {got} ± {err}, expected {expected}"
                );
                if metallic == 1.0 && !compensation {
                    assert!(
                        expected < 0.995,
                        "single scattering loses energy: {expected}"
                    );
                }
            }
        }
    }
}

/// MIS, BSDF-only and environment-only estimates of the same rays on the sunset HDRI agree
/// within their noise (5 standard errors; measured: within 2.1); MIS is the least noisy of
/// the three (its variance at most 0.9 of the better one's; measured: 0.15 to 0.79).
#[test]
fn the_three_strategies_agree_and_mis_is_least_noisy() {
    let env = r#"file = "../../data/hdri/sunset.hdr""#;
    let n = 4000;
    for material in [
        "base_color = [1, 0.8, 0.4], metallic = 1, roughness = 0.4",
        "base_color = [0.6, 0.6, 0.6], metallic = 0, roughness = 0.15",
        "base_color = [0.3, 0.5, 0.9], metallic = 0, roughness = 0.8",
    ] {
        let scene = sphere(env, material);
        let tracer = common::tracer(&scene);
        for x in [0.0f32, 0.5, 0.85] {
            let (ray, _) = ray_at(&tracer, x);
            let run = |sampling| {
                let options = TraceOptions {
                    pbr_sampling: sampling,
                    ..TraceOptions::default()
                };
                estimate(&tracer, &ray, &options, n)
            };
            let (m_mis, v_mis, e_mis) = run(PbrSampling::Mis);
            let (m_bsdf, v_bsdf, e_bsdf) = run(PbrSampling::Bsdf);
            let (m_env, v_env, e_env) = run(PbrSampling::Environment);
            let y = |c: Vec3| c.element_sum() as f64 / 3.0;
            eprintln!(
                "{material} x {x}: MIS {:.4} ± {e_mis:.4} (var {v_mis:.3e}), BSDF {:.4} ± \
                 {e_bsdf:.4} (var {v_bsdf:.3e}), env {:.4} ± {e_env:.4} (var {v_env:.3e})",
                y(m_mis),
                y(m_bsdf),
                y(m_env)
            );
            for (name, m, e) in [("BSDF", m_bsdf, e_bsdf), ("environment", m_env, e_env)] {
                let diff = (y(m) - y(m_mis)).abs();
                let sigma = (e * e + e_mis * e_mis).sqrt();
                assert!(
                    diff < 5.0 * sigma + 1e-3 * y(m_mis),
                    "{material} x {x}: {name} {} against MIS {} (σ {sigma})",
                    y(m),
                    y(m_mis)
                );
            }
            assert!(
                v_mis <= 0.9 * v_bsdf.min(v_env),
                "{material} x {x}: MIS variance {v_mis} against BSDF {v_bsdf}, env {v_env}"
            );
        }
    }
}

/// A white metal of roughness 0 is the mirror material (F0 = 1: Schlick's F is 1 at every
/// angle), up to the BRDF's floor on α (0.002, a lobe of a tenth of a degree).
#[test]
fn smooth_white_metal_is_the_mirror() {
    let env = r#"file = "../../data/hdri/sunset.hdr""#;
    let metal = sphere(env, "base_color = [1, 1, 1], metallic = 1, roughness = 0");
    let mut mirror = metal.clone();
    mirror.objects[0].material = scene::Material::Mirror(Default::default());
    let options = TraceOptions {
        spp: 16,
        ..TraceOptions::default()
    };
    let a = common::trace_with(&metal, 96, 96, &options);
    let b = common::trace_with(&mirror, 96, 96, &options);
    common::dump("pbr_smooth_metal.png", &a);
    common::dump("pbr_mirror.png", &b);
    let m = compare::Metrics::of_linear(&a, &b, 0.05).unwrap();
    eprintln!("smooth metal against mirror: {m:?}");
    // Measured 43.6 dB: the α floor's lobe (0.23°) blurs the buildings' edges a little.
    assert!(m.psnr > 40.0, "PSNR {}", m.psnr);
}

/// Transmission, with ior 1 (no Fresnel at normal incidence, no bending) and roughness 0
/// (no specular reflection at normal incidence): through a thin-walled ball the centre sees
/// the environment tinted by the base colour twice (two walls); through a volume it sees it
/// attenuated by Beer–Lambert over the diameter, `attenuation_color^(2 / distance)`.
#[test]
fn transmission_tints_thin_walls_and_attenuates_volumes() {
    let thin = sphere(
        "color = [1, 1, 1]",
        "base_color = [0.5, 1, 0.8], roughness = 0, ior = 1, transmission = 1",
    );
    let volume = sphere(
        "color = [1, 1, 1]",
        "base_color = [1, 1, 1], roughness = 0, ior = 1, transmission = 1, \
         volume = { attenuation_color = [0.5, 0.8, 1], attenuation_distance = 1 }",
    );
    for (scene, expected) in [
        (thin, Vec3::new(0.25, 1.0, 0.64)),
        (volume, Vec3::new(0.25, 0.64, 1.0)),
    ] {
        let tracer = common::tracer(&scene);
        let (ray, _) = ray_at(&tracer, 0.0);
        let (mean, _, _) = estimate(&tracer, &ray, &TraceOptions::default(), 64);
        eprintln!("transmission: {mean} against {expected}");
        assert!(
            (mean - expected).abs().max_element() < 3e-3,
            "{mean} against {expected}"
        );
    }
}

/// A lit, shadowed scene of physically based objects on a floor traces to the same bits on
/// one thread and on two.
#[test]
fn pbr_traces_the_same_on_one_thread_and_on_two() {
    let scene = common::scene(
        r#"
        [environment]
        file = "../../data/hdri/sunset.hdr"
        [settings]
        shadows = true
        [camera]
        eye = [0, 1.5, 4]
        target = [0, 0.3, 0]
        [[light]]
        type = "point"
        position = [2, 3, 2]
        [[object]]
        mesh = { primitive = "uv-sphere", segments = 32, rings = 16 }
        translate = [0, 0.5, 0]
        scale = 0.5
        material = { type = "pbr", base_color = [0.9, 0.6, 0.3], metallic = 1, roughness = 0.3 }
        [[object]]
        mesh = { primitive = "plane", size = [6, 6] }
        material = { type = "pbr", base_color = [0.5, 0.5, 0.5], roughness = 0.6 }
        "#,
    );
    let tracer = common::tracer(&scene);
    let options = TraceOptions {
        spp: 4,
        ..TraceOptions::default()
    };
    let render = |threads| common::trace_on(threads, &tracer, &scene, (64, 40), &options);
    let one = render(1);
    let two = render(2);
    common::dump("pbr_scene.png", &one);
    assert!(one == two, "the image depends on the thread count");
    assert!(one.as_raw().iter().all(|v| v.is_finite()));
    // Not a flat picture: the floor, the ball and the sky differ.
    let (lo, hi) = one
        .as_raw()
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    assert!(hi - lo > 0.2, "{lo}..{hi}");
    let _ = PI;
}
