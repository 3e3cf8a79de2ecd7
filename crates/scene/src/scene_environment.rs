//! The scene's environment loaded: its description ([`crate::EnvironmentSpec`]) turned into
//! something to sample — a decoded (and optionally baked) environment map or a procedural
//! sky, with its exposure and rotation applied — and sphere-map files loaded. It lives here,
//! below both the rasterizer and the ray tracer, so that the tracer's reference does not load
//! its world through the code it checks.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use envmap::ibl::Ibl;

use envmap::lanes::Vec3x4;
use envmap::{
    CubeMap, EnvMapError, EnvMapImage, Environment, Equirect, Filter, Layout, Sampler, SphereMap,
};
use glam::{Mat3, Vec2, Vec3, Vec3A, Vec4};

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
    /// What is sampled, when it is a map (not a procedural sky).
    shape: Option<MapShape>,
    /// How maps made from it are held (`[environment] texels`).
    texels: envmap::Texels,
    /// What the scene asks for its image-based lighting, and where the source came from.
    ibl_spec: Option<(IblSpec, EnvironmentSource)>,
    /// The IBL once made (shared by clones).
    ibl: Arc<Mutex<Option<Arc<Ibl>>>>,
}

/// What kind of map a scene's environment is sampled from, for choosing how to hold it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapShape {
    /// Its projection.
    pub projection: envmap::Projection,
    /// Whether it is a cube map in the GL convention ([`envmap::CubeMap`], whose lookups
    /// are the fastest), not OpenEXR's.
    pub gl_cube: bool,
    /// Whether it is the scene's bake (the scene chose its projection and size).
    pub baked: bool,
    /// The face edge of a cube map that keeps its resolution
    /// ([`envmap::EnvMapImage::cube_equivalent`]).
    pub cube_equivalent: u32,
}

