//! glTF materials as [`Pbr`] and their textures: every metallic-roughness material maps to
//! [`Material::Pbr`] with its factors and textures (`KHR_materials_emissive_strength`,
//! `KHR_materials_ior`, `KHR_materials_transmission`, `KHR_materials_volume`,
//! `KHR_texture_transform`), the images decoded once each (PNG or JPEG, embedded in a `data:`
//! URI or a buffer view, or a file in the model's folder).
//!
//! `baseColorTexture` and `emissiveTexture` are sRGB and decoded to linear light; the others
//! are linear (glTF 2.0 §3.9.2–3.9.5). Image row 0 is uv `v = 0` (glTF's origin is the top-left
//! corner; see [`crate::texture`]).
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};
use gltf::json::Value;

use super::gltf::{decode_base64, err, material_label, resolve_uri};
use crate::error::MeshError;
use crate::material::{Material, Pbr};
use crate::pbr::{PbrTextures, Volume};
use crate::texture::{
    MAX_TEXTURE_TEXELS, MagFilter, MinFilter, Texture, TextureRef, TextureSampler,
    TextureTransform, Wrap,
};

/// The material extensions the mapping reads; a material's other extensions are reported.
const MATERIAL_EXTENSIONS: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
];

/// A decoded image: width, height and its texels still coded (`[0, 1]`, before any sRGB
/// decoding), shared by every texture that uses it.
type Coded = Arc<(u32, u32, Vec<Vec4>)>;

/// Maps a file's materials and loads their textures, each image decoded once and each
/// (texture, colour space) made once, however many materials use it.
pub(super) struct Materials<'a> {
    buffers: &'a [Vec<u8>],
    file: Option<&'a Path>,
    base_dir: Option<&'a Path>,
    images: HashMap<usize, Coded>,
    textures: HashMap<(usize, bool), Arc<Texture>>,
    mapped: HashMap<usize, (Material, Vec<String>)>,
}

/// One texture slot of a material, as the file gives it.
struct Slot<'a> {
    /// glTF's name of the slot (`normalTexture`).
    name: &'static str,
    texture: gltf::Texture<'a>,
    tex_coord: u32,
    /// `KHR_texture_transform` and its `texCoord` override, if any (or why it is not valid).
    transform: Result<Option<(TextureTransform, Option<u32>)>, String>,
    srgb: bool,
}

impl<'a> Materials<'a> {
    pub(super) fn new(
        buffers: &'a [Vec<u8>],
        file: Option<&'a Path>,
        base_dir: Option<&'a Path>,
    ) -> Self {
        Materials {
            buffers,
            file,
            base_dir,
            images: HashMap::new(),
            textures: HashMap::new(),
            mapped: HashMap::new(),
        }
    }

    /// The material mapped to ours (once per material), with what the mapping leaves out,
    /// one line each, naming the material.
    pub(super) fn map(
        &mut self,
        m: &gltf::Material<'_>,
    ) -> Result<(Material, Vec<String>), MeshError> {
        let Some(index) = m.index() else {
            return Ok((Material::Pbr(Box::default()), Vec::new()));
        };
        if let Some(done) = self.mapped.get(&index) {
            return Ok(done.clone());
        }
        let (pbr, notes) = self.map_pbr(m)?;
        let label = material_label(m);
        let notes: Vec<String> = notes
            .into_iter()
            .map(|n| format!("material {label}: {n}"))
            .collect();
        let out = (Material::Pbr(Box::new(pbr)), notes);
        self.mapped.insert(index, out.clone());
        Ok(out)
    }

