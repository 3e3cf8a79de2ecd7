//! The pipeline's stages at 1920x1080: clears, vertex work + clipping + setup + binning of a
//! 16k-triangle sphere, fill rate of full-screen triangles (plain, depth-rejected, blended,
//! stencil-tested), and a small lit-like scene end to end.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Mat4, Vec3, Vec4};
use raster::{
    Blend, ClipVertex, ColorMask, CompareFunc, CullMode, DepthState, DrawState, Fragment, Frame,
    Framebuffer, Shader, StencilOp, StencilState,
};

const W: u32 = 1920;
const H: u32 = 1080;

/// A UV sphere (positions and normals) of `seg` x `rings`.
fn sphere(seg: u32, rings: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..=rings {
        let t = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=seg {
            let f = std::f32::consts::TAU * j as f32 / seg as f32;
            p.push(Vec3::new(t.sin() * f.sin(), t.cos(), t.sin() * f.cos()));
        }
    }
    let mut tris = Vec::new();
    let id = |i: u32, j: u32| i * (seg + 1) + j;
    for i in 0..rings {
        for j in 0..seg {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (p, tris)
}

/// Normal-shaded mesh, standing in for a lit surface.
struct Lit<'a> {
    positions: &'a [Vec3],
    mvp: Mat4,
}

impl Shader for Lit<'_> {
    type Varyings = Vec3;
    fn vertex(&self, i: u32) -> ClipVertex<Vec3> {
        let p = self.positions[i as usize];
        ClipVertex {
            position: self.mvp * p.extend(1.0),
            varyings: p,
        }
    }
    fn fragment(&self, f: &Fragment<Vec3>) -> Option<Vec4> {
        let n = f.varyings.normalize();
        let l = Vec3::new(-0.32444, 0.81111, 0.48666);
        Some((Vec3::new(0.8, 0.3, 0.2) * (0.15 + n.dot(l).max(0.0))).extend(1.0))
    }
}

/// A constant colour over a full-screen triangle.
struct Fill(f32, Vec4);

impl Shader for Fill {
    type Varyings = ();
    fn vertex(&self, i: u32) -> ClipVertex<()> {
        let p = [[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]][i as usize];
        ClipVertex {
            position: Vec4::new(p[0], p[1], self.0, 1.0),
            varyings: (),
        }
    }
    fn fragment(&self, _: &Fragment<()>) -> Option<Vec4> {
        Some(self.1)
    }
}

fn camera() -> Mat4 {
    let proj = glam::camera::rh::proj::directx::perspective(
        45f32.to_radians(),
        W as f32 / H as f32,
        0.1,
        100.0,
    );
    let view = glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 0.6, 3.2), Vec3::ZERO, Vec3::Y);
    proj * view
}

fn benches(c: &mut Criterion) {
    let mut fb = Framebuffer::new(W, H).unwrap();
    let (pos, tris) = sphere(128, 64);
    let mvp = camera();

    c.bench_function("clear 1920x1080", |b| {
        b.iter(|| {
            let mut frame = Frame::new(&mut fb);
            frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
            frame.finish()
        })
    });

    let lit_state = DrawState {
        cull: CullMode::Back,
        ..DrawState::default()
    };
    c.bench_function("sphere 16k tris: vertex+clip+setup+binning", |b| {
        b.iter(|| {
            let mut frame = Frame::new(&mut fb);
            frame
                .draw(
                    &lit_state,
                    Lit {
                        positions: &pos,
                        mvp,
                    },
                    pos.len() as u32,
                    &tris,
                )
                .unwrap();
            // Dropped without executing: only the front end is timed.
            frame.stats()
        })
    });

    c.bench_function("sphere 16k tris: full frame", |b| {
        b.iter(|| {
            let mut frame = Frame::new(&mut fb);
            frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
            frame
                .draw(
                    &lit_state,
                    Lit {
                        positions: &pos,
                        mvp,
                    },
                    pos.len() as u32,
                    &tris,
                )
                .unwrap();
            frame.finish()
        })
    });

    let fill = |name: &str, state: DrawState, z: f32, c: &mut Criterion, prefill: bool| {
        let mut fb = Framebuffer::new(W, H).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| {
                let mut frame = Frame::new(&mut fb);
                frame.clear(Some(Vec4::ZERO), Some(1.0), Some(1));
                if prefill {
                    frame
                        .draw(&DrawState::default(), Fill(0.1, Vec4::ONE), 3, &[[0, 1, 2]])
                        .unwrap();
                }
                frame
                    .draw(&state, Fill(z, Vec4::splat(0.5)), 3, &[[0, 1, 2]])
                    .unwrap();
                frame.finish()
            })
        });
    };
    fill(
        "fill: depth less + write",
        DrawState::default(),
        0.5,
        c,
        false,
    );
    fill(
        "fill: depth-rejected behind a full-screen layer",
        DrawState::default(),
        0.5,
        c,
        true,
    );
    fill(
        "fill: alpha blended, no depth",
        DrawState {
            depth: DepthState::DISABLED,
            blend: Some(Blend::ALPHA_OVER),
            ..DrawState::default()
        },
        0.5,
        c,
        false,
    );
    fill(
        "fill: stencil equal + incr, colour off",
        DrawState {
            stencil: Some(StencilState::new(
                CompareFunc::Equal,
                1,
                StencilOp::IncrClamp,
            )),
            color_mask: ColorMask::NONE,
            depth: DepthState {
                func: CompareFunc::Less,
                write: false,
            },
            ..DrawState::default()
        },
        0.5,
        c,
        false,
    );
}

criterion_group! {
    name = pipeline;
    config = Criterion::default().sample_size(20);
    targets = benches
}
criterion_main!(pipeline);
