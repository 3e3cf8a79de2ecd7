//! Tangents for normal mapping, generated with MikkTSpace (M. Mikkelsen, "Simulation of
//! Wrinkled Surfaces Revisited", 2008; the `mikktspace` crate is a port of the reference
//! implementation), which glTF 2.0 requires when a file has a normal texture but no
//! `TANGENT` (§3.7.2.1: "client implementations SHOULD calculate tangents using default
//! MikkTSpace algorithms").
//!
//! The handedness follows glTF's files: the bitangent `w · (n × t)` points toward
//! decreasing v, the image's up, which is +Y of a normal texture ("+Y is up", glTF 2.0
//! §3.9.3). glTF's v runs down the image, so MikkTSpace is given `(u, 1 − v)`: that is what
//! exporters compute in their v-up space before writing glTF's v (Blender's exporter does),
//! and it changes only the sign of `w`.
//!
//! MikkTSpace gives one tangent per triangle corner. Corners that share a vertex get the
//! same tangent except where the tangent frame is discontinuous (a uv seam, a mirrored
//! half); there the vertex is split, as a glTF exporter does, so every vertex carries one
//! tangent.

use glam::{Vec2, Vec3, Vec4};

use super::Mesh;
use crate::error::MeshError;

/// The mesh as MikkTSpace's callbacks see it, and the per-corner tangents it writes.
struct Geometry<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    triangles: &'a [[u32; 3]],
    out: Vec<[Vec4; 3]>,
}

impl Geometry<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.triangles
            .get(face)
            .and_then(|t| t.get(vert))
            .map_or(0, |&i| i as usize)
    }
}

impl mikktspace::Geometry for Geometry<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        let i = self.vertex(face, vert);
        self.positions
            .get(i)
            .copied()
            .unwrap_or(Vec3::ZERO)
            .to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        let i = self.vertex(face, vert);
        self.normals.get(i).copied().unwrap_or(Vec3::Y).to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let i = self.vertex(face, vert);
        let uv = self.uvs.get(i).copied().unwrap_or(Vec2::ZERO);
        [uv.x, 1.0 - uv.y]
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        if let Some(c) = self.out.get_mut(face).and_then(|t| t.get_mut(vert)) {
            *c = Vec4::from_array(tangent);
        }
    }
}

/// A unit tangent perpendicular to `n` with handedness ±1, from MikkTSpace's `t`, or any
/// perpendicular unit vector where `t` is unusable (a triangle whose uvs are degenerate).
fn usable(t: Vec4, n: Vec3) -> Vec4 {
    let w = if t.w < 0.0 { -1.0 } else { 1.0 };
    let v = t.truncate();
    let v = v - n * n.dot(v);
    if v.is_finite() && v.length() > 1e-6 {
        return v.normalize().extend(w);
    }
    n.any_orthonormal_vector().extend(w)
}

/// How close two corners' tangents must be to share their vertex.
const SAME_TANGENT: f32 = 1e-4;

impl Mesh {
    /// Generates [`Mesh::tangents`] from the positions, normals and the first uv set with
    /// MikkTSpace ([`Mesh::generate_tangents_for`] with set 0).
    pub fn generate_tangents(&mut self) -> Result<(), MeshError> {
        self.generate_tangents_for(0)
    }

    /// Generates [`Mesh::tangents`] with MikkTSpace from the uv set `set` (0: `uvs`,
    /// 1: `uvs1`; glTF takes the set of the normal texture), splitting vertices where
    /// corners sharing one get different tangents. An error when the mesh lacks that set.
    pub fn generate_tangents_for(&mut self, set: u32) -> Result<(), MeshError> {
        let uvs = match set {
            1 => self.uvs1.as_ref(),
            _ => self.uvs.as_ref(),
        }
        .ok_or(MeshError::NoTexCoords {
            set,
            what: "generating tangents",
        })?;
        let mut g = Geometry {
            positions: &self.positions,
            normals: &self.normals,
            uvs,
            triangles: &self.triangles,
            out: vec![[Vec4::ZERO; 3]; self.triangles.len()],
        };
        // `false` only for geometry it cannot take (no faces): every corner then gets the
        // fallback below.
        let _ = mikktspace::generate_tangents(&mut g);
        let corners = g.out;
        let n = self.positions.len();
        // Per vertex, the distinct tangents of its corners and the vertex each one uses.
        let mut seen: Vec<Vec<(Vec4, u32)>> = vec![Vec::new(); n];
        let mut tangents = vec![Vec4::ZERO; n];
        let mut copies: Vec<usize> = Vec::new();
        for (tri, ts) in self.triangles.iter_mut().zip(&corners) {
            for (index, &t) in tri.iter_mut().zip(ts) {
                let v = *index as usize;
                let Some(normal) = self.normals.get(v).copied() else {
                    continue;
                };
                let t = usable(t, normal);
                let Some(list) = seen.get_mut(v) else {
                    continue;
                };
                if let Some(&(_, k)) = list.iter().find(|(o, _)| {
                    o.w == t.w && (o.truncate() - t.truncate()).length() < SAME_TANGENT
                }) {
                    *index = k;
                    continue;
                }
                let k = if list.is_empty() {
                    v as u32
                } else {
                    // Another tangent at this vertex: a copy of it carries that one.
                    copies.push(v);
                    (n + copies.len() - 1) as u32
                };
                list.push((t, k));
                if list.len() == 1 {
                    if let Some(slot) = tangents.get_mut(v) {
                        *slot = t;
                    }
                } else {
                    tangents.push(t);
                }
                *index = k;
            }
        }
        // Vertices no triangle uses keep any valid tangent.
        for (t, normal) in tangents.iter_mut().zip(&self.normals) {
            if *t == Vec4::ZERO {
                *t = usable(Vec4::X, *normal);
            }
        }
        fn copy<T: Copy>(a: &mut Vec<T>, v: usize) {
            if let Some(&x) = a.get(v) {
                a.push(x);
            }
        }
        for &v in &copies {
            copy(&mut self.positions, v);
            copy(&mut self.normals, v);
            if let Some(a) = self.uvs.as_mut() {
                copy(a, v);
            }
            if let Some(a) = self.uvs1.as_mut() {
                copy(a, v);
            }
        }
        self.tangents = Some(tangents);
        self.validate()
    }
}
