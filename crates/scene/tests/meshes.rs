//! Meshes: the real meshes of `data/` load with the counts and bounding boxes of its README;
//! the primitives are built exactly as `docs/bench-scenes.md` says, closed where they should be,
//! wound outward, with unit normals that agree with their faces.

use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3};
use scene::MeshError;
use scene::mesh::obj::{self, Normals};
use scene::mesh::{Mesh, normals, primitives};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data");

fn data(rel: &str) -> std::path::PathBuf {
    Path::new(DATA).join(rel)
}

fn assert_close(a: f32, b: f32, tol: f32, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

fn assert_vec_close(a: Vec3, b: Vec3, tol: f32, what: &str) {
    assert!(
        (a - b).abs().max_element() <= tol,
        "{what}: {a} vs {b} (tolerance {tol})"
    );
}

/// Boundary edges after welding vertices at the same position: 0 for a closed surface.
fn welded_boundary_edges(m: &Mesh) -> usize {
    let g = normals::weld(&m.positions);
    let mut edges: HashMap<(usize, usize), i32> = HashMap::new();
    for t in &m.triangles {
        let t = t.map(|i| g[i as usize]);
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().filter(|&&n| n == 1).count()
}

/// Every vertex normal points to the same side as the faces that use it.
fn assert_normals_agree_with_faces(m: &Mesh, what: &str) {
    for (k, t) in m.triangles.iter().enumerate() {
        let [a, b, c] = m.triangle_positions(k);
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            let d = m.normals[i as usize].dot(face);
            assert!(
                d > 0.0,
                "{what}: triangle {k}, vertex {i}: normal·face = {d}"
            );
        }
    }
}

/// For a convex mesh around the origin: every face faces away from the origin.
fn assert_faces_outward(m: &Mesh, what: &str) {
    for k in 0..m.triangle_count() {
        let [a, b, c] = m.triangle_positions(k);
        let face = (b - a).cross(c - a);
        let centroid = (a + b + c) / 3.0;
        assert!(
            face.dot(centroid) > 0.0,
            "{what}: triangle {k} faces inward"
        );
    }
}

#[test]
fn bunny_matches_the_data_readme() {
    let m = obj::load(&data("meshes/bunny.obj"), Normals::Auto).expect("bunny loads");
    assert_eq!(m.vertex_count(), 1839);
    assert_eq!(m.triangle_count(), 3674);
    assert_eq!(m.degenerate_dropped, 0);
    let b = m.bounds();
    // README (rounded): x −4.96…4.95, y −0.003…9.65, z −3.73…3.81.
    for (got, want) in [
        (b.min.x, -4.96),
        (b.max.x, 4.95),
        (b.min.y, -0.003),
        (b.max.y, 9.65),
        (b.min.z, -3.73),
        (b.max.z, 3.81),
    ] {
        assert_close(got, want, 0.006, "bunny bbox vs README");
    }
    // The file's exact extremes.
    assert_vec_close(
        b.min,
        Vec3::new(-4.958475, -0.003149, -3.729833),
        1e-6,
        "bunny min",
    );
    assert_vec_close(
        b.max,
        Vec3::new(4.94885, 9.654748, 3.810639),
        1e-6,
        "bunny max",
    );
    // Closed, 2-manifold, CCW outward: signed volume +194.3.
    assert_eq!(m.boundary_edge_count(), 0);
    assert!(
        (m.signed_volume() - 194.3).abs() < 0.1,
        "volume {}",
        m.signed_volume()
    );
    m.validate().expect("valid");
    assert!(m.uvs.is_none(), "the file has no texture coordinates");
}

#[test]
fn teapot_matches_the_data_readme() {
    let m = obj::load(&data("meshes/teapot.obj"), Normals::Auto).expect("teapot loads");
    assert_eq!(m.vertex_count(), 792);
    assert_eq!(m.triangle_count(), 992);
    let b = m.bounds();
    assert_vec_close(
        b.min,
        Vec3::new(-16.070313, -7.875, -10.0),
        1e-5,
        "teapot min",
    );
    assert_vec_close(b.max, Vec3::new(16.070313, 7.875, 10.0), 1e-5, "teapot max");
    // Open (528 boundary edges, counted by index), CCW outward (signed volume +3172.5).
    assert_eq!(m.boundary_edge_count(), 528);
    assert!(
        (m.signed_volume() - 3172.5).abs() < 0.1,
        "volume {}",
        m.signed_volume()
    );
    // The spout points toward +x: the far right is the spout tip, above the middle.
    let tip = m
        .positions
        .iter()
        .max_by(|a, b| a.x.total_cmp(&b.x))
        .expect("vertices");
    assert!(tip.y > 0.0, "spout tip at {tip}");
}

#[test]
fn builtin_teapot_is_the_data_teapot_with_seamless_normals() {
    let file = obj::load(&data("meshes/teapot.obj"), Normals::Auto).expect("teapot loads");
    let builtin = primitives::teapot();
    assert_eq!(builtin, file);
    // 263 duplicated seam vertices: every copy of a position has the same normal.
    let mut by_pos: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (i, p) in builtin.positions.iter().enumerate() {
        by_pos
            .entry(p.to_array().map(f32::to_bits))
            .or_default()
            .push(i);
    }
    let duplicates: usize = by_pos.values().map(|v| v.len() - 1).sum();
    assert_eq!(duplicates, 263);
    for copies in by_pos.values() {
        for &i in &copies[1..] {
            assert_vec_close(
                builtin.normals[i],
                builtin.normals[copies[0]],
                1e-6,
                "seam normal",
            );
        }
    }
    builtin.validate().expect("unit normals");
    // Smooth normals never point against a face that uses them, and agree with the faces
    // closely on the whole (the teapot is coarse: 992 triangles; the sharpest spots are the
    // spout tip and where the handle meets the body).
    let mut dots = Vec::new();
    for (k, t) in builtin.triangles.iter().enumerate() {
        let [a, b, c] = builtin.triangle_positions(k);
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            dots.push(builtin.normals[i as usize].dot(face));
        }
    }
    dots.sort_by(f32::total_cmp);
    assert!(
        dots[0] > 0.0,
        "a normal points against its face: {}",
        dots[0]
    );
    let median = dots[dots.len() / 2];
    let mean = dots.iter().map(|&d| d as f64).sum::<f64>() / dots.len() as f64;
    assert!(median > 0.95 && mean > 0.9, "median {median}, mean {mean}");
}

