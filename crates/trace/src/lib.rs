//! The ray-traced reference of speculum's scenes: the exact image that environment mapping
//! and the planar-mirror algorithms approximate.
//!
//! A Whitted-style tracer ([`shade`]) over the same scene files, the same camera (pixel
//! centres, near and far planes), the same triangle meshes with interpolated vertex normals,
//! the same lights and Phong model, the same optics (`scene::optics`) and the same
//! environment (`scene::SceneEnvironment`, baked as the rasterizer samples it): so a
//! difference between a rasterized and a traced image is the technique's approximation, not
//! an accident of implementation. What it does exactly that the rasterizer approximates:
//! chrome reflects the other objects and itself, glass refracts in and out again (total
//! internal reflection, Fresnel at both interfaces, dispersion per channel), planar mirrors
//! are reflected recursively as the stencil algorithm does, and optional shadows.
//!
//! ```no_run
//! let scene = scene::default_scene();
//! let tracer = trace::Tracer::new(&scene)?;
//! let traced = tracer.render(&scene.camera, 640, 360, &trace::TraceOptions::default(),
//!                            &trace::progress::NoProgress)?;
//! envmap::io::save_image("trace.png", &traced.image)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The triangles of all objects live in one [`bvh::Bvh`] (binned SAH); rows are traced in
//! parallel with rayon, each pixel independently and deterministically, so the image is the
//! same for any number of threads.

pub mod bvh;
pub mod camera;
pub mod envlight;
pub mod intersect;
pub mod memory;
mod path;
pub mod pbr;
pub mod progress;
pub mod ray;
pub mod sampling;
pub mod shade;
pub mod world;

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use envmap::Environment;
use glam::Vec3;
use image::Rgb32FImage;
use rayon::prelude::*;

pub use crate::camera::CameraRays;
pub use crate::path::{Census, Event, Path, PathVertex, Surface};
pub use crate::pbr::PbrSampling;
pub use crate::ray::Ray;
use crate::sampling::Rng;
use crate::shade::{Integrator, PathState};
pub use crate::world::TraceScene;

