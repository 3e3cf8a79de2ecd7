//! Progress reporting: the tracer announces the image's rows and reports each row as it
//! finishes, from whichever thread traced it. It uses the envmap crate's [`Progress`] trait,
//! so one terminal progress bar serves every long operation of the command line.

pub use envmap::{CountProgress, NoProgress, Progress};
