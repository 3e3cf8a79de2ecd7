//! Writes `scenes/models/textured/`: a small textured glTF 2.0 model made here from
//! formulas (no third-party asset), for `scenes/textured.toml` and as a test of the glTF
//! texture reader.
//!
//! `cargo run -p scene --example textured_model [-- OUT_DIR]`
//!
//! The model is a tiled cube and a tiled sphere sharing one material's textures:
//! - `basecolor.png` (sRGB): 4x4 glazed tiles in two colours, one gold inlay tile, grey grout;
//! - `metallic-roughness.png` (linear; G roughness, B metal): tiles smooth with a gentle
//!   per-tile variation, grout rough, the inlay metallic;
//! - `normal.png` (linear, tangent space, +Y up): the tiles' bevels, from a height field;
//! - `emissive.png` (sRGB): a thin glowing stripe along one row of grout.
//!
//! The sphere's material is the cube's with `KHR_texture_transform` (scale 4 x 2), so the
//! tiles are square on it.

#[path = "../tests/support/gltf_writer.rs"]
mod gltf_writer;

use std::path::PathBuf;

use glam::{Vec2, Vec3};
use gltf_writer::{Gltf, Vertices, png};

/// Texture size.
const N: u32 = 256;
/// Tiles per side.
const TILES: u32 = 4;
/// Grout half-width and bevel width, in texels.
const GROUT: f32 = 3.0;
const BEVEL: f32 = 7.0;

/// Distance (texels) from the texel centre (x, y) to the nearest grout line, and its tile.
fn tile(x: u32, y: u32) -> (f32, u32, u32) {
    let cell = (N / TILES) as f32;
    let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
    let (lx, ly) = (fx % cell, fy % cell);
    let d = lx.min(cell - lx).min(ly).min(cell - ly);
    (d, x / (N / TILES), y / (N / TILES))
}

/// The tile surface's height: 0 in the grout, rising over the bevel to 1.
fn height(x: f32, y: f32) -> f32 {
    let cell = (N / TILES) as f32;
    let (lx, ly) = (x.rem_euclid(cell), y.rem_euclid(cell));
    let d = lx.min(cell - lx).min(ly).min(cell - ly);
    ((d - GROUT) / BEVEL).clamp(0.0, 1.0)
}

/// A hash in [0, 1) of a tile, for its variation.
fn hash(i: u32, j: u32) -> f32 {
    let mut h = i.wrapping_mul(0x9e37_79b1) ^ j.wrapping_mul(0x85eb_ca77);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    (h % 1000) as f32 / 1000.0
}

fn inlay(i: u32, j: u32) -> bool {
    (i, j) == (2, 1)
}

