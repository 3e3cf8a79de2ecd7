//! How a texture lookup combines texels and mip levels.

/// How a texture lookup combines texels.
///
/// The names follow OpenGL's minification filters: `Nearest` is `NEAREST_MIPMAP_NEAREST`,
/// `Bilinear` is `LINEAR_MIPMAP_NEAREST` and `Trilinear` is `LINEAR_MIPMAP_LINEAR`. With a
/// level of detail of 0 (or a map without mip levels) the first two are the plain `NEAREST`
/// and `LINEAR` lookups of level 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    /// The texel whose area contains the lookup point, in the level nearest the LOD.
    Nearest,
    /// Bilinear between the four texels around the point, in the level nearest the LOD.
    #[default]
    Bilinear,
    /// Bilinear in the two levels around the LOD, blended linearly between them.
    Trilinear,
}

impl vocab::Vocabulary for Filter {
    const CONCEPT: &'static str = "filter";
    const ALL: &'static [Self] = &[Filter::Nearest, Filter::Bilinear, Filter::Trilinear];

    fn name(self) -> &'static str {
        match self {
            Filter::Nearest => "nearest",
            Filter::Bilinear => "bilinear",
            Filter::Trilinear => "trilinear",
        }
    }

    fn description(self) -> &'static str {
        match self {
            Filter::Nearest => "the nearest texel of the nearest mip level",
            Filter::Bilinear => "bilinear in the nearest mip level",
            Filter::Trilinear => "bilinear in the two nearest mip levels, blended",
        }
    }
}
vocab::display_and_from_str!(Filter);
