//! Errors: every scene-file error names the file, the line and column, and the key.
//!
//! A [`SceneError`] is a [`Location`] (file, 1-based line and column, the offending source line)
//! and an [`ErrorKind`] saying what is wrong, so tests and tools can match the kind while users
//! read one line such as
//! `scenes/foo.toml:12:7: unknown key `colour` in [[object]] #2 (expected one of: name, mesh, ...)`.
//! Mesh readers report a [`MeshError`], which the scene loader wraps with the location of the
//! `mesh` key that asked for the file.

use std::fmt;
use std::path::PathBuf;

/// The most characters of a name, key or value that a message shows.
pub const MAX_SHOWN_CHARS: usize = 80;

/// `text` as a message shows it: control characters (escape sequences, bells, line breaks)
/// written as escapes (`\u{1b}`), and cut after [`MAX_SHOWN_CHARS`] characters with the
/// length of the rest, so that a name from a file can neither drive the terminal nor flood
/// it.
pub fn printable(text: &str) -> String {
    let mut s = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == MAX_SHOWN_CHARS {
            let rest = text.len() - text.char_indices().nth(i).map_or(text.len(), |(b, _)| b);
            s.push_str(&format!("… ({rest} more bytes)"));
            break;
        }
        if c.is_control() {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    s
}

/// Where in a scene file an error is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The scene file as given by the caller (or `<default scene>` / `<string>`).
    pub file: String,
    /// 1-based line, when the error has a place in the text.
    pub line: Option<usize>,
    /// 1-based column in characters, when the error has a place in the text.
    pub column: Option<usize>,
    /// The source line the error points into (without its line break), for an excerpt.
    pub source_line: Option<String>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(line), Some(col)) => write!(f, "{}:{line}:{col}", self.file),
            (Some(line), None) => write!(f, "{}:{line}", self.file),
            _ => write!(f, "{}", self.file),
        }
    }
}

/// Where a scene file names a file that is read later (an environment map is decoded when a
/// renderer is made, not when the scene is loaded): the key's location, its name and its
/// table, so that an error reading the file points at the line that names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileOrigin {
    /// The value of the key in the scene file.
    pub location: Location,
    /// The key (`file`).
    pub key: String,
    /// Its table (`[environment]`, `` `environment` of [[object]] #2 ``).
    pub context: String,
}

impl FileOrigin {
    /// The scene error for an environment map at this key that failed to load.
    pub fn environment_error(&self, source: envmap::EnvMapError) -> SceneError {
        SceneError::new(
            self.location.clone(),
            ErrorKind::EnvironmentMap {
                key: self.key.clone(),
                context: self.context.clone(),
                source,
            },
        )
    }
}

/// An error loading or validating a scene: where it is ([`SceneError::location`]) and what it
/// is ([`SceneError::kind`]). Boxed, so `Result<_, SceneError>` stays one pointer wide.
#[derive(Debug, thiserror::Error)]
#[error("{}: {}", .0.location, .0.kind)]
pub struct SceneError(Box<Inner>);

#[derive(Debug)]
struct Inner {
    location: Location,
    kind: ErrorKind,
}

impl SceneError {
    /// An error at a location.
    pub fn new(location: Location, kind: ErrorKind) -> SceneError {
        SceneError(Box::new(Inner { location, kind }))
    }

    /// File, line and column.
    pub fn location(&self) -> &Location {
        &self.0.location
    }

