//! A small glTF 2.0 writer for tests and the textured example: meshes with any attributes,
//! materials as JSON, and images embedded (buffer view or `data:` URI) or as files. JSON is
//! written by hand (the fields are few and fixed), the binary buffer in little-endian.
#![allow(dead_code)]

use glam::{Vec2, Vec3, Vec4};

/// A document being built.
#[derive(Default)]
pub struct Gltf {
    bin: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
    images: Vec<String>,
    samplers: Vec<String>,
    textures: Vec<String>,
    materials: Vec<String>,
    meshes: Vec<String>,
    nodes: Vec<String>,
    extensions_used: Vec<String>,
}

/// A mesh's vertex data.
pub struct Vertices<'a> {
    pub positions: &'a [Vec3],
    pub normals: Option<&'a [Vec3]>,
    pub uvs: Option<&'a [Vec2]>,
    pub uvs1: Option<&'a [Vec2]>,
    pub tangents: Option<&'a [Vec4]>,
    pub triangles: &'a [[u32; 3]],
}

impl Gltf {
    /// A buffer view of `bytes` (4-byte aligned).
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#,
            bytes.len()
        ));
        self.views.len() - 1
    }

    fn accessor(&mut self, floats: &[f32], n: usize, ty: &str, minmax: bool) -> usize {
        let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let count = floats.len() / n;
        let bounds = if minmax {
            let (mut lo, mut hi) = (vec![f32::INFINITY; n], vec![f32::NEG_INFINITY; n]);
            for c in floats.chunks(n) {
                for k in 0..n {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            format!(r#", "min": {lo:?}, "max": {hi:?}"#)
        } else {
            String::new()
        };
        self.accessors.push(format!(
            r#"{{"bufferView": {view}, "componentType": 5126, "count": {count}, "type": "{ty}"{bounds}}}"#
        ));
        self.accessors.len() - 1
    }

    /// A mesh of one primitive with `material`, placed by a node of its own; returns the
    /// mesh index.
    pub fn mesh(&mut self, name: &str, v: &Vertices, material: Option<usize>) -> usize {
        self.mesh_at(name, v, material, Vec3::ZERO)
    }

    /// [`Gltf::mesh`], its node translated by `at`.
    pub fn mesh_at(
        &mut self,
        name: &str,
        v: &Vertices,
        material: Option<usize>,
        at: Vec3,
    ) -> usize {
        let mut attrs = Vec::new();
        let flat3 = |a: &[Vec3]| a.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>();
        let flat2 = |a: &[Vec2]| a.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>();
        let p = self.accessor(&flat3(v.positions), 3, "VEC3", true);
        attrs.push(format!(r#""POSITION": {p}"#));
        if let Some(n) = v.normals {
            let a = self.accessor(&flat3(n), 3, "VEC3", false);
            attrs.push(format!(r#""NORMAL": {a}"#));
        }
        if let Some(t) = v.uvs {
            let a = self.accessor(&flat2(t), 2, "VEC2", false);
            attrs.push(format!(r#""TEXCOORD_0": {a}"#));
        }
        if let Some(t) = v.uvs1 {
            let a = self.accessor(&flat2(t), 2, "VEC2", false);
            attrs.push(format!(r#""TEXCOORD_1": {a}"#));
        }
        if let Some(t) = v.tangents {
            let f: Vec<f32> = t.iter().flat_map(|p| p.to_array()).collect();
            let a = self.accessor(&f, 4, "VEC4", false);
            attrs.push(format!(r#""TANGENT": {a}"#));
        }
        let idx: Vec<u8> = v
            .triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let view = self.view(&idx);
        self.accessors.push(format!(
            r#"{{"bufferView": {view}, "componentType": 5125, "count": {}, "type": "SCALAR"}}"#,
            v.triangles.len() * 3
        ));
        let indices = self.accessors.len() - 1;
        let material = material.map_or_else(String::new, |m| format!(r#", "material": {m}"#));
        self.meshes.push(format!(
            r#"{{"name": "{name}", "primitives": [{{"attributes": {{{}}}, "indices": {indices}{material}}}]}}"#,
            attrs.join(", ")
        ));
        let mesh = self.meshes.len() - 1;
        let t = if at == Vec3::ZERO {
            String::new()
        } else {
            format!(r#", "translation": [{}, {}, {}]"#, at.x, at.y, at.z)
        };
        self.nodes
            .push(format!(r#"{{"name": "{name}", "mesh": {mesh}{t}}}"#));
        mesh
    }

    /// An image held in a buffer view.
    pub fn image_in_buffer(&mut self, bytes: &[u8], mime: &str) -> usize {
        let view = self.view(bytes);
        self.images
            .push(format!(r#"{{"bufferView": {view}, "mimeType": "{mime}"}}"#));
        self.images.len() - 1
    }

    /// An image as a `data:` URI.
    pub fn image_data_uri(&mut self, bytes: &[u8], mime: &str) -> usize {
        self.images.push(format!(
            r#"{{"uri": "data:{mime};base64,{}"}}"#,
            base64(bytes)
        ));
        self.images.len() - 1
    }

    /// An image as a file (the URI as written).
    pub fn image_uri(&mut self, uri: &str) -> usize {
        self.images.push(format!(r#"{{"uri": "{uri}"}}"#));
        self.images.len() - 1
    }

    /// A sampler from its JSON fields (`"magFilter": 9728, …`).
    pub fn sampler(&mut self, fields: &str) -> usize {
        self.samplers.push(format!("{{{fields}}}"));
        self.samplers.len() - 1
    }

    /// A texture of `image` with `sampler` (`None`: glTF's default sampler).
    pub fn texture(&mut self, image: usize, sampler: Option<usize>) -> usize {
        let s = sampler.map_or_else(String::new, |s| format!(r#", "sampler": {s}"#));
        self.textures.push(format!(r#"{{"source": {image}{s}}}"#));
        self.textures.len() - 1
    }

    /// A material from its JSON object.
    pub fn material(&mut self, json: &str) -> usize {
        self.materials.push(json.to_owned());
        self.materials.len() - 1
    }

    /// Declares an extension used.
    pub fn uses(&mut self, ext: &str) {
        if !self.extensions_used.iter().any(|e| e == ext) {
            self.extensions_used.push(ext.to_owned());
        }
    }

    /// The binary buffer.
    pub fn bin(&self) -> &[u8] {
        &self.bin
    }

    /// The JSON document, its buffer at `buffer_uri` (`None`: a `data:` URI).
    pub fn json(&self, buffer_uri: Option<&str>) -> String {
        let uri = buffer_uri.map_or_else(
            || format!("data:application/octet-stream;base64,{}", base64(&self.bin)),
            str::to_owned,
        );
        let list = |v: &[String]| v.join(",\n    ");
        let used: Vec<String> = self
            .extensions_used
            .iter()
            .map(|e| format!("\"{e}\""))
            .collect();
        let nodes: Vec<String> = (0..self.nodes.len()).map(|i| i.to_string()).collect();
        format!(
            r#"{{
  "asset": {{"version": "2.0", "generator": "speculum tests/support/gltf_writer.rs"}},
  "extensionsUsed": [{}],
  "scene": 0,
  "scenes": [{{"nodes": [{}]}}],
  "nodes": [
    {}
  ],
  "meshes": [
    {}
  ],
  "materials": [
    {}
  ],
  "textures": [
    {}
  ],
  "samplers": [
    {}
  ],
  "images": [
    {}
  ],
  "buffers": [{{"uri": "{uri}", "byteLength": {}}}],
  "bufferViews": [
    {}
  ],
  "accessors": [
    {}
  ]
}}
"#,
            used.join(", "),
            nodes.join(", "),
            list(&self.nodes),
            list(&self.meshes),
            list(&self.materials),
            list(&self.textures),
            list(&self.samplers),
            list(&self.images),
            self.bin.len(),
            list(&self.views),
            list(&self.accessors),
        )
    }
}

/// PNG bytes of an RGBA8 image (row 0 on top).
pub fn png(width: u32, height: u32, rgba: &[u8]) -> Vec<u8> {
    let img = image::RgbaImage::from_raw(width, height, rgba.to_vec()).expect("w·h·4 bytes");
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("PNG encodes");
    out.into_inner()
}

/// Standard base64 with padding (RFC 4648 §4).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A 2×2 quad in the z = 0 plane facing +z, uv (0, 0) at its top left (glTF's origin), the
/// tangent along +u.
pub fn quad(normal: Vec3) -> ([Vec3; 4], [Vec3; 4], [Vec2; 4], [Vec4; 4]) {
    (
        [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        [normal; 4],
        [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        [Vec4::new(1.0, 0.0, 0.0, 1.0); 4],
    )
}

/// Writes a glTF file of the quad with `material` (JSON) and `images` (PNG bytes, each its
/// own texture with the sampler `sampler`) into `dir`; returns its path.
pub fn write_quad(
    dir: &std::path::Path,
    name: &str,
    normal: Vec3,
    material: &str,
    images: &[Vec<u8>],
    sampler: &str,
) -> std::path::PathBuf {
    let (p, n, uv, t) = quad(normal);
    let mut g = Gltf::default();
    let s = g.sampler(sampler);
    for img in images {
        let i = g.image_in_buffer(img, "image/png");
        g.texture(i, Some(s));
    }
    let m = g.material(material);
    g.mesh(
        "quad",
        &Vertices {
            positions: &p,
            normals: Some(&n),
            uvs: Some(&uv),
            uvs1: None,
            tangents: Some(&t),
            triangles: &[[0, 1, 2], [0, 2, 3]],
        },
        Some(m),
    );
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, g.json(None)).unwrap();
    path
}

/// The normal-map oracle's inputs, shared by the rasterizer's and the tracer's tests: a 2×2
/// normal map of one texel tilted toward +u and toward the image's up, the normal that texel
/// decodes to, the material with the map and the same material without it (grey dielectric,
/// roughness 0.5), and a trilinear sampler.
pub struct NormalMapCase {
    pub map: Vec<u8>,
    pub decoded: Vec3,
    pub mapped: &'static str,
    pub plain: &'static str,
    pub sampler: &'static str,
}

impl NormalMapCase {
    pub fn new() -> NormalMapCase {
        let m = Vec3::new(0.35, 0.45, 0.82).normalize();
        let code = ((m + Vec3::ONE) * 0.5 * 255.0).round();
        let texel = [code.x as u8, code.y as u8, code.z as u8, 255];
        let decoded = (Vec3::new(texel[0] as f32, texel[1] as f32, texel[2] as f32) / 255.0 * 2.0
            - Vec3::ONE)
            .normalize();
        NormalMapCase {
            map: png(2, 2, &texel.repeat(4)),
            decoded,
            mapped: r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0, "roughnessFactor": 0.5}, "normalTexture": {"index": 0}}"#,
            plain: r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0, "roughnessFactor": 0.5}}"#,
            sampler: r#""magFilter": 9729, "minFilter": 9987"#,
        }
    }
}

/// The largest difference of any channel of any pixel.
pub fn max_diff(a: &image::Rgb32FImage, b: &image::Rgb32FImage) -> f32 {
    a.pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| p.0.into_iter().zip(q.0).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f32::max)
}
