//! Built-in meshes, built exactly: the UV sphere, box and quad follow `docs/bench-scenes.md`
//! vertex for vertex and triangle for triangle, so the benchmark scenes are the same meshes
//! as the OpenGL reference renders.
//!
//! All of them wind counter-clockwise seen from outside and have unit normals. Counts below
//! the documented minimums are raised to them, so no input makes a broken mesh; the scene
//! loader rejects such values with an error before it gets here.

use std::f64::consts::PI;

use glam::{DVec3, Vec2, Vec3};

use super::Mesh;

/// Builds a mesh the primitives construct correctly by design (tests check every one).
fn build(
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
) -> Mesh {
    Mesh {
        positions,
        normals,
        uvs: Some(uvs),
        triangles,
        uvs1: None,
        tangents: None,
        degenerate_dropped: 0,
    }
}

/// UV sphere of `radius` with `segments` (longitude, at least 3) and `rings` (latitude, at
/// least 2), as `docs/bench-scenes.md` defines it: vertex `(i = 0..=rings, j = 0..=segments)` is
/// number `i * (segments + 1) + j`, at `theta = pi i / rings`, `phi = 2 pi j / segments`,
/// position `r (sin theta sin phi, cos theta, sin theta cos phi)`, normal `position / r`; the
/// seam is duplicated. Each quad gives `(v[i][j], v[i+1][j], v[i+1][j+1])` and
/// `(v[i][j], v[i+1][j+1], v[i][j+1])`, except the degenerate second triangle of ring 0 and
/// first of the last ring. For (128, 64): 65 x 129 vertices, 16128 triangles.
/// Texture coordinates: `u = j / segments`, `v = i / rings` (v = 0 at the north pole, +y).
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let (seg, rings) = (segments.max(3), rings.max(2));
    let w = seg + 1;
    let mut positions = Vec::with_capacity(((rings + 1) * w) as usize);
    let mut normals = Vec::with_capacity(positions.capacity());
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=rings {
        // Angles in f64, as the reference (numpy) computes them, then rounded once to f32.
        let theta = PI * i as f64 / rings as f64;
        for j in 0..=seg {
            let phi = 2.0 * PI * j as f64 / seg as f64;
            let n = DVec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            positions.push((radius as f64 * n).as_vec3());
            normals.push(n.as_vec3());
            uvs.push(Vec2::new(j as f32 / seg as f32, i as f32 / rings as f32));
        }
    }
    let mut triangles = Vec::with_capacity((2 * seg * (rings - 1)) as usize);
    for i in 0..rings {
        for j in 0..seg {
            let (v00, v01, v10, v11) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            if i != rings - 1 {
                triangles.push([v00, v10, v11]);
            }
            if i != 0 {
                triangles.push([v00, v11, v01]);
            }
        }
    }
    build(positions, normals, uvs, triangles)
}

/// Icosphere of `radius`: the icosahedron with each triangle split into four `subdivisions`
/// times (at most 8), new vertices pushed onto the sphere. `10 * 4^s + 2` vertices and
/// `20 * 4^s` triangles; normals are the unit positions. No texture coordinates (an
/// icosphere has no seam to put them on).
pub fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    // The classic icosahedron index list, counter-clockwise seen from outside.
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(8) {
        let mut midpoint = std::collections::HashMap::new();
        let mut mid = |a: u32, b: u32, verts: &mut Vec<DVec3>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                verts.push(((verts[a as usize] + verts[b as usize]) * 0.5).normalize());
                verts.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for &[a, b, c] in &faces {
            let ab = mid(a, b, &mut verts);
            let bc = mid(b, c, &mut verts);
            let ca = mid(c, a, &mut verts);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh {
        positions: verts
            .iter()
            .map(|&n| (radius as f64 * n).as_vec3())
            .collect(),
        normals: verts.iter().map(|n| n.as_vec3()).collect(),
        uvs: None,
        triangles: faces,
        uvs1: None,
        tangents: None,
        degenerate_dropped: 0,
    }
}

/// Box of `size` centred at the origin; `size = (1, 1, 1)` is the unit cube `[-0.5, 0.5]³` of
/// `docs/bench-scenes.md` exactly: for axis x, y, z and sign +, −, a face of 4 vertices
/// `c + a u + b v` for `(a, b)` = (−1,−1), (1,−1), (1,1), (−1,1), where `n` is the face
/// normal, `u` is half the next axis, `v = n × u` and `c = n / 2`; triangles (0,1,2), (0,2,3)
/// of each face. 24 vertices, 12 triangles, face normals, counter-clockwise outside.
pub fn cuboid(size: Vec3) -> Mesh {
    let mut positions = Vec::with_capacity(24);
    let mut normals = Vec::with_capacity(24);
    let mut uvs = Vec::with_capacity(24);
    let mut triangles = Vec::with_capacity(12);
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let mut u = Vec3::ZERO;
            u[(axis + 1) % 3] = 0.5;
            let v = n.cross(u);
            let c = 0.5 * n;
            let base = positions.len() as u32;
            for (a, b) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push((c + a * u + b * v) * size);
                normals.push(n);
                uvs.push(Vec2::new(0.5 * (a + 1.0), 0.5 * (1.0 - b)));
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
    }
    build(positions, normals, uvs, triangles)
}