    /// What is wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.0.kind
    }

    /// The file (as the caller named it).
    pub fn file(&self) -> &str {
        &self.0.location.file
    }

    /// The 1-based line of the error, if it has one.
    pub fn line(&self) -> Option<usize> {
        self.0.location.line
    }

    /// The 1-based column of the error, if it has one.
    pub fn column(&self) -> Option<usize> {
        self.0.location.column
    }

    /// The offending source line with a caret under the column, for terminals:
    ///
    /// ```text
    ///    12 | colour = [1, 0, 0]
    ///       | ^
    /// ```
    pub fn excerpt(&self) -> Option<String> {
        let text = self.0.location.source_line.as_ref()?;
        let line = self.0.location.line?;
        let col = self.0.location.column.unwrap_or(1);
        let gutter = line.to_string().len();
        // A long line (a generated polygon, say) is shown as a window around the column.
        const WIDTH: usize = 100;
        let chars: Vec<char> = text.chars().collect();
        let (text, col) = if chars.len() > WIDTH {
            let start = col
                .saturating_sub(1 + WIDTH / 4)
                .min(chars.len().saturating_sub(WIDTH));
            let end = (start + WIDTH).min(chars.len());
            let head = if start > 0 { "…" } else { "" };
            let tail = if end < chars.len() { "…" } else { "" };
            let window: String = chars[start..end].iter().collect();
            (
                format!("{head}{window}{tail}"),
                col - start + head.chars().count(),
            )
        } else {
            (text.clone(), col)
        };
        // Control characters are shown escaped, and the caret moves by what they became.
        let mut shown = String::new();
        let mut caret = col;
        for (i, c) in text.chars().enumerate() {
            if c.is_control() && c != '\t' {
                let escaped: String = c.escape_default().collect();
                if i + 1 < col {
                    caret += escaped.chars().count() - 1;
                }
                shown.push_str(&escaped);
            } else {
                shown.push(c);
            }
        }
        let (text, col) = (shown, caret);
        Some(format!(
            "{line} | {text}\n{:gutter$} | {:>col$}",
            "",
            "^",
            gutter = gutter,
            col = col
        ))
    }
}

