//! The scene's environment loaded: its description ([`crate::EnvironmentSpec`]) turned into
//! something to sample — a decoded (and optionally baked) environment map or a procedural
//! sky, with its exposure and rotation applied — and sphere-map files loaded. It lives here,
//! below both the rasterizer and the ray tracer, so that the tracer's reference does not load
//! its world through the code it checks.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use envmap::ibl::Ibl;

use envmap::{CubeMap, EnvMapError, EnvMapImage, Environment, Equirect, Filter, Layout, SphereMap};
use glam::{Mat3, Vec3};

use crate::ibl_cache::{IblCache, cache_key, content_hash};
use crate::{
    BakeLayout, EnvironmentBake, EnvironmentSource, EnvironmentSpec, FileOrigin, IblSpec,
    Procedural, SceneError,
};

/// An environment that could not be loaded or built.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    /// A map file that a scene file names failed to load: the error is at the key that names
    /// it (file, line, key, and the map file and the reason).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Anything else: a map named by no scene file, a bake that cannot be made.
    #[error(transparent)]
    Map(#[from] EnvMapError),
}

impl EnvironmentError {
    /// The scene error, when the failure is at a key of a scene file (for its excerpt).
    pub fn scene_error(&self) -> Option<&SceneError> {
        match self {
            EnvironmentError::Scene(e) => Some(e),
            EnvironmentError::Map(_) => None,
        }
    }

    /// `e` at `origin` when the scene file names the map, else as it is.
    pub(crate) fn at(origin: Option<&FileOrigin>, e: EnvMapError) -> EnvironmentError {
        match origin {
            Some(o) => EnvironmentError::Scene(o.environment_error(e)),
            None => EnvironmentError::Map(e),
        }
    }
}

/// A sphere-map file (an object's own map) loaded: the map with its mip levels, and how
/// many values of the file were clamped on reading (see
/// [`envmap::io::LoadedEnvMap::clamped`]).
pub struct LoadedSphereMap {
    /// The map, mip levels built.
    pub map: SphereMap,
    /// Negative or non-finite values set to 0.
    pub clamped: u64,
}

/// Loads a sphere-map file (an object's own map) for the view whose world-to-eye rotation is
/// `view`, as the converter loads a mirror-ball photo (the circle inscribed in the image),
/// with errors naming the file, and the scene line that names it when `origin` is given;
/// builds its mip levels.
pub fn load_sphere_map(
    path: &Path,
    view: Mat3,
    origin: Option<&FileOrigin>,
) -> Result<LoadedSphereMap, EnvironmentError> {
    let loaded = envmap::io::load_envmap(path, Some(Layout::Sphere), Some(view))
        .map_err(|e| EnvironmentError::at(origin, e))?;
    let EnvMapImage::Sphere(mut map) = loaded.map else {
        return Err(EnvironmentError::at(
            origin,
            EnvMapError::InvalidArgument(format!("{}: not loaded as a sphere map", path.display())),
        ));
    };
    map.build_mips();
    Ok(LoadedSphereMap {
        map,
        clamped: loaded.clamped,
    })
}

/// The scene's environment, ready to sample: the source, rotated and scaled by its exposure.
#[derive(Clone)]
pub struct SceneEnvironment {
    /// The source, unrotated and unscaled (what a baked sphere map is made from).
    source: Arc<dyn Environment>,
    /// What is sampled: the source, or its bake.
    inner: Arc<dyn Environment>,
    /// World direction to source direction.
    rotation: Mat3,
    /// `2^exposure`.
    scale: f32,
    /// No rotation and no scale: samples go straight to `inner`.
    identity: bool,
    /// Whether the source is the benchmark's analytic environment (baked exactly as the
    /// reference does).
    bench: bool,
    /// The map file and how many of its values were clamped on reading, when it had any.
    clamped: Option<(PathBuf, u64)>,
    /// What the scene asks for its image-based lighting, and where the source came from.
    ibl_spec: Option<(IblSpec, EnvironmentSource)>,
    /// The IBL once made (shared by clones).
    ibl: Arc<Mutex<Option<Arc<Ibl>>>>,
}

/// Where [`SceneEnvironment::ibl`] got its result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IblProvenance {
    /// Made earlier by this environment (or a clone).
    Memory,
    /// Read from this cache file.
    Cache(PathBuf),
    /// Filtered now, and written to the cache file when `cached` is `Ok`, or not cached
    /// for the reason given (no cache, or the write failed).
    Computed {
        /// The cache file written, or why none was.
        cached: Result<PathBuf, String>,
    },
}

