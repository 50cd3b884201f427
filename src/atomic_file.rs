//! Writing a file so that a reader never sees it half written: the content goes to a temporary
//! file beside it (named after the process, so concurrent writers of one folder do not collide),
//! which is then renamed over the target. Outputs, study tables and checkpoints all write so.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Whether the content must survive a crash of the machine, not only of the process: the file
/// and then its folder are synced to disk before and after the rename (checkpoints and study
/// tables, which a resumed run reads back), at the cost of a disk flush.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// The rename alone: atomic for readers, not across a power loss.
    Renamed,
    /// Synced before and after the rename.
    Synced,
}

fn temporary(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".tmp{}", std::process::id()));
    PathBuf::from(name)
}

/// Writes `path` atomically: `fill` writes into a temporary file beside it, which is then
/// renamed over `path`.
///
/// # Errors
/// I/O errors (the temporary file is removed then).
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