/// What can go wrong preparing or tracing a scene.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// An environment map could not be made.
    #[error(transparent)]
    Environment(#[from] envmap::EnvMapError),
    /// The scene's environment, or the map file it names, could not be loaded.
    #[error(transparent)]
    SceneEnvironment(#[from] ::scene::EnvironmentError),
    /// The image size is not supported (the limits every renderer shares).
    #[error(transparent)]
    Size(#[from] ::scene::ImageSizeError),
    /// An option is out of range.
    #[error("{0}")]
    Option(String),
    /// The job would take more memory than its limit.
    #[error(transparent)]
    Memory(#[from] budget::OverBudget),
}

/// Per-render choices; `None` takes the scene's setting.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceOptions {
    /// Samples per pixel (at least 1). 1 traces the pixel centre, exactly where the
    /// rasterizer samples. 2, 4 and 8 go through the standard multisample positions
    /// ([`samples::SampleCount::position`], sample `k` at position `k`), where the
    /// rasterizer's MSAA samples, so the two can be compared sample for sample; other counts
    /// are stratified over the pixel (a jittered grid). The samples are averaged (a box
    /// filter), which antialiases. Each sample draws its own Monte Carlo estimate on
    /// physically based surfaces, which need hundreds (docs/trace.md).
    pub spp: u32,
    /// Spread the samples over the pixel (`true`, antialiased, as [`TraceOptions::spp`]
    /// says), or send every one through the pixel centre (`false`: Monte Carlo samples only,
    /// the image pixel for pixel where the rasterizer samples, as `speculum compare` wants).
    /// Ignored when [`TraceOptions::positions`] is set.
    pub jitter: bool,
    /// Send the samples through the standard positions of this count, round-robin: sample
    /// `k` through position `k mod n`, never jittered, whatever `jitter` says. With `spp` a
    /// multiple of `n`, each position gets `spp / n` Monte Carlo samples: the traced
    /// counterpart of an `n`-times multisampled raster (`speculum compare --msaa n`). With
    /// `spp` not a multiple, the extra samples still cycle, so the first positions weigh a
    /// little more. `None` (the default): `spp` and `jitter` decide.
    pub positions: Option<samples::SampleCount>,
    /// Which strategies physically based surfaces reach the environment by (both, by
    /// multiple importance sampling, unless a test asks for one).
    pub pbr_sampling: PbrSampling,
    /// Maximum surface bounces (chrome, glass); the scene's `trace_depth` by default. Rays
    /// beyond it return the environment along their direction.
    pub max_depth: Option<u32>,
    /// Shadow rays; the scene's `shadows` setting by default.
    pub shadows: Option<bool>,
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions {
            spp: 1,
            jitter: true,
            positions: None,
            max_depth: None,
            shadows: None,
            pbr_sampling: PbrSampling::Mis,
        }
    }
}

/// The most samples per pixel [`Tracer::render`] accepts.
pub const MAX_SPP: u32 = 4096;
/// The largest `max_depth` [`Tracer::render`] accepts (the scene format's limit).
pub const MAX_DEPTH: u32 = 64;

/// A traced image and what it took.
#[derive(Clone, Debug)]
pub struct Traced {
    /// The image, linear RGB, row 0 at the top.
    pub image: Rgb32FImage,
    /// Rays cast (camera, secondary and shadow rays).
    pub rays: u64,
    /// Wall-clock time of the render.
    pub elapsed: Duration,
}

/// A scene prepared for tracing: triangles in a BVH, the environment loaded.
pub struct Tracer {
    scene: TraceScene,
    env: Arc<dyn Environment>,
    /// The environment's luminance distribution, when the scene has physically based
    /// objects.
    env_light: Option<envlight::EnvDistribution>,
    settings: ::scene::Settings,
    build_time: Duration,
    /// The map file with values clamped on reading, and how many.
    clamped: Vec<(std::path::PathBuf, u64)>,
}

impl Tracer {
    /// Prepares `scene`: loads its environment as the rasterizer does
    /// (`scene::SceneEnvironment`) and builds the BVH.
    pub fn new(scene: &::scene::Scene) -> Result<Tracer, TraceError> {
        let env = ::scene::SceneEnvironment::load(&scene.environment)?;
        let clamped = env.clamped().map(|(p, n)| (p.to_owned(), n));
        let mut tracer = Tracer::with_environment(scene, Arc::new(env));
        tracer.clamped.extend(clamped);
        Ok(tracer)
    }

    /// The environment-map file that had negative or non-finite values set to 0 on
    /// reading, with how many (empty when none had): a program should say so.
    pub fn clamped_inputs(&self) -> &[(std::path::PathBuf, u64)] {
        &self.clamped
    }

    /// Prepares `scene` to be traced under `env` instead of the scene's own environment.
    pub fn with_environment(scene: &::scene::Scene, env: Arc<dyn Environment>) -> Tracer {
        let start = Instant::now();
        let traced = TraceScene::new(scene);
        let env_light = pbr::any_pbr(&traced).then(|| envlight::EnvDistribution::new(&*env));
        Tracer {
            scene: traced,
            env,
            env_light,
            settings: scene.settings.clone(),
            build_time: start.elapsed(),
            clamped: Vec::new(),
        }
    }

    /// The traced scene (triangles, objects, mirrors, lights).
    pub fn scene(&self) -> &TraceScene {
        &self.scene
    }

    /// The scene's settings the tracer follows (mirror depth, background, shadows, depth).
    pub fn settings(&self) -> &::scene::Settings {
        &self.settings
    }

    /// The environment escaped rays sample.
    pub fn environment(&self) -> &dyn Environment {
        &*self.env
    }

    /// How long building the triangle list and the BVH took.
    pub fn build_time(&self) -> Duration {
        self.build_time
    }

    fn integrator(&self, options: &TraceOptions) -> Integrator<'_> {
        Integrator {
            scene: &self.scene,
            env: &*self.env,
            max_depth: options
                .max_depth
                .unwrap_or(self.settings.trace_depth)
                .min(MAX_DEPTH),
            mirror_depth: self.settings.mirror_depth,
            shadows: options.shadows.unwrap_or(self.settings.shadows),
            background: (!self.settings.background).then_some(self.settings.background_color),
            env_light: self.env_light.as_ref(),
            pbr_sampling: options.pbr_sampling,
        }
    }

    /// The radiance a camera ray sees (linear RGB): for one-off queries and tests. On
    /// physically based surfaces it is one Monte Carlo estimate, that of sample 0
    /// ([`Tracer::radiance_sample`]).
    pub fn radiance(&self, ray: &Ray, options: &TraceOptions) -> Vec3 {
        self.radiance_sample(ray, options, 0)
    }

    /// One Monte Carlo estimate of the radiance a camera ray sees, from the stream of
    /// `sample` (independent estimates for different values; for means and variances).
    pub fn radiance_sample(&self, ray: &Ray, options: &TraceOptions, sample: u64) -> Vec3 {
        let mut rays = 0;
        let mut rng = Rng::new(sample);
        self.integrator(options)
            .radiance(ray, PathState::CAMERA, &mut rng, &mut rays)
    }

    /// Traces a `width` × `height` image of the scene from `camera`. `progress` hears of
    /// `height` rows and of each row as it is done.
    pub fn render(
        &self,
        camera: &::scene::Camera,
        width: u32,
        height: u32,
        options: &TraceOptions,
        progress: &dyn progress::Progress,
    ) -> Result<Traced, TraceError> {
        ::scene::check_image_size(width, height)?;
        if options.spp == 0 || options.spp > MAX_SPP {
            return Err(TraceError::Option(format!(
                "samples per pixel must be between 1 and {MAX_SPP}, got {}",
                options.spp
            )));
        }
        if options.max_depth.is_some_and(|d| d > MAX_DEPTH) {
            return Err(TraceError::Option(format!(
                "the maximum depth is at most {MAX_DEPTH}, got {}",
                options.max_depth.unwrap_or_default()
            )));
        }
        let start = Instant::now();
        let integrator = self.integrator(options);
        let rays = CameraRays::new(camera, width, height);
        let spp = options.spp;
        let pattern = SamplePattern::new(options);
        let counter = AtomicU64::new(0);
        progress.start(height as u64);
        let mut data = vec![0.0f32; 3 * width as usize * height as usize];
        data.par_chunks_mut(3 * width as usize)
            .enumerate()
            .for_each(|(y, row)| {
                let mut cast = 0u64;
                for x in 0..width as usize {
                    let (xu, yu) = (x as u32, y as u32);
                    let centre = rays.pixel_center(xu, yu);
                    let mut sum = Vec3::ZERO;
                    for s in 0..spp {
                        let ray = match pattern {
                            SamplePattern::Centre => centre,
                            SamplePattern::Standard(n) => {
                                let (px, py) = n.position((s % n.count()) as usize);
                                rays.ray(x as f32 + px, y as f32 + py)
                            }
                            SamplePattern::Jittered { nx, ny } => {
                                let (cx, cy) = (s % nx, s / nx);
                                let jx = hash01(xu, yu, s, 0);
                                let jy = hash01(xu, yu, s, 1);
                                let px = x as f32 + (cx as f32 + jx) / nx as f32;
                                let py = y as f32 + (cy as f32 + jy) / ny as f32;
                                rays.ray(px, py)
                            }
                        };
                        let mut rng = Rng::for_sample(xu, yu, s);
                        sum += integrator.radiance(&ray, PathState::CAMERA, &mut rng, &mut cast);
                    }
                    let c = sum / spp as f32;
                    // A NaN from degenerate input would spread through filters downstream.
                    let c = if c.is_finite() { c } else { Vec3::ZERO };
                    row[3 * x..3 * x + 3].copy_from_slice(&c.to_array());
                }
                counter.fetch_add(cast, Ordering::Relaxed);
                progress.advance(1);
            });
        let image = Rgb32FImage::from_raw(width, height, data).expect("buffer size matches");
        Ok(Traced {
            image,
            rays: counter.into_inner(),
            elapsed: start.elapsed(),
        })
    }
}