    /// glTF's metallic-roughness material and its extensions as a [`Pbr`]: every factor and
    /// texture as the specification defines it.
    fn map_pbr<'d>(&mut self, m: &gltf::Material<'d>) -> Result<(Pbr, Vec<String>), MeshError> {
        let mut notes = Vec::new();
        let pbr = m.pbr_metallic_roughness();
        let [r, g, b, _alpha] = pbr.base_color_factor();
        if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
            notes.push(format!(
                "alphaMode {:?} drawn opaque (alpha is not read)",
                m.alpha_mode()
            ));
        }
        let mut other: Vec<&str> = m
            .extensions()
            .into_iter()
            .flat_map(|e| e.keys())
            .map(String::as_str)
            .filter(|k| !MATERIAL_EXTENSIONS.contains(k))
            .collect();
        other.sort_unstable();
        other.dedup();
        if !other.is_empty() {
            notes.push(format!(
                "extension{} {} not supported (ignored)",
                if other.len() > 1 { "s" } else { "" },
                other.join(", ")
            ));
        }
        let emissive_strength = m.emissive_strength().unwrap_or(1.0);
        let volume = m.volume().filter(|v| v.thickness_factor() > 0.0).map(|v| {
            if v.thickness_texture().is_some() {
                notes.push("thicknessTexture not read (thicknessFactor applies)".to_owned());
            }
            Volume {
                thickness: v.thickness_factor(),
                attenuation_color: Vec3::from(v.attenuation_color()),
                attenuation_distance: v.attenuation_distance(),
            }
        });
        let transmission = m.transmission();

        // The gltf crate parses the extension on `textureInfo`; on the normal and occlusion
        // infos it is left as JSON.
        let info = |name, i: gltf::texture::Info<'d>, srgb| Slot {
            name,
            texture: i.texture(),
            tex_coord: i.tex_coord(),
            transform: Ok(i.texture_transform().map(|t| {
                (
                    TextureTransform {
                        offset: Vec2::from(t.offset()),
                        rotation: t.rotation(),
                        scale: Vec2::from(t.scale()),
                    },
                    t.tex_coord(),
                )
            })),
            srgb,
        };
        let label = material_label(m);
        let mut textures = PbrTextures::default();
        let mut load = |slot: Option<Slot<'d>>, notes: &mut Vec<String>| {
            slot.map(|s| self.texture_ref(&s, &label, notes))
                .transpose()
        };
        textures.base_color = load(
            pbr.base_color_texture()
                .map(|i| info("baseColorTexture", i, true)),
            &mut notes,
        )?;
        textures.metallic_roughness = load(
            pbr.metallic_roughness_texture()
                .map(|i| info("metallicRoughnessTexture", i, false)),
            &mut notes,
        )?;
        let normal = m.normal_texture();
        let normal_scale = normal.as_ref().map_or(1.0, |n| n.scale());
        textures.normal = load(
            normal.map(|n| {
                let ext = n.extension_value("KHR_texture_transform");
                json_slot("normalTexture", n.texture(), n.tex_coord(), ext)
            }),
            &mut notes,
        )?;
        let occlusion = m.occlusion_texture();
        let occlusion_strength = occlusion.as_ref().map_or(1.0, |o| o.strength());
        textures.occlusion = load(
            occlusion.map(|o| {
                let ext = o.extension_value("KHR_texture_transform");
                json_slot("occlusionTexture", o.texture(), o.tex_coord(), ext)
            }),
            &mut notes,
        )?;
        textures.emissive = load(
            m.emissive_texture()
                .map(|i| info("emissiveTexture", i, true)),
            &mut notes,
        )?;
        textures.transmission = load(
            m.transmission()
                .and_then(|t| t.transmission_texture())
                .map(|i| info("transmissionTexture", i, false)),
            &mut notes,
        )?;
        let out = Pbr {
            base_color: Vec3::new(r, g, b),
            metallic: pbr.metallic_factor().clamp(0.0, 1.0),
            roughness: pbr.roughness_factor().clamp(0.0, 1.0),
            emissive: Vec3::from(m.emissive_factor()) * emissive_strength.max(0.0),
            ior: m.ior().unwrap_or(1.5),
            occlusion_strength,
            normal_scale,
            transmission: transmission.map_or(0.0, |t| t.transmission_factor().clamp(0.0, 1.0)),
            volume,
            textures,
            ..Pbr::default()
        };
        Ok((out, notes))
    }

    /// How an error about a texture begins: the file, the material, the slot and the image.
    fn context(&self, material: &str, slot: &str, image: &gltf::Image) -> String {
        let file = self
            .file
            .map_or_else(String::new, |f| format!("{}: ", f.display()));
        let what = match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                format!(
                    "images[{}] `{}`",
                    image.index(),
                    crate::error::printable(uri)
                )
            }
            gltf::image::Source::Uri { .. } => format!("images[{}] (a data: URI)", image.index()),
            gltf::image::Source::View { view, .. } => {
                format!("images[{}] (bufferViews[{}])", image.index(), view.index())
            }
        };
        format!("{file}material {material}, {slot}, {what}")
    }

    /// The [`TextureRef`] of a slot: its texture (made once), its set and transform.
    fn texture_ref(
        &mut self,
        slot: &Slot<'_>,
        material: &str,
        notes: &mut Vec<String>,
    ) -> Result<TextureRef, MeshError> {
        let image = slot.texture.source();
        let fail = |this: &Self, why: String| {
            err(format!(
                "{}: {why}",
                this.context(material, slot.name, &image)
            ))
        };
        let (transform, set_override) = match &slot.transform {
            Ok(Some((t, set))) => (Some(*t), *set),
            Ok(None) => (None, None),
            Err(why) => {
                return Err(fail(
                    self,
                    format!("its KHR_texture_transform is not valid: {why}"),
                ));
            }
        };
        if transform.is_some_and(|t| {
            !(t.offset.is_finite() && t.rotation.is_finite() && t.scale.is_finite())
        }) {
            return Err(fail(
                self,
                "its KHR_texture_transform has a number that is not finite".to_owned(),
            ));
        }
        let mut tex_coord = set_override.unwrap_or(slot.tex_coord);
        if tex_coord > 1 {
            notes.push(format!(
                "{} reads TEXCOORD_{tex_coord}; only TEXCOORD_0 and TEXCOORD_1 are read, so it \
                 reads TEXCOORD_0",
                slot.name
            ));
            tex_coord = 0;
        }
        let key = (slot.texture.index(), slot.srgb);
        let texture = match self.textures.get(&key) {
            Some(t) => t.clone(),
            None => {
                let coded = self.image(&image).map_err(|why| fail(self, why))?;
                let sampler = sampler_of(&slot.texture.sampler());
                let (w, h, texels) = &*coded;
                let texels = if slot.srgb {
                    texels
                        .iter()
                        .map(|t| Vec4::new(srgb_coded(t.x), srgb_coded(t.y), srgb_coded(t.z), t.w))
                        .collect()
                } else {
                    texels.clone()
                };
                let name = self.context(material, slot.name, &image);
                let t = Arc::new(
                    Texture::new(name, *w, *h, texels, sampler)
                        .map_err(|e| fail(self, e.to_string()))?,
                );
                self.textures.insert(key, t.clone());
                t
            }
        };
        Ok(TextureRef {
            texture,
            tex_coord,
            transform,
        })
    }

    /// An image's bytes decoded (once), its values still coded in [0, 1].
    fn image(&mut self, image: &gltf::Image) -> Result<Coded, String> {
        if let Some(c) = self.images.get(&image.index()) {
            return Ok(c.clone());
        }
        let bytes: std::borrow::Cow<[u8]> = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = self
                    .buffers
                    .get(view.buffer().index())
                    .ok_or("its buffer is missing")?;
                let end = view.offset().checked_add(view.length());
                let data = end
                    .and_then(|end| buffer.get(view.offset()..end))
                    .ok_or_else(|| {
                        format!(
                            "bufferViews[{}] (offset {}, length {}) lies outside its buffer of \
                             {} bytes",
                            view.index(),
                            view.offset(),
                            view.length(),
                            buffer.len()
                        )
                    })?;
                data.into()
            }
            gltf::image::Source::Uri { uri, .. } => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (header, payload) = rest
                        .split_once(',')
                        .ok_or("its data: URI is malformed (no comma)")?;
                    if !header.ends_with(";base64") {
                        return Err("its data: URI is not base64".to_owned());
                    }
                    decode_base64(payload)
                        .ok_or("its data: URI holds invalid base64")?
                        .into()
                } else {
                    let dir = self
                        .base_dir
                        .ok_or("an external image without a folder to resolve it")?;
                    let path = resolve_uri(dir, uri, "its", None).map_err(|e| match e {
                        MeshError::Gltf { message } => message,
                        e => e.to_string(),
                    })?;
                    super::read_file(&path, super::MAX_MESH_FILE_BYTES)
                        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
                        .into()
                }
            }
        };
        let coded = Arc::new(decode(&bytes)?);
        self.images.insert(image.index(), coded.clone());
        Ok(coded)
    }
}