/// The unit cube `[-0.5, 0.5]³` of `docs/bench-scenes.md` (see [`cuboid`]).
pub fn unit_box() -> Mesh {
    cuboid(Vec3::ONE)
}

/// `Quad(c, u, v)` of `docs/bench-scenes.md`: vertices `c−u−v, c+u−v, c+u+v, c−u+v`, normal
/// `normalize(u × v)`, triangles (0,1,2), (0,2,3): counter-clockwise seen from the normal's
/// side. Texture coordinates (0,0), (1,0), (1,1), (0,1). Returns `None` when `u × v` is zero
/// (parallel or zero edges) or not finite.
pub fn quad(c: Vec3, u: Vec3, v: Vec3) -> Option<Mesh> {
    let n = u.cross(v).try_normalize()?;
    Some(build(
        vec![c - u - v, c + u - v, c + u + v, c - u + v],
        vec![n; 4],
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    ))
}

/// The plane `y = 0`, `width` along x by `depth` along z, centred at the origin, facing +y:
/// `Quad(0, (width/2, 0, 0), (0, 0, −depth/2))`. Returns `None` for a zero size.
pub fn plane(width: f32, depth: f32) -> Option<Mesh> {
    quad(
        Vec3::ZERO,
        Vec3::new(0.5 * width, 0.0, 0.0),
        Vec3::new(0.0, 0.0, -0.5 * depth),
    )
}

/// Disc of `radius` in the plane `y = 0`, facing +y: a centre vertex and a ring of
/// `segments` (at least 3) vertices at `phi = 2 pi j / segments`, position
/// `r (sin phi, 0, cos phi)` (the seam duplicated, as on the sphere).
pub fn disc(radius: f32, segments: u32) -> Mesh {
    let mut m = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        uvs: Some(Vec::new()),
        triangles: Vec::new(),
        uvs1: None,
        tangents: None,
        degenerate_dropped: 0,
    };
    push_disc(&mut m, radius, 0.0, segments.max(3), true);
    m
}

/// Appends a disc at height `y` facing +y (`up`) or −y to a mesh.
fn push_disc(m: &mut Mesh, radius: f32, y: f32, segments: u32, up: bool) {
    let base = m.positions.len() as u32;
    let n = if up { Vec3::Y } else { Vec3::NEG_Y };
    let uvs = m.uvs.get_or_insert_with(Vec::new);
    m.positions.push(Vec3::new(0.0, y, 0.0));
    m.normals.push(n);
    uvs.push(Vec2::splat(0.5));
    for j in 0..=segments {
        let phi = 2.0 * PI * j as f64 / segments as f64;
        let (s, c) = (phi.sin() as f32, phi.cos() as f32);
        m.positions.push(Vec3::new(radius * s, y, radius * c));
        m.normals.push(n);
        uvs.push(Vec2::new(0.5 + 0.5 * s, 0.5 - 0.5 * c));
    }
    for j in 0..segments {
        let (a, b) = (base + 1 + j, base + 2 + j);
        m.triangles
            .push(if up { [base, a, b] } else { [base, b, a] });
    }
}

