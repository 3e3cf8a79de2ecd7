//! Tone mapping and exposure: what takes linear radiance to the display values in [0, 1]
//! that 8-bit outputs (PNG, JPEG, GIF frames, the viewer's window) sRGB-encode.
//!
//! A picture goes `linear radiance · 2^EV` ([`exposure_scale`]) → [`ToneMap::apply`] → sRGB
//! encoding; [`Look`] holds the two choices. Radiance files (`.hdr`, `.exr`) are not tone
//! mapped (they keep the linear values; see `docs/conventions.md`, "Tone mapping and
//! exposure").
//!
//! The operators, on linear Rec. 709 / sRGB-primaries RGB:
//! - `none`: each channel clamped to [0, 1] (what 8-bit encoding did before tone mapping
//!   existed, byte for byte).
//! - `reinhard`: `x / (1 + x)` per channel — Reinhard et al. 2002, "Photographic Tone
//!   Reproduction for Digital Images", eq. 3, applied to each channel rather than to
//!   luminance, as three.js's `ReinhardToneMapping` does (it desaturates bright colours
//!   toward white less than the luminance form, and never leaves [0, 1)).
//! - `aces`: three.js's `ACESFilmicToneMapping` (`tonemapping_pars_fragment.glsl.js`): the
//!   input scaled by 1/0.6 (three.js's brighter-viewing-environment factor), the sRGB → AP1
//!   (RRT_SAT) matrix, Stephen Hill's fit of the ACES RRT + ODT
//!   (`(v(v + 0.0245786) − 0.000090537) / (v(0.983729 v + 0.4329510) + 0.238081)`, from
//!   BakingLab's `ACES.hlsl`), the ODT_SAT → sRGB matrix, clamped.
//! - `agx`: Troy Sobotka's AgX as three.js's `AgXToneMapping` implements it (after
//!   iolite-engine's "minimal AgX"): sRGB → Rec. 2020, the AgX inset matrix, log2 encoding
//!   over [−12.47393, 4.026069] EV, the 6th-order polynomial fit of the base-contrast
//!   sigmoid, the outset matrix, a 2.2 power back to linear, Rec. 2020 → sRGB, clamped.
//! - `pbr-neutral`: Khronos PBR Neutral (KhronosGroup/ToneMapping, `PBR_Neutral/
//!   pbrNeutral.glsl`; start of compression 0.8 − 0.04, desaturation 0.15): below the start
//!   of compression colours pass unchanged but for a small toe (`6.25 x²` for the smallest
//!   channel under 0.08, else a 0.04 offset), above it the peak channel is compressed
//!   toward 1 and the colour desaturated toward white.
//!
//! `scripts/tonemap-reference.py` transcribes the same reference GLSL independently (Python,
//! double precision); `tests/reference.rs` checks these operators against its numbers.
//!
//! This crate depends only on `vocab` (the names) and `glam` (the vectors).

use glam::{Mat3, Vec3};

/// A tone-mapping operator: linear radiance (after exposure) to display values in [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ToneMap {
    /// Clamp each channel to [0, 1].
    #[default]
    None,
    /// `x / (1 + x)` per channel.
    Reinhard,
    /// The ACES filmic fit, as three.js's `ACESFilmicToneMapping`.
    Aces,
    /// AgX base contrast, as three.js's `AgXToneMapping`.
    Agx,
    /// Khronos PBR Neutral.
    PbrNeutral,
}

impl vocab::Vocabulary for ToneMap {
    const CONCEPT: &'static str = "tone mapper";
    const ALL: &'static [Self] = &[
        ToneMap::None,
        ToneMap::Reinhard,
        ToneMap::Aces,
        ToneMap::Agx,
        ToneMap::PbrNeutral,
    ];

    fn name(self) -> &'static str {
        match self {
            ToneMap::None => "none",
            ToneMap::Reinhard => "reinhard",
            ToneMap::Aces => "aces",
            ToneMap::Agx => "agx",
            ToneMap::PbrNeutral => "pbr-neutral",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            ToneMap::None => &["clamp"],
            ToneMap::Reinhard => &[],
            ToneMap::Aces => &["aces-filmic"],
            ToneMap::Agx => &[],
            ToneMap::PbrNeutral => &["neutral", "khronos-neutral"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            ToneMap::None => "clamp each channel to [0, 1] (radiance above 1 clips)",
            ToneMap::Reinhard => "x / (1 + x) per channel (Reinhard 2002, as three.js)",
            ToneMap::Aces => {
                "ACES filmic: Hill's RRT+ODT fit with the AP1 matrices, as three.js (input / 0.6)"
            }
            ToneMap::Agx => "AgX base contrast (Sobotka), as three.js",
            ToneMap::PbrNeutral => {
                "Khronos PBR Neutral: colours under 0.76 kept (less a 0.04 offset), highlights compressed"
            }
        }
    }
}
vocab::display_and_from_str!(ToneMap);