/// The sRGB EOTF of a coded value.
fn srgb_coded(c: f32) -> f32 {
    crate::texture::srgb_to_linear(c)
}

/// glTF's sampler as ours; a missing filter is the glTF viewers' default (linear, trilinear).
fn sampler_of(s: &gltf::texture::Sampler) -> TextureSampler {
    use gltf::texture::{MagFilter as GM, MinFilter as Gm, WrappingMode as GW};
    let wrap = |w: GW| match w {
        GW::Repeat => Wrap::Repeat,
        GW::ClampToEdge => Wrap::ClampToEdge,
        GW::MirroredRepeat => Wrap::MirroredRepeat,
    };
    TextureSampler {
        wrap_s: wrap(s.wrap_s()),
        wrap_t: wrap(s.wrap_t()),
        mag: match s.mag_filter() {
            Some(GM::Nearest) => MagFilter::Nearest,
            Some(GM::Linear) | None => MagFilter::Linear,
        },
        min: match s.min_filter() {
            Some(Gm::Nearest) => MinFilter::Nearest,
            Some(Gm::Linear) => MinFilter::Linear,
            Some(Gm::NearestMipmapNearest) => MinFilter::NearestMipmapNearest,
            Some(Gm::LinearMipmapNearest) => MinFilter::LinearMipmapNearest,
            Some(Gm::NearestMipmapLinear) => MinFilter::NearestMipmapLinear,
            Some(Gm::LinearMipmapLinear) | None => MinFilter::LinearMipmapLinear,
        },
    }
}

