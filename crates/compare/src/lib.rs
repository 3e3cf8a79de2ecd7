//! compare (placeholder)