/// The radiance multiplier of an exposure of `ev` stops: `2^ev`.
#[inline]
pub fn exposure_scale(ev: f32) -> f32 {
    ev.exp2()
}

/// The inputs every operator but `none` sees are clamped to [0, `MAX_INPUT`]: radiance is
/// never negative, NaN is no light, and every operator has reached its white (to 8 bits)
/// long before 10^6, while squares of larger values would overflow the fits' arithmetic.
pub const MAX_INPUT: f32 = 1.0e6;

/// How a picture is made from linear radiance: the exposure, then the tone mapper.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// The operator.
    pub tone_map: ToneMap,
    /// Exposure in stops: radiance is scaled by `2^exposure` before the operator.
    pub exposure: f32,
}

impl Look {
    /// The display value of linear `rgb`: `tone_map(rgb · 2^exposure)`, in [0, 1].
    #[inline]
    pub fn apply(self, rgb: Vec3) -> Vec3 {
        self.tone_map.apply(rgb * exposure_scale(self.exposure))
    }
}

impl ToneMap {
    /// The operator on linear RGB (already exposed); the result is in [0, 1] per channel.
    /// NaN channels count as 0.
    #[inline]
    pub fn apply(self, rgb: Vec3) -> Vec3 {
        if self == ToneMap::None {
            // `max` takes the number when one side is NaN, so NaN becomes 0; infinities
            // clip to 1: exactly the clamp 8-bit encoding does.
            return rgb.max(Vec3::ZERO).min(Vec3::ONE);
        }
        let c = rgb.max(Vec3::ZERO).min(Vec3::splat(MAX_INPUT));
        let out = match self {
            ToneMap::None => c,
            ToneMap::Reinhard => c / (Vec3::ONE + c),
            ToneMap::Aces => aces(c),
            ToneMap::Agx => agx(c),
            ToneMap::PbrNeutral => pbr_neutral(c),
        };
        out.max(Vec3::ZERO).min(Vec3::ONE)
    }
}

/// A matrix from its three columns, as GLSL's `mat3(c0, c1, c2)` takes them (and glam's
/// `Mat3::from_cols`), so that the constants below read as their sources write them.
const fn glsl_mat3(c: [[f64; 3]; 3]) -> Mat3 {
    Mat3::from_cols(
        Vec3::new(c[0][0] as f32, c[0][1] as f32, c[0][2] as f32),
        Vec3::new(c[1][0] as f32, c[1][1] as f32, c[1][2] as f32),
        Vec3::new(c[2][0] as f32, c[2][1] as f32, c[2][2] as f32),
    )
}

/// The inverse of a 3×3 matrix held as an array of columns (or of rows: the inverse of the
/// transpose is the transpose of the inverse, so the layout carries through), in double
/// precision at compile time, as GLSL's `inverse()` is taken in three.js's AgX.
const fn inverse3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let [[a, b, c], [d, e, f], [g, h, i]] = m;
    let det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    [
        [
            (e * i - f * h) / det,
            (c * h - b * i) / det,
            (b * f - c * e) / det,
        ],
        [
            (f * g - d * i) / det,
            (a * i - c * g) / det,
            (c * d - a * f) / det,
        ],
        [
            (d * h - e * g) / det,
            (b * g - a * h) / det,
            (a * e - b * d) / det,
        ],
    ]
}

const fn transpose3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// three.js's `ACESInputMat` (sRGB → XYZ → D65_2_D60 → AP1 → RRT_SAT), columns.
const ACES_INPUT: Mat3 = glsl_mat3([
    [0.59719, 0.07600, 0.02840],
    [0.35458, 0.90834, 0.13383],
    [0.04823, 0.01566, 0.83777],
]);

/// three.js's `ACESOutputMat` (ODT_SAT → XYZ → D60_2_D65 → sRGB), columns.
const ACES_OUTPUT: Mat3 = glsl_mat3([
    [1.60475, -0.10208, -0.00327],
    [-0.53108, 1.10813, -0.07276],
    [-0.07367, -0.00605, 1.07602],
]);

