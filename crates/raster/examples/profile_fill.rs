//! Renders full-screen fills and a sphere, for profiling the pipeline with an instruction
//! counter (`valgrind --tool=callgrind`), where timings are too noisy.

use glam::{Vec3, Vec4};
use raster::{ClipVertex, DrawState, Fragment, Frame, Framebuffer, Shader};

struct Fill(f32, Vec4);

impl Shader for Fill {
    type Varyings = Vec3;
    fn vertex(&self, i: u32) -> ClipVertex<Vec3> {
        let p = [[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]][i as usize];
        ClipVertex {
            position: Vec4::new(p[0], p[1], self.0, 1.0),
            varyings: Vec3::new(p[0], p[1], 1.0),
        }
    }
    fn fragment(&self, f: &Fragment<Vec3>) -> Option<Vec4> {
        Some(f.varyings.extend(1.0) * self.1)
    }
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let mut fb = Framebuffer::new(1920, 1080).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        for _ in 0..4 {
            let mut frame = Frame::new(&mut fb);
            frame.clear(Some(Vec4::ZERO), Some(1.0), Some(0));
            if mode != "clear" {
                frame
                    .draw(&DrawState::default(), Fill(0.5, Vec4::ONE), 3, &[[0, 1, 2]])
                    .unwrap();
            }
            frame.finish();
        }
    });
    println!("{:?}", fb.color(5, 5));
}
