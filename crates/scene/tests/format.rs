//! The scene format's features, one by one, as `docs/scene-format.md` describes them.

use std::path::Path;

use envmap::{Layout, Texels};
use glam::{Mat4, Vec3};
use scene::{
    Attenuation, BakeLayout, EnvironmentSource, EnvmapInterp, ErrorKind, Light, Material,
    MirrorAlgorithm, MirrorShading, ObjectEnvironment, Procedural, Scene, SphereMapSource,
    SphereMapView,
};
use vocab::Vocabulary;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data");

fn parse(text: &str) -> Scene {
    scene::from_str(text, "test.toml", Path::new(DATA))
        .unwrap_or_else(|e| panic!("{e}\n{}", e.excerpt().unwrap_or_default()))
}

fn parse_err(text: &str) -> scene::SceneError {
    scene::from_str(text, "test.toml", Path::new(DATA)).expect_err("should fail")
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn an_empty_file_is_the_defaults() {
    let s = parse("");
    assert_eq!(s.camera, scene::Camera::default());
    assert_eq!(
        s.environment.source,
        EnvironmentSource::Procedural(Procedural::Sky)
    );
    assert!(s.objects.is_empty() && s.lights.is_empty() && s.mirrors.is_empty());
    assert_eq!(s.settings, scene::Settings::default());
}

#[test]
fn camera_keys_and_turntable() {
    let s = parse(
        "[camera]\neye = [1, 2, 3]\ntarget = [0, 1, 0]\nup = [0, 2, 0]\nfov_y = 30.5\nnear = 0.5\nfar = 50\nanimation = { frames = 24, degrees = 90 }\n",
    );
    let c = &s.camera;
    assert_eq!(
        (c.eye, c.target, c.up),
        (Vec3::new(1.0, 2.0, 3.0), Vec3::Y, Vec3::Y),
        "up is normalized"
    );
    assert_eq!((c.fov_y_degrees, c.near, c.far), (30.5, 0.5, 50.0));
    assert_eq!(
        c.animation,
        Some(scene::CameraAnimation {
            frames: 24,
            degrees: 90.0
        })
    );
    let e = parse_err("[camera]\nup = [0, 1, 0]\neye = [0, 5, 0]\n");
    assert!(matches!(e.kind(), ErrorKind::Camera { .. }), "{e}");
    assert_eq!(e.line(), Some(2), "points at `up`");
}

#[test]
fn environment_sources_and_options() {
    let s = parse(
        "[environment]\nfile = \"hdri/studio_512x256_zip.exr\"\nlayout = \"equirect\"\nexposure = -1.5\nrotate = [0, 90, 0]\n",
    );
    match &s.environment.source {
        EnvironmentSource::File { path, layout, .. } => {
            assert_eq!(path, &Path::new(DATA).join("hdri/studio_512x256_zip.exr"));
            assert_eq!(*layout, Some(Layout::Equirect));
        }
        e => panic!("{e:?}"),
    }
    assert_eq!(s.environment.exposure, -1.5);
    assert!(
        close(s.environment.rotation * Vec3::Z, Vec3::X),
        "90° about y takes +z to +x"
    );
    let s = parse(
        "[environment]\ncolor = [0.1, 0.2, 0.3]\nbake = { layout = \"equirect\", size = 256 }\n",
    );
    assert_eq!(
        s.environment.source,
        EnvironmentSource::Color(Vec3::new(0.1, 0.2, 0.3))
    );
    let b = s.environment.bake.expect("bake");
    assert_eq!(
        (b.layout, b.size, b.quantize),
        (BakeLayout::Equirect, 256, None)
    );
    let s = parse(
        "[environment]\nbuiltin = \"studio\"\nrotate = { axis = [0, 1, 0], degrees = 180 }\n",
    );
    assert!(matches!(s.environment.source, EnvironmentSource::Builtin(b) if b.name == "studio"));
    assert!(close(s.environment.rotation * Vec3::Z, -Vec3::Z));
    // Every layout name and alias of the envmap crate's one list parses, to its layout: the
    // same words `convert --to` and `bake --to` take.
    for &layout in <Layout as Vocabulary>::ALL {
        for name in std::iter::once(layout.name()).chain(layout.aliases().iter().copied()) {
            let s = parse(&format!(
                "[environment]\nfile = \"hdri\"\nlayout = \"{name}\"\n"
            ));
            assert!(
                matches!(s.environment.source, EnvironmentSource::File { layout: Some(l), .. } if l == layout),
                "{name}"
            );
        }
    }
    let e = parse_err("[environment]\nfile = \"hdri\"\nlayout = \"cubemap\"\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownName { expected, .. }
            if expected.join(", ") == vocab::names::<Layout>()),
        "{e}"
    );
    let e = parse_err("[environment]\nprocedural = \"sky\"\nlayout = \"equirect\"\n");
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, .. } if key == "layout"),
        "{e}"
    );
    let e = parse_err("[environment]\nexposure = 1\n");
    assert!(matches!(e.kind(), ErrorKind::MissingKey { .. }), "{e}");
    // How the map is held: f32 unless the scene says otherwise, every name of the envmap
    // crate's list read, anything else refused with that list.
    assert_eq!(
        parse("[environment]\nbuiltin = \"studio\"\n")
            .environment
            .texels,
        Texels::F32
    );
    for &t in <Texels as Vocabulary>::ALL {
        for name in std::iter::once(t.name()).chain(t.aliases().iter().copied()) {
            let s = parse(&format!(
                "[environment]\nbuiltin = \"studio\"\ntexels = \"{name}\"\n"
            ));
            assert_eq!(s.environment.texels, t, "{name}");
        }
    }
    let e = parse_err("[environment]\nbuiltin = \"studio\"\ntexels = \"f8\"\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownName { expected, .. }
            if expected.join(", ") == vocab::names::<Texels>()),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (Some(3), Some(10)), "{e}");
}