/// ACES filmic, as three.js's `ACESFilmicToneMapping` (without its exposure uniform, which
/// [`Look`] applies before).
// The fit's constants as its source writes them (`0.4329510`), not rounded to f32's digits.
#[allow(clippy::excessive_precision)]
fn aces(c: Vec3) -> Vec3 {
    // three.js: "the scale factor of 1/0.6 is subjective" (its issue #19621), for a
    // brighter viewing environment than ACES's reference.
    let v = ACES_INPUT * (c / 0.6);
    // Stephen Hill's fit of the RRT and ODT (BakingLab ACES.hlsl, `RRTAndODTFit`).
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    ACES_OUTPUT * (a / b)
}

/// ITU-R BT.2407 Rec. 2020 → Rec. 709 (sRGB primaries), *rows* (three.js writes them as
/// rows and transposes).
const REC2020_TO_SRGB_ROWS: [[f64; 3]; 3] = [
    [1.6605, -0.5876, -0.0728],
    [-0.1246, 1.1329, -0.0083],
    [-0.0182, -0.1006, 1.1187],
];
const REC2020_TO_SRGB: Mat3 = glsl_mat3(transpose3(REC2020_TO_SRGB_ROWS));
/// Its inverse, as three.js takes it (`inverse(LINEAR_REC2020_TO_LINEAR_SRGB)`).
const SRGB_TO_REC2020: Mat3 = glsl_mat3(transpose3(inverse3(REC2020_TO_SRGB_ROWS)));

/// three.js's `AgXInsetMatrix`, columns.
const AGX_INSET: Mat3 = glsl_mat3([
    [0.856627153315983, 0.137318972929847, 0.11189821299995],
    [0.0951212405381588, 0.761241990602591, 0.0767994186031903],
    [0.0482516061458583, 0.101439036467562, 0.811302368396859],
]);

/// three.js's `AgXOutsetMatrix`: the inverse of its `AgXOutsetMatrixInv` (columns).
const AGX_OUTSET: Mat3 = glsl_mat3(inverse3([
    [0.899796955911611, 0.11142098895748, 0.11142098895748],
    [0.0871996192028351, 0.875575586156966, 0.0871996192028349],
    [0.013003424885555, 0.0130034248855548, 0.801379391839686],
]));

/// `log2(2^LOG2_MIN · MIDDLE_GRAY)` and `log2(2^LOG2_MAX · MIDDLE_GRAY)` of AgX: the range
/// of exposures the log encoding spans.
const AGX_MIN_EV: f32 = -12.47393;
const AGX_MAX_EV: f32 = 4.026069;

/// The polynomial fit of AgX's base-contrast sigmoid on [0, 1] (three.js's
/// `agxDefaultContrastApprox`; mean squared error 3.67e-6 by its source).
fn agx_contrast(x: Vec3) -> Vec3 {
    let x2 = x * x;
    let x4 = x2 * x2;
    15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x
        - 0.00232
}

/// AgX, as three.js's `AgXToneMapping` (without its exposure uniform).
fn agx(c: Vec3) -> Vec3 {
    let v = (SRGB_TO_REC2020 * c).max(Vec3::ZERO);
    let v = (AGX_INSET * v).max(Vec3::splat(1e-10));
    let v =
        (Vec3::new(v.x.log2(), v.y.log2(), v.z.log2()) - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
    let v = agx_contrast(v.clamp(Vec3::ZERO, Vec3::ONE));
    let v = (AGX_OUTSET * v).max(Vec3::ZERO);
    REC2020_TO_SRGB * v.powf(2.2)
}

/// Khronos PBR Neutral: `startCompression = 0.8 − 0.04`, `desaturation = 0.15`
/// (KhronosGroup/ToneMapping, `PBR_Neutral/pbrNeutral.glsl`).
fn pbr_neutral(c: Vec3) -> Vec3 {
    const START_COMPRESSION: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = c.min_element();
    // The toe: a smooth 0.04 offset that reaches 0 at black.
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - offset;
    let peak = c.max_element();
    if peak < START_COMPRESSION {
        return c;
    }
    const D: f32 = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - D * D / (peak + D - START_COMPRESSION);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c.lerp(Vec3::splat(new_peak), g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_compile_time_inverses_are_inverses() {
        for (m, inv) in [
            (REC2020_TO_SRGB, SRGB_TO_REC2020),
            (
                glsl_mat3([
                    [0.899796955911611, 0.11142098895748, 0.11142098895748],
                    [0.0871996192028351, 0.875575586156966, 0.0871996192028349],
                    [0.013003424885555, 0.0130034248855548, 0.801379391839686],
                ]),
                AGX_OUTSET,
            ),
        ] {
            let id = m * inv;
            assert!(id.abs_diff_eq(Mat3::IDENTITY, 1e-6), "{id}");
            assert!(inv.abs_diff_eq(m.inverse(), 1e-5));
        }
    }
}
