//! Smooth vertex normals for meshes that come without them.
//!
//! Each vertex gets the angle-weighted mean of the normals of the triangles around it
//! (G. Thürmer and C. A. Wüthrich, "Computing vertex normals from polygonal facets", Journal of
//! Graphics Tools 3(1), 1998): weighting by the corner angle makes the result independent of
//! how a surface happens to be split into triangles. Vertices at the same position are welded
//! for the average, so a mesh whose patches were tessellated separately (the Utah teapot: 263
//! duplicated seam vertices) is smooth across its seams, while keeping its vertex count.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

/// Vertices closer than this fraction of the bounding-box diagonal count as one position.
pub const WELD_TOLERANCE: f64 = 1e-6;

/// Angle-weighted smooth normals, one per position, welded across coincident positions.
/// Vertices that no triangle uses (or whose triangles cancel out) get +y, so every normal
/// has unit length.
pub fn smooth(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let group = weld(positions);
    let mut sum = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let p = t.map(|i| positions[i as usize].as_dvec3());
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        let Some(face) = face.try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let e1 = p[(k + 1) % 3] - p[k];
            let e2 = p[(k + 2) % 3] - p[k];
            let angle = e1.angle_between(e2);
            if angle.is_finite() {
                sum[group[t[k] as usize]] += angle * face;
            }
        }
    }
    group
        .iter()
        .map(|&g| sum[g].try_normalize().map_or(Vec3::Y, |n| n.as_vec3()))
        .collect()
}

/// For each vertex, the index of the first vertex at (nearly) the same position: vertices
/// within [`WELD_TOLERANCE`] of the bounding-box diagonal of each other. A uniform grid of
/// that cell size finds the candidates; the 27 neighbouring cells catch pairs that straddle a
/// cell boundary.
pub fn weld(positions: &[Vec3]) -> Vec<usize> {
    let mut min = DVec3::splat(f64::INFINITY);
    let mut max = DVec3::splat(f64::NEG_INFINITY);
    for p in positions {
        min = min.min(p.as_dvec3());
        max = max.max(p.as_dvec3());
    }
    let diagonal = (max - min).length();
    let eps = WELD_TOLERANCE * diagonal;
    if !(eps > 0.0 && eps.is_finite()) {
        // One point, or non-finite input (rejected elsewhere): weld exact duplicates only.
        let mut seen: HashMap<[u32; 3], usize> = HashMap::new();
        return positions
            .iter()
            .enumerate()
            .map(|(i, p)| *seen.entry(p.to_array().map(f32::to_bits)).or_insert(i))
            .collect();
    }
    let cell_of = |p: DVec3| -> [i64; 3] { ((p - min) / eps).floor().to_array().map(|c| c as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut group = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let p = p.as_dvec3();
        let c = cell_of(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(reps) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        && let Some(&r) = reps
                            .iter()
                            .find(|&&r| positions[r].as_dvec3().distance(p) <= eps)
                    {
                        found = Some(r);
                        break 'search;
                    }
                }
            }
        }
        match found {
            Some(r) => group.push(r),
            None => {
                grid.entry(c).or_default().push(i);
                group.push(i);
            }
        }
    }
    group
}