#[test]
fn lights() {
    let s = parse(
        "[[light]]\ntype = \"directional\"\ndirection = [0, 2, 0]\ncolor = [1, 0.5, 0.25]\nintensity = 2\n\n[[light]]\ntype = \"point\"\nposition = [1, 2, 3]\nattenuation = [1, 0.1, 0.01]\n",
    );
    assert_eq!(
        s.lights[0],
        Light::Directional {
            direction: Vec3::Y,
            color: Vec3::new(2.0, 1.0, 0.5)
        }
    );
    assert_eq!(
        s.lights[1],
        Light::Point {
            position: Vec3::new(1.0, 2.0, 3.0),
            color: Vec3::ONE,
            attenuation: Attenuation {
                constant: 1.0,
                linear: 0.1,
                quadratic: 0.01
            }
        }
    );
    let e = parse_err("[[light]]\ntype = \"point\"\ndirection = [0, 1, 0]\n");
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, .. } if key == "direction"),
        "{e}"
    );
    let e = parse_err("[[light]]\ndirection = [0, 1, 0]\n");
    assert!(
        matches!(e.kind(), ErrorKind::MissingKey { key, .. } if key == "type"),
        "{e}"
    );
}

#[test]
fn transforms_translate_rotate_scale_and_matrix() {
    let s = parse(
        r#"
[[object]]
mesh = { primitive = "box" }
translate = [1, 2, 3]
rotate = { axis = [0, 0, 1], degrees = 90 }
scale = 2

[[object]]
mesh = { primitive = "box" }
matrix = [[1, 0, 0, 5], [0, 1, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]]

[[object]]
mesh = { primitive = "box" }
scale = [1, -1, 1]
"#,
    );
    let p = s.objects[0].transform.transform_point3(Vec3::X);
    assert!(close(p, Vec3::new(1.0, 4.0, 3.0)), "{p}");
    // Rows as written: the last column is the translation.
    assert_eq!(
        s.objects[1].transform,
        Mat4::from_translation(Vec3::new(5.0, 6.0, 7.0))
    );
    // A mirroring scale is allowed (the renderer flips the winding by the determinant).
    assert!(s.objects[2].transform.determinant() < 0.0);
    // Objects using the same primitive share one mesh.
    assert!(std::sync::Arc::ptr_eq(
        &s.objects[0].mesh,
        &s.objects[1].mesh
    ));
    let e = parse_err(
        "[[object]]\nmesh = { primitive = \"box\" }\nmatrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]\n",
    );
    assert!(matches!(e.kind(), ErrorKind::Invalid { .. }), "{e}");
    assert_eq!(e.column(), Some(53), "points at the last row");
}

