//! `[[probe]]`: a reflection probe, its capture point, parallax proxy and influence volume.

use glam::{Mat3, Vec3};

use super::read_name;
use super::reader::{Result, Table, Value};
use crate::environment::IblSpec;
use crate::probe::{DEFAULT_PROBE_SIZE, Probe, ProbeShape};
use crate::settings::MAX_MIRROR_DEPTH;

/// The image-based lighting made from a probe for `pbr` materials when the file says
/// nothing: a chain from 64² faces at 128 samples a texel, a few hundred milliseconds, since
/// a probe may be captured every frame and its chain is never cached on disk.
pub const DEFAULT_PROBE_IBL: IblSpec = IblSpec {
    size: 64,
    levels: 7,
    samples: 128,
};

/// One `[[probe]]` table, the `index`-th.
pub(super) fn read(t: &Table, index: usize) -> Result<Probe> {
    let name = read_name(t, || format!("probe {}", index + 1))?;
    let position = t.get("position");
    let proxy_v = t.get("proxy");
    let influence_v = t.get("influence");
    let blend = t.opt("blend", 0.0, |v| v.non_negative())?;
    let size = t.opt("size", DEFAULT_PROBE_SIZE, |v| v.u32_in(1, 4096))?;
    let refresh = t.opt("refresh", Default::default(), Value::vocab)?;
    let mirror_depth = t.opt("mirror_depth", None, |v| {
        v.u32_in(0, MAX_MIRROR_DEPTH).map(Some)
    })?;
    let ibl_v = t.get("ibl");
    let ibl = match &ibl_v {
        Some(v) => super::environment::read_ibl(&v.table()?, DEFAULT_PROBE_IBL)?,
        // The default chain, no larger than the capture.
        None => {
            let size = DEFAULT_PROBE_IBL.size.min(size);
            IblSpec {
                size,
                levels: envmap::ibl::specular::max_levels(size),
                samples: DEFAULT_PROBE_IBL.samples,
            }
        }
    };
    if let Some(v) = &ibl_v
        && ibl.size > size
    {
        return Err(v.invalid(format!(
            "the chain's faces ({0}x{0}) are larger than the capture's ({size}x{size}): it is \
             made from the capture, so give `ibl.size` at most `size`",
            ibl.size
        )));
    }
    t.finish()?;
    // `proxy = "none"` keeps the map at infinity; a missing proxy is the influence volume.
    let proxy = match &proxy_v {
        Some(v) if v.is_str() => {
            v.choice("probe proxy", &[("none", ())])?;
            Some(None)
        }
        Some(v) => Some(Some(read_shape(v)?)),
        None => None,
    };
    let influence = influence_v.as_ref().map(read_shape).transpose()?;
    let (proxy, influence) = match (proxy, influence) {
        (Some(p), Some(i)) => (p, i),
        (Some(Some(p)), None) => (Some(p), p),
        (None, Some(i)) => (Some(i), i),
        (Some(None), None) | (None, None) => {
            return Err(t.missing(
                "influence",
                Some(
                    "where the probe is used, { shape = \"box\", center, half_size } or \
                     { shape = \"sphere\", center, radius } (a `proxy` volume serves as both)",
                ),
            ));
        }
    };
    let position = match position {
        Some(v) => {
            let p = v.vec3()?;
            if let Some(s) = &proxy
                && !s.contains(p)
            {
                return Err(v.incompatible(
                    "the capture point is outside the probe's proxy: the parallax correction \
                     looks up the map from inside it; move `position` inside the proxy",
                ));
            }
            p
        }
        None => proxy.as_ref().unwrap_or(&influence).center(),
    };
    Ok(Probe {
        name,
        position,
        proxy,
        influence,
        blend,
        size,
        refresh,
        mirror_depth,
        ibl,
    })
}

/// `{ shape = "box", center, half_size, rotate }` or `{ shape = "sphere", center, radius }`.
pub(super) fn read_shape(v: &Value) -> Result<ProbeShape> {
    if !v.is_table() {
        return Err(v.wrong(
            "a volume, { shape = \"box\", center = [x, y, z], half_size = [x, y, z] } or \
             { shape = \"sphere\", center = [x, y, z], radius = r }",
        ));
    }
    let t = v.table()?;
    let kind = t
        .require("shape", Some("\"box\" or \"sphere\""))?
        .choice("volume shape", &[("box", true), ("sphere", false)])?;
    let center = t.opt("center", Vec3::ZERO, |v| v.vec3())?;
    if kind {
        let half = t.want("half_size", Some("half the box's edges, [x, y, z]"));
        let rotation = t.opt("rotate", Mat3::IDENTITY, |v| {
            super::transform::read_rotation(v)
        })?;
        t.finish_kind("a box volume")?;
        let hv = half.get()?;
        let half_size = hv.vec3()?;
        if half_size.min_element() <= 0.0 {
            return Err(hv.out_of_range(
                format!("[{}, {}, {}]", half_size.x, half_size.y, half_size.z),
                "every half size must be more than 0",
            ));
        }
        Ok(ProbeShape::Box {
            center,
            half_size,
            rotation,
        })
    } else {
        let radius = t.want("radius", Some("the sphere's radius"));
        t.finish_kind("a sphere volume")?;
        let radius = radius.get()?.positive()?;
        Ok(ProbeShape::Sphere { center, radius })
    }
}
