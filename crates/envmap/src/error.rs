//! The crate's error type: every variant names the file (or argument) it is about, so a
//! command-line user can tell at once which input is wrong and why.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = EnvMapError> = std::result::Result<T, E>;

/// Everything that can go wrong reading, writing or converting an environment map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvMapError {
    /// The operating system refused a read, write, rename or directory listing.
    #[error("{path}: cannot access")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said (the error's `source`, so `{:#}` / anyhow print
        /// "path: cannot access: No such file or directory").
        source: std::io::Error,
    },
    /// The file exists but could not be decoded (truncated, corrupt, not an image).
    #[error("{path}: cannot decode: {message}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's complaint.
        message: String,
    },
    /// The image could not be encoded into the requested format.
    #[error("{path}: cannot encode: {message}")]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// The encoder's complaint.
        message: String,
    },
    /// An OpenEXR file uses a compression method the decoder lacks.
    #[error(
        "{path}: unsupported OpenEXR compression {codec} (the exr decoder lacks this codec; re-save the file with ZIP or PIZ compression)"
    )]
    UnsupportedCompression {
        /// The file.
        path: PathBuf,
        /// The codec's name as OpenEXR spells it (e.g. `DWAB`, `HTJ2K256`).
        codec: String,
    },
    /// The file extension names no format this crate reads or writes.
    #[error("{path}: unsupported file format {extension:?} (use .png, .jpg/.jpeg, .hdr or .exr)")]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
        /// Its extension (empty when it has none).
        extension: String,
    },
    /// A cube face is not square.
    #[error("{path}: cube face is {width}x{height}, but faces must be square")]
    NonSquareFace {
        /// The face file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// The six faces do not all have the same size.
    #[error("{path}: cube face is {width}x{height}, but the other faces are {expected}x{expected}")]
    MismatchedFaces {
        /// The odd face.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The edge of the first face.
        expected: u32,
    },
    /// A folder of faces lacks one of the six.
    #[error("{path}: no {face} face (looked for {tried})")]
    MissingFace {
        /// The folder.
        path: PathBuf,
        /// The face, e.g. `+X`.
        face: &'static str,
        /// The file names looked for.
        tried: String,
    },
    /// The image's size does not fit the layout it was asked (or detected) to be.
    #[error("{path}: a {layout} image must be {expected}, but this one is {width}x{height}")]
    BadAspect {
        /// The file.
        path: PathBuf,
        /// The layout's name.
        layout: &'static str,
        /// The aspect the layout needs, in words.
        expected: &'static str,
        /// The image's width.
        width: u32,
        /// The image's height.
        height: u32,
    },
    /// The layout could not be inferred from the image's aspect ratio.
    #[error(
        "{path}: cannot tell the layout of a {width}x{height} image from its aspect ratio; name it with `--from` on the command line ({known}) or `layout` in a scene file"
    )]
    UnknownAspect {
        /// The file.
        path: PathBuf,
        /// The image's width.
        width: u32,
        /// The image's height.
        height: u32,
        /// The layouts there are.
        known: String,
    },
    /// A layout name that is not one of ours.
    #[error("unknown layout {name:?} (known layouts: {known})")]
    UnknownLayout {
        /// The name given.
        name: String,
        /// The layouts there are.
        known: String,
    },
    /// An argument outside its domain (a zero size, a zero view direction, ...).
    #[error("{0}")]
    InvalidArgument(String),
    /// Decoding or making a map would take more memory than the job's limit
    /// ([`budget::limit`]); the error says how much, the limit, and what to do.
    #[error("{0}")]
    Memory(#[from] budget::OverBudget),
}

impl EnvMapError {
    /// An [`EnvMapError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// An [`EnvMapError::Decode`] for `path`.
    pub fn decode(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Self::Decode {
            path: path.into(),
            message: message.to_string(),
        }
    }

    /// An [`EnvMapError::Encode`] for `path`.
    pub fn encode(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Self::Encode {
            path: path.into(),
            message: message.to_string(),
        }
    }
}
