//! ParaView's time series of a run: a `.pvd` collection listing its VTK files with their times,
//! which ParaView opens as one animated data set.

use std::path::Path;

/// Writes the collection of `files` (name relative to the `.pvd`'s folder, time in s), in order.
///
/// # Errors
/// I/O errors.
pub fn write_pvd(path: &Path, files: &[(String, f64)]) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
        )?;
        writeln!(w, "<Collection>")?;
        for (file, time) in files {
            // `{:e}` keeps every bit of the time and is valid XML/float text.
            writeln!(
                w,
                r#"<DataSet timestep="{time:e}" group="" part="0" file="{file}"/>"#
            )?;
        }
        writeln!(w, "</Collection>\n</VTKFile>")
    })
}
