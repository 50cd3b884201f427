//! The one way perigrain writes a file that someone may read while it is written or after a
//! crash: outputs, study tables and reports, checkpoints and the verification's `validation.json`
//! all go through [`write_atomic`]; the wrappers beside their callers (`output`, `study::table`,
//! `checkpoint`, `cli::validate`) only choose the [`Durability`] and map the error.
//!
//! What it guarantees, with either durability:
//!
//! - **Atomic for readers.** The content goes to a temporary file in the target's own folder
//!   (`NAME.tmpPID`, so the rename never crosses a file system), which is then renamed over the
//!   target: a reader opening the path sees the old file or the whole new one, never a part.
//! - **Nothing changed on failure.** An error before the rename leaves the target as it was and
//!   removes the temporary file.
//! - **Concurrent processes do not collide.** The temporary file is named after the process, so
//!   two processes writing one path each rename a whole file (the last rename wins); two threads
//!   of one process must not write the same path at once.
//!
//! A process killed between the creation of the temporary file and the rename leaves it behind
//! (a later write from a process of the same id overwrites it); the target is intact.

use std::io::Write;
use std::path::{Path, PathBuf};

/// What survives a crash of the machine (power loss, kernel panic), not only of the process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// The rename alone. A killed process leaves the old or the new file, as above; after a
    /// machine crash the path may hold the old content, the new one, or, on some file systems,
    /// a file the data never reached. For what the next run rewrites and nobody resumes from:
    /// a run's outputs, the verification report.
    Renamed,
    /// The temporary file is synced (`fsync`) before the rename, so the name never points at
    /// data not on disk, and the folder is synced after it, so the rename is on disk when
    /// [`write_atomic`] returns: after a machine crash the path holds the new content if the
    /// call had returned, else the old one. Costs a disk flush or two; for what a resumed run
    /// or study reads back: checkpoints, study tables. The folder's sync is skipped where a
    /// folder cannot be opened for it (Windows), which leaves the rename to the file system.
    Synced,
}

fn temporary(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".tmp{}", std::process::id()));
    PathBuf::from(name)
}

/// Writes `path` atomically with `durability` (the module's doc says what that guarantees):
/// `fill` writes the content into a temporary file beside it, which is then renamed over
/// `path`.
///
/// # Errors
/// I/O errors of the creation, the writing, the file's sync or the rename (the temporary file
/// is removed then and `path` is untouched).
pub fn write_atomic(
    path: &Path,
    durability: Durability,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temporary(path);
    let written = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        if durability == Durability::Synced {
            file.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
        return written;
    }
    if durability == Durability::Synced {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
        // Folders cannot be opened for syncing everywhere (Windows): the rename is done either way.
        if let Ok(d) = std::fs::File::open(dir.unwrap_or(Path::new("."))) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}
