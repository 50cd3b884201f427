//! A loading's own history table (`impact.csv`, `shear.csv`): the columns it records beside the
//! generic `force.csv`, sampled by its record system and written by `perigrain run`.

use bevy_ecs::prelude::Resource;

use crate::math::Real;

/// One table of samples, one row every `output.record_every` steps.
#[derive(Resource, Debug, Clone)]
pub struct LoadingHistory {
    /// File name in the output folder.
    pub file: &'static str,
    /// Column names.
    pub columns: &'static [&'static str],
    /// Rows, each `columns.len()` long.
    pub rows: Vec<Vec<Real>>,
}

impl LoadingHistory {
    /// An empty table.
    pub fn new(file: &'static str, columns: &'static [&'static str]) -> Self {
        Self {
            file,
            columns,
            rows: Vec::new(),
        }
    }
}
