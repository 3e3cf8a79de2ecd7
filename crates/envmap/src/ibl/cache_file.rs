//! An [`Ibl`] as one binary file, for caches: read back exactly as written (f32 texels).
//!
//! Layout (little-endian): the magic `speculum-ibl 1\n`, a caller's key (u32 length, bytes),
//! the 27 SH floats, the DFG table (u32 size, then size² pairs A, B), then the specular
//! chain and the irradiance cube as two RGBA32F KTX2 files (u64 length, bytes).

use std::path::Path;

use glam::Vec3;

use crate::error::{EnvMapError, Result};
use crate::ibl::Ibl;
use crate::ibl::dfg::DfgTable;
use crate::ibl::sh::Sh9;
use crate::ibl::specular::SpecularChain;
use crate::io::ktx2::{Ktx2Format, decode_ktx2_cube, encode_ktx2_cube};

const MAGIC: &[u8] = b"speculum-ibl 1\n";

/// The bytes of `ibl` with `key` (what the file was made from) stored in them.
pub fn encode_ibl(ibl: &Ibl, key: &str) -> Result<Vec<u8>> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&(key.len() as u32).to_le_bytes());
    out.extend_from_slice(key.as_bytes());
    for c in &ibl.sh.coefficients {
        for x in c.to_array() {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let n = ibl.dfg.size();
    out.extend_from_slice(&n.to_le_bytes());
    for j in 0..n {
        for i in 0..n {
            let (a, b) = ibl.dfg.get(i, j);
            out.extend_from_slice(&a.to_le_bytes());
            out.extend_from_slice(&b.to_le_bytes());
        }
    }
    for blob in [
        encode_ktx2_cube(ibl.specular.levels(), Ktx2Format::Rgba32Float, &[])?,
        encode_ktx2_cube(
            std::slice::from_ref(&ibl.irradiance),
            Ktx2Format::Rgba32Float,
            &[],
        )?,
    ] {
        out.extend_from_slice(&(blob.len() as u64).to_le_bytes());
        out.extend_from_slice(&blob);
    }
    Ok(out)
}

/// Reads what [`encode_ibl`] wrote; an error (naming `path`) when the bytes are not such a
/// file or were made for another key.
pub fn decode_ibl(bytes: &[u8], key: &str, path: &Path) -> Result<Ibl> {
    let bad = |what: &str| EnvMapError::decode(path, format!("IBL cache file: {what}"));
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8]> {
        let s = at
            .checked_add(n)
            .and_then(|end| bytes.get(at..end))
            .ok_or_else(|| bad("truncated"))?;
        at += n;
        Ok(s)
    };
    if take(MAGIC.len())? != MAGIC {
        return Err(bad("not one (wrong magic)"));
    }
    let u32_of = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let f32_of = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let klen = u32_of(take(4)?) as usize;
    if take(klen)? != key.as_bytes() {
        return Err(bad("made for other parameters"));
    }
    let sh = take(27 * 4)?;
    let coefficients = std::array::from_fn(|k| {
        Vec3::new(
            f32_of(&sh[12 * k..]),
            f32_of(&sh[12 * k + 4..]),
            f32_of(&sh[12 * k + 8..]),
        )
    });
    let n = u32_of(take(4)?);
    if n == 0 || n > 4096 {
        return Err(bad("bad DFG size"));
    }
    let data = take(8 * (n as usize).pow(2))?;
    let values = (0..(n * n) as usize)
        .map(|k| (f32_of(&data[8 * k..]), f32_of(&data[8 * k + 4..])))
        .collect();
    let dfg = DfgTable::from_values(n, values)?;
    let mut cubes = Vec::new();
    for _ in 0..2 {
        let l = take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(l);
        let len = usize::try_from(u64::from_le_bytes(a)).map_err(|_| bad("bad length"))?;
        cubes.push(decode_ktx2_cube(take(len)?, path)?);
    }
    let irradiance = cubes
        .pop()
        .and_then(|c| c.levels.into_iter().next())
        .ok_or_else(|| bad("no irradiance"))?;
    let specular = SpecularChain::from_levels(cubes.pop().map(|c| c.levels).unwrap_or_default())?;
    Ok(Ibl {
        specular,
        irradiance,
        sh: Sh9 { coefficients },
        dfg,
    })
}
