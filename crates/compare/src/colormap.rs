//! A perceptual colormap for error images: matplotlib's *inferno* (Stéfan van der Walt and
//! Nathaniel Smith, 2015, CC0), whose brightness grows steadily from black to pale yellow, so
//! a bigger error always looks brighter, in colour and in grey print alike.

/// Inferno sampled at 17 evenly spaced points, `t = k/16` (entries 0, 16, 32, … 255 of
/// matplotlib's 256-entry table, `_cm_listed.py`), as sRGB-encoded values in [0, 1].
/// [`inferno`] interpolates linearly between them; the largest deviation from the full
/// table is under 1/255.
pub const INFERNO: [[f32; 3]; 17] = [
    [0.001462, 0.000466, 0.013866],
    [0.042253, 0.028139, 0.141141],
    [0.129285, 0.047293, 0.290788],
    [0.238273, 0.036621, 0.396353],
    [0.341500, 0.062325, 0.429425],
    [0.441207, 0.099338, 0.431594],
    [0.540920, 0.134729, 0.415123],
    [0.640135, 0.171438, 0.381065],
    [0.735683, 0.215906, 0.330245],
    [0.817341, 0.270954, 0.270390],
    [0.890341, 0.347957, 0.198286],
    [0.944285, 0.442772, 0.120354],
    [0.977092, 0.550850, 0.039050],
    [0.987945, 0.667748, 0.058329],
    [0.976108, 0.789974, 0.196018],
    [0.948683, 0.910473, 0.395289],
    [0.988362, 0.998364, 0.644924],
];

/// The inferno colour at `t` in [0, 1] (clamped; NaN gives the colour of 0) as 8-bit sRGB.
pub fn inferno(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * 16.0;
    let i = (x as usize).min(15);
    let f = x - i as f32;
    let (a, b) = (INFERNO[i], INFERNO[i + 1]);
    std::array::from_fn(|k| ((a[k] + (b[k] - a[k]) * f) * 255.0).round() as u8)
}