#[test]
fn uv_sphere_128_by_64_is_the_benchmark_mesh() {
    let m = primitives::uv_sphere(1.0, 128, 64);
    assert_eq!(m.vertex_count(), 65 * 129);
    assert_eq!(m.triangle_count(), 16128);
    // Vertex (i, j) is number i*129 + j at r (sin θ sin φ, cos θ, sin θ cos φ).
    for (i, j) in [(0, 0), (1, 5), (32, 64), (40, 128), (64, 77)] {
        let (theta, phi) = (
            std::f64::consts::PI * i as f64 / 64.0,
            2.0 * std::f64::consts::PI * j as f64 / 128.0,
        );
        let expect = Vec3::new(
            (theta.sin() * phi.sin()) as f32,
            theta.cos() as f32,
            (theta.sin() * phi.cos()) as f32,
        );
        let k = i * 129 + j;
        assert_vec_close(m.positions[k], expect, 1e-7, "uv-sphere vertex");
        assert_vec_close(m.normals[k], expect, 1e-7, "uv-sphere normal");
    }
    // The seam is duplicated: j = 0 and j = 128 coincide.
    assert_vec_close(
        m.positions[40 * 129],
        m.positions[40 * 129 + 128],
        1e-6,
        "seam",
    );
    // Triangle order: ring 0 has only (v00, v10, v11); later rings both; the last ring only
    // (v00, v11, v01).
    assert_eq!(m.triangles[0], [0, 129, 130]);
    assert_eq!(m.triangles[127], [127, 256, 257]);
    assert_eq!(m.triangles[128], [129, 258, 259]);
    assert_eq!(m.triangles[129], [129, 259, 130]);
    assert_eq!(*m.triangles.last().expect("triangles"), [8254, 8384, 8255]);
    assert_eq!(m.degenerate_dropped, 0);
    // Outward, closed once welded, volume close to 4/3 π.
    assert_faces_outward(&m, "uv-sphere");
    assert_eq!(welded_boundary_edges(&m), 0);
    let v = m.signed_volume();
    let sphere = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(v > 0.0 && (v - sphere).abs() / sphere < 2e-3, "volume {v}");
    m.validate().expect("valid");
    // Building through Mesh::new keeps every triangle: none is degenerate.
    let rebuilt = Mesh::new(
        m.positions.clone(),
        m.normals.clone(),
        m.uvs.clone(),
        m.triangles.clone(),
    )
    .expect("valid");
    assert_eq!(rebuilt.triangle_count(), 16128);
}

