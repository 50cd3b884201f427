//! Square-grid meshes of bodies.

use crate::components::Lattice;

/// The grid cells of a disk of `nodes_per_diameter` spacings across: every integer point `(i, j)`
/// with `i² + j² ≤ (n/2)²`, row by row (the node set LAMMPS's `region cylinder` gives the same
/// disk: 51 433 nodes for n = 256).
pub fn disk_lattice(nodes_per_diameter: u32, spacing: f64) -> Lattice {
    let r = f64::from(nodes_per_diameter) / 2.0;
    let r2 = r * r * (1.0 + 1e-12);
    let m = r.floor() as i32;
    let mut cell = Vec::new();
    for j in -m..=m {
        for i in -m..=m {
            if f64::from(i * i + j * j) <= r2 {
                cell.push([i, j]);
            }
        }
    }
    lattice_from_cells(cell, spacing)
}

/// The grid cells of a rectangle of `columns × rows` nodes, row by row: `i` from `−(columns/2)` to
/// `columns − 1 − columns/2` (integer division), likewise `j`, so the node set is centred on the
/// origin when both counts are odd.
pub fn rect_lattice(columns: u32, rows: u32, spacing: f64) -> Lattice {
    let (nx, ny) = (columns as i32, rows as i32);
    let (i0, j0) = (-(nx / 2), -(ny / 2));
    let cell = (j0..j0 + ny)
        .flat_map(|j| (i0..i0 + nx).map(move |i| [i, j]))
        .collect();
    lattice_from_cells(cell, spacing)
}

/// A lattice over the given cells (in the order given).
pub fn lattice_from_cells(cell: Vec<[i32; 2]>, spacing: f64) -> Lattice {
    let min = [
        cell.iter().map(|c| c[0]).min().unwrap_or(0),
        cell.iter().map(|c| c[1]).min().unwrap_or(0),
    ];
    let max = [
        cell.iter().map(|c| c[0]).max().unwrap_or(0),
        cell.iter().map(|c| c[1]).max().unwrap_or(0),
    ];
    let size = [
        (max[0] - min[0] + 1) as usize,
        (max[1] - min[1] + 1) as usize,
    ];
    let mut index = vec![u32::MAX; size[0] * size[1]];
    for (n, c) in cell.iter().enumerate() {
        index[(c[1] - min[1]) as usize * size[0] + (c[0] - min[0]) as usize] = n as u32;
    }
    Lattice {
        spacing,
        cell,
        min,
        size,
        index,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_disk_has_the_lammps_node_count() {
        // The LAMMPS input of shared/peers/lammps creates 51 433 atoms for n = 256.
        assert_eq!(disk_lattice(256, 1.0).cell.len(), 51_433);
    }

    #[test]
    fn rectangle_is_row_major_and_centred() {
        let l = rect_lattice(5, 3, 1.0);
        assert_eq!(l.cell.len(), 15);
        assert_eq!(l.cell[0], [-2, -1]);
        assert_eq!(l.cell[1], [-1, -1]);
        assert_eq!(l.cell[14], [2, 1]);
    }

    #[test]
    fn small_disk_counts_lattice_points_in_the_circle() {
        // Integer points with i² + j² ≤ 4: 13 (Gauss circle problem, r = 2).
        let l = disk_lattice(4, 1.0);
        assert_eq!(l.cell.len(), 13);
        assert_eq!(l.node_at(0, 0).map(|n| l.cell[n as usize]), Some([0, 0]));
        assert_eq!(l.node_at(2, 2), None);
    }
}
