//! The renderer: prepares a scene once (environments decoded, sphere maps baked) and renders
//! frames of it, baking per-view sphere maps and dynamic cube maps as each frame needs.

use std::sync::Arc;

use envmap::{CubeMap, Filter, Projection, Sampler, SphereMap};
use glam::{Mat3, Vec3};
use raster::{Frame, FrameStats, Framebuffer};
use scene::{
    Camera, EnvProjection, EnvmapInterp, MapShape, Material, Mesh, MirrorAlgorithm,
    ObjectEnvironment, Scene, SceneEnvironment, SphereMapSource, SphereMapView,
};

use crate::RenderError;
use crate::mirrors::{
    MAX_REFLECTED_WORLDS, MAX_TRIANGLES_PER_FRAME, MirrorPasses, PassLog, count_worlds,
    draw_reflect_first, draw_stencil,
};
use crate::probes::{LocalMap, LocalMaps, MAX_PROBES_PER_OBJECT};
use crate::shaders::{Coordinates, ShaderIbl, ViewUniforms};
use crate::shadows::ShadowMaps;
use crate::world::{FrameContext, MirrorTransform, ObjectEnv, draw_world, lights};

/// Per-frame choices; the scene's settings fill in what is `None`.
#[derive(Clone, Debug, Default)]
pub struct FrameOptions {
    /// Environment filtering (trilinear by default).
    pub filter: Option<Filter>,
    /// The most lookups of the anisotropic filter, 1 (off) to 16 (the scene's setting by
    /// default).
    pub anisotropy: Option<u32>,
    /// Env-map coordinates per pixel or per vertex (the scene's setting by default).
    pub envmap_interp: Option<EnvmapInterp>,
    /// The planar-mirror algorithm (the scene's setting by default).
    pub mirrors: Option<MirrorAlgorithm>,
    /// Mirror recursion depth, at most 255 (the scene's setting by default).
    pub mirror_depth: Option<u32>,
    /// Hold the scene's environment in this projection (resampled from its source once, a
    /// sphere map for each view), or as loaded; `None`: the scene's setting, else
    /// automatic (see [`held_projection`]).
    pub projection: Option<EnvProjection>,
    /// Resolution of that projection, as a cube map's face edge (the others get the
    /// equivalent size: an equirect four times as wide, etc.); `None`: the scene's
    /// setting, else [`default_cube_size`] (512 for a procedural sky).
    pub projection_size: Option<u32>,
    /// Give every glass material this index of refraction instead of its own.
    pub ior: Option<scene::Ior>,
    /// Samples per pixel of the framebuffer (the scene's `msaa` by default): see
    /// [`FrameOptions::samples`] and [`FrameOptions::framebuffer`].
    pub msaa: Option<raster::SampleCount>,
    /// Shadow maps for the lights (the scene's `shadows` setting by default): see
    /// [`crate::shadows`].
    pub shadows: Option<bool>,
}

impl FrameOptions {
    /// The samples per pixel a frame of `scene` is drawn with: these options', else the
    /// scene's `[settings] msaa`.
    pub fn samples(&self, settings: &scene::Settings) -> raster::SampleCount {
        self.msaa.unwrap_or(settings.msaa)
    }

    /// Whether a frame of a scene with `settings` casts shadows: these options', else the
    /// scene's `[settings] shadows`.
    pub fn shadows(&self, settings: &scene::Settings) -> bool {
        self.shadows.unwrap_or(settings.shadows)
    }

    /// A framebuffer of `width` x `height` with [`FrameOptions::samples`] per pixel, for
    /// drawing `scene` into.
    pub fn framebuffer(
        &self,
        settings: &scene::Settings,
        width: u32,
        height: u32,
    ) -> Result<Framebuffer, raster::RasterError> {
        Framebuffer::with_samples(width, height, self.samples(settings))
    }
}

/// The projection and size (a cube map's face edge) a frame holds the scene's environment
/// in, or `None` to sample it as loaded: what `options` say, else the scene's `[settings]`,
/// else automatic: a map file in any projection but a GL cube map is held as a cube map with
/// its mip levels, as GPUs hold environments (its lookups are the fastest, and its
/// seamless trilinear filtering the one GL defines), with faces of [`default_cube_size`];
/// a cube-map file, the scene's bake and procedural skies as loaded. `shape` is the loaded
/// environment's
/// ([`SceneEnvironment::shape`]).
pub fn held_projection(
    settings: &scene::Settings,
    options: &FrameOptions,
    shape: Option<MapShape>,
) -> Option<(Projection, u32)> {
    let projection = match options.projection.or(settings.projection) {
        Some(EnvProjection(p)) => p?,
        None => {
            let s = shape?;
            if s.gl_cube || s.baked {
                return None;
            }
            Projection::Cube
        }
    };
    let size = options
        .projection_size
        .or(settings.projection_size)
        .unwrap_or_else(|| shape.map_or(512, |s| default_cube_size(s.cube_equivalent)));
    Some((projection, size))
}

