//! Drawing the world (the objects, then the sky) as seen directly or through a chain of
//! mirrors: the mirror transform `X` moves every object and light, flips the winding when it
//! is a reflection, and maps environment lookups back (docs/conventions.md, the mirror
//! matrix).

use std::sync::Arc;

use envmap::{Environment, Sampler};
use glam::{Mat3, Mat4, Vec4};
use raster::{ClipPlane, CullMode, DepthState, DrawState, Frame, StencilState, Winding};
use scene::{EnvmapInterp, Material, Scene};

use crate::RenderError;
use crate::shaders::{
    Coordinates, EnvMappedShader, Lights, ModelUniforms, Optics, PbrShader, PerPixel, PerVertex,
    PhongShader, ShaderIbl, ShaderLight, SkyShader, ViewUniforms,
};
use crate::shadows::ShadowLookup;

/// The environment an env-mapped object looks up in this frame.
#[derive(Clone)]
pub struct ObjectEnv {
    /// What is sampled.
    pub env: Arc<dyn Environment>,
    /// Directions, or sphere-map coordinates of a map made for the given view.
    pub coordinates: Coordinates,
}

/// What every pass of a frame shares.
pub struct FrameContext<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// What the sky shows: the scene's environment.
    pub sky: &'a dyn Environment,
    /// The environment of each object (`None` for lit objects).
    pub object_envs: &'a [Option<ObjectEnv>],
    /// The camera's view.
    pub view: ViewUniforms,
    /// Inverse of `view.view_proj`, for full-screen passes.
    pub inv_view_proj: Mat4,
    /// Environment filtering.
    pub sampler: Sampler,
    /// Env-map coordinates per pixel or per vertex.
    pub interp: EnvmapInterp,
    /// Objects left out (the one a dynamic cube map is rendered for, the users of a
    /// probe being captured).
    pub hidden: &'a [usize],
    /// The local cube maps each object blends with its environment (reflection probes,
    /// a parallax-corrected dynamic cube map); empty for most.
    pub object_probes: &'a [crate::probes::LocalMaps],
    /// Overrides the index of refraction of every glass material.
    pub ior: Option<scene::Ior>,
    /// The image-based lighting of `pbr` materials (`None` when the scene has none).
    pub ibl: Option<&'a ShaderIbl>,
    /// The framebuffer's samples per pixel: the positions procedural patterns are evaluated
    /// at.
    pub samples: raster::SampleCount,
    /// The lights' shadow maps (`None` when shadows are off).
    pub shadows: Option<&'a crate::shadows::ShadowMaps>,
}

/// A world seen through mirrors: the product of their reflections and, when drawn inside a
/// mirror, the plane (in final world coordinates) points must be in front of to be drawn.
#[derive(Clone, Copy, Debug)]
pub struct MirrorTransform {
    /// The product `X` of the mirrors' reflection matrices (identity for the real world).
    pub reflection: Mat4,
    /// Keep points where `plane · (p, 1) >= 0`.
    pub clip: Option<Vec4>,
}

impl MirrorTransform {
    /// The real world.
    pub const IDENTITY: MirrorTransform = MirrorTransform {
        reflection: Mat4::IDENTITY,
        clip: None,
    };

    /// Whether the transform reflects (an odd number of mirrors): the winding flips.
    pub fn is_reflection(&self) -> bool {
        front_face(self.reflection) == Winding::Clockwise
    }
}

/// The winding of front faces for a mesh drawn with `model`: every reflection in it (a mirror
/// in the chain, a negative scale) flips the winding; what counts is the sign of the whole
/// determinant.
pub(crate) fn front_face(model: Mat4) -> Winding {
    if Mat3::from_mat4(model).determinant() < 0.0 {
        Winding::Clockwise
    } else {
        Winding::CounterClockwise
    }
}

/// The draw state of the world's meshes under a mirror transform and stencil test; each draw
/// sets its own [`front_face`].
pub(crate) fn mesh_state(
    ctx: &FrameContext<'_>,
    world: &MirrorTransform,
    stencil: Option<StencilState>,
) -> DrawState {
    DrawState {
        depth: DepthState::LESS,
        stencil,
        cull: CullMode::Back,
        clip_planes: world
            .clip
            .map(|p| vec![ClipPlane::from_world(p, ctx.view.view_proj)])
            .unwrap_or_default(),
        ..DrawState::default()
    }
}

