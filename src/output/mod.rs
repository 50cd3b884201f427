//! Output files of a run (README § What a run prints and writes): `summary.json`, `force.csv`, `nodes.csv`, `damage.png`,
//! `fragments.png`, VTK `.vtu` snapshots and their ParaView time series (`snapshots.pvd`), the
//! movie `movie.gif`, and the pictures of `perigrain preview`. Each writer goes through a
//! temporary file and a rename, so a reader never sees half a file.

mod images;
mod movie;
mod pvd;
mod summary;
mod tables;
mod vtu;

pub use images::{
    FILE_ACROSS, Legend, PLATE_BAND, PLATE_GREY, PlateBand, Raster, SIDE_GAP, Scale, TITLE_BAND,
    damage_colour, damage_figure, field_at, fragment_colours, fragments_figure, save_png,
    side_by_side, with_legend, write_damage_png, write_fragments_png,
};
pub use movie::{FRAME_SIZE, FRAMES_FILE, FrameHead, FrameLog, MOVIE_FILE, write_movie};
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
