//! `[settings]`: rendering choices (the mirror algorithm and depth, env-map interpolation,
//! background, image size, ray-tracer options, the pictures' tone mapper and exposure).

use super::reader::{Result, Table, Value};
use crate::settings::{MAX_EXPOSURE, MAX_IMAGE_PIXELS, MAX_MIRROR_DEPTH, Settings};

/// The `[settings]` table.
pub(super) fn read(t: &Table) -> Result<Settings> {
    let d = Settings::default();
    let settings = Settings {
        mirrors: t.opt("mirrors", d.mirrors, Value::vocab)?,
        mirror_depth: t.opt("mirror_depth", d.mirror_depth, |v| {
            v.u32_in(0, MAX_MIRROR_DEPTH)
        })?,
        envmap_interp: t.opt("envmap_interp", d.envmap_interp, Value::vocab)?,
        background: t.opt("background", d.background, |v| v.bool())?,
        background_color: t.opt("background_color", d.background_color, |v| v.color())?,
        size: t.opt("size", d.size, |v| read_size(v).map(Some))?,
        shadows: t.opt("shadows", d.shadows, |v| v.bool())?,
        trace_depth: t.opt("trace_depth", d.trace_depth, |v| v.u32_in(0, 64))?,
        projection: t.opt("projection", d.projection, |v| v.vocab().map(Some))?,
        projection_size: t.opt("projection_size", d.projection_size, |v| {
            v.u32_in(1, 4096).map(Some)
        })?,
        anisotropy: t.opt("anisotropy", d.anisotropy, |v| {
            v.u32_in(1, envmap::MAX_ANISOTROPY)
        })?,
        msaa: t.opt("msaa", d.msaa, read_msaa)?,
        tone_map: t.opt("tonemap", d.tone_map, |v| v.vocab().map(Some))?,
        exposure: t.opt("exposure", d.exposure, read_exposure)?,
    };
    t.finish()?;
    Ok(settings)
}

/// `msaa = N`: samples per pixel, 1, 2, 4 or 8 (as `--msaa`).
fn read_msaa(v: &Value) -> Result<samples::SampleCount> {
    let n = v.u32_in(1, 8)?;
    samples::SampleCount::from_count(n)
        .ok_or_else(|| v.invalid(format!("{n} samples per pixel: use 1, 2, 4 or 8")))
}

/// `exposure = EV`: a number of stops within ±[`MAX_EXPOSURE`] (as `--exposure`).
fn read_exposure(v: &Value) -> Result<f32> {
    v.f32_where(
        |ev| ev.abs() <= MAX_EXPOSURE,
        "must be a number of stops from -64 to 64",
    )
}

/// `size = [width, height]`, within what the rasterizer takes.
fn read_size(v: &Value) -> Result<(u32, u32)> {
    let items = v.array("[width, height] in pixels")?;
    let [width, height] = &items[..] else {
        return Err(v.wrong("[width, height] in pixels"));
    };
    let (w, h) = (width.u32_in(1, 16384)?, height.u32_in(1, 16384)?);
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(v.invalid(format!(
            "{w}x{h} is {} pixels; the rasterizer takes at most {MAX_IMAGE_PIXELS} (8192x8192)",
            u64::from(w) * u64::from(h),
        )));
    }
    Ok((w, h))
}
