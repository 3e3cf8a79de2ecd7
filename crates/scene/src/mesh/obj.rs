//! Wavefront OBJ meshes, read with `tobj`.
//!
//! Faces are triangulated (fans), points and lines ignored, and all objects and groups of the
//! file merged into one mesh. Vertices are unified per distinct (position, uv, normal) corner,
//! numbered in the order faces first use them. Normals come from the file when it has them
//! ([`Normals::Auto`]) and are computed smooth otherwise ([`super::normals::smooth`]).
//! Material libraries (`mtllib`) are not read: the scene file gives the material.
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

use std::io::Cursor;
use std::path::Path;

use glam::{Vec2, Vec3};

use super::Mesh;
use crate::error::MeshError;

/// Where a loaded mesh's normals come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Normals {
    /// The file's normals when it has them (normalized), smooth ones otherwise.
    #[default]
    Auto,
    /// Always compute smooth normals, ignoring the file's.
    Smooth,
    /// Flat (faceted): each triangle its own vertices with the face normal.
    Flat,
}

/// Reads an OBJ file.
pub fn load(path: &Path, normals: Normals) -> Result<Mesh, MeshError> {
    let bytes =
        super::read_file(path, super::MAX_MESH_FILE_BYTES).map_err(|source| MeshError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let text = String::from_utf8_lossy(&bytes);
    parse_str(&text, normals)
}

/// Checks every face corner's `v/vt/vn` indices against what the file declares, before
/// `tobj` sees them: it multiplies an index by 3 unchecked, so a huge one wraps around to a
/// small one and the face silently reads some other normal. OBJ indices start at 1; a
/// negative one counts back from the last element declared so far.
fn check_face_indices(text: &str) -> Result<(), MeshError> {
    const KINDS: [&str; 3] = ["position", "texture coordinate", "normal"];
    // Positive indices may name elements declared later in the file, as tobj allows.
    let mut total = [0u64; 3];
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => total[0] += 1,
            Some("vt") => total[1] += 1,
            Some("vn") => total[2] += 1,
            _ => {}
        }
    }
    let mut so_far = [0u64; 3];
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => so_far[0] += 1,
            Some("vt") => so_far[1] += 1,
            Some("vn") => so_far[2] += 1,
            Some("f") => {
                for corner in words {
                    let kinds = total.iter().zip(&so_far).zip(KINDS);
                    for (part, ((&total, &so_far), kind)) in corner.split('/').zip(kinds) {
                        if part.is_empty() {
                            continue;
                        }
                        // What is not a number at all is tobj's to report.
                        let Ok(i) = part.parse::<i64>() else { continue };
                        let ok = match i {
                            0 => false,
                            1.. => i.unsigned_abs() <= total,
                            _ => i.unsigned_abs() <= so_far,
                        };
                        if !ok {
                            let have = if i < 0 {
                                format!("{so_far} are declared before it")
                            } else {
                                format!("the file declares {total}")
                            };
                            return Err(MeshError::Obj {
                                message: format!(
                                    "line {}: face corner `{corner}` refers to {} {i}, but \
                                     {have}; OBJ indices count from 1, negative ones back \
                                     from the last one declared",
                                    n + 1,
                                    kind,
                                ),
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Parses OBJ text.
pub fn parse_str(text: &str, normals: Normals) -> Result<Mesh, MeshError> {
    check_face_indices(text)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) =
        tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .map_err(|e| MeshError::Obj {
            message: e.to_string(),
        })?;

    let mut positions: Vec<Vec3> = Vec::new();
    let mut file_normals: Vec<Vec3> = Vec::new();
    let mut uvs: Vec<Vec2> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut all_have_normals = true;
    let mut all_have_uvs = true;
    for model in &models {
        let m = &model.mesh;
        let base = positions.len();
        let count = m.positions.len() / 3;
        if base + count > u32::MAX as usize {
            return Err(MeshError::TooManyVertices {
                count: base + count,
            });
        }
        positions.extend(
            m.positions
                .as_chunks::<3>()
                .0
                .iter()
                .map(|&p| Vec3::from(p)),
        );
        if m.normals.len() == 3 * count {
            file_normals.extend(m.normals.as_chunks::<3>().0.iter().map(|&n| Vec3::from(n)));
        } else {
            all_have_normals = false;
        }
        if m.texcoords.len() == 2 * count {
            uvs.extend(
                m.texcoords
                    .as_chunks::<2>()
                    .0
                    .iter()
                    .map(|&t| Vec2::from(t)),
            );
        } else {
            all_have_uvs = false;
        }
        for t in m.indices.as_chunks::<3>().0 {
            triangles.push(t.map(|i| (base as u32).saturating_add(i)));
        }
    }
    if triangles.is_empty() {
        return Err(MeshError::Empty);
    }
    let uvs = (all_have_uvs && !uvs.is_empty()).then_some(uvs);

    let use_file_normals = normals == Normals::Auto
        && all_have_normals
        && !file_normals.is_empty()
        && file_normals
            .iter()
            .all(|n| n.is_finite() && n.length() > 0.0);
    let mut mesh = if use_file_normals {
        let n = file_normals.into_iter().map(Vec3::normalize).collect();
        Mesh::new(positions, n, uvs, triangles)?
    } else {
        Mesh::with_smooth_normals(positions, uvs, triangles)?
    };
    if normals == Normals::Flat {
        mesh.flatten();
    }
    Ok(mesh)
}