#[test]
fn mesh_options_primitives_files_fit_and_normals() {
    let s = parse(
        r#"
[[object]]
mesh = { file = "meshes/bunny.obj", fit = 2 }

[[object]]
mesh = { primitive = "teapot", normals = "flat" }

[[object]]
mesh = { primitive = "cylinder", radius = 0.5, height = 3, segments = 12, caps = false }

[[object]]
mesh = { primitive = "torus", major_radius = 2, minor_radius = 0.5, segments = 10, sides = 6 }

[[object]]
mesh = { primitive = "icosphere", radius = 3, subdivisions = 0 }

[[object]]
mesh = { primitive = "plane", size = [4, 2] }

[[object]]
mesh = { primitive = "disc", radius = 2, segments = 5 }

[[object]]
mesh = { primitive = "box", size = [1, 2, 3], normals = "smooth" }
"#,
    );
    // fit = 2: the largest extent becomes 2, centred on the origin.
    let b = s.objects[0].world_bounds();
    assert!((b.size().max_element() - 2.0).abs() < 1e-5, "{:?}", b);
    assert!(b.center().length() < 1e-5);
    assert_eq!(
        s.objects[0].mesh.vertex_count(),
        1839,
        "the mesh itself is untouched"
    );
    // Flat normals: three vertices per triangle.
    assert_eq!(s.objects[1].mesh.vertex_count(), 3 * 992);
    assert_eq!(s.objects[2].mesh.triangle_count(), 2 * 12);
    assert_eq!(s.objects[2].mesh.bounds().size(), Vec3::new(1.0, 3.0, 1.0));
    assert_eq!(s.objects[3].mesh.triangle_count(), 2 * 10 * 6);
    assert_eq!(s.objects[4].mesh.vertex_count(), 12);
    assert!((s.objects[4].mesh.positions[0].length() - 3.0).abs() < 1e-5);
    assert_eq!(s.objects[5].mesh.bounds().size(), Vec3::new(4.0, 0.0, 2.0));
    assert_eq!(s.objects[6].mesh.triangle_count(), 5);
    let boxed = &s.objects[7].mesh;
    assert_eq!(boxed.bounds().size(), Vec3::new(1.0, 2.0, 3.0));
    assert!(
        boxed
            .normals
            .iter()
            .all(|n| n.x != 0.0 && n.y != 0.0 && n.z != 0.0),
        "smoothed corners"
    );
    let e = parse_err("[[object]]\nmesh = { file = \"meshes/bunny.obj\", segments = 3 }\n");
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, .. } if key == "segments"),
        "{e}"
    );
    let e = parse_err("[[object]]\nmesh = { file = \"hdri/LICENSE.CC0-1.0\" }\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownMeshFormat { extension, .. } if extension == "0"),
        "{e}"
    );
    let e = parse_err("[[object]]\nmesh = { primitive = \"box\", file = \"meshes/bunny.obj\" }\n");
    assert!(matches!(e.kind(), ErrorKind::Conflict { .. }), "{e}");
    let e =
        parse_err("[[object]]\nmesh = { primitive = \"quad\", u = [1, 0, 0], v = [2, 0, 0] }\n");
    assert!(
        matches!(e.kind(), ErrorKind::Invalid { key, .. } if key == "v"),
        "{e}"
    );
    let e = parse_err("[[object]]\nmesh = { primitive = \"uv-sphere\", segments = 2 }\n");
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "segments"),
        "{e}"
    );
}