#[test]
fn box_is_the_benchmark_unit_cube() {
    let m = primitives::unit_box();
    assert_eq!(m.vertex_count(), 24);
    assert_eq!(m.triangle_count(), 12);
    // Face +x: n = (1,0,0), u = (0,0.5,0), v = n × u = (0,0,0.5), corners c ± u ± v.
    let expect = [
        [0.5, -0.5, -0.5],
        [0.5, 0.5, -0.5],
        [0.5, 0.5, 0.5],
        [0.5, -0.5, 0.5],
    ]
    .map(Vec3::from);
    assert_eq!(&m.positions[..4], &expect);
    assert_eq!(&m.triangles[..2], &[[0, 1, 2], [0, 2, 3]]);
    // Face order +x, −x, +y, −y, +z, −z with face normals.
    let normals = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ];
    for (f, n) in normals.iter().enumerate() {
        for k in 0..4 {
            assert_eq!(m.normals[4 * f + k], *n);
            assert_close(m.positions[4 * f + k].dot(*n), 0.5, 0.0, "on its face");
        }
    }
    assert_faces_outward(&m, "box");
    assert_normals_agree_with_faces(&m, "box");
    assert_eq!(welded_boundary_edges(&m), 0);
    assert_close(m.signed_volume() as f32, 1.0, 1e-6, "box volume");
    let b = primitives::cuboid(Vec3::new(2.0, 3.0, 4.0));
    assert_close(b.signed_volume() as f32, 24.0, 1e-5, "cuboid volume");
}

#[test]
fn quad_is_scenes_md_quad() {
    let (c, u, v) = (
        Vec3::new(-2.5, 1.5, 0.0),
        Vec3::new(0.0, 0.0, -3.5),
        Vec3::new(0.0, 1.5, 0.0),
    );
    let m = primitives::quad(c, u, v).expect("a quad");
    assert_eq!(
        m.positions,
        vec![c - u - v, c + u - v, c + u + v, c - u + v]
    );
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(m.normals.iter().all(|&n| n == Vec3::X), "u × v = +x");
    assert_normals_agree_with_faces(&m, "quad");
    assert!(primitives::quad(c, u, 2.0 * u).is_none(), "parallel edges");
    let p = primitives::plane(5.0, 7.0).expect("a plane");
    assert_eq!(p.positions[0], Vec3::new(-2.5, 0.0, 3.5));
    assert!(p.normals.iter().all(|&n| n == Vec3::Y));
    assert_eq!(p.uvs.as_deref().map(|u| u[2]), Some(Vec2::ONE));
}