impl MapShape {
    fn of(map: &EnvMapImage, baked: bool) -> Self {
        MapShape {
            projection: map.projection(),
            gl_cube: matches!(map, EnvMapImage::Cube(_)),
            baked,
            cube_equivalent: map.cube_equivalent(),
        }
    }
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
        let mut shape = None;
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
                map.set_texels(desc.texels);
                shape = Some(MapShape::of(&map, false));
                map.into_shared()
            }
            EnvironmentSource::Builtin(b) => {
                let name = std::path::Path::new(b.file_name);
                let mut loaded =
                    envmap::io::load_envmap_bytes(b.bytes, name, Some(b.layout), None)?.map;
                loaded.build_mips();
                loaded.set_texels(desc.texels);
                shape = Some(MapShape::of(&loaded, false));
                loaded.into_shared()
            }
        };
        let inner = match &desc.bake {
            None => source.clone(),
            Some(bake) => {
                let mut map = Self::bake(&*source, bench, bake)?;
                map.set_texels(desc.texels);
                shape = Some(MapShape::of(&map, true));
                map.into_shared()
            }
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
            shape,
            texels: desc.texels,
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

    /// What kind of map is sampled; `None` for a procedural sky.
    pub fn shape(&self) -> Option<MapShape> {
        self.shape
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
        let mut map = self.sphere_map_f32(size, view, bits)?;
        map.set_texels(self.texels);
        Ok(map)
    }

    /// How the maps made from this environment are held (`[environment] texels`): the
    /// loaded map or bake, per-view sphere maps, and what the rasterizer resamples from it.
    pub fn texels(&self) -> envmap::Texels {
        self.texels
    }

    /// [`Self::sphere_map`] in f32.
    fn sphere_map_f32(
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
    fn footprint(&self, dir: Vec3, ddx: Vec3, ddy: Vec3) -> Vec2 {
        let r = self.rotation;
        self.inner.footprint(r * dir, r * ddx, r * ddy)
    }
    #[inline]
    fn footprint4(&self, dirs: &Vec3x4, ddx: &Vec3x4, ddy: &Vec3x4) -> (Vec4, Vec4) {
        let r = &self.rotation;
        self.inner
            .footprint4(&dirs.transform(r), &ddx.transform(r), &ddy.transform(r))
    }
    #[inline]
    fn sample_grad(&self, dir: Vec3, ddx: Vec3, ddy: Vec3, sampler: Sampler) -> Vec3 {
        if self.identity {
            return self.inner.sample_grad(dir, ddx, ddy, sampler);
        }
        let r = self.rotation;
        self.inner.sample_grad(r * dir, r * ddx, r * ddy, sampler) * self.scale
    }
    #[inline]
    fn levels(&self) -> u32 {
        self.inner.levels()
    }
    #[inline]
    fn sample4(&self, dirs: &Vec3x4) -> [Vec3A; 4] {
        if self.identity {
            return self.inner.sample4(dirs);
        }
        let c = self.inner.sample4(&dirs.transform(&self.rotation));
        c.map(|c| c * self.scale)
    }
    #[inline]
    fn sample4_lod(&self, dirs: &Vec3x4, filter: Filter, lod: Vec4) -> [Vec3A; 4] {
        if self.identity {
            return self.inner.sample4_lod(dirs, filter, lod);
        }
        let c = self
            .inner
            .sample4_lod(&dirs.transform(&self.rotation), filter, lod);
        c.map(|c| c * self.scale)
    }
    #[inline]
    fn sample4_grad(
        &self,
        dirs: &Vec3x4,
        ddx: &Vec3x4,
        ddy: &Vec3x4,
        sampler: Sampler,
    ) -> [Vec3A; 4] {
        if self.identity {
            return self.inner.sample4_grad(dirs, ddx, ddy, sampler);
        }
        let r = &self.rotation;
        let c = self.inner.sample4_grad(
            &dirs.transform(r),
            &ddx.transform(r),
            &ddy.transform(r),
            sampler,
        );
        c.map(|c| c * self.scale)
    }
    #[inline]
    fn texel_density_bound(&self) -> Option<f32> {
        // A rotation keeps every length.
        self.inner.texel_density_bound()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_exposed_environment_forwards_every_lane_lookup_bit_for_bit() {
        // A panorama with its mips, rotated and scaled: the lane lookups equal the
        // one-direction lookups, lane by lane.
        let desc = EnvironmentSpec {
            source: EnvironmentSource::File {
                path: "../../data/hdri/studio_512x256_zip.exr".into(),
                layout: None,
                origin: None,
            },
            exposure: 1.5,
            rotation: glam::Quat::from_rotation_y(0.7) * glam::Quat::from_rotation_x(0.2),
            ..EnvironmentSpec::default()
        };
        let env = SceneEnvironment::load(&desc).unwrap();
        assert!(!env.identity);
        assert!(env.levels() > 1);
        assert_eq!(env.shape().map(|s| s.baked), Some(false));
        let sampler = Sampler::new(Filter::Trilinear);
        for k in 0..500 {
            let a = k as f32 * 0.37;
            let d = Vec3::new(a.sin(), (1.3 * a).cos(), a.cos());
            let q = [
                d,
                d + Vec3::X * 0.01,
                d + Vec3::Y * 0.01,
                d + Vec3::ONE * 0.01,
            ];
            let lanes = Vec3x4::from_array(q);
            let (ddx, ddy) = (lanes.quad_ddx(), lanes.quad_ddy());
            let four = env.sample4(&lanes);
            let grad = env.sample4_grad(&lanes, &ddx, &ddy, sampler);
            let lod = env.sample4_lod(&lanes, Filter::Trilinear, Vec4::splat(1.3));
            let (xs, ys) = (ddx.to_array(), ddy.to_array());
            for i in 0..4 {
                let bits = |v: Vec3| v.to_array().map(f32::to_bits);
                assert_eq!(bits(four[i].into()), bits(env.sample(q[i])));
                assert_eq!(
                    bits(grad[i].into()),
                    bits(env.sample_grad(q[i], xs[i], ys[i], sampler))
                );
                assert_eq!(
                    bits(lod[i].into()),
                    bits(env.sample_lod(q[i], Filter::Trilinear, 1.3))
                );
            }
        }
    }
}
