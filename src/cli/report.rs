//! `perigrain report DIR...`: merges study folders (shards) and remakes the fits, figures and
//! report (the work is in [`super::study`]).

pub use super::study::{ReportArgs, report};