#[test]
fn closed_primitives_are_closed_outward_and_unit() {
    let cases: Vec<(&str, Mesh, f64)> = vec![
        (
            "icosphere",
            primitives::icosphere(1.0, 3),
            4.0 / 3.0 * std::f64::consts::PI,
        ),
        (
            "uv-sphere 64x32",
            primitives::uv_sphere(2.0, 64, 32),
            32.0 / 3.0 * std::f64::consts::PI,
        ),
        (
            "cylinder",
            primitives::cylinder(1.0, 2.0, 64, true),
            2.0 * std::f64::consts::PI,
        ),
        (
            "torus",
            primitives::torus(1.0, 0.25, 96, 48),
            2.0 * std::f64::consts::PI.powi(2) * 0.0625,
        ),
    ];
    for (name, m, volume) in cases {
        m.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(welded_boundary_edges(&m), 0, "{name} is not closed");
        let v = m.signed_volume();
        assert!(v > 0.0, "{name}: signed volume {v} (inward winding?)");
        assert!(
            (v - volume).abs() / volume < 0.02,
            "{name}: volume {v}, analytic {volume}"
        );
        assert_normals_agree_with_faces(&m, name);
        if name != "torus" {
            assert_faces_outward(&m, name);
        }
    }
}

#[test]
fn icosphere_counts_follow_subdivision() {
    for s in 0..4u32 {
        let m = primitives::icosphere(1.0, s);
        assert_eq!(m.vertex_count(), 10 * 4usize.pow(s) + 2, "subdivisions {s}");
        assert_eq!(m.triangle_count(), 20 * 4usize.pow(s), "subdivisions {s}");
        for p in &m.positions {
            assert_close(p.length(), 1.0, 1e-6, "on the sphere");
        }
    }
}

#[test]
fn open_primitives_face_up() {
    for (name, m) in [
        ("disc", primitives::disc(1.5, 32)),
        ("plane", primitives::plane(2.0, 3.0).expect("plane")),
        (
            "cylinder without caps",
            primitives::cylinder(1.0, 1.0, 16, false),
        ),
    ] {
        m.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_normals_agree_with_faces(&m, name);
        if name != "cylinder without caps" {
            assert!(m.normals.iter().all(|&n| n == Vec3::Y), "{name} faces +y");
        } else {
            assert_eq!(welded_boundary_edges(&m), 2 * 16, "{name}: two open rims");
        }
    }
    let d = primitives::disc(1.5, 32);
    assert_eq!((d.vertex_count(), d.triangle_count()), (34, 32));
    assert_close(
        d.surface_area() as f32,
        1.5 * 1.5 * 32.0 * 0.5 * (std::f32::consts::TAU / 32.0).sin(),
        1e-4,
        "disc area",
    );
}

#[test]
fn counts_below_the_minimum_are_raised_not_broken() {
    let m = primitives::uv_sphere(1.0, 0, 0);
    m.validate().expect("valid");
    // Raised to 3 segments and 2 rings: 2 x segments x (rings - 1) triangles.
    assert_eq!(m.triangle_count(), 6);
    primitives::torus(1.0, 0.2, 1, 1).validate().expect("valid");
    primitives::disc(1.0, 0).validate().expect("valid");
}

#[test]
fn mesh_new_checks_invariants_and_drops_degenerates() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
    let n = vec![Vec3::Z; 4];
    // A repeated index and a zero-area (collinear) triangle are dropped and counted.
    let m = Mesh::new(
        p.clone(),
        n.clone(),
        None,
        vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]],
    )
    .expect("valid");
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.degenerate_dropped, 2);
    assert!(matches!(
        Mesh::new(p.clone(), n.clone(), None, vec![[0, 1, 9]]),
        Err(MeshError::IndexOutOfRange {
            triangle: 0,
            index: 9,
            vertex_count: 4
        })
    ));
    assert!(matches!(
        Mesh::new(p.clone(), n.clone(), None, vec![[0, 0, 1]]),
        Err(MeshError::Empty)
    ));
    let mut bad = p.clone();
    bad[2].y = f32::NAN;
    assert!(matches!(
        Mesh::new(bad, n.clone(), None, vec![[0, 1, 2], [0, 1, 3]]),
        Err(MeshError::NotFinite {
            what: "position",
            index: 2
        })
    ));
    assert!(matches!(
        Mesh::new(p.clone(), vec![Vec3::Z * 2.0; 4], None, vec![[0, 1, 2]]),
        Err(MeshError::NormalNotUnit { index: 0, .. })
    ));
    assert!(matches!(
        Mesh::new(p.clone(), n[..3].to_vec(), None, vec![[0, 1, 2]]),
        Err(MeshError::LengthMismatch {
            what: "normals",
            expected: 4,
            found: 3
        })
    ));
    assert!(matches!(
        Mesh::new(p, n, Some(vec![Vec2::ZERO; 2]), vec![[0, 1, 2]]),
        Err(MeshError::LengthMismatch { what: "uvs", .. })
    ));
}

