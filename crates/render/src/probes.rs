//! Local cube maps as the shaders read them: a reflection probe's capture (or an object's
//! dynamic cube map with a parallax proxy), looked up through its proxy
//! ([`scene::probe::parallax_direction`]) and weighed by its influence volume
//! ([`scene::probe::influence_weight`]), blended with the other probes at the point and with
//! the environment ([`scene::probe::blend_weights`]).

use std::sync::Arc;

use envmap::CubeMap;
use envmap::lanes::Vec3x4;
use glam::{Vec3, Vec3A, Vec4};
use scene::ProbeShape;

use crate::shaders::ShaderIbl;

/// The most local maps one object blends: the nearest of those whose influence may meet it.
/// Four cover a point where two boxes' corners meet with the environment; more would be
/// lookups few pixels need.
pub const MAX_PROBES_PER_OBJECT: usize = 4;

/// A captured local cube map.
pub struct LocalMap {
    /// The capture, with its mip levels.
    pub cube: Arc<CubeMap>,
    /// Its prefiltered chain and irradiance, for `pbr` materials (`None` when no `pbr`
    /// material uses it).
    pub ibl: Option<ShaderIbl>,
    /// Where it was captured.
    pub position: Vec3,
    /// The parallax proxy (`None`: at infinity).
    pub proxy: Option<ProbeShape>,
    /// The influence volume and its blend distance (`None`: weight 1 everywhere, an
    /// object's own dynamic cube map).
    pub influence: Option<(ProbeShape, f32)>,
}

impl LocalMap {
    /// The map's weight at four points, in SIMD lanes ([`scene::probe::influence_weight4`]).
    #[inline(always)]
    pub(crate) fn weight4(&self, p: &Vec3x4) -> Vec4 {
        match &self.influence {
            None => Vec4::ONE,
            Some((shape, blend)) => scene::probe::influence_weight4(shape, *blend, p),
        }
    }

    /// The lookup directions for rays from four points along unit directions, through the
    /// proxy, in SIMD lanes ([`scene::probe::parallax_direction4`]).
    #[inline(always)]
    pub(crate) fn directions4(&self, p: &Vec3x4, d: &Vec3x4) -> Vec3x4 {
        scene::probe::parallax_direction4(self.proxy.as_ref(), self.position, p, d)
    }
}

/// Four points of the world being drawn in the environment's world (`m` the inverse of
/// the mirror transform; the identity in the real world, skipped).
#[inline(always)]
pub(crate) fn points_back4(m: &glam::Mat4, p: &Vec3x4) -> Vec3x4 {
    if *m == glam::Mat4::IDENTITY {
        return *p;
    }
    let t = Vec3x4::splat(m.w_axis.truncate());
    let r = glam::Mat3::from_mat4(*m);
    let moved = p.transform(&r);
    Vec3x4 {
        x: moved.x + t.x,
        y: moved.y + t.y,
        z: moved.z + t.z,
    }
}

/// The local maps an object blends, shared by every frame that uses them.
pub type LocalMaps = Arc<[Arc<LocalMap>]>;

/// The weights of up to [`MAX_PROBES_PER_OBJECT`] maps and of the environment at the four
/// points of a quad, blended so that each lane sums to 1.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Weights4 {
    /// Per map, per lane.
    pub maps: [Vec4; MAX_PROBES_PER_OBJECT],
    /// The environment's, per lane.
    pub env: Vec4,
}

impl Weights4 {
    /// The blended weights of `maps` at the points `p`.
    #[inline(always)]
    pub(crate) fn new(maps: &[Arc<LocalMap>], p: &Vec3x4) -> Self {
        let n = maps.len().min(MAX_PROBES_PER_OBJECT);
        let mut w = [Vec4::ZERO; MAX_PROBES_PER_OBJECT];
        for (slot, map) in w.iter_mut().zip(&maps[..n]) {
            *slot = map.weight4(p);
        }
        let env = scene::probe::blend_weights4(&mut w[..n]);
        Weights4 { maps: w, env }
    }
}

/// The blend of lookups at a quad's four points: each map with weight in some lane looked
/// up by `sample_map` along its directions (corrected through its proxy when `parallax`),
/// the environment (where it has weight) by `sample_env` along `d`, summed by weight.
#[inline(always)]
pub(crate) fn blend4(
    maps: &[Arc<LocalMap>],
    weights: &Weights4,
    p: &Vec3x4,
    d: &Vec3x4,
    parallax: bool,
    sample_map: impl Fn(&LocalMap, &Vec3x4) -> [Vec3A; 4],
    sample_env: impl Fn(&Vec3x4) -> [Vec3A; 4],
) -> [Vec3A; 4] {
    let mut out = [Vec3A::ZERO; 4];
    let mut add = |c: [Vec3A; 4], w: Vec4| {
        // A lone map of full weight (inside its influence, past the blend band) is the
        // lookup itself.
        if w.cmpeq(Vec4::ONE).all() && out == [Vec3A::ZERO; 4] {
            out = c;
            return;
        }
        let w = w.to_array();
        for i in 0..4 {
            out[i] += c[i] * w[i];
        }
    };
    for (map, w) in maps.iter().zip(weights.maps) {
        if w.cmpgt(Vec4::ZERO).any() {
            let dirs = if parallax { map.directions4(p, d) } else { *d };
            add(sample_map(map, &dirs), w);
        }
    }
    if weights.env.cmpgt(Vec4::ZERO).any() {
        add(sample_env(d), weights.env);
    }
    out
}
