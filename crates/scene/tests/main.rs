//! The integration tests of `scene`, built as one test binary: each file of this folder is
//! a module of it, so the dependencies are linked, and the helpers and generic code the files
//! share compiled, once rather than once per file (the test build is the longest step of CI).
//! A new test file needs its line here. `cargo test -p scene --test integration NAME` runs
//! the tests whose path contains NAME (a file's name picks that file).

mod broken;
mod format;
mod gltf;
mod gltf_textures;
mod ibl;
mod meshes;
mod model;
mod optics;
mod scenes;
mod support;
mod textures;