/// Torus around the y axis: the tube's centre line is a circle of `major_radius` in `y = 0`,
/// the tube has `minor_radius`. `segments` (at least 3) around the y axis, `sides` (at least 3)
/// around the tube; vertex `(i, j)` at `phi = 2 pi i / segments`, `theta = 2 pi j / sides`,
/// normal `cos theta (sin phi, 0, cos phi) + sin theta (0, 1, 0)`, position
/// `major (sin phi, 0, cos phi) + minor normal`; both seams duplicated.
pub fn torus(major_radius: f32, minor_radius: f32, segments: u32, sides: u32) -> Mesh {
    let (seg, sides) = (segments.max(3), sides.max(3));
    let (big, small) = (major_radius as f64, minor_radius as f64);
    let w = sides + 1;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=seg {
        let phi = 2.0 * PI * i as f64 / seg as f64;
        let out = DVec3::new(phi.sin(), 0.0, phi.cos());
        for j in 0..=sides {
            let theta = 2.0 * PI * j as f64 / sides as f64;
            let n = theta.cos() * out + theta.sin() * DVec3::Y;
            positions.push((big * out + small * n).as_vec3());
            normals.push(n.as_vec3());
            uvs.push(Vec2::new(i as f32 / seg as f32, j as f32 / sides as f32));
        }
    }
    let mut triangles = Vec::new();
    for i in 0..seg {
        for j in 0..sides {
            let (v00, v01, v10, v11) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            triangles.push([v00, v10, v11]);
            triangles.push([v00, v11, v01]);
        }
    }
    build(positions, normals, uvs, triangles)
}

/// Cylinder around the y axis of `radius` and `height`, centred at the origin
/// (`y` in `[-height/2, height/2]`), `segments` (at least 3) around; the side has outward
/// normals `(sin phi, 0, cos phi)` with the seam duplicated, and `caps` adds a disc at each end
/// with its own vertices and normals ±y, so the cylinder is closed.
pub fn cylinder(radius: f32, height: f32, segments: u32, caps: bool) -> Mesh {
    let seg = segments.max(3);
    let h = 0.5 * height;
    let mut m = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        uvs: Some(Vec::new()),
        triangles: Vec::new(),
        uvs1: None,
        tangents: None,
        degenerate_dropped: 0,
    };
    let uvs = m.uvs.get_or_insert_with(Vec::new);
    for j in 0..=seg {
        let phi = 2.0 * PI * j as f64 / seg as f64;
        let n = Vec3::new(phi.sin() as f32, 0.0, phi.cos() as f32);
        for (y, v) in [(-h, 1.0), (h, 0.0)] {
            m.positions.push(Vec3::new(radius * n.x, y, radius * n.z));
            m.normals.push(n);
            uvs.push(Vec2::new(j as f32 / seg as f32, v));
        }
    }
    for j in 0..seg {
        let (b0, t0, b1, t1) = (2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3);
        m.triangles.push([b0, b1, t1]);
        m.triangles.push([b0, t1, t0]);
    }
    if caps {
        push_disc(&mut m, radius, h, seg, true);
        push_disc(&mut m, radius, -h, seg, false);
    }
    m
}

/// The Utah teapot (Martin Newell, 1975; public domain), embedded: the 32 Bézier patches
/// tessellated separately, 792 vertices and 992 triangles, open (no bottom; 528 boundary
/// edges), spout toward +x, y up, about 32 x 15.75 x 20 units (bounding box x ±16.07,
/// y ±7.875, z ±10). The file has no normals: they are smooth and welded across the 263
/// duplicated seam vertices, so the seams do not show.
pub fn teapot() -> Mesh {
    super::obj::parse_str(crate::builtin::TEAPOT_OBJ, super::obj::Normals::Auto)
        .expect("the embedded teapot is a valid OBJ (tested)")
}
