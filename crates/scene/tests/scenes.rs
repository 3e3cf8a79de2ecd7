//! Every scene under `scenes/` loads and validates; the benchmark scenes carry exactly the
//! numbers of `docs/bench-scenes.md`; the default scene parses and prints as a usable file.

use std::path::{Path, PathBuf};

use glam::{DMat4, Mat4, Vec3, Vec4};
use scene::{
    BakeLayout, EnvironmentSource, Glass, Interfaces, Ior, Light, Material, MirrorAlgorithm,
    MirrorShading, ObjectEnvironment, Procedural, Scene, SphereMapSource, SphereMapView,
};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn all_scene_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("scenes/ exists") {
        let path = entry.expect("readable").path();
        if path.is_dir() {
            all_scene_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
}

fn load(rel: &str) -> Scene {
    let path = scenes_dir().join(rel);
    scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_scene_under_scenes_loads_and_validates() {
    let mut files = Vec::new();
    all_scene_files(&scenes_dir(), &mut files);
    files.sort();
    assert!(
        files.len() >= 14,
        "expected the technique and bench scenes, found {files:?}"
    );
    for f in &files {
        let s = scene::load(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.objects.is_empty(), "{} has no objects", f.display());
        for o in &s.objects {
            o.mesh
                .validate()
                .unwrap_or_else(|e| panic!("{}: {}: {e}", f.display(), o.name));
            assert!(o.transform.is_finite(), "{}: {}", f.display(), o.name);
            assert!(
                o.transform.determinant().abs() > 1e-9,
                "{}: {}",
                f.display(),
                o.name
            );
        }
        for m in &s.mirrors {
            assert!(
                (m.normal.length() - 1.0).abs() < 1e-5,
                "{}: {}",
                f.display(),
                m.name
            );
        }
        assert_eq!(s.source.as_deref(), Some(f.as_path()));
        // The summary names every object.
        let summary = s.summary();
        for o in &s.objects {
            assert!(
                summary.contains(&o.name),
                "{}: summary lacks {}",
                f.display(),
                o.name
            );
        }
    }
}

#[test]
fn one_scene_per_technique_exists() {
    for name in [
        "chrome.toml",
        "spheremap.toml",
        "glass.toml",
        "dynamic.toml",
        "mirror.toml",
        "reflect-first.toml",
        "mirrors2.toml",
        "bunny.toml",
        "gltf.toml",
        "bench/envsphere.toml",
        "bench/spheremap.toml",
        "bench/refract.toml",
        "bench/mirror.toml",
        "bench/mirrors2.toml",
        "bench/pbr.toml",
        "pbr.toml",
    ] {
        assert!(
            scenes_dir().join(name).is_file(),
            "scenes/{name} is missing"
        );
    }
}

#[test]
fn technique_scenes_say_what_they_demonstrate() {
    let dynamic = load("dynamic.toml");
    let sphere = dynamic
        .objects
        .iter()
        .find(|o| o.name == "chrome sphere")
        .expect("sphere");
    assert_eq!(
        sphere.environment,
        ObjectEnvironment::DynamicCube {
            size: 256,
            refresh: true,
            proxy: None
        }
    );

    let rf = load("reflect-first.toml");
    assert_eq!(rf.settings.mirrors, MirrorAlgorithm::ReflectFirst);
    assert_eq!(rf.mirrors.len(), 1);
    // An object stands behind the mirror's plane.
    let plane = rf.mirrors[0].plane();
    assert!(
        rf.objects
            .iter()
            .any(|o| plane.dot(o.center().extend(1.0)) < 0.0)
    );

    let two = load("mirrors2.toml");
    assert_eq!(two.mirrors.len(), 2);
    assert!((two.mirrors[0].normal - Vec3::X).length() < 1e-6);
    assert!((two.mirrors[1].normal + Vec3::X).length() < 1e-6);

    let glass = load("glass.toml");
    let diamond = glass
        .objects
        .iter()
        .find(|o| o.name == "diamond")
        .expect("diamond");
    match &diamond.material {
        Material::Glass(g) => {
            assert!(g.ior.is_dispersive());
            assert_eq!(g.interfaces, Interfaces::Double);
        }
        m => panic!("diamond is {m:?}"),
    }
    match &glass.objects[0].material {
        Material::Glass(g) => assert_eq!(g.ior, Ior::Scalar(1.5)),
        m => panic!("{m:?}"),
    }

    let sm = load("spheremap.toml");
    match &sm.environment.source {
        EnvironmentSource::File { path, layout, .. } => {
            assert!(path.is_dir(), "cube faces folder {}", path.display());
            assert_eq!(*layout, Some(envmap::Layout::Faces));
        }
        s => panic!("{s:?}"),
    }

    let bunny = load("bunny.toml");
    let b: Vec<_> = bunny
        .objects
        .iter()
        .filter(|o| o.name.contains("bunny"))
        .collect();
    assert_eq!(b.len(), 2);
    assert!(
        std::sync::Arc::ptr_eq(&b[0].mesh, &b[1].mesh),
        "the same file is loaded once"
    );
    assert_eq!(b[0].mesh.triangle_count(), 3674);

    let gltf = load("gltf.toml");
    let parts: Vec<_> = gltf
        .objects
        .iter()
        .filter(|o| o.name.starts_with("cubes/"))
        .collect();
    assert_eq!(parts.len(), 2);
    // Both map to pbr: the glass cube transmits (KHR_materials_transmission, the index
    // 1.45 of KHR_materials_ior) without KHR_materials_volume, so it is thin-walled; the
    // other is a polished metal. Nothing is simplified, so nothing is reported.
    let pbr = |o: &&scene::Object| match &o.material {
        Material::Pbr(p) => (**p).clone(),
        m => panic!("{}: {m:?}", o.name),
    };
    assert!(parts.iter().map(pbr).any(|p| p.transmission == 1.0
        && p.ior == 1.45
        && p.volume.is_none()
        && p.roughness == 0.0));
    assert!(
        parts
            .iter()
            .map(pbr)
            .any(|p| p.metallic == 1.0 && p.roughness == 0.2 && p.transmission == 0.0)
    );
    assert!(gltf.warnings.is_empty(), "{:?}", gltf.warnings);
}

/// `T(c) Ry(deg) S(s)` as gl_reference.py builds it, in f64, rounded once.
fn reference_trs(c: [f64; 3], deg: f64, s: [f64; 3]) -> Mat4 {
    let (sin, cos) = deg.to_radians().sin_cos();
    let ry = DMat4::from_cols_array_2d(&[
        [cos, 0.0, -sin, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [sin, 0.0, cos, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    (DMat4::from_translation(c.into()) * ry * DMat4::from_scale(s.into())).as_mat4()
}

fn assert_mat_close(a: Mat4, b: Mat4, tol: f32, what: &str) {
    let d = (a - b)
        .to_cols_array()
        .iter()
        .fold(0.0f32, |m, x| m.max(x.abs()));
    assert!(d <= tol, "{what}: max difference {d} > {tol}\n{a}\n{b}");
}

fn check_bench_camera(s: &Scene, eye: [f32; 3], target: [f32; 3], fov: f32) {
    assert_eq!(s.camera.eye, Vec3::from(eye));
    assert_eq!(s.camera.target, Vec3::from(target));
    assert_eq!(s.camera.up, Vec3::Y);
    assert_eq!(s.camera.fov_y_degrees, fov);
    assert_eq!((s.camera.near, s.camera.far), (0.1, 100.0));
    assert_eq!(s.settings.size, Some((1920, 1080)));
    assert!(s.settings.background);
    assert_eq!(
        s.environment.source,
        EnvironmentSource::Procedural(Procedural::BenchChecker)
    );
    let bake = s.environment.bake.expect("baked to a cube map");
    assert_eq!(
        (bake.layout, bake.size, bake.quantize),
        (BakeLayout::Cube, 512, Some(8))
    );
}

fn check_bench_sphere(o: &scene::Object, model: Mat4) {
    assert_eq!(o.mesh.vertex_count(), 65 * 129);
    assert_eq!(o.mesh.triangle_count(), 16128);
    assert_mat_close(o.transform, model, 0.0, &o.name);
}

#[test]
fn bench_env_sphere_scenes_match_scenes_md() {
    for (file, kind) in [
        ("bench/envsphere.toml", 0),
        ("bench/spheremap.toml", 1),
        ("bench/refract.toml", 2),
    ] {
        let s = load(file);
        check_bench_camera(&s, [0.0, 0.6, 3.2], [0.0, 0.0, 0.0], 45.0);
        assert_eq!(s.objects.len(), 1, "{file}");
        assert!(s.mirrors.is_empty() && s.lights.is_empty(), "{file}");
        check_bench_sphere(&s.objects[0], Mat4::IDENTITY);
        let o = &s.objects[0];
        match kind {
            0 => {
                assert_eq!(
                    o.material,
                    Material::Mirror(scene::MirrorMaterial::default())
                );
                assert_eq!(o.environment, ObjectEnvironment::Scene);
            }
            1 => {
                match &o.material {
                    Material::Mirror(m) => assert_eq!(m.shading, MirrorShading::SphereMap),
                    m => panic!("{m:?}"),
                }
                // A fixed 512² 8-bit sphere map made for SPHERE_CAM.
                assert_eq!(
                    o.environment,
                    ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                        view: SphereMapView::Fixed {
                            eye: Vec3::new(0.0, 0.6, 3.2),
                            target: Vec3::ZERO,
                            up: Vec3::Y
                        },
                        size: 512,
                        quantize: Some(8),
                    })
                );
            }
            _ => {
                let Material::Glass(g) = &o.material else {
                    panic!("{:?}", o.material)
                };
                assert_eq!(
                    *g,
                    Glass {
                        ior: Ior::Scalar(1.5),
                        tint: Vec3::ONE,
                        fresnel: true,
                        interfaces: Interfaces::Single
                    }
                );
                // F0 = ((1 − 1.5) / (1 + 1.5))² = 0.04.
                assert!((g.f0() - Vec3::splat(0.04)).abs().max_element() < 1e-7);
            }
        }
    }
}

fn check_phong(o: &scene::Object, kd: [f32; 3]) {
    let Material::Phong(p) = &o.material else {
        panic!("{} is {:?}", o.name, o.material)
    };
    assert_eq!(p.color, Vec3::from(kd), "{}", o.name);
    assert_eq!(
        (p.ambient, p.specular, p.shininess),
        (0.15, 0.35, 32.0),
        "{}",
        o.name
    );
    assert_eq!(o.mesh.vertex_count(), 24);
    assert_eq!(o.mesh.triangle_count(), 12);
}

fn check_bench_light(s: &Scene) {
    assert_eq!(s.lights.len(), 1);
    let Light::Directional { direction, color } = s.lights[0] else {
        panic!("{:?}", s.lights[0])
    };
    // L = normalize(-0.4, 1.0, 0.6) = (-0.32444, 0.81111, 0.48666).
    assert!(
        (direction - Vec3::new(-0.32444, 0.81111, 0.48666))
            .abs()
            .max_element()
            < 1e-5
    );
    assert_eq!(color, Vec3::ONE);
}

fn check_bench_mirror(m: &scene::Mirror) {
    assert_eq!(m.tint, Vec3::new(0.75, 0.80, 0.85));
    assert_eq!(m.tint_alpha, 0.2);
    assert_eq!(m.tint_mode, scene::TintMode::Blend);
    assert_eq!(m.opaque_color, Vec3::new(0.25, 0.27, 0.30));
    // out = 0.2 tint + 0.8 reflection.
    let out = m.shown(Vec3::ONE);
    assert!(
        (out - (0.2 * m.tint + Vec3::splat(0.8)))
            .abs()
            .max_element()
            < 1e-7
    );
}

#[test]
fn bench_mirror_scene_matches_scenes_md() {
    let s = load("bench/mirror.toml");
    check_bench_camera(&s, [0.0, 2.4, 6.0], [0.0, 0.5, 0.0], 50.0);
    check_bench_light(&s);
    assert_eq!(s.settings.mirrors, MirrorAlgorithm::Stencil);
    let boxes = [
        (
            "box red",
            [-1.6, 0.5, 0.2],
            20.0,
            [1.0, 1.0, 1.0],
            [0.85, 0.20, 0.15],
        ),
        (
            "box green",
            [1.7, 0.6, -0.4],
            -30.0,
            [0.8, 1.2, 0.8],
            [0.20, 0.70, 0.25],
        ),
        (
            "box blue",
            [0.9, 0.25, 1.5],
            45.0,
            [0.5, 0.5, 0.5],
            [0.20, 0.35, 0.90],
        ),
    ];
    assert_eq!(s.objects.len(), 4);
    for (o, (name, c, deg, size, kd)) in s.objects.iter().zip(boxes) {
        assert_eq!(o.name, name);
        assert_mat_close(o.transform, reference_trs(c, deg, size), 1e-6, name);
        check_phong(o, kd);
    }
    check_bench_sphere(
        &s.objects[3],
        reference_trs([0.0, 1.0, 0.0], 0.0, [0.75; 3]),
    );
    assert_eq!(s.mirrors.len(), 1);
    let m = &s.mirrors[0];
    check_bench_mirror(m);
    assert_eq!(m.normal, Vec3::Y);
    let expect = [
        [-3.0, 0.0, 3.0],
        [3.0, 0.0, 3.0],
        [3.0, 0.0, -3.0],
        [-3.0, 0.0, -3.0],
    ]
    .map(Vec3::from);
    assert_eq!(m.polygon, expect.to_vec());
    assert_eq!(m.plane(), Vec4::new(0.0, 1.0, 0.0, 0.0));
    // For the plane y = 0 the reflection is diag(1, −1, 1, 1).
    assert_mat_close(
        m.reflection_matrix(),
        Mat4::from_diagonal(Vec4::new(1.0, -1.0, 1.0, 1.0)),
        0.0,
        "M",
    );
}

#[test]
fn bench_mirrors2_scene_matches_scenes_md() {
    let s = load("bench/mirrors2.toml");
    check_bench_camera(&s, [1.6, 1.7, 2.8], [-2.5, 1.1, 0.6], 55.0);
    check_bench_light(&s);
    assert_eq!(s.settings.mirror_depth, 4);
    assert_eq!(s.objects.len(), 5);
    let floor = &s.objects[0];
    assert_eq!(floor.transform, Mat4::IDENTITY);
    let expect = [
        [-2.5, 0.0, 3.5],
        [2.5, 0.0, 3.5],
        [2.5, 0.0, -3.5],
        [-2.5, 0.0, -3.5],
    ]
    .map(Vec3::from);
    assert_eq!(floor.mesh.positions, expect.to_vec());
    assert_eq!(floor.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(floor.mesh.normals.iter().all(|&n| n == Vec3::Y));
    let Material::Phong(p) = &floor.material else {
        panic!("{:?}", floor.material)
    };
    let ch = p.checker.as_ref().expect("checker floor");
    assert_eq!(
        (ch.size, ch.color_a, ch.color_b),
        (
            1.0,
            Vec3::new(0.75, 0.75, 0.72),
            Vec3::new(0.25, 0.25, 0.30)
        )
    );
    // (floor(x) + floor(z)) mod 2 == 0 -> a.
    assert_eq!(p.diffuse_at(Vec3::new(0.5, 0.0, 0.5)), ch.color_a);
    assert_eq!(p.diffuse_at(Vec3::new(-0.5, 0.0, 0.5)), ch.color_b);
    assert_eq!(p.diffuse_at(Vec3::new(-0.5, 0.0, -0.5)), ch.color_a);
    let boxes = [
        (
            "box red",
            [-0.9, 0.35, -1.2],
            30.0,
            [0.7, 0.7, 0.7],
            [0.85, 0.20, 0.15],
        ),
        (
            "box green",
            [1.1, 0.5, 0.9],
            -20.0,
            [0.6, 1.0, 0.6],
            [0.20, 0.70, 0.25],
        ),
        (
            "box blue",
            [0.3, 0.25, -2.4],
            10.0,
            [0.5, 0.5, 0.5],
            [0.20, 0.35, 0.90],
        ),
    ];
    for (o, (name, c, deg, size, kd)) in s.objects[1..4].iter().zip(boxes) {
        assert_eq!(o.name, name);
        assert_mat_close(o.transform, reference_trs(c, deg, size), 1e-6, name);
        check_phong(o, kd);
    }
    check_bench_sphere(&s.objects[4], reference_trs([0.0, 1.0, 0.0], 0.0, [0.6; 3]));
    assert_eq!(s.mirrors.len(), 2);
    let (a, b) = (&s.mirrors[0], &s.mirrors[1]);
    check_bench_mirror(a);
    check_bench_mirror(b);
    assert_eq!((a.normal, b.normal), (Vec3::X, Vec3::NEG_X));
    // Planes (n, −n·c): x = −2.5 facing +x, x = +2.5 facing −x.
    assert_eq!(a.plane(), Vec4::new(1.0, 0.0, 0.0, 2.5));
    assert_eq!(b.plane(), Vec4::new(-1.0, 0.0, 0.0, 2.5));
    let ya: Vec<f32> = a.polygon.iter().map(|p| p.y).collect();
    assert_eq!(ya, vec![0.0, 0.0, 3.0, 3.0]);
}

#[test]
fn default_scene_is_the_showroom() {
    let s = scene::default_scene();
    assert_eq!(s.source, None);
    let EnvironmentSource::Builtin(hdri) = &s.environment.source else {
        panic!("{:?}", s.environment.source)
    };
    assert_eq!(hdri.name, "studio");
    assert!(hdri.file_name.ends_with(".exr"));
    // An OpenEXR file begins with the magic number 76 2f 31 01.
    assert_eq!(&hdri.bytes[..4], &[0x76, 0x2f, 0x31, 0x01]);
    assert_eq!(hdri.bytes.len(), 458_219);
    let kinds: Vec<&str> = s.objects.iter().map(|o| o.material.kind()).collect();
    for kind in ["mirror", "glass", "phong", "pbr"] {
        assert!(kinds.contains(&kind), "no {kind} material: {kinds:?}");
    }
    // Rough and polished physically based surfaces.
    let roughness: Vec<f32> = s
        .objects
        .iter()
        .filter_map(|o| match &o.material {
            Material::Pbr(p) => Some(p.roughness),
            _ => None,
        })
        .collect();
    assert!(roughness.iter().any(|&r| r <= 0.2) && roughness.iter().any(|&r| r >= 0.4));
    let teapot = s
        .objects
        .iter()
        .find(|o| o.name == "teapot")
        .expect("a teapot");
    assert_eq!(teapot.mesh.triangle_count(), 992);
    let floor = &s.objects[0];
    assert!(matches!(&floor.material, Material::Phong(p) if p.checker.is_some()));
    assert_eq!(s.mirrors.len(), 1);
    // Everything stands on the floor (y >= 0 within 1 mm) and in front of the mirror.
    let mirror_plane = s.mirrors[0].plane();
    for o in &s.objects[1..] {
        let b = o.world_bounds();
        assert!(
            b.min.y > -1e-3,
            "{} dips below the floor: {}",
            o.name,
            b.min.y
        );
        assert!(
            mirror_plane.dot(b.min.extend(1.0)) > 0.0,
            "{} is behind the mirror",
            o.name
        );
    }
    // The camera sees every object: each centre projects inside the 16:9 frame.
    let vp = s.camera.view_projection(16.0 / 9.0);
    for o in &s.objects[1..] {
        let c = vp * o.center().extend(1.0);
        let ndc = c.truncate() / c.w;
        assert!(
            c.w > 0.0 && ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0,
            "{} is off screen: {ndc}",
            o.name
        );
    }
}

#[test]
fn printed_default_scene_works_from_any_folder() {
    // What `speculum scene --print-default` prints, read back from an unrelated folder.
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("showroom.toml");
    std::fs::write(&path, scene::DEFAULT_SCENE_TOML).expect("write");
    let copy = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let builtin = scene::default_scene();
    assert_eq!(copy.objects, builtin.objects);
    assert_eq!(copy.mirrors, builtin.mirrors);
    assert_eq!(copy.camera, builtin.camera);
    assert_eq!(copy.environment, builtin.environment);
}

/// `scenes/bench/pbr.toml` carries the numbers of docs/bench-scenes.md (`pbr`): 7 roughness
/// steps k/6 by a metal row (gold, metallic 1, y = 0.5) and a dielectric row (red, metallic
/// 0, y = −0.5) of 64 x 32 UV spheres of radius 0.4 at x = k − 3, under the studio HDRI with
/// the default IBL, at 1280x720; `scenes/pbr.toml` is the same grid.
#[test]
fn bench_pbr_scene_matches_bench_scenes_md() {
    for file in ["bench/pbr.toml", "pbr.toml"] {
        let s = load(file);
        assert_eq!(s.camera.eye, Vec3::new(0.0, 1.0, 7.9), "{file}");
        assert_eq!(s.camera.target, Vec3::ZERO);
        assert_eq!(s.camera.fov_y_degrees, 30.0);
        assert_eq!(s.settings.size, Some((1280, 720)));
        assert!(s.settings.background && s.lights.is_empty() && s.mirrors.is_empty());
        assert_eq!(s.environment.ibl, Some(scene::IblSpec::default()), "{file}");
        assert_eq!(s.objects.len(), 14, "{file}");
        for (i, o) in s.objects.iter().enumerate() {
            let (row, k) = (i / 7, i % 7);
            assert_eq!(o.mesh.vertex_count(), 33 * 65, "{}", o.name);
            assert_eq!(o.mesh.triangle_count(), 2 * 64 * 31, "{}", o.name);
            let y = if row == 0 { 0.5 } else { -0.5 };
            let model = Mat4::from_translation(Vec3::new(k as f32 - 3.0, y, 0.0));
            assert_mat_close(o.transform, model, 0.0, &o.name);
            let Material::Pbr(m) = &o.material else {
                panic!("{}: {:?}", o.name, o.material)
            };
            assert_eq!(m.roughness, k as f32 / 6.0, "{}", o.name);
            assert_eq!(m.metallic, if row == 0 { 1.0 } else { 0.0 }, "{}", o.name);
            let base = if row == 0 {
                Vec3::new(1.0, 0.766, 0.336)
            } else {
                Vec3::new(0.8, 0.1, 0.1)
            };
            assert_eq!(m.base_color, base, "{}", o.name);
            assert_eq!(m.ior, 1.5);
        }
    }
    let b = load("bench/pbr.toml");
    assert_eq!(b.settings.projection_size, Some(256));
}
