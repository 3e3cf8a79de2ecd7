//! viewer (placeholder)