/// A linear slot whose `KHR_texture_transform` the gltf crate leaves as JSON (the normal
/// and occlusion infos).
fn json_slot<'a>(
    name: &'static str,
    texture: gltf::Texture<'a>,
    tex_coord: u32,
    transform: Option<&Value>,
) -> Slot<'a> {
    Slot {
        name,
        texture,
        tex_coord,
        transform: transform.map(parse_transform).transpose(),
        srgb: false,
    }
}

/// `KHR_texture_transform`'s object: the transform and its `texCoord` override.
fn parse_transform(v: &Value) -> Result<(TextureTransform, Option<u32>), String> {
    let obj = v.as_object().ok_or("not an object")?;
    let num = |x: &Value, what: &str| -> Result<f32, String> {
        x.as_f64()
            .map(|f| f as f32)
            .filter(|f| f.is_finite())
            .ok_or_else(|| format!("`{what}` must be a finite number"))
    };
    let pair = |key: &str, default: Vec2| -> Result<Vec2, String> {
        match obj.get(key) {
            None => Ok(default),
            Some(Value::Array(a)) => match a.as_slice() {
                [x, y] => Ok(Vec2::new(num(x, key)?, num(y, key)?)),
                _ => Err(format!("`{key}` must be two numbers")),
            },
            Some(_) => Err(format!("`{key}` must be two numbers")),
        }
    };
    let t = TextureTransform {
        offset: pair("offset", Vec2::ZERO)?,
        rotation: obj
            .get("rotation")
            .map_or(Ok(0.0), |r| num(r, "rotation"))?,
        scale: pair("scale", Vec2::ONE)?,
    };
    let set = match obj.get("texCoord") {
        None => None,
        Some(x) => Some(
            x.as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or("`texCoord` must be a non-negative integer")?,
        ),
    };
    Ok((t, set))
}

/// Decodes a PNG or JPEG to coded RGBA in [0, 1] (8- and 16-bit channels kept at their
/// precision), refusing more than [`MAX_TEXTURE_TEXELS`] or the job's memory limit before
/// the pixels are decoded.
fn decode(bytes: &[u8]) -> Result<(u32, u32, Vec<Vec4>), String> {
    use image::ImageDecoder;
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?;
    match reader.format() {
        Some(image::ImageFormat::Png | image::ImageFormat::Jpeg) => {}
        Some(f) => {
            return Err(format!(
                "the image is {f:?}; glTF textures are PNG or JPEG (other formats need extensions \
                 that are not supported)"
            ));
        }
        None => return Err("the image is neither PNG nor JPEG (its bytes say neither)".into()),
    }
    let mut decoder = reader
        .into_decoder()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let (w, h) = decoder.dimensions();
    let texels = u64::from(w) * u64::from(h);
    if texels > MAX_TEXTURE_TEXELS {
        return Err(format!(
            "the image is {w}x{h} pixels, more than the {MAX_TEXTURE_TEXELS} a texture may have; \
             make it smaller"
        ));
    }
    // Decoded bytes (up to 8 a pixel) plus the texture's f32 texels and their mips.
    budget::check(
        &format!("decoding a {w}x{h} texture"),
        texels * (8 + 16 * 4 / 3),
    )
    .map_err(|e| e.to_string())?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(texels.saturating_mul(8).saturating_add(1 << 20));
    decoder
        .set_limits(limits)
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let img = image::DynamicImage::from_decoder(decoder)
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let deep = matches!(
        img.color(),
        image::ColorType::L16
            | image::ColorType::La16
            | image::ColorType::Rgb16
            | image::ColorType::Rgba16
    );
    let out: Vec<Vec4> = if deep {
        img.to_rgba16()
            .as_raw()
            .as_chunks::<4>()
            .0
            .iter()
            .map(|c| Vec4::from_array(c.map(|k| k as f32 / 65535.0)))
            .collect()
    } else {
        img.to_rgba8()
            .as_raw()
            .as_chunks::<4>()
            .0
            .iter()
            .map(|c| Vec4::from_array(c.map(|k| k as f32 / 255.0)))
            .collect()
    };
    Ok((w, h, out))
}
