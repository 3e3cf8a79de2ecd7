//! Triangle meshes: the validated [`Mesh`], built-in [`primitives`], and readers for
//! Wavefront [`obj`] and [`gltf`] 2.0 files.
//!
//! Conventions: right-handed object space, +y up; triangles wind counter-clockwise seen from
//! outside (front faces are CCW, as in OpenGL); normals are unit length, one per vertex.

pub mod gltf;
mod gltf_material;
pub mod normals;
pub mod obj;
pub mod primitives;
pub mod tangents;

/// The largest mesh or buffer file read: 4 GiB.
pub(crate) const MAX_MESH_FILE_BYTES: u64 = 4 << 30;

/// Reads a whole mesh or buffer file (regular files only: see [`envmap::io::read_file`]).
pub(crate) use envmap::io::read_file;

use std::collections::HashMap;

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::error::MeshError;

/// What a path names when it is not a regular file: `a folder`, `a named pipe (fifo)`,
/// `a character device` (`/dev/zero`), `a block device`, `a socket`; `None` for a regular
/// file, or for a path that cannot be looked at (whose error the read then reports).
/// Symbolic links are followed.
pub fn non_file_kind(path: &std::path::Path) -> Option<&'static str> {
    let meta = std::fs::metadata(path).ok()?;
    let kind = meta.file_type();
    if kind.is_file() {
        return None;
    }
    if kind.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return Some("a named pipe (fifo)");
        }
        if kind.is_char_device() {
            return Some("a character device");
        }
        if kind.is_block_device() {
            return Some("a block device");
        }
        if kind.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// How far a normal's length may be from 1 and still count as unit length. Generous enough
/// for normals read from files with 6 decimals, strict enough to catch unnormalized ones.
pub const UNIT_NORMAL_TOLERANCE: f32 = 1e-3;

/// An indexed triangle mesh whose invariants hold: every index is in range, every position,
/// normal, uv and tangent is finite, every normal and tangent has unit length, every
/// tangent's handedness is ±1, and the per-vertex arrays have one entry per position. Build one with [`Mesh::new`] or [`Mesh::with_smooth_normals`], which
/// check them; the fields are public for reading, and code that changes them should call
/// [`Mesh::validate`] again.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Vertex positions in object space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position, when the mesh has them (glTF `TEXCOORD_0`;
    /// v = 0 at the top of an image, glTF's convention).
    pub uvs: Option<Vec<Vec2>>,
    /// The second set of texture coordinates (glTF `TEXCOORD_1`), when the mesh has it.
    pub uvs1: Option<Vec<Vec2>>,
    /// Tangents, one per position, when the mesh has them (glTF `TANGENT`): `xyz` a unit
    /// vector along increasing u (of `uvs`), `w = ±1` the handedness, the bitangent being
    /// `w · (normal × xyz)` and pointing toward decreasing v (the image's up, a normal
    /// texture's +Y). From the file, or [`Mesh::generate_tangents`] (MikkTSpace).
    pub tangents: Option<Vec<Vec4>>,
    /// Triangles as vertex indices, counter-clockwise seen from the front (outside).
    pub triangles: Vec<[u32; 3]>,
    /// Degenerate triangles (a repeated index, or zero area) removed when the mesh was built.
    /// They cover no pixel and have no normal, so they are dropped rather than kept and flagged.
    pub degenerate_dropped: usize,
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box's centre.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Its extent along each axis.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The length of its diagonal.
    pub fn diagonal(&self) -> f32 {
        self.size().length()
    }

    /// The box around this box's eight corners after a transform.
    pub fn transformed(&self, m: Mat4) -> Aabb {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            let p = m.transform_point3(c);
            min = min.min(p);
            max = max.max(p);
        }
        Aabb { min, max }
    }
}

impl Mesh {
    /// Builds a mesh and checks its invariants. Degenerate triangles are dropped (counted in
    /// [`Mesh::degenerate_dropped`]).
    pub fn new(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Option<Vec<Vec2>>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        let mut mesh = Mesh {
            positions,
            normals,
            uvs,
            uvs1: None,
            tangents: None,
            triangles,
            degenerate_dropped: 0,
        };
        // Indices first: dropping degenerates reads positions through them.
        mesh.check_indices()?;
        mesh.drop_degenerate();
        mesh.validate()?;
        Ok(mesh)
    }

