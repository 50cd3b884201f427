//! Output files of a run (README § What a run prints and writes): `summary.json`, `force.csv`, `nodes.csv`, `damage.png`,
//! `fragments.png`, VTK `.vtu` snapshots and their ParaView time series (`snapshots.pvd`). Each
//! writer goes through a temporary file and a rename, so a reader never sees half a file.

mod images;
mod pvd;
mod summary;
mod tables;
mod vtu;

pub use images::{write_damage_png, write_fragments_png};
pub use pvd::write_pvd;
pub use summary::Summary;
pub use tables::{write_force_csv, write_history_csv, write_nodes_csv};
pub use vtu::write_vtu;

use std::io::Write;
use std::path::Path;

/// Writes an output file atomically ([`crate::atomic_file`]): a run's outputs are rewritten by
/// the next run, not read back, so the rename is enough.
pub(crate) fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    crate::atomic_file::write_atomic(path, crate::atomic_file::Durability::Renamed, fill)
}
