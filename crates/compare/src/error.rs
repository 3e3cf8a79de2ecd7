//! Why two images cannot be compared.

/// Why two images (or an image and a mask) cannot be compared.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CompareError {
    /// The images have different sizes.
    #[error("the images differ in size: {a_width}x{a_height} and {b_width}x{b_height}")]
    SizeMismatch {
        /// Width of the first image.
        a_width: u32,
        /// Height of the first image.
        a_height: u32,
        /// Width of the second image.
        b_width: u32,
        /// Height of the second image.
        b_height: u32,
    },
    /// A mask does not have one entry per pixel.
    #[error("the mask has {found} entries for {expected} pixels")]
    MaskSize {
        /// Pixels in the images.
        expected: usize,
        /// Entries in the mask.
        found: usize,
    },
}

/// Checks that two images have the same size.
pub(crate) fn same_size(a: (u32, u32), b: (u32, u32)) -> Result<(), CompareError> {
    if a == b {
        Ok(())
    } else {
        Err(CompareError::SizeMismatch {
            a_width: a.0,
            a_height: a.1,
            b_width: b.0,
            b_height: b.1,
        })
    }
}
