//! The integration tests of `render`, built as one test binary: each file of this folder is
//! a module of it, so the dependencies are linked, and the helpers and generic code the files
//! share compiled, once rather than once per file (the test build is the longest step of CI).
//! A new test file needs its line here. `cargo test -p render --test integration NAME` runs
//! the tests whose path contains NAME (a file's name picks that file).

mod bench_reference;
mod common;
mod envmapping;
mod mip_lod;
mod mirrors;
mod mirrors_vs_trace;
mod multisample;
mod pbr;
mod pbr_textures;
mod probes;
mod scenes_render;
mod shadows;
mod trace_reference;
