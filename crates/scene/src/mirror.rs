//! Planar mirrors: convex, planar polygons that reflect the scene, rendered by the stencil
//! or reflect-first algorithms of the lecture (not env-mapped).

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::mesh::Mesh;

/// How far from planar a mirror polygon may be, relative to its diameter (the largest
/// distance between two of its vertices): 1e-4, a tenth of a millimetre on a metre.
pub const PLANARITY_TOLERANCE: f32 = 1e-4;

/// How a planar mirror's tint colours what it reflects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TintMode {
    /// `shown = tint ⊙ reflection`: the tint is the mirror's reflectance per channel, as a
    /// tinted mirror (silvered glass, a metal) reflects light; black stays black.
    #[default]
    Multiply,
    /// The lecture's and the benchmark's blend, `shown = a·tint + (1 − a)·reflection` with
    /// `a = tint_alpha` (`glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA)`): a tinted pane laid
    /// over the reflection, which lifts every black to `a·tint`.
    Blend,
}

impl vocab::Vocabulary for TintMode {
    const CONCEPT: &'static str = "mirror tint";
    const ALL: &'static [Self] = &[TintMode::Multiply, TintMode::Blend];

    fn name(self) -> &'static str {
        match self {
            TintMode::Multiply => "multiply",
            TintMode::Blend => "blend",
        }
    }

    fn description(self) -> &'static str {
        match self {
            TintMode::Multiply => "shown = tint × reflection, the tint a reflectance (default)",
            TintMode::Blend => {
                "shown = a·tint + (1 − a)·reflection, a = tint_alpha (the lecture's blend)"
            }
        }
    }
}
vocab::display_and_from_str!(TintMode);

/// The benchmark's mirror tint (`docs/bench-scenes.md`).
pub const DEFAULT_TINT: Vec3 = Vec3::new(0.75, 0.80, 0.85);
/// The benchmark's tint opacity: `out = 0.2 tint + 0.8 reflection`.
pub const DEFAULT_TINT_ALPHA: f32 = 0.2;
/// The benchmark's colour of a mirror at the recursion cut.
pub const DEFAULT_OPAQUE_COLOR: Vec3 = Vec3::new(0.25, 0.27, 0.30);

/// A planar mirror.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// Its name (for summaries and per-pass dumps).
    pub name: String,
    /// The vertices of a convex planar polygon, counter-clockwise seen from the reflecting side.
    pub polygon: Vec<Vec3>,
    /// Unit normal on the reflecting side (from the winding).
    pub normal: Vec3,
    /// A point of the plane: the quad's centre, or the mean of the vertices.
    pub center: Vec3,
    /// The tint (0.75, 0.80, 0.85): the reflectance, or the colour blended over the
    /// reflection, as `tint_mode` says.
    pub tint: Vec3,
    /// How the tint applies (multiply).
    pub tint_mode: TintMode,
    /// Tint opacity `a` of [`TintMode::Blend`]: `out = a tint + (1 − a) reflection` (0.2;
    /// the blend `SRC_ALPHA, ONE_MINUS_SRC_ALPHA` of `docs/bench-scenes.md`).
    pub tint_alpha: f32,
    /// The mirror's colour where the recursion stops (depth reached): (0.25, 0.27, 0.30).
    pub opaque_color: Vec3,
}

/// Why a polygon cannot be a mirror.
#[derive(Clone, Debug, PartialEq)]
pub enum PolygonError {
    /// Fewer than 3 vertices (the count).
    TooFewVertices(usize),
    /// A vertex that is NaN or infinite (its index).
    NotFinite(usize),
    /// Zero area, or two consecutive vertices at the same place.
    Degenerate,
    /// A vertex off the plane.
    NotPlanar {
        /// Its index.
        vertex: usize,
        /// Its distance from the plane.
        distance: f32,
        /// The allowed distance.
        tolerance: f32,
    },
    /// Turns the wrong way at a vertex, or winds more than once.
    NotConvex {
        /// The vertex index.
        vertex: usize,
    },
}

impl Mirror {
    /// A mirror from a polygon, checked: at least 3 finite vertices, nonzero area, planar
    /// within [`PLANARITY_TOLERANCE`] of its diameter, convex and winding once. The normal is
    /// Newell's (M. Newell; see Sutherland, Sproull and Schumacker, "A characterization of ten
    /// hidden-surface algorithms", 1974), which points to the side the polygon is
    /// counter-clockwise from. Tint and colours take the benchmark's defaults.
    pub fn from_polygon(
        name: impl Into<String>,
        polygon: Vec<Vec3>,
    ) -> Result<Mirror, PolygonError> {
        let normal = check_polygon(&polygon)?;
        let center = polygon.iter().copied().sum::<Vec3>() / polygon.len() as f32;
        Ok(Mirror {
            name: name.into(),
            polygon,
            normal,
            center,
            tint: DEFAULT_TINT,
            tint_mode: TintMode::default(),
            tint_alpha: DEFAULT_TINT_ALPHA,
            opaque_color: DEFAULT_OPAQUE_COLOR,
        })
    }

    /// `Quad(c, u, v)` of `docs/bench-scenes.md`: vertices `c−u−v, c+u−v, c+u+v, c−u+v`, normal
    /// exactly `normalize(u × v)` (the reflecting side), centre `c`.
    pub fn quad(
        name: impl Into<String>,
        c: Vec3,
        u: Vec3,
        v: Vec3,
    ) -> Result<Mirror, PolygonError> {
        let polygon = vec![c - u - v, c + u - v, c + u + v, c - u + v];
        let mut m = Mirror::from_polygon(name, polygon)?;
        m.normal = u.cross(v).normalize();
        m.center = c;
        Ok(m)
    }