/// `round((2^bits − 1) c) / (2^bits − 1)` per channel after clamping to [0, 1], as a unorm
/// texture stores it.
fn quantize(c: Vec3, bits: Option<u32>) -> Vec3 {
    match bits {
        Some(b) if b < 24 => {
            let m = ((1u32 << b) - 1) as f32;
            (c.clamp(Vec3::ZERO, Vec3::ONE) * m).round() / m
        }
        _ => c,
    }
}

impl SceneEnvironment {
    /// Loads (or builds) the environment a scene describes; builds mip levels for filtering.
    /// A map file that fails to load is reported at the scene line that names it.
    pub fn load(desc: &EnvironmentSpec) -> Result<Self, EnvironmentError> {
        let mut bench = false;
        let mut clamped = None;
        let source: Arc<dyn Environment> = match &desc.source {
            EnvironmentSource::Procedural(Procedural::BenchChecker) => {
                bench = true;
                Arc::new(envmap::procedural::BenchChecker)
            }
            EnvironmentSource::Procedural(Procedural::Sky) => {
                Arc::new(envmap::procedural::Sky::default())
            }
            EnvironmentSource::Procedural(Procedural::Directions) => {
                Arc::new(envmap::procedural::DirectionColor)
            }
            EnvironmentSource::Color(c) => Arc::new(envmap::procedural::Constant(*c)),
            EnvironmentSource::File {
                path,
                layout: l,
                origin,
            } => {
                let loaded = envmap::io::load_envmap(path, *l, None)
                    .map_err(|e| EnvironmentError::at(origin.as_ref(), e))?;
                if loaded.clamped > 0 {
                    clamped = Some((path.clone(), loaded.clamped));
                }
                let mut map = loaded.map;
                map.build_mips();
                map.into_shared()
            }
            EnvironmentSource::Builtin(b) => {
                let name = std::path::Path::new(b.file_name);
                let mut loaded =
                    envmap::io::load_envmap_bytes(b.bytes, name, Some(b.layout), None)?.map;
                loaded.build_mips();
                loaded.into_shared()
            }
        };
        let inner = match &desc.bake {
            None => source.clone(),
            Some(bake) => Self::bake(&*source, bench, bake)?.into_shared(),
        };
        let rotation = crate::environment::source_lookup(desc.rotation);
        let scale = desc.scale();
        Ok(SceneEnvironment {
            source,
            inner,
            rotation,
            scale,
            identity: rotation == Mat3::IDENTITY && scale == 1.0,
            bench,
            clamped,
            ibl_spec: desc.ibl.map(|spec| (spec, desc.source.clone())),
            ibl: Arc::new(Mutex::new(None)),
        })
    }

    /// The image-based lighting of the source as `[environment] ibl` asks for it (`None`
    /// when it does not): made on the first call from the source before rotation and
    /// exposure (look it up at `rotation() · d` and scale by `scale()`, as the environment
    /// itself is), read from `cache` when a file made from the same content and parameters
    /// is there, else filtered and written to it.
    pub fn ibl(
        &self,
        cache: &IblCache,
    ) -> Result<Option<(Arc<Ibl>, IblProvenance)>, EnvironmentError> {
        let Some((spec, source)) = &self.ibl_spec else {
            return Ok(None);
        };
        let mut slot = self.ibl.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(ibl) = slot.as_ref() {
            return Ok(Some((ibl.clone(), IblProvenance::Memory)));
        }
        let opts = spec.options();
        let origin = match source {
            EnvironmentSource::File { origin, .. } => origin.clone(),
            _ => None,
        };
        let key = match content_hash(source) {
            Ok(content) => Some(cache_key(&content, spec)),
            Err(_) => None,
        };
        let file = key.as_deref().and_then(|k| cache.file_for(k));
        if let (Some(path), Some(key)) = (&file, &key)
            && let Ok(bytes) = std::fs::read(path)
            && let Ok(ibl) = envmap::ibl::cache_file::decode_ibl(&bytes, key, path)
        {
            let ibl = Arc::new(ibl);
            *slot = Some(ibl.clone());
            return Ok(Some((ibl, IblProvenance::Cache(path.clone()))));
        }
        let ibl = envmap::ibl::compute(&*self.source, &opts, &envmap::NoProgress)
            .map_err(|e| EnvironmentError::at(origin.as_ref(), e))?;
        let cached = match (&file, &key) {
            (Some(path), Some(key)) => write_cache(path, &ibl, key).map(|()| path.clone()),
            _ => Err("no cache folder".to_string()),
        };
        let ibl = Arc::new(ibl);
        *slot = Some(ibl.clone());
        Ok(Some((ibl, IblProvenance::Computed { cached })))
    }