    /// Builds a mesh from positions and triangles, computing smooth normals
    /// ([`normals::smooth`]: angle-weighted, shared across vertices at the same position, so
    /// unwelded seams are smooth too).
    pub fn with_smooth_normals(
        positions: Vec<Vec3>,
        uvs: Option<Vec<Vec2>>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        let mut mesh = Mesh {
            normals: Vec::new(),
            positions,
            uvs,
            uvs1: None,
            tangents: None,
            triangles,
            degenerate_dropped: 0,
        };
        mesh.check_indices()?;
        mesh.check_finite_positions()?;
        mesh.drop_degenerate();
        mesh.normals = normals::smooth(&mesh.positions, &mesh.triangles);
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks every invariant: at least one triangle, indices in range, finite values, unit
    /// normals, matching array lengths.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.positions.len() > u32::MAX as usize {
            return Err(MeshError::TooManyVertices {
                count: self.positions.len(),
            });
        }
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        self.check_indices()?;
        self.check_finite_positions()?;
        if self.normals.len() != self.positions.len() {
            return Err(MeshError::LengthMismatch {
                what: "normals",
                expected: self.positions.len(),
                found: self.normals.len(),
            });
        }
        for (index, n) in self.normals.iter().enumerate() {
            if !n.is_finite() {
                return Err(MeshError::NotFinite {
                    what: "normal",
                    index,
                });
            }
            let length = n.length();
            if (length - 1.0).abs() > UNIT_NORMAL_TOLERANCE {
                return Err(MeshError::NormalNotUnit { index, length });
            }
        }
        for (uvs, what, one) in [(&self.uvs, "uvs", "uv"), (&self.uvs1, "uvs1", "uv1")] {
            let Some(uvs) = uvs else { continue };
            if uvs.len() != self.positions.len() {
                return Err(MeshError::LengthMismatch {
                    what,
                    expected: self.positions.len(),
                    found: uvs.len(),
                });
            }
            if let Some(index) = uvs.iter().position(|uv| !uv.is_finite()) {
                return Err(MeshError::NotFinite { what: one, index });
            }
        }
        if let Some(tangents) = &self.tangents {
            if tangents.len() != self.positions.len() {
                return Err(MeshError::LengthMismatch {
                    what: "tangents",
                    expected: self.positions.len(),
                    found: tangents.len(),
                });
            }
            for (index, t) in tangents.iter().enumerate() {
                if !t.is_finite() {
                    return Err(MeshError::NotFinite {
                        what: "tangent",
                        index,
                    });
                }
                let length = t.truncate().length();
                if (length - 1.0).abs() > UNIT_NORMAL_TOLERANCE {
                    return Err(MeshError::TangentInvalid {
                        index,
                        why: format!("has length {length}, not 1"),
                    });
                }
                if t.w != 1.0 && t.w != -1.0 {
                    return Err(MeshError::TangentInvalid {
                        index,
                        why: format!("has handedness (w) {}, not 1 or -1", t.w),
                    });
                }
            }
        }
        Ok(())
    }

    fn check_indices(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        for (triangle, t) in self.triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    vertex_count: n,
                });
            }
        }
        Ok(())
    }

    fn check_finite_positions(&self) -> Result<(), MeshError> {
        match self.positions.iter().position(|p| !p.is_finite()) {
            Some(index) => Err(MeshError::NotFinite {
                what: "position",
                index,
            }),
            None => Ok(()),
        }
    }

    /// Removes triangles with a repeated index or exactly zero area (coincident or collinear
    /// corners), adding their number to `degenerate_dropped`.
    fn drop_degenerate(&mut self) {
        let positions = &self.positions;
        let before = self.triangles.len();
        self.triangles.retain(|&[a, b, c]| {
            if a == b || b == c || a == c {
                return false;
            }
            let (pa, pb, pc) = (
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            );
            (pb - pa).cross(pc - pa) != Vec3::ZERO
        });
        self.degenerate_dropped += before - self.triangles.len();
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The bytes its vertex and index arrays hold (what the memory budget counts for it).
    pub fn heap_bytes(&self) -> u64 {
        let uvs = self.uvs.as_ref().map_or(0, Vec::len) + self.uvs1.as_ref().map_or(0, Vec::len);
        let tangents = self.tangents.as_ref().map_or(0, Vec::len);
        (self.positions.len() * 2 * std::mem::size_of::<Vec3>()
            + uvs * std::mem::size_of::<Vec2>()
            + tangents * std::mem::size_of::<Vec4>()
            + self.triangles.len() * std::mem::size_of::<[u32; 3]>()) as u64
    }

    /// The bounding box of the positions.
    pub fn bounds(&self) -> Aabb {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for &p in &self.positions {
            min = min.min(p);
            max = max.max(p);
        }
        Aabb { min, max }
    }

    /// The three corner positions of triangle `t`.
    pub fn triangle_positions(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.positions[i as usize])
    }

    /// Signed volume enclosed, by the divergence theorem: the sum over triangles of
    /// `a · (b × c) / 6`. Positive for a closed mesh wound counter-clockwise seen from
    /// outside (for an open mesh it is the volume of the cone of each triangle to the origin).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Total surface area.
    pub fn surface_area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize].as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Number of edges used by only one triangle, with vertices identified by index.
    /// Zero for a closed mesh (meshes with duplicated seam vertices, like the UV sphere's seam,
    /// count their seams here: weld by position first to test watertightness).
    pub fn boundary_edge_count(&self) -> usize {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for &[a, b, c] in &self.triangles {
            for (u, v) in [(a, b), (b, c), (c, a)] {
                *edges.entry((u.min(v), u.max(v))).or_insert(0) += 1;
            }
        }
        edges.values().filter(|&&n| n == 1).count()
    }

    /// Applies a transform to the positions, the normals (by the inverse transpose) and the
    /// tangents (by the transform, as directions in the surface), in place. A transform with
    /// negative determinant reverses the triangles' winding so they stay counter-clockwise
    /// from outside, and flips the tangents' handedness so that the bitangent
    /// `w · (n × t)` is still the transformed one.
    pub fn transform(&mut self, m: Mat4) {
        let linear = glam::Mat3::from_mat4(m);
        let normal_matrix = linear.inverse().transpose();
        for p in &mut self.positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut self.normals {
            *n = (normal_matrix * *n).normalize_or(Vec3::Y);
        }
        let flip = if m.determinant() < 0.0 { -1.0 } else { 1.0 };
        for t in self.tangents.iter_mut().flatten() {
            *t = (linear * t.truncate())
                .normalize_or(Vec3::X)
                .extend(t.w * flip);
        }
        if m.determinant() < 0.0 {
            for t in &mut self.triangles {
                t.swap(1, 2);
            }
        }
    }

    /// Replaces the normals by flat (faceted) ones: every triangle gets its own three
    /// vertices with the face normal.
    pub fn flatten(&mut self) {
        let mut positions = Vec::with_capacity(self.triangles.len() * 3);
        let mut normals = Vec::with_capacity(self.triangles.len() * 3);
        let corners = self.triangles.len() * 3;
        let mut uvs = self.uvs.as_ref().map(|_| Vec::with_capacity(corners));
        let mut uvs1 = self.uvs1.as_ref().map(|_| Vec::with_capacity(corners));
        let mut tangents = self.tangents.as_ref().map(|_| Vec::with_capacity(corners));
        let mut triangles = Vec::with_capacity(self.triangles.len());
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a).normalize_or(Vec3::Y);
            let base = positions.len() as u32;
            for &i in t {
                positions.push(self.positions[i as usize]);
                normals.push(n);
                if let (Some(out), Some(src)) = (uvs.as_mut(), self.uvs.as_ref()) {
                    out.push(src[i as usize]);
                }
                if let (Some(out), Some(src)) = (uvs1.as_mut(), self.uvs1.as_ref()) {
                    out.push(src[i as usize]);
                }
                if let (Some(out), Some(src)) = (tangents.as_mut(), self.tangents.as_ref()) {
                    // Kept, re-orthogonalized against the face normal (Gram–Schmidt).
                    let t: Vec4 = src[i as usize];
                    let v = t.truncate();
                    let o = (v - n * n.dot(v)).normalize_or(v);
                    out.push(o.extend(t.w));
                }
            }
            triangles.push([base, base + 1, base + 2]);
        }
        self.positions = positions;
        self.normals = normals;
        self.uvs = uvs;
        self.uvs1 = uvs1;
        self.tangents = tangents;
        self.triangles = triangles;
    }
}