#[test]
fn materials() {
    let s = parse(
        r#"
[[object]]
mesh = { primitive = "box" }
material = { type = "phong", color = [1, 0, 0], ambient = 0.1, specular = 0.5, shininess = 8, checker = { size = 2, color_a = [1, 1, 1], color_b = [0, 0, 0], space = "object-xz" } }

[[object]]
mesh = { primitive = "box" }
material = { type = "mirror", tint = [1, 0.8, 0.3] }

[[object]]
mesh = { primitive = "box" }
material = { type = "glass", ior = "diamond", tint = [0.9, 0.9, 1], fresnel = false, interfaces = "double" }

[[object]]
mesh = { primitive = "box" }
material = { type = "glass", ior = 2 }

[[object]]
mesh = { primitive = "box" }
"#,
    );
    let Material::Phong(p) = &s.objects[0].material else {
        panic!()
    };
    assert_eq!(
        (p.color, p.ambient, p.specular, p.shininess),
        (Vec3::X, 0.1, 0.5, 8.0)
    );
    let c = p.checker.as_ref().expect("checker");
    assert_eq!((c.size, c.color_a, c.color_b), (2.0, Vec3::ONE, Vec3::ZERO));
    assert!(
        matches!(&s.objects[1].material, Material::Mirror(m) if m.tint == Vec3::new(1.0, 0.8, 0.3) && m.shading == MirrorShading::Reflect)
    );
    let Material::Glass(g) = &s.objects[2].material else {
        panic!()
    };
    assert_eq!(g.ior, scene::Ior::Scalar(2.417));
    assert!(!g.fresnel);
    assert_eq!(g.interfaces, scene::Interfaces::Double);
    assert!(
        matches!(&s.objects[3].material, Material::Glass(g) if g.ior == scene::Ior::Scalar(2.0))
    );
    assert_eq!(s.objects[4].material, Material::default());
    let e = parse_err(
        "[[object]]\nmesh = { primitive = \"box\" }\nmaterial = { type = \"mirror\", ior = 1.5 }\n",
    );
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, .. } if key == "ior"),
        "{e}"
    );
    let e = parse_err(
        "[[object]]\nmesh = { primitive = \"box\" }\nmaterial = { checker = { size = 1, colour_a = [1, 1, 1] } }\n",
    );
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { suggestion: Some(s), .. } if s == "color_a"),
        "{e}"
    );
}

#[test]
fn object_environments() {
    let s = parse(
        r#"
[camera]
eye = [0, 0, 4]

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "mirror" }
environment = "dynamic"

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "glass" }
environment = { kind = "dynamic", size = 64, refresh = false }

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "mirror", shading = "sphere-map" }

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "mirror", shading = "sphere-map" }
environment = { kind = "sphere-map", view = "per-view", size = 128 }

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "mirror", shading = "sphere-map" }
environment = { kind = "sphere-map", view = { eye = [0, 5, 0], up = [0, 0, -1] }, quantize = 8 }

