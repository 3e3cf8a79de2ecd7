//! KTX2 cube maps (`envmap::io::ktx2`): the round trip is bit-exact, the layout is the
//! specification's, and damaged files are errors, never panics.

use envmap::io::ktx2::{Ktx2Format, decode_ktx2_cube, encode_ktx2_cube};
use envmap::{CubeMap, Face};
use glam::Vec3;
use std::path::Path;

/// A 3-level chain (8, 4, 2) of distinct, awkward values (tiny, huge, fractional).
fn chain() -> Vec<CubeMap> {
    (0..3)
        .map(|l| {
            CubeMap::from_fn(8 >> l, |d| {
                let d = d.normalize();
                Vec3::new(
                    d.x.abs() * 1e-3,
                    (d.y + 1.0) * 700.0,
                    d.z * d.z / 3.0 + l as f32,
                )
            })
            .unwrap()
        })
        .collect()
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}
fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(a)
}

#[test]
fn rgba32f_round_trips_bit_exactly() {
    let levels = chain();
    let bytes = encode_ktx2_cube(&levels, Ktx2Format::Rgba32Float, &[("k", "v")]).unwrap();
    let back = decode_ktx2_cube(&bytes, Path::new("t.ktx2")).unwrap();
    assert_eq!(back.format, Ktx2Format::Rgba32Float);
    assert_eq!(back.levels.len(), 3);
    for (a, b) in levels.iter().zip(&back.levels) {
        for face in Face::ALL {
            for j in 0..a.size() {
                for i in 0..a.size() {
                    let (x, y) = (a.texel(face, i, j), b.texel(face, i, j));
                    assert_eq!(
                        x.to_array().map(f32::to_bits),
                        y.to_array().map(f32::to_bits)
                    );
                }
            }
        }
    }
    assert_eq!(back.value("KTXorientation"), Some("rd"));
    assert_eq!(back.value("k"), Some("v"));
    // Written again, the same bytes.
    let again = encode_ktx2_cube(&back.levels, Ktx2Format::Rgba32Float, &[("k", "v")]).unwrap();
    assert_eq!(bytes, again);
}

#[test]
fn rgba16f_round_trips_bit_exactly_after_the_first_rounding() {
    let levels = chain();
    let bytes = encode_ktx2_cube(&levels, Ktx2Format::Rgba16Float, &[]).unwrap();
    let back = decode_ktx2_cube(&bytes, Path::new("t.ktx2")).unwrap();
    // Half floats keep 11 significant bits: relative error at most 2^-11 (normal range).
    for (a, b) in levels.iter().zip(&back.levels) {
        for face in Face::ALL {
            for j in 0..a.size() {
                for i in 0..a.size() {
                    let (x, y) = (a.texel(face, i, j), b.texel(face, i, j));
                    let err = ((x - y).abs() / x.abs().max(Vec3::splat(1e-4))).max_element();
                    assert!(err <= 1.0 / 2048.0 + 1e-7, "{x} -> {y}");
                }
            }
        }
    }
    let again = encode_ktx2_cube(&back.levels, Ktx2Format::Rgba16Float, &[]).unwrap();
    assert_eq!(bytes, again, "decoded half floats encode to the same bits");
}

#[test]
fn the_layout_is_the_specifications() {
    let levels = chain();
    let b = encode_ktx2_cube(&levels, Ktx2Format::Rgba16Float, &[]).unwrap();
    assert_eq!(&b[..12], b"\xABKTX 20\xBB\r\n\x1A\n");
    // vkFormat, typeSize, width, height, depth, layers, faces, levels, supercompression.
    let header: Vec<u32> = (0..9).map(|k| u32_at(&b, 12 + 4 * k)).collect();
    assert_eq!(header, [97, 2, 8, 8, 0, 0, 6, 3, 0]);
    let (dfd_at, dfd_len) = (u32_at(&b, 48) as usize, u32_at(&b, 52) as usize);
    assert_eq!(dfd_at, 80 + 3 * 24, "the DFD follows the level index");
    assert_eq!(u32_at(&b, dfd_at) as usize, dfd_len);
    // The basic descriptor: RGBSDA, BT.709, linear; 8 bytes a texel.
    assert_eq!(u32_at(&b, dfd_at + 12) & 0xFF_FFFF, 0x01_0101);
    assert_eq!(u32_at(&b, dfd_at + 20) & 0xFF, 8);
    // Levels stored smallest first, each aligned to 8 bytes, the largest last.
    let offs: Vec<(u64, u64)> = (0..3)
        .map(|l| (u64_at(&b, 80 + 24 * l), u64_at(&b, 80 + 24 * l + 8)))
        .collect();
    assert!(offs[2].0 < offs[1].0 && offs[1].0 < offs[0].0);
    for (l, &(o, len)) in offs.iter().enumerate() {
        assert_eq!(o % 8, 0);
        assert_eq!(len, 6 * (8u64 >> l).pow(2) * 8);
    }
    assert_eq!(
        offs[0].0 + offs[0].1,
        b.len() as u64,
        "level 0 ends the file"
    );
}

#[test]
fn damaged_files_are_errors() {
    let b = encode_ktx2_cube(&chain(), Ktx2Format::Rgba32Float, &[]).unwrap();
    // Every truncation, and every single-byte corruption of the header and index.
    for len in 0..b.len() {
        let r = decode_ktx2_cube(&b[..len], Path::new("cut.ktx2"));
        let e = r.expect_err("a truncated file is refused").to_string();
        assert!(e.contains("cut.ktx2"), "{e}");
    }
    for at in 12..80 {
        let mut c = b.clone();
        c[at] ^= 0xFF;
        let _ = decode_ktx2_cube(&c, Path::new("bad.ktx2"));
    }
    let e = decode_ktx2_cube(b"not a ktx file at all", Path::new("x.ktx2")).unwrap_err();
    assert!(e.to_string().contains("KTX2 identifier"), "{e}");
}