/// The largest face edge [`held_projection`] chooses by itself (a 6 x 2048² cube with its
/// mips is 537 MB of f32 texels).
pub const MAX_DEFAULT_CUBE_SIZE: u32 = 2048;

/// The face edge a map is held at by default: the power of two nearest (within a factor √2)
/// to the edge that keeps its resolution ([`MapShape::cube_equivalent`]: ⌈W/π⌉ for a
/// panorama W texels wide), at most [`MAX_DEFAULT_CUBE_SIZE`]. A power of two, because its
/// mip chain halves exactly down to 1x1 (GL's chain of another size rounds each level down,
/// and against a supersampled truth a chrome sphere's coarse levels come out 2 dB worse:
/// `render/tests/mip_lod.rs`); the nearest, so that the cube holds about as many texels as
/// the map (a 1024 x 512 panorama: 256² faces, 393 k texels against 524 k).
pub fn default_cube_size(cube_equivalent: u32) -> u32 {
    let n = cube_equivalent.clamp(1, MAX_DEFAULT_CUBE_SIZE);
    let up = n.next_power_of_two();
    // The nearest in log2: `up/2` when n < up/√2, i.e. 2n² < up².
    let size = if 2 * u64::from(n) * u64::from(n) < u64::from(up) * u64::from(up) {
        up / 2
    } else {
        up
    };
    size.max(1)
}

/// How an object's environment is obtained.
enum EnvPlan {
    /// A lit object: none.
    None,
    /// The scene's environment (in the frame's projection).
    Scene,
    /// Ready for every frame.
    Fixed(ObjectEnv),
    /// A sphere map re-made for each view.
    PerViewSphere { size: u32, bits: Option<u32> },
    /// A cube map rendered from the object's centre, looked up through `proxy` if any.
    DynamicCube {
        size: u32,
        refresh: bool,
        proxy: Option<scene::ProbeShape>,
    },
}

/// Each object's environment in a frame, and the dynamic cube maps rendered for it.
type ObjectEnvs = (Vec<Option<ObjectEnv>>, Vec<Option<Arc<CubeMap>>>);

/// A dynamic cube map rendered once, and whether it was drawn with shadows.
type CachedCube = Option<(bool, Arc<CubeMap>)>;

/// Which frame [`Renderer::render_with`] draws.
#[derive(Clone, Copy)]
enum Pass<'m> {
    /// A frame of its own: its dynamic cube maps and probes rendered, its shadow maps drawn.
    Frame,
    /// A face of a cube map or a probe's capture: env-mapped objects see the static
    /// environment, and the shadow maps are the frame's (`None`: shadows off).
    CubeFace(Option<&'m ShadowMaps>),
}

/// A scene prepared for rasterizing.
pub struct Renderer<'s> {
    scene: &'s Scene,
    env: SceneEnvironment,
    plans: Vec<EnvPlan>,
    /// The mirrors' polygons as triangle fans.
    mirror_meshes: Vec<Mesh>,
    /// Dynamic cube maps rendered once (`refresh = false`), by object, with whether they
    /// were drawn with shadows.
    cached_cubes: std::sync::Mutex<Vec<CachedCube>>,
    /// The environment resampled into a projection: the last one asked for.
    cached_projection: std::sync::Mutex<Option<(ProjectionKey, ObjectEnv)>>,
    /// Map files with values clamped on reading, and how many.
    clamped: Vec<(std::path::PathBuf, u64)>,
    /// The image-based lighting of `pbr` materials, once made.
    ibl: std::sync::Mutex<Option<Arc<ShaderIbl>>>,
    /// The probes each object blends (at most [`MAX_PROBES_PER_OBJECT`], the nearest).
    probe_users: Vec<Vec<usize>>,
    /// Probes captured once (`refresh = "once"`), by probe.
    captured: std::sync::Mutex<Vec<Option<Arc<LocalMap>>>>,
    /// The framebuffers shadow maps are drawn in.
    shadow_targets: crate::shadows::Pool,
    /// The last shadow maps drawn and the camera they were fitted to (`None`: the whole
    /// scene). The scene does not change while it is rendered, so maps fitted the same way
    /// are the same maps: a frame, its dynamic cube maps and probe captures, and every later
    /// frame that fits them the same way (all of them, where mirrors or probes make the
    /// maps cover the whole scene) share one drawing.
    cached_shadows: std::sync::Mutex<Option<(ShadowFit, Arc<ShadowMaps>)>>,
}

