//! Cube-map generation by rendering: the six 90° views of the OpenGL face convention.

use envmap::FaceImage;
use glam::Vec3;
use raster::Framebuffer;

/// View direction and up vector of each face, in GL order +X −X +Y −Y +Z −Z: the classic
/// table for rendering cube faces (the up vectors point down the face's t axis, because a
/// cube face's t grows downward while our camera's NDC y grows upward; see
/// `face_from_framebuffer`).
pub const FACE_VIEWS: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Y),
    (Vec3::NEG_X, Vec3::NEG_Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::NEG_Z),
    (Vec3::Z, Vec3::NEG_Y),
    (Vec3::NEG_Z, Vec3::NEG_Y),
];

/// A rendered face as a cube-map face image. With the up vectors of [`FACE_VIEWS`] the
/// rendered picture is the face turned upside down (OpenGL reads its render targets from the
/// bottom row), so rows are reversed: row 0 of the face is the bottom row of the frame.
pub fn face_from_framebuffer(fb: &Framebuffer) -> FaceImage {
    let (w, h) = (fb.width(), fb.height());
    let colors = fb.color_buffer();
    let mut data = Vec::with_capacity((w * h * 3) as usize);
    for row in (0..h).rev() {
        for c in &colors[(row * w) as usize..((row + 1) * w) as usize] {
            data.extend_from_slice(&[c.x, c.y, c.z]);
        }
    }
    FaceImage::from_raw(w, h, data).expect("buffer size matches")
}

/// A copy of `fb` (colour, depth and stencil of each pixel) with its rows reversed: a
/// rendered face the right way up, for showing it.
pub fn flipped(fb: &Framebuffer) -> Result<Framebuffer, raster::RasterError> {
    let (w, h) = (fb.width(), fb.height());
    let mut out = Framebuffer::new(w, h)?;
    for y in 0..h {
        for x in 0..w {
            let from = h - 1 - y;
            out.set_color(x, y, fb.color(x, from));
            out.set_depth(x, y, fb.depth(x, from));
            out.set_stencil(x, y, fb.stencil(x, from));
        }
    }
    Ok(out)
}