/// What is wrong in a scene file. Messages name the key and the table it is in (`context`,
/// such as `[camera]`, `[[object]] #2` or `` `mesh` of [[object]] #2 ``).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The scene file could not be read.
    #[error("cannot read the scene file: {source}")]
    Read {
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML (the parser's message).
    #[error("TOML syntax error: {message}")]
    Syntax {
        /// The TOML parser's description.
        message: String,
    },
    /// A key the format does not know (often a typo).
    #[error("unknown key `{}` in {context}{suggestion} (expected one of: {expected})", printable(key),
        suggestion = suggestion.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default(),
        expected = expected.join(", "))]
    UnknownKey {
        /// The key as written.
        key: String,
        /// The table it is in.
        context: String,
        /// The keys allowed there.
        expected: Vec<String>,
        /// The closest allowed key, when one is close.
        suggestion: Option<String>,
    },
    /// A required key is absent.
    #[error("missing key `{key}` in {context}{hint}", hint = hint.as_ref().map(|h| format!(": {h}")).unwrap_or_default())]
    MissingKey {
        /// The key that must be given.
        key: String,
        /// The table it belongs in.
        context: String,
        /// What it is for, or the choices.
        hint: Option<String>,
    },
    /// A value of the wrong TOML type (a string where a number is needed, 2 numbers for 3, ...).
    #[error("key `{key}` in {context}: expected {expected}, found {found}")]
    WrongType {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// What the format wants.
        expected: String,
        /// What the file has.
        found: String,
    },
    /// NaN or infinity where a finite number is needed.
    #[error(
        "key `{key}` in {context}: {} is not a finite number",
        printable(value)
    )]
    NotFinite {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The value as written (`nan`, `inf`, ...).
        value: String,
    },
    /// A direction (normal, up, light direction, rotation axis) of length zero.
    #[error("key `{key}` in {context}: a direction of zero length cannot be normalized")]
    ZeroLength {
        /// The key.
        key: String,
        /// Its table.
        context: String,
    },
    /// A number outside its allowed range (negative fov, near <= 0, zero segments, ...).
    #[error(
        "key `{key}` in {context}: {} is out of range: {expected}",
        printable(value)
    )]
    OutOfRange {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The value found.
        value: String,
        /// The allowed range, in words.
        expected: String,
    },
    /// A name that is not one of the choices (primitive, material type, IOR name, layout, ...).
    #[error("key `{key}` in {context}: unknown {what} `{}`{suggestion} (expected one of: {expected})", printable(value),
        suggestion = suggestion.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default(),
        expected = expected.join(", "))]
    UnknownName {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// What kind of name (`primitive`, `material type`, ...).
        what: String,
        /// The name as written.
        value: String,
        /// The choices.
        expected: Vec<String>,
        /// The closest choice, when one is close.
        suggestion: Option<String>,
    },
    /// A key that the table's kind does not take (`rings` on a box, `ior` on a Phong
    /// material).
    #[error("key `{}` does not apply to {owner} in {context} (its keys: {allowed})", printable(key),
        allowed = allowed.join(", "))]
    KeyNotApplicable {
        /// The key.
        key: String,
        /// What it was given to (`primitive "box"`, `material type "phong"`).
        owner: String,
        /// Its table.
        context: String,
        /// The keys that do apply.
        allowed: Vec<String>,
    },
    /// Keys that exclude each other, or a choice with none given.
    #[error("{context}: {message}")]
    Conflict {
        /// Its table.
        context: String,
        /// What conflicts and how to resolve it.
        message: String,
    },
    /// A mesh file that does not exist (the path after resolving against the scene folder).
    #[error("key `{key}` in {context}: mesh file not found: {}", path.display())]
    MeshFileMissing {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The resolved path.
        path: PathBuf,
    },
    /// A path that names something other than the file the key wants: a folder, a device,
    /// a pipe (`what` says which, `wanted` what was wanted and how to give it).
    #[error("key `{key}` in {context}: {} is {what}, not {wanted}", path.display())]
    NotAFile {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The resolved path.
        path: PathBuf,
        /// What it is (`a folder`, `a character device`, ...).
        what: String,
        /// What the key wants, and what to write instead.
        wanted: String,
    },
    /// A mesh file whose extension names no mesh format (the format is told by it).
    #[error("key `{key}` in {context}: {} {}; name it .obj, .gltf or .glb for its format (OBJ, glTF or binary glTF)",
        path.display(),
        if extension.is_empty() { "has no extension".to_owned() } else { format!("has the extension `.{}`, which is no mesh format", printable(extension)) })]
    UnknownMeshFormat {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The resolved path.
        path: PathBuf,
        /// Its extension, empty when it has none.
        extension: String,
    },
    /// A mesh file that exists but could not be read, or a mesh that fails validation.
    #[error("key `{key}` in {context}: {source}")]
    Mesh {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// What the mesh reader found.
        #[source]
        source: MeshError,
    },
    /// An environment-map file that does not exist.
    #[error("key `{key}` in {context}: environment map not found: {}", path.display())]
    EnvironmentFileMissing {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// The resolved path.
        path: PathBuf,
    },
    /// An environment map the scene names (`[environment]` `file`, an object's sphere-map
    /// `file`) that exists but could not be loaded: the map file and the reason are in
    /// `source`.
    #[error("key `{key}` in {context}: {source}")]
    EnvironmentMap {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// What the envmap reader found (it names the map file).
        #[source]
        source: envmap::EnvMapError,
    },
    /// A mirror polygon with fewer than three vertices.
    #[error("{context}: a mirror polygon needs at least 3 vertices, found {count}")]
    MirrorTooFewVertices {
        /// Its table.
        context: String,
        /// Vertices given.
        count: usize,
    },
    /// A mirror polygon of (nearly) zero area, or with repeated vertices.
    #[error(
        "{context}: the mirror polygon has zero area (collinear or repeated vertices, or parallel u and v)"
    )]
    MirrorDegenerate {
        /// Its table.
        context: String,
    },
    /// A mirror polygon whose vertices do not lie in one plane.
    #[error(
        "{context}: the mirror polygon is not planar: vertex {vertex} is {distance:.3e} from the plane (tolerance {tolerance:.1e}, relative to its size)"
    )]
    MirrorNotPlanar {
        /// Its table.
        context: String,
        /// 0-based index of the vertex farthest from the best-fit plane.
        vertex: usize,
        /// Its distance from the plane.
        distance: f32,
        /// The allowed distance (relative to the polygon's size).
        tolerance: f32,
    },
    /// A mirror polygon that is not convex (or winds more than once).
    #[error(
        "{context}: the mirror polygon is not convex at vertex {vertex} (mirrors must be convex; split it into several [[mirror]])"
    )]
    MirrorNotConvex {
        /// Its table.
        context: String,
        /// 0-based index of the first vertex where it turns the wrong way.
        vertex: usize,
    },
    /// A mirror `normal` that disagrees with the polygon's winding.
    #[error("key `normal` in {context}: ({}, {}, {}) disagrees with the winding normal ({}, {}, {}); list the vertices counter-clockwise as seen from the reflecting side",
        given[0], given[1], given[2], winding[0], winding[1], winding[2])]
    MirrorNormalMismatch {
        /// Its table.
        context: String,
        /// The normal written in the file (normalized).
        given: [f32; 3],
        /// The normal implied by the vertex order.
        winding: [f32; 3],
    },
    /// A camera that cannot form a view (eye at the target, up along the view direction).
    #[error("{context}: {message}")]
    Camera {
        /// Its table.
        context: String,
        /// What is degenerate.
        message: String,
    },
    /// A value that is well-formed but unusable (a singular matrix, parallel quad edges).
    #[error("key `{key}` in {context}: {message}")]
    Invalid {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// What is wrong with it.
        message: String,
    },
    /// Settings that do not fit together (a material and an environment kind that do not mix).
    #[error("key `{key}` in {context}: {message}")]
    Incompatible {
        /// The key.
        key: String,
        /// Its table.
        context: String,
        /// Why, and what to write instead.
        message: String,
    },
}

