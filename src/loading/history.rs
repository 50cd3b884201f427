//! A loading's own history table (`impact.csv`, `shear.csv`): the columns it records beside the
//! generic `force.csv`, sampled by its record system and written by `perigrain run`.

use bevy_ecs::prelude::Resource;

use crate::math::Real;
use crate::saved_state::Saved;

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

impl Saved for LoadingHistory {
    type State = Vec<Vec<Real>>;
    fn save(&self) -> Self::State {
        self.rows.clone()
    }
    fn check(&self, rows: &Self::State) -> Result<(), String> {
        match rows.iter().find(|r| r.len() != self.columns.len()) {
            Some(r) => Err(format!(
                "a row of {} values saved for the {} columns of {}",
                r.len(),
                self.columns.len(),
                self.file
            )),
            None => Ok(()),
        }
    }
    fn restore(&mut self, rows: Self::State) {
        self.rows = rows;
    }
}