/// Records the objects of the world seen through `world`, then the sky (when the scene draws
/// its background), all limited by `stencil`.
pub(crate) fn draw_world<'a>(
    frame: &mut Frame<'a>,
    ctx: &'a FrameContext<'a>,
    lights: &Lights,
    world: &MirrorTransform,
    stencil: Option<StencilState>,
) -> Result<(), RenderError> {
    let base_state = mesh_state(ctx, world, stencil);
    let env_from_world = Mat3::from_mat4(world.reflection).transpose();
    // A mirror's reflection is its own inverse, but a chain of them is not.
    let env_from_world_point = world.reflection.inverse();
    // The reflected world is lit as the real one: its shadows are looked up there.
    let shadows = ctx.shadows.filter(|m| m.any()).map(|maps| ShadowLookup {
        maps,
        real_from_drawn: env_from_world_point,
    });
    for (index, object) in ctx.scene.objects.iter().enumerate() {
        if ctx.hidden.contains(&index) {
            continue;
        }
        let probes: &[_] = ctx.object_probes.get(index).map_or(&[], |p| &p[..]);
        let model_matrix = world.reflection * object.transform;
        let state = DrawState {
            front_face: front_face(model_matrix),
            ..base_state.clone()
        };
        let model = ModelUniforms::new(model_matrix);
        let mesh = &*object.mesh;
        let (count, tris) = (mesh.positions.len() as u32, &mesh.triangles[..]);
        let optics = match &object.material {
            Material::Phong(material) => {
                let shader = PhongShader {
                    mesh,
                    model,
                    view: ctx.view,
                    lights: lights.clone(),
                    material,
                    samples: ctx.samples,
                    shadows,
                };
                frame.draw(&state, shader, count, tris)?;
                continue;
            }
            Material::Pbr(material) => {
                let Some(ibl) = ctx.ibl else {
                    return Err(RenderError::Unsupported(format!(
                        "object {} has no image-based lighting prepared",
                        object.name
                    )));
                };
                let shader = PbrShader {
                    mesh,
                    model,
                    view: ctx.view,
                    lights: lights.clone(),
                    shadows,
                    material,
                    ibl,
                    env_from_world,
                    sky: ctx.sky,
                    sampler: ctx.sampler,
                    dfg: ibl.dfg.row(material.roughness),
                    untextured: [material.sample_at(&scene::texture::TexCoords::default()); 4],
                    probes,
                    env_from_world_point,
                    handedness: if front_face(model_matrix) == Winding::Clockwise {
                        -1.0
                    } else {
                        1.0
                    },
                };
                frame.draw(&state, shader, count, tris)?;
                continue;
            }
            Material::Mirror(m) => Optics::Reflect { tint: m.tint },
            Material::Glass(g) => Optics::Refract {
                tint: g.tint,
                ior: ctx.ior.unwrap_or(g.ior).rgb(),
                dispersive: ctx.ior.unwrap_or(g.ior).is_dispersive(),
                fresnel: g.fresnel,
                exit: match g.interfaces {
                    scene::Interfaces::Single => None,
                    scene::Interfaces::Double => {
                        let b = object.world_bounds();
                        let c = world.reflection.transform_point3(b.center());
                        Some((c, 0.5 * b.size().max_element()))
                    }
                },
            },
        };
        let Some(Some(oe)) = ctx.object_envs.get(index) else {
            return Err(RenderError::Unsupported(format!(
                "object {} has no environment prepared",
                object.name
            )));
        };
        let shader = EnvMappedShader {
            mesh,
            model,
            view: ctx.view,
            env: &*oe.env,
            env_from_world,
            optics,
            coordinates: oe.coordinates,
            sampler: ctx.sampler,
            probes,
            env_from_world_point,
        };
        match ctx.interp {
            EnvmapInterp::Pixel => frame.draw(&state, PerPixel(shader), count, tris)?,
            EnvmapInterp::Vertex => frame.draw(&state, PerVertex(shader), count, tris)?,
        }
    }
    if ctx.scene.settings.background {
        draw_sky(frame, ctx, world, stencil)?;
    } else if stencil.is_some() {
        // A world seen in a mirror has the background colour behind it, as the real world
        // has from the clear: without this the real world drawn earlier would show through.
        let state = DrawState {
            depth: DepthState {
                func: raster::CompareFunc::LessEqual,
                write: false,
            },
            stencil,
            ..DrawState::default()
        };
        let color = ctx.scene.settings.background_color.extend(1.0);
        frame.draw(
            &state,
            crate::shaders::FlatShader::fullscreen(color),
            3,
            &[[0, 1, 2]],
        )?;
    }
    Ok(())
}

/// Records the sky behind everything drawn so far (depth `LessEqual` at the far plane).
pub(crate) fn draw_sky<'a>(
    frame: &mut Frame<'a>,
    ctx: &'a FrameContext<'a>,
    world: &MirrorTransform,
    stencil: Option<StencilState>,
) -> Result<(), RenderError> {
    let state = DrawState {
        depth: DepthState {
            func: raster::CompareFunc::LessEqual,
            write: false,
        },
        stencil,
        ..DrawState::default()
    };
    frame.draw(
        &state,
        SkyShader {
            inv_view_proj: ctx.inv_view_proj,
            eye: ctx.view.eye,
            env: ctx.sky,
            env_from_world: Mat3::from_mat4(world.reflection).transpose(),
            sampler: ctx.sampler,
        },
        3,
        &[[0, 1, 2]],
    )?;
    Ok(())
}

/// The scene's lights as shaders see them through `world`.
pub(crate) fn lights(scene: &Scene, world: &MirrorTransform) -> Lights {
    scene
        .lights
        .iter()
        .map(|l| ShaderLight::from_scene(l, world.reflection))
        .collect()
}
