//! The on-disk cache of an environment's image-based lighting (`[environment] ibl`): the
//! filtering takes seconds, so it is done once per source content and parameters, and a
//! second render reads the result back.
//!
//! The key is a 128-bit FNV-1a hash (two 64-bit FNV-1a passes with different offset bases,
//! Fowler–Noll–Vo) of the source's content — the map file's bytes (every face file of a
//! folder, by name), a built-in image's bytes, a procedural environment's name or a colour's
//! bits — and of the parameters and the format version. Not cryptographic: the cache file
//! also stores the full key string and is used only when it matches. Files are written
//! atomically; a damaged or foreign file is recomputed and replaced.
//!
//! The folder: `$SPECULUM_CACHE_DIR`, else `$XDG_CACHE_HOME/speculum`, else
//! `~/.cache/speculum`.

use std::path::{Path, PathBuf};

use crate::environment::{EnvironmentSource, IblSpec, Procedural};

/// Where IBL results are cached, if anywhere.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IblCache {
    dir: Option<PathBuf>,
}

impl IblCache {
    /// No cache: every request filters (`--no-cache`).
    pub fn disabled() -> Self {
        Self { dir: None }
    }

    /// A cache in `dir` (created when first written).
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: Some(dir.into()),
        }
    }

    /// The default folder (see the module documentation); disabled when no variable names
    /// one.
    pub fn from_env() -> Self {
        let var = |k: &str| {
            std::env::var_os(k)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
        };
        let dir = var("SPECULUM_CACHE_DIR")
            .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("speculum")))
            .or_else(|| var("HOME").map(|d| d.join(".cache").join("speculum")));
        Self { dir }
    }

    /// The folder, when caching.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The cache file for `key`.
    pub fn file_for(&self, key: &str) -> Option<PathBuf> {
        self.dir
            .as_ref()
            .map(|d| d.join(format!("ibl-{}.bin", hex128(key.as_bytes()))))
    }
}

/// FNV-1a over `bytes` from offset basis `basis` (prime 2^40 + 2^8 + 0xb3).
fn fnv1a(bytes: &[u8], basis: u64) -> u64 {
    let mut h = basis;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// The two FNV-1a passes as 32 hex digits.
fn hex128(bytes: &[u8]) -> String {
    // The standard offset basis, and the hash of a fixed string as the second.
    let a = fnv1a(bytes, 0xcbf2_9ce4_8422_2325);
    let b = fnv1a(bytes, fnv1a(b"speculum ibl cache", 0xcbf2_9ce4_8422_2325));
    format!("{a:016x}{b:016x}")
}

/// The content hash of an environment's source (reads the files it names).
pub fn content_hash(source: &EnvironmentSource) -> std::io::Result<String> {
    let bytes: Vec<u8> = match source {
        EnvironmentSource::File { path, .. } if path.is_dir() => {
            let mut names: Vec<PathBuf> = std::fs::read_dir(path)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file())
                .collect();
            names.sort();
            let mut all = Vec::new();
            for p in names {
                all.extend_from_slice(p.file_name().unwrap_or_default().as_encoded_bytes());
                all.push(0);
                let data = std::fs::read(&p)?;
                all.extend_from_slice(&(data.len() as u64).to_le_bytes());
                all.extend_from_slice(&data);
            }
            all
        }
        EnvironmentSource::File { path, .. } => std::fs::read(path)?,
        EnvironmentSource::Builtin(b) => b.bytes.to_vec(),
        EnvironmentSource::Procedural(p) => format!(
            "procedural {}",
            match p {
                Procedural::Sky => "sky",
                Procedural::BenchChecker => "bench-checker",
                Procedural::Directions => "directions",
            }
        )
        .into_bytes(),
        EnvironmentSource::Color(c) => {
            let mut v = b"color ".to_vec();
            for x in c.to_array() {
                v.extend_from_slice(&x.to_bits().to_le_bytes());
            }
            v
        }
    };
    Ok(format!("{}-{}", hex128(&bytes), bytes.len()))
}

/// The full key of an IBL result: the content hash, every parameter and the version.
pub fn cache_key(content: &str, spec: &IblSpec) -> String {
    let o = spec.options();
    format!(
        "speculum-ibl v1; content {content}; size {}; levels {}; samples {}; strategy {:?}; \
         lod bias {}; irradiance {}; dfg {} x {} samples",
        o.specular.size,
        o.specular.levels,
        o.specular.samples,
        o.specular.strategy,
        o.specular.lod_bias,
        o.irradiance_size,
        o.dfg_size,
        o.dfg_samples
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_vectors() {
        // FNV-1a 64 test vectors (Fowler–Noll–Vo reference: "" and "a").
        assert_eq!(fnv1a(b"", 0xcbf2_9ce4_8422_2325), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a", 0xcbf2_9ce4_8422_2325), 0xaf63_dc4c_8601_ec8c);
        assert_ne!(hex128(b"a"), hex128(b"b"));
    }
}