[[object]]
mesh = { primitive = "uv-sphere" }
material = { type = "mirror", shading = "sphere-map" }
environment = { kind = "sphere-map", file = "openexr_envmaps/WavyLinesSphere.exr" }
"#,
    );
    let envs: Vec<&ObjectEnvironment> = s.objects.iter().map(|o| &o.environment).collect();
    assert_eq!(
        *envs[0],
        ObjectEnvironment::DynamicCube {
            size: 256,
            refresh: true,
            proxy: None
        }
    );
    assert_eq!(
        *envs[1],
        ObjectEnvironment::DynamicCube {
            size: 64,
            refresh: false,
            proxy: None
        }
    );
    // Sphere-map shading without an environment: baked for the scene camera.
    let camera_view = SphereMapView::Fixed {
        eye: Vec3::new(0.0, 0.0, 4.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
    };
    assert_eq!(
        *envs[2],
        ObjectEnvironment::SphereMap(SphereMapSource::Baked {
            view: camera_view,
            size: 512,
            quantize: None
        })
    );
    assert_eq!(
        *envs[3],
        ObjectEnvironment::SphereMap(SphereMapSource::Baked {
            view: SphereMapView::PerView,
            size: 128,
            quantize: None
        })
    );
    assert!(
        matches!(envs[4], ObjectEnvironment::SphereMap(SphereMapSource::Baked { view: SphereMapView::Fixed { eye, up, .. }, quantize: Some(8), .. }) if *eye == Vec3::new(0.0, 5.0, 0.0) && *up == Vec3::NEG_Z)
    );
    assert!(
        matches!(envs[5], ObjectEnvironment::SphereMap(SphereMapSource::File { path, .. }) if path.is_file())
    );

    for (material, environment) in [
        ("{ type = \"mirror\" }", "\"sphere-map\""),
        (
            "{ type = \"mirror\", shading = \"sphere-map\" }",
            "\"dynamic\"",
        ),
        ("{ type = \"glass\" }", "{ kind = \"sphere-map\" }"),
    ] {
        let e = parse_err(&format!(
            "[[object]]\nmesh = {{ primitive = \"box\" }}\nmaterial = {material}\nenvironment = {environment}\n"
        ));
        assert!(
            matches!(e.kind(), ErrorKind::Incompatible { .. }),
            "{material} + {environment}: {e}"
        );
        assert_eq!(e.line(), Some(4));
    }
    let e = parse_err(
        "[[object]]\nmesh = { primitive = \"box\" }\nmaterial = { type = \"mirror\" }\nenvironment = { kind = \"dynamic\", view = \"camera\" }\n",
    );
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, .. } if key == "view"),
        "{e}"
    );
}

#[test]
fn mirrors_and_settings() {
    let s = parse(
        r#"
[[mirror]]
name = "hexagon"
polygon = [[1, 0, 0], [0.5, 0.866, 0], [-0.5, 0.866, 0], [-1, 0, 0], [-0.5, -0.866, 0], [0.5, -0.866, 0]]
normal = [0, 0, 1]
tint = [1, 1, 1]
tint_mode = "blend"
tint_alpha = 0
opaque_color = [0, 0, 0]

[settings]
mirrors = "reflect-first"
mirror_depth = 0
envmap_interp = "vertex"
background = false
background_color = [0.1, 0.1, 0.1]
size = [640, 480]
shadows = true
trace_depth = 3
"#,
    );
    let m = &s.mirrors[0];
    assert_eq!(
        (m.name.as_str(), m.polygon.len(), m.normal),
        ("hexagon", 6, Vec3::Z)
    );
    assert_eq!(
        (m.tint, m.tint_alpha, m.opaque_color),
        (Vec3::ONE, 0.0, Vec3::ZERO)
    );
    let st = &s.settings;
    assert_eq!(st.mirrors, MirrorAlgorithm::ReflectFirst);
    assert_eq!(
        (st.mirror_depth, st.envmap_interp, st.background),
        (0, EnvmapInterp::Vertex, false)
    );
    assert_eq!(
        (st.size, st.shadows, st.trace_depth),
        (Some((640, 480)), true, 3)
    );
    assert_eq!(st.background_color, Vec3::splat(0.1));
    let e = parse_err(
        "[[mirror]]\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\npolygon = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n",
    );
    assert!(matches!(e.kind(), ErrorKind::Conflict { .. }), "{e}");
    let e = parse_err("[settings]\nsize = [640]\n");
    assert!(
        matches!(e.kind(), ErrorKind::WrongType { key, .. } if key == "size"),
        "{e}"
    );
    let e = parse_err(
        "[[mirror]]\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\ntint_mode = \"blend\"\ntint_alpha = 1.5\n",
    );
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "tint_alpha"),
        "{e}"
    );
    // An opacity belongs to the blend: without it the message says what to add.
    let e = parse_err("[[mirror]]\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\ntint_alpha = 0.2\n");
    assert!(matches!(e.kind(), ErrorKind::Conflict { .. }), "{e}");
    assert!(e.to_string().contains("tint_mode = \"blend\""), "{e}");
    let e = parse_err("[[mirror]]\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\ntint_mode = \"mix\"\n");
    assert!(
        e.to_string().contains("multiply") && e.to_string().contains("blend"),
        "{e}"
    );
}

