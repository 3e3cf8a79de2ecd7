//! envmap (placeholder)
