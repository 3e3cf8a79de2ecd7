//! Helpers shared by tests.
pub mod gltf_writer;