    /// The plane `(n, −n·p)`: `plane · (x, 1) > 0` on the reflecting side.
    pub fn plane(&self) -> Vec4 {
        self.normal.extend(-self.normal.dot(self.center))
    }

    /// The reflection about the mirror's plane, `M = [I − 2nnᵀ | 2(p·n)n]`, equal to the
    /// lecture's `T(p) R(n) S(1,1,−1) R(n)⁻¹ T(−p)` (docs/conventions.md). `det M = −1`.
    pub fn reflection_matrix(&self) -> Mat4 {
        let n = self.normal;
        let d = 2.0 * self.center.dot(n);
        Mat4::from_cols(
            (Vec3::X - 2.0 * n.x * n).extend(0.0),
            (Vec3::Y - 2.0 * n.y * n).extend(0.0),
            (Vec3::Z - 2.0 * n.z * n).extend(0.0),
            (d * n).extend(1.0),
        )
    }

    /// What the mirror shows of a reflection: `tint ⊙ reflection`, or with
    /// [`TintMode::Blend`] `tint_alpha tint + (1 − tint_alpha) reflection`.
    pub fn shown(&self, reflection: Vec3) -> Vec3 {
        self.tint_weight() * reflection + self.tint_offset()
    }

    /// The factor on the reflection in [`Mirror::shown`], per channel: `tint`, or
    /// `1 − tint_alpha`.
    pub fn tint_weight(&self) -> Vec3 {
        match self.tint_mode {
            TintMode::Multiply => self.tint,
            TintMode::Blend => Vec3::splat(1.0 - self.tint_alpha),
        }
    }

    /// The colour [`Mirror::shown`] adds to the weighted reflection: 0, or
    /// `tint_alpha tint`.
    pub fn tint_offset(&self) -> Vec3 {
        match self.tint_mode {
            TintMode::Multiply => Vec3::ZERO,
            TintMode::Blend => self.tint_alpha * self.tint,
        }
    }

    /// The polygon as a mesh: a fan (0, i, i+1), counter-clockwise seen from the reflecting
    /// side, every normal the mirror's (for a quad, the triangles (0,1,2), (0,2,3) of
    /// `docs/bench-scenes.md`).
    pub fn to_mesh(&self) -> Mesh {
        let n = self.polygon.len() as u32;
        Mesh {
            positions: self.polygon.clone(),
            normals: vec![self.normal; self.polygon.len()],
            uvs: None,
            triangles: (1..n.saturating_sub(1)).map(|i| [0, i, i + 1]).collect(),
            uvs1: None,
            tangents: None,
            degenerate_dropped: 0,
        }
    }

    /// The polygon's area.
    pub fn area(&self) -> f32 {
        0.5 * newell(&self.polygon).length()
    }
}

/// Newell's normal: twice the area vector of the polygon.
fn newell(p: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        n += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

/// Checks a mirror polygon; returns its unit normal.
fn check_polygon(p: &[Vec3]) -> Result<Vec3, PolygonError> {
    if p.len() < 3 {
        return Err(PolygonError::TooFewVertices(p.len()));
    }
    if let Some(i) = p.iter().position(|v| !v.is_finite()) {
        return Err(PolygonError::NotFinite(i));
    }
    let mut diameter = 0.0f32;
    for a in p {
        for b in p {
            diameter = diameter.max(a.distance(*b));
        }
    }
    let min_edge = (0..p.len())
        .map(|i| p[i].distance(p[(i + 1) % p.len()]))
        .fold(f32::INFINITY, f32::min);
    let area2 = newell(p);
    if diameter == 0.0
        || min_edge <= 1e-6 * diameter
        || area2.length() <= 1e-6 * diameter * diameter
    {
        return Err(PolygonError::Degenerate);
    }
    let n = area2.normalize();
    let center = p.iter().copied().sum::<Vec3>() / p.len() as f32;
    let tolerance = PLANARITY_TOLERANCE * diameter;
    let (vertex, distance) = p
        .iter()
        .enumerate()
        .map(|(i, v)| (i, n.dot(*v - center).abs()))
        .fold((0, 0.0f32), |best, x| if x.1 > best.1 { x } else { best });
    if distance > tolerance {
        return Err(PolygonError::NotPlanar {
            vertex,
            distance,
            tolerance,
        });
    }
    // Convexity in the plane: every turn left (counter-clockwise about n) or straight, and the
    // turns add up to one full turn (a pentagram turns left everywhere but winds twice).
    let e1 = (p[1] - p[0]).normalize();
    let e2 = n.cross(e1);
    let flat: Vec<Vec2> = p
        .iter()
        .map(|v| Vec2::new((*v - center).dot(e1), (*v - center).dot(e2)))
        .collect();
    let count = flat.len();
    let mut turning = 0.0f64;
    for i in 0..count {
        let a = flat[(i + count - 1) % count];
        let b = flat[i];
        let c = flat[(i + 1) % count];
        let (d1, d2) = (b - a, c - b);
        let cross = d1.perp_dot(d2);
        if cross < -1e-6 * d1.length() * d2.length() {
            return Err(PolygonError::NotConvex { vertex: i });
        }
        turning += (cross as f64).atan2(d1.dot(d2) as f64);
    }
    if (turning - std::f64::consts::TAU).abs() > 1e-3 {
        return Err(PolygonError::NotConvex { vertex: 0 });
    }
    Ok(n)
}