/// An error reading or validating a mesh (OBJ, glTF or a built mesh).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The OBJ reader rejected the file.
    #[error("invalid OBJ: {message}")]
    Obj {
        /// What the reader said.
        message: String,
    },
    /// The glTF reader rejected the file, or a feature we do not read.
    #[error("invalid glTF: {message}")]
    Gltf {
        /// What went wrong.
        message: String,
    },
    /// No triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// A triangle that refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {index}, but there are {vertex_count} vertices")]
    IndexOutOfRange {
        /// 0-based triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A position, normal or texture coordinate that is NaN or infinite.
    #[error("{what} {index} is not finite")]
    NotFinite {
        /// `position`, `normal`, `uv`, `uv1` or `tangent`.
        what: &'static str,
        /// 0-based vertex index.
        index: usize,
    },
    /// A normal that is not of unit length.
    #[error("normal {index} has length {length}, not 1")]
    NormalNotUnit {
        /// 0-based vertex index.
        index: usize,
        /// Its length.
        length: f32,
    },
    /// Per-vertex arrays of different lengths.
    #[error("{what} has {found} entries for {expected} vertices")]
    LengthMismatch {
        /// `normals`, `uvs`, `uvs1` or `tangents`.
        what: &'static str,
        /// Number of positions.
        expected: usize,
        /// Entries found.
        found: usize,
    },
    /// A tangent that is not a unit vector with a handedness of ±1 (glTF's `TANGENT`).
    #[error("tangent {index} {why}")]
    TangentInvalid {
        /// 0-based vertex index.
        index: usize,
        /// What is wrong with it.
        why: String,
    },
    /// A uv set that something needs is missing.
    #[error("the mesh has no texture coordinates TEXCOORD_{set}, which {what} needs")]
    NoTexCoords {
        /// The set (0 or 1).
        set: u32,
        /// What needs it.
        what: &'static str,
    },
    /// More vertices than 32-bit indices address.
    #[error("{count} vertices is more than 32-bit indices address")]
    TooManyVertices {
        /// Vertices.
        count: usize,
    },
}
