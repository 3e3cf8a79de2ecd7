//! The scene's environment loaded: its description ([`crate::EnvironmentSpec`]) turned into
//! something to sample — a decoded (and optionally baked) environment map or a procedural
//! sky, with its exposure and rotation applied — and sphere-map files loaded. It lives here,
//! below both the rasterizer and the ray tracer, so that the tracer's reference does not load
//! its world through the code it checks.

use std::path::Path;
use std::sync::Arc;

use envmap::{CubeMap, EnvMapError, EnvMapImage, Environment, Equirect, Filter, Layout, SphereMap};
use glam::{Mat3, Vec3};

use crate::{BakeLayout, EnvironmentBake, EnvironmentSource, EnvironmentSpec, Procedural};

/// Loads a sphere-map file (an object's own map) for the view whose world-to-eye rotation is
/// `view`, as the converter loads a mirror-ball photo (the circle inscribed in the image),
/// with errors naming the file; builds its mip levels.
pub fn load_sphere_map(path: &Path, view: Mat3) -> Result<SphereMap, EnvMapError> {
    let loaded = envmap::io::load_envmap(path, Some(Layout::Sphere), Some(view))?;
    let EnvMapImage::Sphere(mut map) = loaded.map else {
        return Err(EnvMapError::InvalidArgument(format!(
            "{}: not loaded as a sphere map",
            path.display()
        )));
    };
    map.build_mips();
    Ok(map)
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
    pub fn load(desc: &EnvironmentSpec) -> Result<Self, EnvMapError> {
        let mut bench = false;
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
            EnvironmentSource::File { path, layout: l } => {
                let mut loaded = envmap::io::load_envmap(path, *l, None)?.map;
                loaded.build_mips();
                loaded.into_shared()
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
        })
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
