//! VTK XML unstructured grid (`.vtu`, ASCII) of the node fields, for ParaView: one vertex cell
//! per node, at its current position.

use std::path::Path;

use crate::analysis::TestResults;
use crate::components::Nodes;

/// Writes the nodes with `displacement`, `velocity`, `damage`, `fragment` (the flood fill at the
/// scene's damage threshold, −1 for crack nodes) and `stress` point arrays. `stress` is the
/// virial stress as a full 3×3 tensor (row-major, `σzz = σxz = σyz = 0`): nine components are
/// what ParaView reads as a tensor (eigenvalues, principal directions, tensor glyphs).
///
/// # Errors
/// I/O errors.
pub fn write_vtu(path: &Path, nodes: &Nodes, r: &TestResults) -> std::io::Result<()> {
    let n = nodes.len();
    super::write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">"#
        )?;
        writeln!(
            w,
            "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
        )?;
        writeln!(
            w,
            r#"<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">"#
        )?;
        for x in &nodes.pos {
            writeln!(w, "{} {} 0", x.x, x.y)?;
        }
        writeln!(w, "</DataArray></Points>\n<Cells>")?;
        writeln!(
            w,
            r#"<DataArray type="Int32" Name="connectivity" format="ascii">"#
        )?;
        for i in 0..n {
            writeln!(w, "{i}")?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">"
        )?;
        for i in 1..=n {
            writeln!(w, "{i}")?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
        )?;
        for _ in 0..n {
            writeln!(w, "1")?;
        }
        writeln!(w, "</DataArray>\n</Cells>\n<PointData Scalars=\"damage\">")?;
        writeln!(
            w,
            r#"<DataArray type="Float64" Name="displacement" NumberOfComponents="3" format="ascii">"#
        )?;
        for (x, x0) in nodes.pos.iter().zip(&nodes.ref_pos) {
            writeln!(w, "{} {} 0", x.x - x0.x, x.y - x0.y)?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">"
        )?;
        for v in &nodes.vel {
            writeln!(w, "{} {} 0", v.x, v.y)?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"Float64\" Name=\"damage\" format=\"ascii\">"
        )?;
        for d in &r.damage {
            writeln!(w, "{d}")?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"Int32\" Name=\"fragment\" format=\"ascii\">"
        )?;
        for f in &r.fragments.label {
            writeln!(w, "{f}")?;
        }
        writeln!(
            w,
            "</DataArray>\n<DataArray type=\"Float64\" Name=\"stress\" NumberOfComponents=\"9\" format=\"ascii\">"
        )?;
        for &[xx, yy, xy] in &r.stress {
            writeln!(w, "{xx} {xy} 0 {xy} {yy} 0 0 0 0")?;
        }
        writeln!(
            w,
            "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>"
        )
    })
}
