//! How a map holds its texels in memory.

/// How a map holds its texels: what a GPU texture's internal format is to it.
///
/// Maps are made, filtered and mipmapped in f32; a map held in half floats rounds every
/// texel once, after its mip chain is built (or as it is written, by the equirect <-> cube
/// conversions [`crate::CubeMap::from_equirect_in`] and [`crate::Equirect::from_cube_in`],
/// whose border texels that are means of others are means of rounded texels),
/// and is looked up as before: the same bilinear and trilinear maths, in f32, on the
/// rounded texels. Half the bytes means half the memory
/// (a lookup still reads two cache lines, one per row of its 2×2 block, so it is no faster:
/// the README has the figures). The cost is the rounding: at most 2⁻¹¹ of
/// a texel's value (half a unit in the last place of binary16's 11-bit significand) from
/// 2⁻¹⁴ (6.1·10⁻⁵, the smallest normal half) up to 65504, at most 2⁻²⁵ (3·10⁻⁸) below it,
/// values above 65504 held at 65504.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Texels {
    /// 32-bit floats: RGB in 16 bytes a texel (with a pad, for aligned SIMD loads).
    #[default]
    F32,
    /// IEEE 754 half floats (binary16): RGB in 8 bytes a texel, as `RGBA16F`.
    F16,
}

impl vocab::Vocabulary for Texels {
    const CONCEPT: &'static str = "texel format";
    const ALL: &'static [Self] = &[Texels::F32, Texels::F16];

    fn name(self) -> &'static str {
        match self {
            Texels::F32 => "f32",
            Texels::F16 => "f16",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            Texels::F32 => &["float", "rgba32f"],
            Texels::F16 => &["half", "rgba16f"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            Texels::F32 => "32-bit floats, 16 bytes a texel (exact)",
            Texels::F16 => {
                "half floats, 8 bytes a texel (each value rounded to 2^-11 of itself, at most 65504)"
            }
        }
    }
}
vocab::display_and_from_str!(Texels);

impl Texels {
    /// Bytes a texel takes in memory.
    pub fn bytes_per_texel(self) -> u64 {
        match self {
            Texels::F32 => 16,
            Texels::F16 => 8,
        }
    }
}