    /// World direction to source direction (the rotation lookups into [`Self::ibl`] take).
    pub fn rotation(&self) -> Mat3 {
        self.rotation
    }

    /// The exposure scale `2^exposure` (what values from [`Self::ibl`] are multiplied by).
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// The map file and how many of its values (colour channels of texels) were negative or
    /// non-finite and set to 0 on reading, when there were any: a program should say so, as
    /// `speculum convert` does.
    pub fn clamped(&self) -> Option<(&Path, u64)> {
        self.clamped.as_ref().map(|(p, n)| (p.as_path(), *n))
    }

    /// Bakes the source into a texture, as the benchmark does (no mip levels: the reference
    /// samples level 0 only).
    fn bake(
        source: &dyn Environment,
        bench: bool,
        bake: &EnvironmentBake,
    ) -> Result<EnvMapImage, EnvMapError> {
        Ok(match bake.layout {
            BakeLayout::Cube if bench && bake.quantize == Some(8) => {
                // Bit-exact with the reference's texture (f64 maths, round half to even).
                EnvMapImage::Cube(envmap::procedural::bench_cube_map(bake.size)?)
            }
            BakeLayout::Cube => EnvMapImage::Cube(CubeMap::from_fn(bake.size, |d| {
                quantize(source.sample(d), bake.quantize)
            })?),
            BakeLayout::Equirect => {
                let eq = Equirect::from_fn(2 * bake.size, bake.size, |d| {
                    quantize(source.sample(d), bake.quantize)
                })?;
                EnvMapImage::Equirect(eq)
            }
        })
    }

    /// What shaders should sample: the map itself when there is no rotation or exposure to
    /// apply (one virtual call per lookup instead of two), else this wrapper.
    pub fn sampler(&self) -> &dyn Environment {
        if self.identity { &*self.inner } else { self }
    }

    /// [`SceneEnvironment::sampler`], shared.
    pub fn shared_sampler(&self) -> Arc<dyn Environment> {
        if self.identity {
            self.inner.clone()
        } else {
            Arc::new(self.clone())
        }
    }

    /// A sphere map of this environment (rotation and exposure applied) for the view whose
    /// world-to-eye rotation is `view`.
    pub fn sphere_map(
        &self,
        size: u32,
        view: Mat3,
        bits: Option<u32>,
    ) -> Result<SphereMap, EnvMapError> {
        if self.bench && bits == Some(8) && self.rotation == Mat3::IDENTITY && self.scale == 1.0 {
            let bench_view = envmap::procedural::bench_sphere_view_f64().as_mat3();
            if (bench_view - view).abs_diff_eq(Mat3::ZERO, 1e-6) {
                return envmap::procedural::bench_sphere_map(size);
            }
        }
        let src = &*self.source;
        let (rot, scale) = (self.rotation, self.scale);
        let f = FnEnv(|d: Vec3| quantize(src.sample(rot * d) * scale, bits));
        SphereMap::from_env(&f, size, view)
    }
}

/// Writes the cache file (its folder created), atomically; the reason when it fails.
fn write_cache(path: &Path, ibl: &Ibl, key: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let bytes = envmap::ibl::cache_file::encode_ibl(ibl, key).map_err(|e| e.to_string())?;
    envmap::io::write_file_atomic(path, &bytes).map_err(|e| e.to_string())
}

/// An environment given by a function of direction.
struct FnEnv<F>(F);

impl<F: Fn(Vec3) -> Vec3 + Send + Sync> Environment for FnEnv<F> {
    fn sample(&self, dir: Vec3) -> Vec3 {
        (self.0)(dir.normalize_or(Vec3::Z))
    }
}

impl Environment for SceneEnvironment {
    #[inline]
    fn sample(&self, dir: Vec3) -> Vec3 {
        if self.identity {
            return self.inner.sample(dir);
        }
        self.inner.sample(self.rotation * dir) * self.scale
    }
    #[inline]
    fn sample_lod(&self, dir: Vec3, filter: Filter, lod: f32) -> Vec3 {
        if self.identity {
            return self.inner.sample_lod(dir, filter, lod);
        }
        self.inner.sample_lod(self.rotation * dir, filter, lod) * self.scale
    }
    #[inline]
    fn lod(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> f32 {
        if self.identity {
            return self.inner.lod(dir, ddx, ddy);
        }
        self.inner.lod(
            self.rotation * dir,
            self.rotation * ddx,
            self.rotation * ddy,
        )
    }
    #[inline]
    fn levels(&self) -> u32 {
        self.inner.levels()
    }
}