/// What a frame's shadow maps were fitted to: the camera and its aspect ratio, or (`None`)
/// the whole scene.
type ShadowFit = Option<(Camera, f32)>;

/// What a resampled environment was made for.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ProjectionKey {
    projection: Projection,
    size: u32,
    /// The view (sphere maps only).
    view: Option<Mat3>,
}

/// The world-to-eye rotation of a look-at view.
fn view_rotation(eye: Vec3, target: Vec3, up: Vec3) -> Result<Mat3, RenderError> {
    Ok(envmap::view_rotation(target - eye, up)?)
}

impl<'s> Renderer<'s> {
    /// Prepares `scene`: decodes its environment and the fixed sphere maps.
    pub fn new(scene: &'s Scene) -> Result<Self, RenderError> {
        // `pbr` materials are lit by the environment's image-based lighting: the scene's
        // `[environment] ibl` when it has one, else the defaults, made on demand.
        let has_pbr = scene
            .objects
            .iter()
            .any(|o| matches!(o.material, Material::Pbr(_)));
        let env = if has_pbr && scene.environment.ibl.is_none() {
            let mut desc = scene.environment.clone();
            desc.ibl = Some(scene::IblSpec::default());
            SceneEnvironment::load(&desc)?
        } else {
            SceneEnvironment::load(&scene.environment)?
        };
        let mut clamped: Vec<_> = env
            .clamped()
            .map(|(p, n)| (p.to_owned(), n))
            .into_iter()
            .collect();
        let mut plans = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            if matches!(object.material, Material::Pbr(_))
                && object.environment != ObjectEnvironment::Scene
            {
                return Err(RenderError::Unsupported(format!(
                    "object {}: a pbr material is lit by the scene environment's image-based \
                     lighting; a dynamic cube map or sphere map is for mirror and glass \
                     materials: remove its `environment` key",
                    object.name
                )));
            }
            let plan = if !object.material.uses_environment() {
                EnvPlan::None
            } else {
                // A sphere-map surface always has a sphere map here: the scene loader gives
                // one without a map of its own a map baked for the scene camera.
                match &object.environment {
                    ObjectEnvironment::Scene => EnvPlan::Scene,
                    ObjectEnvironment::SphereMap(SphereMapSource::File { path, origin }) => {
                        let c = &scene.camera;
                        let view = view_rotation(c.eye, c.target, c.up)?;
                        let loaded =
                            scene::scene_environment::load_sphere_map(path, view, origin.as_ref())?;
                        if loaded.clamped > 0 {
                            clamped.push((path.clone(), loaded.clamped));
                        }
                        EnvPlan::Fixed(sphere_env(loaded.map))
                    }
                    ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                        view: SphereMapView::Fixed { eye, target, up },
                        size,
                        quantize,
                    }) => {
                        let view = view_rotation(*eye, *target, *up)?;
                        let map = env.sphere_map(*size, view, *quantize)?;
                        EnvPlan::Fixed(sphere_env(map))
                    }
                    ObjectEnvironment::SphereMap(SphereMapSource::Baked {
                        view: SphereMapView::PerView,
                        size,
                        quantize,
                    }) => EnvPlan::PerViewSphere {
                        size: *size,
                        bits: *quantize,
                    },
                    ObjectEnvironment::DynamicCube {
                        size,
                        refresh,
                        proxy,
                    } => EnvPlan::DynamicCube {
                        size: *size,
                        refresh: *refresh,
                        proxy: *proxy,
                    },
                }
            };
            plans.push(plan);
        }
        let probe_users = (0..scene.objects.len())
            .map(|i| {
                let mut users = scene.probes_of(i);
                // The nearest influence centres to the object's centre first.
                let c = scene.objects[i].center();
                users.sort_by(|&a, &b| {
                    let d = |k: usize| scene.probes[k].influence.center().distance_squared(c);
                    d(a).total_cmp(&d(b))
                });
                users.truncate(MAX_PROBES_PER_OBJECT);
                users
            })
            .collect();
        Ok(Renderer {
            scene,
            env,
            probe_users,
            captured: std::sync::Mutex::new(vec![None; scene.probes.len()]),
            cached_cubes: std::sync::Mutex::new(vec![None; plans.len()]),
            cached_projection: std::sync::Mutex::new(None),
            plans,
            mirror_meshes: scene.mirrors.iter().map(|m| m.to_mesh()).collect(),
            clamped,
            ibl: std::sync::Mutex::new(None),
            shadow_targets: Default::default(),
            cached_shadows: Default::default(),
        })
    }

    /// The image-based lighting the scene's `pbr` materials are lit by (`None` without
    /// any): the environment's [`SceneEnvironment::ibl`], made now without the disk cache
    /// unless a caller made it first (as the command line does, with its cache).
    pub fn shader_ibl(&self) -> Result<Option<Arc<ShaderIbl>>, RenderError> {
        let mut slot = self.ibl.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(ibl) = slot.as_ref() {
            return Ok(Some(ibl.clone()));
        }
        let has_pbr = self
            .scene
            .objects
            .iter()
            .any(|o| matches!(o.material, Material::Pbr(_)));
        if !has_pbr {
            return Ok(None);
        }
        let Some((ibl, _)) = self.env.ibl(&scene::ibl_cache::IblCache::disabled())? else {
            return Ok(None);
        };
        let made = Arc::new(ShaderIbl::new(&ibl, self.env.rotation(), self.env.scale()));
        *slot = Some(made.clone());
        Ok(Some(made))
    }

    /// The environment-map files (the scene's, objects' sphere maps) that had negative or
    /// non-finite values set to 0 on reading, with how many: a program should say so.
    pub fn clamped_inputs(&self) -> &[(std::path::PathBuf, u64)] {
        &self.clamped
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        self.scene
    }

    /// The scene's environment, ready to sample.
    pub fn environment(&self) -> &SceneEnvironment {
        &self.env
    }

    /// The scene's environment as the frame samples it: as loaded, or resampled into the
    /// projection `options` asks for.
    fn scene_env(&self, camera: &Camera, options: &FrameOptions) -> Result<ObjectEnv, RenderError> {
        let held = held_projection(&self.scene.settings, options, self.env.shape());
        let Some((projection, size)) = held else {
            return Ok(ObjectEnv {
                env: self.env.shared_sampler(),
                coordinates: Coordinates::Direction,
            });
        };
        let view = match projection {
            Projection::Sphere => Some(view_rotation(camera.eye, camera.target, camera.up)?),
            _ => None,
        };
        let key = ProjectionKey {
            projection,
            size,
            view,
        };
        let mut cache = self.cached_projection.lock().expect("cache lock");
        if let Some((k, e)) = &*cache
            && *k == key
        {
            return Ok(e.clone());
        }
        let opts = envmap::ConvertOptions {
            view: view.unwrap_or(Mat3::IDENTITY),
            ..envmap::ConvertOptions::default()
        };
        let mut map = envmap::convert(
            &self.env,
            projection,
            envmap::equivalent_size(size, projection),
            &opts,
        )?;
        map.build_mips();
        map.set_texels(self.env.texels());
        let env = match map {
            envmap::EnvMapImage::Sphere(m) => sphere_env(m),
            other => ObjectEnv {
                env: other.into_shared(),
                coordinates: Coordinates::Direction,
            },
        };
        *cache = Some((key, env.clone()));
        Ok(env)
    }

    /// The environments of the objects for a frame seen from `camera`: fixed ones as
    /// prepared, per-view sphere maps made for this view, dynamic cube maps rendered.
    fn object_envs(
        &self,
        camera: &Camera,
        options: &FrameOptions,
        scene_env: &ObjectEnv,
        shadows: Option<&ShadowMaps>,
    ) -> Result<ObjectEnvs, RenderError> {
        let mut envs = Vec::with_capacity(self.plans.len());
        let mut cubes = vec![None; self.plans.len()];
        for (index, plan) in self.plans.iter().enumerate() {
            envs.push(match plan {
                EnvPlan::None => None,
                EnvPlan::Scene => Some(scene_env.clone()),
                EnvPlan::Fixed(e) => Some(e.clone()),
                EnvPlan::PerViewSphere { size, bits } => {
                    let view = view_rotation(camera.eye, camera.target, camera.up)?;
                    Some(sphere_env(self.env.sphere_map(*size, view, *bits)?))
                }
                EnvPlan::DynamicCube { size, refresh, .. } => {
                    let cube = self.dynamic_cube(index, *size, *refresh, options, shadows)?;
                    cubes[index] = Some(cube.clone());
                    Some(ObjectEnv {
                        env: cube,
                        coordinates: Coordinates::Direction,
                    })
                }
            });
        }
        Ok((envs, cubes))
    }

    /// The dynamic cube map of object `index`: rendered from its centre, itself hidden.
    fn dynamic_cube(
        &self,
        index: usize,
        size: u32,
        refresh: bool,
        options: &FrameOptions,
        shadows: Option<&ShadowMaps>,
    ) -> Result<Arc<CubeMap>, RenderError> {
        let shadowed = shadows.is_some();
        if !refresh
            && let Some((s, c)) = &self.cached_cubes.lock().expect("cache lock")[index]
            && *s == shadowed
        {
            return Ok(c.clone());
        }
        let centre = self.scene.objects[index].center();
        let cube = Arc::new(self.render_cube(
            centre,
            size,
            &[index],
            options,
            &mut PassLog::none(),
            "",
            shadows,
        )?);
        if !refresh {
            self.cached_cubes.lock().expect("cache lock")[index] = Some((shadowed, cube.clone()));
        }
        Ok(cube)
    }

    /// Whether a frame shows only what its camera's frustum holds (no mirrors, no dynamic
    /// cube maps, no probes): a directional light's map may then be fitted to the frustum.
    fn sees_only_the_frustum(&self) -> bool {
        self.scene.mirrors.is_empty()
            && self.scene.probes.is_empty()
            && !self
                .plans
                .iter()
                .any(|p| matches!(p, EnvPlan::DynamicCube { .. }))
    }

    /// The shadow maps of a frame seen from `camera` (with its `aspect`), `None` when shadows
    /// are off; each map is handed to `log` as a pass. A directional light's map is fitted
    /// to the frustum when the frame shows nothing beyond it, else to the whole scene. Maps
    /// fitted as the last ones were are those maps, not drawn again, except while passes are
    /// recorded (each frame's passes are complete).
    pub fn shadow_maps(
        &self,
        camera: Option<(&Camera, f32)>,
        options: &FrameOptions,
        log: &mut PassLog<'_>,
    ) -> Result<Option<Arc<ShadowMaps>>, RenderError> {
        if !options.shadows(&self.scene.settings) || self.scene.lights.is_empty() {
            return Ok(None);
        }
        let fit = camera.filter(|_| self.sees_only_the_frustum());
        let key: ShadowFit = fit.map(|(c, a)| (c.clone(), a));
        let mut cache = self
            .cached_shadows
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if !log.is_recording()
            && let Some((k, maps)) = cache.as_ref()
            && *k == key
        {
            return Ok(Some(maps.clone()));
        }
        // The old maps go before the new are drawn: one set is held at a time.
        *cache = None;
        let maps = Arc::new(self.draw_shadow_maps(fit, log)?);
        *cache = Some((key, maps.clone()));
        Ok(Some(maps))
    }

    /// Draws the shadow maps of the scene's lights anew, fitted to `fit` (a camera and its
    /// aspect ratio) or, with `None`, to the whole scene, each handed to `log`: what
    /// [`Renderer::shadow_maps`] does when it has no maps fitted the same way.
    pub fn draw_shadow_maps(
        &self,
        fit: Option<(&Camera, f32)>,
        log: &mut PassLog<'_>,
    ) -> Result<ShadowMaps, RenderError> {
        ShadowMaps::build(
            self.scene,
            &self.mirror_meshes,
            fit,
            log,
            &self.shadow_targets,
        )
    }

    /// Renders the scene six times (90° square views along ±x, ±y, ±z) from `at` into a
    /// cube map in the OpenGL face convention, leaving out the objects `hidden`. Env-mapped
    /// objects in these views see the static environment (no recursion, no probes).
    pub fn bake_cube(
        &self,
        at: Vec3,
        size: u32,
        hidden: &[usize],
        options: &FrameOptions,
    ) -> Result<CubeMap, RenderError> {
        let maps = self.shadow_maps(None, options, &mut PassLog::none())?;
        self.render_cube(
            at,
            size,
            hidden,
            options,
            &mut PassLog::none(),
            "",
            maps.as_deref(),
        )
    }

    /// [`Renderer::bake_cube`] with the frame's shadow maps, handing each face to `log` as
    /// pass `{name}-{face}` when it records.
    #[allow(clippy::too_many_arguments)]
    fn render_cube(
        &self,
        at: Vec3,
        size: u32,
        hidden: &[usize],
        options: &FrameOptions,
        log: &mut PassLog<'_>,
        name: &str,
        shadows: Option<&ShadowMaps>,
    ) -> Result<CubeMap, RenderError> {
        let mut fb = Framebuffer::new(size, size)?;
        let mut faces = Vec::with_capacity(6);
        for (face, (forward, up)) in crate::cubemap::FACE_VIEWS.into_iter().enumerate() {
            let camera = Camera {
                eye: at,
                target: at + forward,
                up,
                fov_y_degrees: 90.0,
                near: (self.scene.camera.near * 0.1).max(1e-4),
                far: self.scene.camera.far,
                animation: None,
            };
            self.render_with(
                &mut fb,
                &camera,
                options,
                hidden,
                Pass::CubeFace(shadows),
                &mut PassLog::none(),
            )?;
            if log.is_recording() {
                // Shown upright, as the face image holds it (the frame is upside down).
                let upright = crate::cubemap::flipped(&fb)?;
                log.image(
                    &upright,
                    &format!("{name}-{}", envmap::Face::from_index(face).short_name()),
                );
            }
            faces.push(crate::cubemap::face_from_framebuffer(&fb));
        }
        let faces: [envmap::FaceImage; 6] = faces
            .try_into()
            .map_err(|_| RenderError::Unsupported("a cube map has six faces".to_owned()))?;
        let mut cube = CubeMap::from_faces(faces)?;
        cube.build_mips();
        Ok(cube)
    }

    /// The index of the probe named `name` in [`Scene::probes`].
    pub fn probe_index(&self, name: &str) -> Option<usize> {
        self.scene.probes.iter().position(|p| p.name == name)
    }

    /// Captures probe `k` of the scene with faces of `size` (the renderer uses the probe's
    /// own [`scene::Probe::size`]): six views from its capture point without the objects
    /// that use it ([`Scene::hidden_from_probe`]), mirrors to the probe's `mirror_depth`,
    /// each face handed to `log`; with `ibl`, its prefiltered set too
    /// ([`scene::Probe::ibl`]).
    pub fn capture_probe(
        &self,
        k: usize,
        size: u32,
        options: &FrameOptions,
        ibl: bool,
        log: &mut PassLog<'_>,
    ) -> Result<(CubeMap, Option<envmap::ibl::Ibl>), RenderError> {
        let maps = self.shadow_maps(None, options, &mut PassLog::none())?;
        self.capture_probe_with(k, size, options, ibl, log, maps.as_deref())
    }

    /// [`Renderer::capture_probe`] lit by a frame's shadow maps.
    fn capture_probe_with(
        &self,
        k: usize,
        size: u32,
        options: &FrameOptions,
        ibl: bool,
        log: &mut PassLog<'_>,
        shadows: Option<&ShadowMaps>,
    ) -> Result<(CubeMap, Option<envmap::ibl::Ibl>), RenderError> {
        let probe = &self.scene.probes[k];
        let mut options = options.clone();
        if let Some(depth) = probe.mirror_depth {
            options.mirror_depth = Some(depth);
        }
        let hidden = self.scene.hidden_from_probe(k);
        let name = format!("probe-{}", probe.name);
        let cube =
            self.render_cube(probe.position, size, &hidden, &options, log, &name, shadows)?;
        let ibl = if ibl {
            // The chain's level 0 is the capture at the chain's size: its box-filtered mip
            // level when the sizes are a power of two apart, else resampled.
            let want = probe.ibl.size;
            let source = match (0..envmap::Environment::levels(&cube) as usize)
                .find_map(|l| cube.level(l).filter(|c| c.size() == want))
            {
                Some(level) => level,
                None => CubeMap::from_env(&cube, want)?,
            };
            Some(envmap::ibl::compute_from_cube(
                &source,
                &probe.ibl.options(),
                &envmap::NoProgress,
            )?)
        } else {
            None
        };
        Ok((cube, ibl))
    }

    /// Probe `k` as the shaders read it: captured now, or as captured at an earlier frame
    /// when it is captured once.
    fn probe_map(
        &self,
        k: usize,
        options: &FrameOptions,
        log: &mut PassLog<'_>,
        shadows: Option<&ShadowMaps>,
    ) -> Result<Arc<LocalMap>, RenderError> {
        let probe = &self.scene.probes[k];
        let once = probe.refresh == scene::ProbeRefresh::Once;
        if once && let Some(m) = &self.captured.lock().expect("cache lock")[k] {
            return Ok(m.clone());
        }
        let needs_ibl = self.probe_users.iter().enumerate().any(|(i, users)| {
            users.contains(&k) && matches!(self.scene.objects[i].material, Material::Pbr(_))
        });
        let (cube, ibl) =
            self.capture_probe_with(k, probe.size, options, needs_ibl, log, shadows)?;
        let map = Arc::new(LocalMap {
            cube: Arc::new(cube),
            ibl: ibl.map(|i| ShaderIbl::new(&i, Mat3::IDENTITY, 1.0)),
            position: probe.position,
            proxy: probe.proxy,
            influence: Some((probe.influence, probe.blend)),
        });
        if once {
            self.captured.lock().expect("cache lock")[k] = Some(map.clone());
        }
        Ok(map)
    }

    /// The local maps of every object for a frame: its probes (captured as needed), or its
    /// dynamic cube map when that has a proxy.
    fn object_probes(
        &self,
        options: &FrameOptions,
        dynamic_cubes: &[Option<Arc<CubeMap>>],
        log: &mut PassLog<'_>,
        shadows: Option<&ShadowMaps>,
    ) -> Result<Vec<LocalMaps>, RenderError> {
        let mut maps: Vec<Option<Arc<LocalMap>>> = vec![None; self.scene.probes.len()];
        let mut out = Vec::with_capacity(self.plans.len());
        for (index, plan) in self.plans.iter().enumerate() {
            if let EnvPlan::DynamicCube {
                proxy: Some(proxy), ..
            } = plan
                && let Some(Some(cube)) = dynamic_cubes.get(index)
            {
                out.push(LocalMaps::from(vec![Arc::new(LocalMap {
                    cube: cube.clone(),
                    ibl: None,
                    position: self.scene.objects[index].center(),
                    proxy: Some(*proxy),
                    influence: None,
                })]));
                continue;
            }
            let mut list = Vec::new();
            for &k in &self.probe_users[index] {
                if maps[k].is_none() {
                    maps[k] = Some(self.probe_map(k, options, log, shadows)?);
                }
                list.extend(maps[k].clone());
            }
            out.push(LocalMaps::from(list));
        }
        Ok(out)
    }

    /// Renders one frame of the scene from `camera` into `fb` (cleared first).
    pub fn render(
        &self,
        fb: &mut Framebuffer,
        camera: &Camera,
        options: &FrameOptions,
    ) -> Result<FrameStats, RenderError> {
        self.render_with(fb, camera, options, &[], Pass::Frame, &mut PassLog::none())
    }

    /// [`Renderer::render`], handing the framebuffer to `on_pass` after every pass (named
    /// in order, e.g. `03-L1-mirror-depth-clear`), to show how the algorithms build a frame.
    pub fn render_passes(
        &self,
        fb: &mut Framebuffer,
        camera: &Camera,
        options: &FrameOptions,
        on_pass: &mut dyn FnMut(&str, &Framebuffer),
    ) -> Result<FrameStats, RenderError> {
        self.render_with(
            fb,
            camera,
            options,
            &[],
            Pass::Frame,
            &mut PassLog::new(on_pass),
        )
    }

    fn render_with(
        &self,
        fb: &mut Framebuffer,
        camera: &Camera,
        options: &FrameOptions,
        hidden: &[usize],
        pass: Pass<'_>,
        log: &mut PassLog<'_>,
    ) -> Result<FrameStats, RenderError> {
        let aspect = fb.width() as f32 / fb.height() as f32;
        // The maps are drawn once a frame, before everything that is lit by them (dynamic
        // cube maps and probe captures included); a cube map's faces take the frame's.
        let built;
        let shadows = match pass {
            Pass::CubeFace(maps) => maps,
            Pass::Frame => {
                built = self.shadow_maps(Some((camera, aspect)), options, log)?;
                built.as_deref()
            }
        };
        let scene_env = self.scene_env(camera, options)?;
        let (object_envs, object_probes) = if matches!(pass, Pass::Frame) {
            let (envs, cubes) = self.object_envs(camera, options, &scene_env, shadows)?;
            let probes = self.object_probes(options, &cubes, log, shadows)?;
            (envs, probes)
        } else {
            // Inside a cube-map bake or a probe's capture: env-mapped objects reflect the
            // static environment, with no probes.
            let envs = self
                .plans
                .iter()
                .map(|p| match p {
                    EnvPlan::None => None,
                    EnvPlan::Fixed(e) => Some(e.clone()),
                    _ => Some(scene_env.clone()),
                })
                .collect();
            (envs, Vec::new())
        };
        let ibl = self.shader_ibl()?;
        let view_proj = camera.view_projection(aspect);
        let ctx = FrameContext {
            ibl: ibl.as_deref(),
            scene: self.scene,
            sky: &*scene_env.env,
            object_envs: &object_envs,
            view: ViewUniforms {
                view_proj,
                eye: camera.eye,
            },
            inv_view_proj: view_proj.inverse(),
            sampler: Sampler::with_anisotropy(
                options.filter.unwrap_or(Filter::Trilinear),
                options.anisotropy.unwrap_or(self.scene.settings.anisotropy),
            ),
            interp: options
                .envmap_interp
                .unwrap_or(self.scene.settings.envmap_interp),
            hidden,
            object_probes: &object_probes,
            ior: options.ior,
            samples: fb.samples(),
            shadows,
        };
        let settings = &self.scene.settings;
        let algorithm = options.mirrors.unwrap_or(settings.mirrors);
        let depth = options
            .mirror_depth
            .unwrap_or(settings.mirror_depth)
            .min(scene::settings::MAX_MIRROR_DEPTH) as u8;
        let mut frame = Frame::new(fb);
        frame.clear(
            Some(settings.background_color.extend(1.0)),
            Some(1.0),
            Some(0),
        );
        let real = MirrorTransform::IDENTITY;
        let mut passes = MirrorPasses {
            ctx: &ctx,
            meshes: &self.mirror_meshes,
            max_depth: depth,
            log,
        };
        // One arm per algorithm of scene::MirrorAlgorithm's list: a new algorithm is added here
        // (and in crate::mirrors); every front end takes its name from that list.
        match algorithm {
            MirrorAlgorithm::ReflectFirst if !self.scene.mirrors.is_empty() => {
                draw_reflect_first(&mut frame, &mut passes)?;
            }
            // Without mirrors the reflected-first frame is the plain world, as stencil's is.
            MirrorAlgorithm::ReflectFirst | MirrorAlgorithm::Stencil => {
                let Some(worlds) = count_worlds(&ctx, &real, 0, depth, None, MAX_REFLECTED_WORLDS)
                else {
                    return Err(RenderError::Unsupported(format!(
                        "the mirrors at mirror depth {depth} would draw more than \
                     {MAX_REFLECTED_WORLDS} reflected worlds (mirrors that see each other \
                     multiply them at every level): lower the mirror depth (--mirror-depth \
                     or mirror_depth in [settings])"
                    )));
                };
                let triangles = self.scene.triangle_count() as u64;
                let drawn = (worlds as u64 + 1).saturating_mul(triangles);
                if drawn > MAX_TRIANGLES_PER_FRAME {
                    return Err(RenderError::Unsupported(format!(
                        "the mirrors at mirror depth {depth} draw the scene's {triangles} \
                         triangles in {worlds} reflected worlds besides the real one: {drawn} \
                         triangles, more than the {MAX_TRIANGLES_PER_FRAME} one frame may draw \
                         (minutes of work); lower the mirror depth (--mirror-depth or \
                         mirror_depth in [settings]) or use lighter meshes"
                    )));
                }
                let world_lights = lights(self.scene, &real);
                draw_world(&mut frame, &ctx, &world_lights, &real, None)?;
                passes.log.pass(&mut frame, "world");
                draw_stencil(&mut frame, &mut passes)?;
                // The tint passes put every stencil back to 0: leave the levels the mirrors
                // marked instead, for the buffers shown after the frame.
                frame.stencil_from_notes();
            }
        }
        // The frame's samples are resolved as they are written back: what is read of the
        // framebuffer now is the image (and sample 0's depth and stencil).
        Ok(frame.finish_resolved())
    }
}