#[test]
fn name_is_a_string_in_every_section() {
    let s = parse(
        "[[light]]\nname = \"sun\"\ntype = \"directional\"\ndirection = [0, 1, 0]\n\n[[object]]\nname = \"ball\"\nmesh = { primitive = \"box\" }\n\n[[mirror]]\nname = \"wall\"\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\n",
    );
    assert_eq!(s.objects[0].name, "ball");
    assert_eq!(s.mirrors[0].name, "wall");
    assert_eq!(s.lights.len(), 1);
    for (section, rest) in [
        ("light", "type = \"directional\"\ndirection = [0, 1, 0]\n"),
        ("object", "mesh = { primitive = \"box\" }\n"),
        ("mirror", "quad = { u = [1, 0, 0], v = [0, 1, 0] }\n"),
    ] {
        let e = parse_err(&format!("[[{section}]]\nname = 5\n{rest}"));
        assert!(
            matches!(e.kind(), ErrorKind::WrongType { key, expected, found, .. }
                if key == "name" && expected == "a string" && found == "the integer 5"),
            "{section}: {e}"
        );
        assert_eq!((e.line(), e.column()), (Some(2), Some(8)), "{section}: {e}");
        assert!(
            e.to_string().contains(&format!(
                "key `name` in [[{section}]] #1: expected a string"
            )),
            "{section}: {e}"
        );
    }
}

#[test]
fn unknown_keys_list_the_keys_the_table_reads() {
    // The keys listed are those the reader takes, in the order the format documents them.
    let e = parse_err("[camera]\nfov = 45\n");
    match e.kind() {
        ErrorKind::UnknownKey {
            key,
            expected,
            suggestion,
            ..
        } => {
            assert_eq!(key, "fov");
            assert_eq!(suggestion.as_deref(), Some("fov_y"));
            assert_eq!(
                expected,
                &["eye", "target", "up", "fov_y", "near", "far", "animation"]
            );
        }
        k => panic!("{k:?}"),
    }
    let e = parse_err("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\ntarget = [0, 0, 0]\n");
    assert!(
        matches!(e.kind(), ErrorKind::KeyNotApplicable { key, allowed, .. }
            if key == "target"
                && allowed
                    == &["name", "type", "position", "color", "intensity", "attenuation", "shadow"]),
        "{e}"
    );
    // A misspelt required key is reported as the misspelling, not as the key missing.
    let e = parse_err("[[object]]\nmesh2 = { primitive = \"box\" }\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, suggestion: Some(s), .. }
            if key == "mesh2" && s == "mesh"),
        "{e}"
    );
    let e = parse_err("[[object]]\nmesh = { primitiv = \"box\" }\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, suggestion: Some(s), .. }
            if key == "primitiv" && s == "primitive"),
        "{e}"
    );
    // Unknown keys come before the values of the table are checked further.
    let e = parse_err("[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 0]\ntraget = [1, 0, 0]\n");
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, .. } if key == "traget"),
        "{e}"
    );
}

#[test]
fn lights_take_a_shadow_key() {
    use scene::{ShadowFilter, ShadowSpec};
    let s = parse(
        r#"
[[light]]
type = "directional"
direction = [0, 1, 0]
shadow = { size = 512, bias = 2.5, filter = "bilinear" }
[[light]]
type = "point"
position = [0, 1, 0]
shadow = false
[[light]]
type = "spot"
position = [0, 2, 0]
target = [0, 0, 0]
"#,
    );
    assert_eq!(
        s.light_shadow(0),
        Some(ShadowSpec {
            size: 512,
            bias: 2.5,
            filter: ShadowFilter::Bilinear
        })
    );
    assert_eq!(s.light_shadow(1), None);
    assert_eq!(
        s.light_shadow(2),
        Some(ShadowSpec::default_for(&s.lights[2]))
    );
    // Each bad value names its key.
    for (shadow, key) in [
        ("{ size = 8 }", "size"),
        ("{ size = 5000 }", "size"),
        ("{ bias = -1 }", "bias"),
        ("{ filter = \"gaussian\" }", "filter"),
        ("{ sise = 512 }", "sise"),
        ("\"yes\"", "shadow"),
    ] {
        let e = parse_err(&format!(
            "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nshadow = {shadow}\n"
        ));
        let text = e.to_string();
        assert!(text.contains(key), "{shadow}: {text}");
        println!("shadow = {shadow}: {text}");
    }
}