#[test]
fn smooth_normals_of_a_cube_point_along_the_diagonals() {
    // 8 corners, 12 triangles, outward: each corner's normal is its diagonal.
    let m = primitives::unit_box();
    let smooth =
        Mesh::with_smooth_normals(m.positions.clone(), None, m.triangles.clone()).expect("valid");
    for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
        assert_vec_close(*n, p.normalize(), 1e-6, "corner normal");
    }
}

#[test]
fn obj_reader_handles_normals_uvs_polygons_and_bad_input() {
    let quad_with_normals = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 2\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";
    let m = obj::parse_str(quad_with_normals, Normals::Auto).expect("parses");
    assert_eq!(m.triangle_count(), 2, "the quad is triangulated");
    assert!(
        m.normals.iter().all(|&n| n == Vec3::Z),
        "file normals, normalized"
    );
    assert_eq!(m.uvs.as_ref().map(Vec::len), Some(4));
    // Flat normals: a vertex per corner.
    let tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let flat = obj::parse_str(tetra, Normals::Flat).expect("parses");
    assert_eq!((flat.vertex_count(), flat.triangle_count()), (12, 4));
    assert_normals_agree_with_faces(&flat, "flat tetrahedron");
    assert!(flat.signed_volume() > 0.0);
    // Bad input is an error, never a panic.
    for (text, what) in [
        ("v 0 0 0\nf 1 2 3\n", "index out of range"),
        ("v 0 0 zero\nf 1 1 1\n", "bad number"),
        ("# nothing\n", "no faces"),
        (
            "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n",
            "only degenerate faces",
        ),
        ("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"),
    ] {
        let r = obj::parse_str(text, Normals::Auto);
        assert!(r.is_err(), "{what}: {r:?}");
    }
}

#[test]
fn obj_face_indices_are_checked_before_use() {
    let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nvn 0 0 1\n";
    // 6148914691236517206 * 3 wraps to 2 in usize: the face read another normal.
    for (face, want) in [
        (
            "f 1//6148914691236517207 2//1 3//1",
            "line 7: face corner `1//6148914691236517207` refers to normal \
             6148914691236517207, but the file declares 2",
        ),
        (
            "f 0 1 2",
            "line 7: face corner `0` refers to position 0, but the file declares 3",
        ),
        (
            "f 1/2 2/1 3/1",
            "line 7: face corner `1/2` refers to texture coordinate 2, but the file declares 1",
        ),
        (
            "f -4 -2 -1",
            "line 7: face corner `-4` refers to position -4, but 3 are declared before it",
        ),
        (
            "f 1 2 9223372036854775807",
            "line 7: face corner `9223372036854775807` refers to position 9223372036854775807",
        ),
    ] {
        let text = format!("{head}{face}\n");
        match obj::parse_str(&text, Normals::Auto) {
            Ok(m) => panic!("{face}: loaded {} triangles", m.triangle_count()),
            Err(MeshError::Obj { message }) => {
                assert!(message.starts_with(want), "{face}: {message}");
                assert!(
                    message.ends_with(
                        "OBJ indices count from 1, negative ones back from the last one declared"
                    ),
                    "{message}"
                );
            }
            Err(e) => panic!("{face}: {e:?}"),
        }
    }
    // Relative indices in range still load.
    let m = obj::parse_str(&format!("{head}f -3//1 -2//2 -1//1\n"), Normals::Auto)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((m.vertex_count(), m.triangle_count()), (3, 1));
}
