//! Texture storage, the layer under every projection: float RGB images with a one-texel
//! border, the rules that fill the border, the lookup kernels, the texel buffers and the mip
//! chains.
//!
//! Every lookup reads a 2x2 block, so a one-texel ring around the image, filled by the
//! projection's own rule (wrap around the panorama, across the pole, onto the neighbouring
//! cube face, ...), makes bilinear filtering seamless with no branch and no per-lookup
//! clamping or wrapping: the fast path of every sampler is a face/coordinate computation,
//! four loads and three lerps.
//!
//! Bottom-up: [`alloc`] (texel buffers: zeroed pages, the reuse pool, the size limit) ->
//! [`image`] ([`BorderedImage`]: storage and plain access) -> [`border`] (the ring's rules)
//! and [`kernel`] (unchecked bilinear fetches, streaming stores) -> [`mips`] (mip chains
//! and their one filtered lookup). The unsafe code is all in `alloc` and `kernel`.

pub(crate) mod alloc;
pub(crate) mod border;
pub(crate) mod image;
pub(crate) mod kernel;
pub(crate) mod mips;

pub(crate) use alloc::check_map_size;
pub use alloc::{MAX_MAP_TEXELS, reused_texel_buffers};
pub(crate) use border::{Border, border_ring};
pub(crate) use image::{BorderedImage, to_vec3};
pub(crate) use kernel::trunc_positive;
pub(crate) use mips::{Mips, mip_sizes, sample_levels, sample_levels4};