/// Linear to an sRGB byte (the inverse EOTF, IEC 61966-2-1).
fn srgb_byte(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

fn image(f: impl Fn(u32, u32) -> [u8; 4]) -> Vec<u8> {
    (0..N)
        .flat_map(|y| (0..N).map(move |x| (x, y)))
        .flat_map(|(x, y)| f(x, y))
        .collect()
}

fn main() {
    let out: PathBuf = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models/textured"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&out).expect("create the output folder");

    let base = image(|x, y| {
        let (d, i, j) = tile(x, y);
        let c = if d < GROUT {
            Vec3::splat(0.35)
        } else if inlay(i, j) {
            Vec3::new(1.0, 0.78, 0.34) // gold's F0, as a metal's base colour
        } else if (i + j) % 2 == 0 {
            Vec3::new(0.62, 0.22, 0.12) * (0.85 + 0.3 * hash(i, j))
        } else {
            Vec3::new(0.85, 0.80, 0.68) * (0.9 + 0.2 * hash(i, j))
        };
        [srgb_byte(c.x), srgb_byte(c.y), srgb_byte(c.z), 255]
    });
    let mr = image(|x, y| {
        let (d, i, j) = tile(x, y);
        let (rough, metal) = if d < GROUT {
            (0.9, 0.0)
        } else if inlay(i, j) {
            (0.25, 1.0)
        } else {
            (0.15 + 0.25 * hash(j, i), 0.0)
        };
        [
            0,
            (rough * 255.0f32).round() as u8,
            (metal * 255.0f32).round() as u8,
            255,
        ]
    });
    let normal = image(|x, y| {
        // Central differences of the height (in texels, scaled by the bevel's depth), with
        // image y down: the gradient along −y is +Y of tangent space ("+Y is up").
        let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
        let depth = 4.0;
        let dhdx = (height(fx + 1.0, fy) - height(fx - 1.0, fy)) * 0.5 * depth;
        let dhdy_up = -(height(fx, fy + 1.0) - height(fx, fy - 1.0)) * 0.5 * depth;
        let n = Vec3::new(-dhdx, -dhdy_up, 1.0).normalize();
        let b = |c: f32| ((c * 0.5 + 0.5) * 255.0).round() as u8;
        [b(n.x), b(n.y), b(n.z), 255]
    });
    let emissive = image(|x, y| {
        // The grout line between the second and third rows of tiles, two texels wide.
        let line = (y as i32 - (2 * N / TILES) as i32).abs() <= 1;
        if line && tile(x, y).0 < GROUT {
            [srgb_byte(1.0), srgb_byte(0.45), srgb_byte(0.1), 255]
        } else {
            [0, 0, 0, 255]
        }
    });
    for (name, bytes) in [
        ("basecolor.png", &base),
        ("metallic-roughness.png", &mr),
        ("normal.png", &normal),
        ("emissive.png", &emissive),
    ] {
        std::fs::write(out.join(name), png(N, N, bytes)).expect("write a texture");
    }

    let mut g = Gltf::default();
    g.uses("KHR_texture_transform");
    g.uses("KHR_materials_emissive_strength");
    let images = [
        "basecolor.png",
        "metallic-roughness.png",
        "normal.png",
        "emissive.png",
    ]
    .map(|f| g.image_uri(f));
    // Repeat, trilinear (glTF's numbers: LINEAR 9729, LINEAR_MIPMAP_LINEAR 9987).
    let s = g.sampler(r#""magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497"#);
    let [tb, tmr, tn, te] = images.map(|i| g.texture(i, Some(s)));
    let material = |name: &str, transform: &str| {
        let info = |t: usize| format!(r#"{{"index": {t}{transform}}}"#);
        format!(
            r#"{{"name": "{name}",
      "pbrMetallicRoughness": {{"baseColorTexture": {}, "metallicRoughnessTexture": {},
        "metallicFactor": 1, "roughnessFactor": 1}},
      "normalTexture": {}, "emissiveTexture": {}, "emissiveFactor": [1, 1, 1],
      "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 3}}}}}}"#,
            info(tb),
            info(tmr),
            info(tn),
            info(te)
        )
    };
    let cube_m = g.material(&material("tiles", ""));
    let sphere_m = g.material(&material(
        "tiles on a sphere",
        r#", "extensions": {"KHR_texture_transform": {"scale": [4, 2]}}"#,
    ));
    // The cube's faces (v flipped: the primitives' uvs are v up, glTF's v runs down).
    let flip = |m: &scene::Mesh| -> Vec<Vec2> {
        m.uvs
            .as_ref()
            .expect("the primitives have uvs")
            .iter()
            .map(|u| Vec2::new(u.x, 1.0 - u.y))
            .collect()
    };
    let cube = scene::mesh::primitives::cuboid(Vec3::splat(1.0));
    let cube_uv = flip(&cube);
    g.mesh_at(
        "cube",
        &Vertices {
            positions: &cube.positions,
            normals: Some(&cube.normals),
            uvs: Some(&cube_uv),
            uvs1: None,
            tangents: None,
            triangles: &cube.triangles,
        },
        Some(cube_m),
        Vec3::new(-0.8, 0.5, 0.0),
    );
    // The UV sphere's v already runs from the north pole down, as glTF's does.
    let sphere = scene::mesh::primitives::uv_sphere(0.55, 64, 32);
    let sphere_uv = sphere.uvs.clone().expect("uvs");
    g.mesh_at(
        "sphere",
        &Vertices {
            positions: &sphere.positions,
            normals: Some(&sphere.normals),
            uvs: Some(&sphere_uv),
            uvs1: None,
            tangents: None,
            triangles: &sphere.triangles,
        },
        Some(sphere_m),
        Vec3::new(0.8, 0.55, 0.0),
    );
    std::fs::write(out.join("tiles.bin"), g.bin()).expect("write the buffer");
    std::fs::write(out.join("tiles.gltf"), g.json(Some("tiles.bin"))).expect("write the glTF");
    // Check what was written by reading it back.
    let prims = scene::mesh::gltf::load(&out.join("tiles.gltf"), scene::mesh::obj::Normals::Auto)
        .unwrap_or_else(|e| panic!("the model does not read back: {e}"));
    println!("wrote {} ({} primitives)", out.display(), prims.len());
}
