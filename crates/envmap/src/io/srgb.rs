//! The sRGB transfer function (IEC 61966-2-1), exact for 8-bit data.

use std::sync::OnceLock;

/// sRGB-encoded value in [0, 1] -> linear.
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear value -> sRGB-encoded, clamped to [0, 1].
#[inline]
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

fn decode_lut() -> &'static [f32; 256] {
    static LUT: OnceLock<[f32; 256]> = OnceLock::new();
    LUT.get_or_init(|| {
        std::array::from_fn(|k| {
            let c = k as f64 / 255.0;
            (if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }) as f32
        })
    })
}

/// The linear values at which the correctly rounded 8-bit encoding steps from k to k + 1:
/// `decode((k + 0.5)/255)`, computed in f64.
fn encode_thresholds() -> &'static [f32; 255] {
    static T: OnceLock<[f32; 255]> = OnceLock::new();
    T.get_or_init(|| {
        std::array::from_fn(|k| {
            let c = (k as f64 + 0.5) / 255.0;
            (if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }) as f32
        })
    })
}

/// An sRGB byte -> linear (a table lookup).
#[inline]
pub fn decode_u8(b: u8) -> f32 {
    decode_lut()[b as usize]
}

/// Linear -> the correctly rounded sRGB byte, `round(255 encode(l))`, by binary search in
/// the 255 step thresholds: exact, and no `powf` per pixel. NaN and negatives give 0.
#[inline]
pub fn encode_u8(l: f32) -> u8 {
    encode_thresholds().partition_point(|&t| t <= l) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_then_encode_is_the_identity_on_bytes() {
        for b in 0..=255u8 {
            assert_eq!(encode_u8(decode_u8(b)), b);
        }
    }

    #[test]
    fn encode_matches_the_formula_rounded() {
        let mut mismatches = 0;
        for k in 0..100_000 {
            let l = k as f32 / 100_000.0;
            let want = (linear_to_srgb(l) as f64 * 255.0).round() as u8;
            let got = encode_u8(l);
            // f32 powf can land on the other side of a .5 only within an ulp of a step.
            if got != want {
                mismatches += 1;
                assert!(got.abs_diff(want) == 1);
            }
        }
        assert!(mismatches < 5, "{mismatches} mismatches");
        assert_eq!(encode_u8(-1.0), 0);
        assert_eq!(encode_u8(f32::NAN), 0);
        assert_eq!(encode_u8(7.0), 255);
        assert!((srgb_to_linear(0.5) - 0.214_041_14).abs() < 1e-6);
    }
}
