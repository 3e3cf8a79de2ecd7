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
