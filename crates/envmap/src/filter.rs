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

/// The most lookups an anisotropic lookup averages along a stretched footprint (the largest
/// value of GL's `TEXTURE_MAX_ANISOTROPY` speculum takes; 16 is the usual hardware limit).
pub const MAX_ANISOTROPY: u32 = 16;

/// How a lookup with screen-space derivatives filters (the state of an OpenGL sampler
/// object that speculum models): the minification filter and the most lookups the
/// anisotropic filter may spread along a stretched footprint (GL's
/// `TEXTURE_MAX_ANISOTROPY`; 1 turns it off, giving the plain GL level of detail).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Texel and mip-level combination.
    pub filter: Filter,
    /// 1 to [`MAX_ANISOTROPY`].
    pub max_anisotropy: u32,
}

impl Sampler {
    /// `filter` with anisotropic filtering up to [`MAX_ANISOTROPY`] lookups.
    pub fn new(filter: Filter) -> Self {
        Self::with_anisotropy(filter, MAX_ANISOTROPY)
    }

    /// `filter` with at most `max_anisotropy` lookups (clamped to 1..=16).
    pub fn with_anisotropy(filter: Filter, max_anisotropy: u32) -> Self {
        Self {
            filter,
            max_anisotropy: max_anisotropy.clamp(1, MAX_ANISOTROPY),
        }
    }
}

impl Default for Sampler {
    /// Trilinear with anisotropic filtering up to 16 lookups: what the renderer uses.
    fn default() -> Self {
        Self::new(Filter::Trilinear)
    }
}
