//! The integration tests of `envmap`, built as one test binary: each file of this folder is
//! a module of it, so the dependencies are linked, and the helpers and generic code the files
//! share compiled, once rather than once per file (the test build is the longest step of CI).
//! A new test file needs its line here. `cargo test -p envmap --test integration NAME` runs
//! the tests whose path contains NAME (a file's name picks that file).

mod bad_input;
mod bench_bake;
mod buffer_reuse;
mod conversions;
mod ibl_dfg;
mod ibl_diffuse;
mod ibl_ktx2;
mod ibl_specular;
mod lanes;
mod layers;
mod outputs;
mod real_data;