#[test]
fn probes_their_volumes_defaults_users_and_errors() {
    let s = parse(
        r#"
[[object]]
name = "ball"
mesh = { primitive = "uv-sphere" }
translate = [1, 1, 0]
scale = 0.5
material = { type = "mirror" }

[[object]]
name = "far ball"
mesh = { primitive = "uv-sphere" }
translate = [9, 1, 0]
material = { type = "mirror" }

[[object]]
name = "floor"
mesh = { primitive = "plane", size = [4, 4] }
material = { type = "phong" }

[[probe]]
name = "room"
proxy = { shape = "box", center = [0, 1.5, 0], half_size = [3, 1.5, 2], rotate = [0, 90, 0] }

[[probe]]
position = [1, 1, 0]
proxy = "none"
influence = { shape = "sphere", center = [1, 1, 0], radius = 1 }
blend = 0.25
size = 64
refresh = "every-frame"
mirror_depth = 2
ibl = { size = 16, samples = 8 }
"#,
    );
    let [room, second] = &s.probes[..] else {
        panic!("two probes");
    };
    // The proxy is the influence too, and its centre the capture point.
    assert_eq!(room.name, "room");
    assert_eq!(room.influence, room.proxy.unwrap());
    assert!(close(room.position, Vec3::new(0.0, 1.5, 0.0)));
    assert_eq!((room.size, room.blend, room.mirror_depth), (256, 0.0, None));
    assert_eq!(room.refresh, scene::ProbeRefresh::Once);
    // Turned 90° about y, the box's x half size lies along world z.
    let b = room.influence.bounds();
    assert!(close(b.max, Vec3::new(2.0, 3.0, 3.0)), "{:?}", b);
    assert_eq!(second.name, "probe 2");
    assert_eq!(second.proxy, None);
    assert_eq!((second.size, second.blend), (64, 0.25));
    assert_eq!(second.refresh, scene::ProbeRefresh::EveryFrame);
    assert_eq!(second.mirror_depth, Some(2));
    assert_eq!(
        (second.ibl.size, second.ibl.samples, second.ibl.levels),
        (16, 8, 5)
    );
    // Who uses which: the near ball both, the far one neither, the Phong floor none.
    assert_eq!(s.probes_of(0), vec![0, 1]);
    assert_eq!(s.probes_of(1), Vec::<usize>::new());
    assert_eq!(s.probes_of(2), Vec::<usize>::new());
    assert_eq!(s.hidden_from_probe(1), vec![0]);

    for (text, wanted) in [
        ("[[probe]]\nname = \"p\"\n", "missing key `influence`"),
        (
            "[[probe]]\nposition = [9, 0, 0]\nproxy = { shape = \"sphere\", radius = 1 }\n",
            "the capture point is outside the probe's proxy",
        ),
        ("[[probe]]\ninfluence = { shape = \"cone\" }\n", "cone"),
        (
            "[[probe]]\ninfluence = { shape = \"box\", half_size = [1, 0, 1] }\n",
            "every half size must be more than 0",
        ),
        (
            "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1, half_size = [1, 1, 1] }\n",
            "half_size",
        ),
        (
            "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1 }\nrefresh = \"always\"\n",
            "every-frame",
        ),
        (
            "[[probe]]\nname = \"a\"\ninfluence = { shape = \"sphere\", radius = 1 }\n\
             [[probe]]\nname = \"a\"\ninfluence = { shape = \"sphere\", radius = 1 }\n",
            "another [[probe]] is named \"a\" too",
        ),
        (
            "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1 }\nblend = -1\n",
            "blend",
        ),
    ] {
        let e = parse_err(text).to_string();
        println!("{e}");
        assert!(e.contains(wanted), "{text}: {e}");
    }
}