/// Where the samples of a pixel go through it.
#[derive(Clone, Copy, Debug)]
enum SamplePattern {
    /// Every sample through the pixel centre.
    Centre,
    /// Sample `k` through standard position `k mod n`.
    Standard(samples::SampleCount),
    /// A jittered grid of `nx` × `ny` cells, the first `spp` of them used.
    Jittered { nx: u32, ny: u32 },
}

impl SamplePattern {
    /// The pattern `options` ask for (see [`TraceOptions::spp`]).
    fn new(options: &TraceOptions) -> SamplePattern {
        let spp = options.spp;
        if let Some(n) = options.positions {
            return SamplePattern::Standard(n);
        }
        if spp == 1 || !options.jitter {
            return SamplePattern::Centre;
        }
        if let Some(n) = samples::SampleCount::from_count(spp) {
            return SamplePattern::Standard(n);
        }
        let nx = (spp as f32).sqrt().ceil() as u32;
        SamplePattern::Jittered {
            nx,
            ny: spp.div_ceil(nx),
        }
    }
}

/// A uniform number in [0, 1) from a pixel, a sample index and a dimension: a stateless hash
/// (a splitmix64 finalizer, S. Vigna), so every pixel's samples are the same on every run
/// and thread.
fn hash01(x: u32, y: u32, s: u32, dim: u32) -> f32 {
    let mut z = (x as u64) << 40 ^ (y as u64) << 16 ^ (s as u64) << 2 ^ dim as u64;
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 24) as f32
}
