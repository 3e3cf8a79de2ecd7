//! raster (placeholder)
