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

/// Writes `path` atomically: `fill` writes into `path.tmp`, which is then renamed.
pub(crate) fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        w.flush()?;
    }
    std::fs::rename(&tmp, path)
}
