//! KTX 2.0 cube maps with all their mip levels: the container glTF viewers, Filament and
//! the Khronos glTF-IBL-Sampler use for prefiltered environments.
//!
//! Written and read as the KTX 2.0 specification (Khronos, version 2.0.3) lays the file
//! out, §3: the 12-byte identifier, the header (vkFormat, typeSize, pixelWidth/Height/Depth,
//! layerCount, faceCount, levelCount, supercompressionScheme), the index (DFD, key/value
//! data and supercompression global data offsets and lengths), the level index (level 0 =
//! the largest first), the data format descriptor (§3.10: a Khronos basic descriptor block,
//! Khronos Data Format Specification 1.3 §5, describing the VkFormat), the key/value data
//! (§3.11, sorted by key, each entry padded to 4 bytes) and the levels, stored smallest
//! first (§3.9.7), each aligned to `lcm(texel size, 4)` bytes. Faces are in Vulkan order
//! +X −X +Y −Y +Z −Z, rows top to bottom as speculum's cube faces store them
//! (`KTXorientation` "rd"). Only uncompressed `VK_FORMAT_R16G16B16A16_SFLOAT` (97) and
//! `VK_FORMAT_R32G32B32A32_SFLOAT` (109) without supercompression are read and written;
//! alpha is written as 1 and ignored on reading.

use std::path::Path;

use half::f16;
use image::Rgb32FImage;

use crate::cube::{CubeMap, Face};
use crate::error::{EnvMapError, Result};

/// The file identifier, `«KTX 20»\r\n\x1A\n` (§3.1).
pub const KTX2_IDENTIFIER: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// The largest face edge read (6 x 16384² RGBA32F texels are 24 GiB).
const MAX_FACE: u32 = 16384;

/// The texel formats this module reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ktx2Format {
    /// `VK_FORMAT_R16G16B16A16_SFLOAT`: half floats, 8 bytes a texel.
    Rgba16Float,
    /// `VK_FORMAT_R32G32B32A32_SFLOAT`: floats, 16 bytes a texel.
    Rgba32Float,
}

impl Ktx2Format {
    /// The VkFormat enumerant.
    pub fn vk_format(self) -> u32 {
        match self {
            Ktx2Format::Rgba16Float => 97,
            Ktx2Format::Rgba32Float => 109,
        }
    }

    fn from_vk(v: u32) -> Option<Self> {
        match v {
            97 => Some(Ktx2Format::Rgba16Float),
            109 => Some(Ktx2Format::Rgba32Float),
            _ => None,
        }
    }

    /// Bytes of one channel (the header's typeSize).
    pub fn type_size(self) -> u32 {
        match self {
            Ktx2Format::Rgba16Float => 2,
            Ktx2Format::Rgba32Float => 4,
        }
    }

    /// Bytes of one texel.
    pub fn texel_bytes(self) -> u32 {
        4 * self.type_size()
    }

    /// The format's name as Vulkan spells it.
    pub fn vk_name(self) -> &'static str {
        match self {
            Ktx2Format::Rgba16Float => "VK_FORMAT_R16G16B16A16_SFLOAT",
            Ktx2Format::Rgba32Float => "VK_FORMAT_R32G32B32A32_SFLOAT",
        }
    }
}

/// A cube map read from a KTX2 file: its levels, level 0 first, and its key/value data.
#[derive(Clone, Debug)]
pub struct Ktx2Cube {
    /// The texel format of the file.
    pub format: Ktx2Format,
    /// Every level, level 0 (the largest) first; each a cube map of one level.
    pub levels: Vec<CubeMap>,
    /// The key/value pairs, values without their terminating NUL when they had one.
    pub key_values: Vec<(String, Vec<u8>)>,
}

impl Ktx2Cube {
    /// The value of `key` as text, if present and UTF-8.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.key_values
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| std::str::from_utf8(v).ok())
    }
}

/// Whether `bytes` start with the KTX2 identifier.
pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(&KTX2_IDENTIFIER)
}