fn sphere_env(map: SphereMap) -> ObjectEnv {
    let view = map.view();
    ObjectEnv {
        env: Arc::new(map),
        coordinates: Coordinates::SphereUv(view),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_cube_is_the_nearest_power_of_two_to_the_resolution() {
        // ⌈W/π⌉ of 1k, 2k, 4k and 8k panoramas; the boundary between 256 and 512 is
        // 256·√2 = 362.04.
        for (n, want) in [
            (326, 256),
            (362, 256),
            (363, 512),
            (652, 512),
            (1304, 1024),
            (2608, 2048),
            (100_000, MAX_DEFAULT_CUBE_SIZE),
            (1, 1),
            (3, 4),
            (0, 1),
        ] {
            assert_eq!(default_cube_size(n), want, "{n}");
        }
    }

    #[test]
    fn the_held_projection_follows_options_then_settings_then_the_map() {
        let panorama = MapShape {
            projection: Projection::Equirect,
            gl_cube: false,
            baked: false,
            cube_equivalent: 326,
        };
        let cube = MapShape {
            projection: Projection::Cube,
            gl_cube: true,
            ..panorama
        };
        let baked = MapShape {
            baked: true,
            ..panorama
        };
        let mut settings = scene::Settings::default();
        let none = FrameOptions::default();
        assert_eq!(
            held_projection(&settings, &none, Some(panorama)),
            Some((Projection::Cube, 256))
        );
        assert_eq!(held_projection(&settings, &none, Some(cube)), None);
        assert_eq!(held_projection(&settings, &none, Some(baked)), None);
        assert_eq!(held_projection(&settings, &none, None), None, "procedural");
        let as_loaded = FrameOptions {
            projection: Some(EnvProjection(None)),
            ..FrameOptions::default()
        };
        assert_eq!(held_projection(&settings, &as_loaded, Some(panorama)), None);
        let octahedral = FrameOptions {
            projection: Some(EnvProjection(Some(Projection::Octahedral))),
            ..FrameOptions::default()
        };
        assert_eq!(
            held_projection(&settings, &octahedral, None),
            Some((Projection::Octahedral, 512))
        );
        // The scene's settings, then the options over them.
        settings.projection_size = Some(100);
        assert_eq!(
            held_projection(&settings, &none, Some(panorama)),
            Some((Projection::Cube, 100))
        );
        settings.projection = Some(EnvProjection(None));
        assert_eq!(held_projection(&settings, &none, Some(panorama)), None);
        let sized = FrameOptions {
            projection_size: Some(64),
            ..octahedral
        };
        assert_eq!(
            held_projection(&settings, &sized, Some(panorama)),
            Some((Projection::Octahedral, 64))
        );
    }
}
