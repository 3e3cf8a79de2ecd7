//! One module per subcommand.

pub mod bake;
pub mod bench;
pub mod compare;
pub mod convert;
pub mod diff;
pub mod ibl;
pub mod render;
pub mod scene;
pub mod trace;
pub mod view;