/// The basic data format descriptor of `format` (KDFS 1.3 §5.5 and §5.6): RGBSDA colour
/// model, BT.709 primaries, linear transfer, straight alpha, one 1x1x1 texel block of
/// `texel_bytes` in plane 0, four samples R G B A, each signed float, bounds −1.0 and 1.0
/// (the float bit patterns KTX-Software writes for float formats).
fn dfd(format: Ktx2Format) -> Vec<u8> {
    let bits = 8 * format.type_size();
    let block_size = 24 + 16 * 4;
    let mut w: Vec<u32> = vec![
        4 + block_size,       // dfdTotalSize
        0,                    // vendorId 0 (Khronos) | descriptorType 0 (basic) << 17
        2 | block_size << 16, // versionNumber 2 (KDFS 1.3) | descriptorBlockSize
        1 | 1 << 8 | 1 << 16, // colorModel RGBSDA | primaries BT709 | transfer LINEAR | flags 0
        0,                    // texelBlockDimension 0..3: 1x1x1x1, stored as value − 1
        format.texel_bytes(), // bytesPlane0
        0,                    // bytesPlane4..7
    ];
    // Channel ids: R 0, G 1, B 2, A 15; qualifiers FLOAT 0x80 | SIGNED 0x40.
    for (k, channel) in [0u32, 1, 2, 15].into_iter().enumerate() {
        let channel_type = channel | 0x80 | 0x40;
        w.push((k as u32 * bits) | (bits - 1) << 16 | channel_type << 24);
        w.push(0); // sample position 0, 0, 0, 0
        w.push(0xBF80_0000); // sampleLower: −1.0f
        w.push(0x3F80_0000); // sampleUpper: 1.0f
    }
    w.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Key/value data (§3.11): the pairs sorted by key bytes, each `keyAndValueByteLength`,
/// the key, NUL, the value with its NUL, then padding to a multiple of 4.
fn key_value_data(pairs: &[(&str, &str)]) -> Vec<u8> {
    let mut sorted: Vec<&(&str, &str)> = pairs.iter().collect();
    sorted.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    let mut out = Vec::new();
    for (k, v) in sorted {
        let len = k.len() + 1 + v.len() + 1;
        out.extend_from_slice(&(len as u32).to_le_bytes());
        out.extend_from_slice(k.as_bytes());
        out.push(0);
        out.extend_from_slice(v.as_bytes());
        out.push(0);
        while out.len() % 4 != 0 {
            out.push(0);
        }
    }
    out
}

fn lcm4(n: usize) -> usize {
    // lcm(n, 4) for the texel sizes 8 and 16 (multiples of 4).
    if n.is_multiple_of(4) { n } else { n * 4 }
}

/// Encodes `levels` (level 0 first, each half the size of the one before) as a KTX2 cube
/// map in `format`, with `KTXorientation` "rd", `KTXwriter` and the caller's pairs (keys
/// must not start with "KTX" or "ktx", which the specification reserves, and must not
/// contain NUL). Values that do not fit in half floats saturate to ±65504.
pub fn encode_ktx2_cube(
    levels: &[CubeMap],
    format: Ktx2Format,
    pairs: &[(&str, &str)],
) -> Result<Vec<u8>> {
    let Some(first) = levels.first() else {
        return Err(EnvMapError::InvalidArgument(
            "a KTX2 cube map needs at least one level".into(),
        ));
    };
    let size = first.size();
    let max_levels = 32 - size.leading_zeros();
    if levels.len() > max_levels as usize {
        return Err(EnvMapError::InvalidArgument(format!(
            "{} KTX2 levels for faces of {size}: at most {max_levels}",
            levels.len()
        )));
    }
    for (i, l) in levels.iter().enumerate() {
        let want = (size >> i).max(1);
        if l.size() != want {
            return Err(EnvMapError::InvalidArgument(format!(
                "KTX2 level {i} is {0}x{0}, but a chain from {size}x{size} has {want}x{want} there",
                l.size()
            )));
        }
    }
    for (k, v) in pairs {
        if k.starts_with("KTX") || k.starts_with("ktx") || k.contains('\0') || v.contains('\0') {
            return Err(EnvMapError::InvalidArgument(format!(
                "KTX2 key {k:?}: keys starting with KTX/ktx are reserved, and keys and values \
                 cannot contain NUL"
            )));
        }
    }
    let writer = format!("speculum {}", env!("CARGO_PKG_VERSION"));
    let mut all: Vec<(&str, &str)> = vec![("KTXorientation", "rd"), ("KTXwriter", &writer)];
    all.extend_from_slice(pairs);
    let dfd = dfd(format);
    let kvd = key_value_data(&all);
    let n_levels = levels.len();
    let level_index_at = 80;
    let dfd_at = level_index_at + 24 * n_levels;
    let kvd_at = dfd_at + dfd.len();
    let texel = format.texel_bytes() as usize;
    let align = lcm4(texel);
    // The level data, smallest level first, each start aligned.
    let mut data_offsets = vec![0usize; n_levels];
    let mut lengths = vec![0usize; n_levels];
    let mut at = kvd_at + kvd.len();
    for l in (0..n_levels).rev() {
        at = at.next_multiple_of(align);
        let n = levels[l].size() as usize;
        data_offsets[l] = at;
        lengths[l] = 6 * n * n * texel;
        at += lengths[l];
    }
    let mut out = Vec::with_capacity(at);
    out.extend_from_slice(&KTX2_IDENTIFIER);
    let header = [
        format.vk_format(),
        format.type_size(),
        size,
        size,
        0, // pixelDepth
        0, // layerCount: not an array
        6, // faceCount
        n_levels as u32,
        0, // supercompressionScheme: none
    ];
    for h in header {
        out.extend_from_slice(&h.to_le_bytes());
    }
    for v in [
        dfd_at as u32,
        dfd.len() as u32,
        kvd_at as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteOffset
    out.extend_from_slice(&0u64.to_le_bytes()); // sgdByteLength
    for l in 0..n_levels {
        for v in [data_offsets[l], lengths[l], lengths[l]] {
            out.extend_from_slice(&(v as u64).to_le_bytes());
        }
    }
    debug_assert_eq!(out.len(), dfd_at);
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    for l in (0..n_levels).rev() {
        out.resize(data_offsets[l], 0);
        let cube = &levels[l];
        let n = cube.size();
        for face in Face::ALL {
            for j in 0..n {
                for i in 0..n {
                    let c = cube.texel(face, i, j);
                    let rgba = [c.x, c.y, c.z, 1.0];
                    match format {
                        Ktx2Format::Rgba16Float => {
                            for x in rgba {
                                let h = f16::from_f32(x.clamp(-65504.0, 65504.0));
                                out.extend_from_slice(&h.to_le_bytes());
                            }
                        }
                        Ktx2Format::Rgba32Float => {
                            for x in rgba {
                                out.extend_from_slice(&x.to_le_bytes());
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

/// A little-endian reader over the file that names it in every error.
struct Reader<'a> {
    bytes: &'a [u8],
    path: &'a Path,
}

impl Reader<'_> {
    fn err(&self, what: impl std::fmt::Display) -> EnvMapError {
        EnvMapError::decode(self.path, format!("KTX2: {what}"))
    }

    fn slice(&self, at: usize, len: usize, what: &str) -> Result<&[u8]> {
        at.checked_add(len)
            .and_then(|end| self.bytes.get(at..end))
            .ok_or_else(|| {
                self.err(format!(
                    "the {what} ({len} bytes at offset {at}) runs past the end of the file \
                     ({} bytes): the file is truncated or damaged",
                    self.bytes.len()
                ))
            })
    }

    fn u32(&self, at: usize) -> Result<u32> {
        let b = self.slice(at, 4, "header")?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&self, at: usize) -> Result<u64> {
        let b = self.slice(at, 8, "header")?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}

/// Decodes a KTX2 cube map written in one of [`Ktx2Format`]'s formats; `path` names the
/// file in errors, which say what in the file is not what this reader takes.
pub fn decode_ktx2_cube(bytes: &[u8], path: &Path) -> Result<Ktx2Cube> {
    let r = Reader { bytes, path };
    if !is_ktx2(bytes) {
        return Err(r.err("not a KTX 2.0 file (its first 12 bytes are not the KTX2 identifier)"));
    }
    let vk = r.u32(12)?;
    let format = Ktx2Format::from_vk(vk).ok_or_else(|| {
        r.err(format!(
            "vkFormat {vk} is not supported: speculum reads VK_FORMAT_R16G16B16A16_SFLOAT (97) \
             and VK_FORMAT_R32G32B32A32_SFLOAT (109); convert the file to one of them"
        ))
    })?;
    let type_size = r.u32(16)?;
    let (w, h, depth, layers, faces, level_count, scheme) = (
        r.u32(20)?,
        r.u32(24)?,
        r.u32(28)?,
        r.u32(32)?,
        r.u32(36)?,
        r.u32(40)?,
        r.u32(44)?,
    );
    if type_size != format.type_size() {
        return Err(r.err(format!(
            "typeSize is {type_size}, but {} has {}",
            format.vk_name(),
            format.type_size()
        )));
    }
    if faces != 6 {
        return Err(r.err(format!(
            "faceCount is {faces}: not a cube map (speculum reads cube maps, faceCount 6)"
        )));
    }
    if w == 0 || w != h || depth != 0 || layers > 1 {
        return Err(r.err(format!(
            "a cube map has square faces, no depth and no array layers; this file has \
             {w}x{h}, depth {depth}, {layers} layers"
        )));
    }
    if w > MAX_FACE {
        return Err(r.err(format!(
            "faces of {w}x{w}: speculum reads cube maps of at most {MAX_FACE}x{MAX_FACE}"
        )));
    }
    if scheme != 0 {
        return Err(r.err(format!(
            "supercompression scheme {scheme}: speculum reads uncompressed files only"
        )));
    }
    let max_levels = 32 - w.leading_zeros();
    let count = level_count.max(1);
    if count > max_levels {
        return Err(r.err(format!(
            "levelCount {level_count} exceeds the {max_levels} levels faces of {w} can have"
        )));
    }
    let (kvd_at, kvd_len) = (r.u32(56)? as usize, r.u32(60)? as usize);
    let texel = format.texel_bytes() as usize;
    let mut levels = Vec::with_capacity(count as usize);
    for l in 0..count as usize {
        let at = 80 + 24 * l;
        let (offset, length) = (r.u64(at)?, r.u64(at + 8)?);
        let n = (w >> l).max(1) as usize;
        let want = 6 * n * n * texel;
        if length != want as u64 {
            return Err(r.err(format!(
                "level {l} holds {length} bytes, but 6 faces of {n}x{n} in {} are {want}",
                format.vk_name()
            )));
        }
        let data = r.slice(offset as usize, want, &format!("level {l}"))?;
        let face_bytes = n * n * texel;
        let faces: [Rgb32FImage; 6] = std::array::from_fn(|f| {
            let fd = &data[f * face_bytes..(f + 1) * face_bytes];
            let mut img = Rgb32FImage::new(n as u32, n as u32);
            for (k, p) in img.pixels_mut().enumerate() {
                let t = &fd[k * texel..(k + 1) * texel];
                let ch = |c: usize| match format {
                    Ktx2Format::Rgba16Float => {
                        f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32()
                    }
                    Ktx2Format::Rgba32Float => {
                        f32::from_le_bytes([t[4 * c], t[4 * c + 1], t[4 * c + 2], t[4 * c + 3]])
                    }
                };
                p.0 = [ch(0), ch(1), ch(2)];
            }
            img
        });
        levels.push(CubeMap::from_faces(faces).map_err(|e| r.err(e))?);
    }
    let mut key_values = Vec::new();
    if kvd_len > 0 {
        let kvd = r.slice(kvd_at, kvd_len, "key/value data")?;
        let mut at = 0;
        while at + 4 <= kvd.len() {
            let len = u32::from_le_bytes([kvd[at], kvd[at + 1], kvd[at + 2], kvd[at + 3]]) as usize;
            let entry = kvd
                .get(at + 4..at + 4 + len)
                .ok_or_else(|| r.err("a key/value entry runs past the key/value data"))?;
            let nul = entry
                .iter()
                .position(|&b| b == 0)
                .ok_or_else(|| r.err("a key/value entry has no NUL after its key"))?;
            let key = String::from_utf8_lossy(&entry[..nul]).into_owned();
            let mut value = entry[nul + 1..].to_vec();
            if value.last() == Some(&0) {
                value.pop();
            }
            key_values.push((key, value));
            at = (at + 4 + len).next_multiple_of(4);
        }
    }
    Ok(Ktx2Cube {
        format,
        levels,
        key_values,
    })
}

/// Whether the file at `path` starts with the KTX2 identifier (false when it cannot be read:
/// the image reader then says why).
pub fn file_is_ktx2(path: &Path) -> bool {
    use std::io::Read;
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    let mut id = [0u8; 12];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut id))
        .is_ok()
        && is_ktx2(&id)
}

/// The texels a KTX2 cube file's header states (six faces with their mips), for memory
/// estimates before reading it; 0 for a header too short to read (the reader says why).
pub fn ktx2_pixels(path: &Path) -> Result<u64> {
    use std::io::Read;
    let mut head = [0u8; 48];
    let mut f = std::fs::File::open(path).map_err(|e| EnvMapError::io(path, e))?;
    if f.read_exact(&mut head).is_err() {
        return Ok(0);
    }
    let w = u32::from_le_bytes([head[20], head[21], head[22], head[23]]) as u64;
    // Six faces, and a full chain adds a third.
    Ok(8 * w * w)
}

/// Reads a KTX2 cube map file (see [`decode_ktx2_cube`]).
pub fn read_ktx2_cube(path: &Path) -> Result<Ktx2Cube> {
    let bytes = std::fs::read(path).map_err(|e| EnvMapError::io(path, e))?;
    decode_ktx2_cube(&bytes, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dfd_is_the_size_the_specification_gives() {
        // 4 (total size) + 24 (block header) + 4 samples x 16.
        for f in [Ktx2Format::Rgba16Float, Ktx2Format::Rgba32Float] {
            let d = dfd(f);
            assert_eq!(d.len(), 92);
            assert_eq!(u32::from_le_bytes([d[0], d[1], d[2], d[3]]), 92);
        }
    }

    #[test]
    fn key_values_are_sorted_and_padded() {
        let kvd = key_value_data(&[("b", "x"), ("KTXa", "yz")]);
        // "KTXa\0yz\0" = 8 bytes, then "b\0x\0" = 4 bytes: 4 + 8 + 4 + 4.
        assert_eq!(kvd.len(), 20);
        assert_eq!(&kvd[4..8], b"KTXa");
    }
}
