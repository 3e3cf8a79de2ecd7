//! The integration tests of `raster`, built as one test binary: each file of this folder is
//! a module of it, so the dependencies are linked, and the helpers and generic code the files
//! share compiled, once rather than once per file (the test build is the longest step of CI).
//! A new test file needs its line here. `cargo test -p raster --test integration NAME` runs
//! the tests whose path contains NAME (a file's name picks that file).

mod bad_input;
mod clipping;
mod common;
mod determinism;
mod fill_rule;
mod interpolation;
mod multisample;
mod small_triangles;
mod stencil_depth_color;
mod zbuffer_seed;
