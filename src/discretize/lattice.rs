//! Meshes of bodies on a square or triangular lattice.

use crate::components::{Lattice, LatticeKind};

/// The cells of a disk of `nodes_per_diameter` spacings across: every lattice point within
/// `n/2` spacings of the centre (a tiny tolerance keeps points on the circle), row by row, `i`
/// ascending in each row. On the square lattice that is the node set LAMMPS's `region cylinder`
/// gives for the same disk (51 433 nodes for n = 256).
pub fn disk_lattice(kind: LatticeKind, nodes_per_diameter: u32, spacing: f64) -> Lattice {
    let cell = disk_rows(kind, nodes_per_diameter)
        .flat_map(|(j, i0, i1)| (i0..=i1).map(move |i| [i, j]))
        .collect();
    lattice_from_cells(kind, cell, spacing)
}

/// The rows of [`disk_lattice`]: `(j, first i, last i)` of each non-empty row, without building
/// the cells (what the memory estimate counts).
pub fn disk_rows(
    kind: LatticeKind,
    nodes_per_diameter: u32,
) -> impl Iterator<Item = (i32, i32, i32)> {
    let r = f64::from(nodes_per_diameter) / 2.0;
    let r2 = r * r * (1.0 + 1e-12);
    // Rows and columns reach at most r/pitch from the centre in grid coordinates.
    let m = match kind {
        LatticeKind::Square => r.floor() as i32,
        LatticeKind::Triangular => (2.0 * r).ceil() as i32 + 1,
    };
    (-m..=m).filter_map(move |j| {
        let inside = |i: i32| match kind {
            // The integer sum, as the square disk was always built.
            LatticeKind::Square => f64::from(i * i + j * j) <= r2,
            LatticeKind::Triangular => {
                let (x, y) = kind.offset(i, j);
                x * x + y * y <= r2
            }
        };
        // The row is a chord, so its cells are contiguous: bracket it from the circle's equation
        // in grid coordinates, then trim to the exact test.
        let y = kind.offset(0, j).1;
        let half = (r2 - y * y).max(0.0).sqrt();
        let (u0, _) = kind.coords(-half, y);
        let (u1, _) = kind.coords(half, y);
        let (mut first, mut last) = (u0.floor() as i32 - 1, u1.ceil() as i32 + 1);
        while first <= last && !inside(first) {
            first += 1;
        }
        while last >= first && !inside(last) {
            last -= 1;
        }
        (first <= last).then_some((j, first, last))
    })
}

/// The cells of a rectangle of `columns × rows` nodes, row by row, centred on the origin. On the
/// square lattice `i` runs from `−(columns/2)` to `columns − 1 − columns/2` (integer division),
/// likewise `j`, so the node set is exactly centred when both counts are odd. On the triangular
/// lattice the rows are `a·√3/2` apart and alternate rows are shifted by half a pitch: row `j`
/// holds the `columns` cells whose x is nearest to centred, so the sides are zigzags of half a
/// pitch.
pub fn rect_lattice(kind: LatticeKind, columns: u32, rows: u32, spacing: f64) -> Lattice {
    let (nx, ny) = (columns as i32, rows as i32);
    let (i0, j0) = (-(nx / 2), -(ny / 2));
    let cell = (j0..j0 + ny)
        .flat_map(|j| {
            // The row's first column: on the triangular lattice x = (i + j/2)·a, so shifting i
            // by −⌊j/2⌋ keeps every row within half a pitch of the others.
            let shift = match kind {
                LatticeKind::Square => 0,
                LatticeKind::Triangular => -j.div_euclid(2),
            };
            (i0 + shift..i0 + shift + nx).map(move |i| [i, j])
        })
        .collect();
    lattice_from_cells(kind, cell, spacing)
}

/// A lattice over the given cells (in the order given).
pub fn lattice_from_cells(kind: LatticeKind, cell: Vec<[i32; 2]>, spacing: f64) -> Lattice {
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
        kind,
        spacing,
        cell,
        min,
        size,
        index,
        rotation: (1.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::LatticeKind;

    #[test]
    fn reference_disk_has_the_lammps_node_count() {
        // The LAMMPS input of benches/peers (in.pmb) creates 51 433 atoms for n = 256.
        assert_eq!(
            disk_lattice(LatticeKind::Square, 256, 1.0).cell.len(),
            51_433
        );
    }

    #[test]
    fn rectangle_is_row_major_and_centred() {
        let l = rect_lattice(LatticeKind::Square, 5, 3, 1.0);
        assert_eq!(l.cell.len(), 15);
        assert_eq!(l.cell[0], [-2, -1]);
        assert_eq!(l.cell[1], [-1, -1]);
        assert_eq!(l.cell[14], [2, 1]);
    }

    #[test]
    fn small_disk_counts_lattice_points_in_the_circle() {
        // Integer points with i² + j² ≤ 4: 13 (Gauss circle problem, r = 2).
        let l = disk_lattice(LatticeKind::Square, 4, 1.0);
        assert_eq!(l.cell.len(), 13);
        assert_eq!(l.node_at(0, 0).map(|n| l.cell[n as usize]), Some([0, 0]));
        assert_eq!(l.node_at(2, 2), None);
    }

    #[test]
    fn triangular_disk_has_one_node_per_dx_squared() {
        // Gauss's circle problem on the triangular lattice: the count approaches the area over the
        // area per node, πn²/4, with an error of order the perimeter in spacings.
        for n in [64, 256] {
            let l = disk_lattice(LatticeKind::Triangular, n, 1.0);
            let area = std::f64::consts::PI * f64::from(n * n) / 4.0;
            let count = l.cell.len() as f64;
            assert!(
                (count - area).abs() < 2.0 * f64::from(n),
                "n = {n}: {count} vs {area}"
            );
            for c in &l.cell {
                assert!(l.position(*c).length() <= f64::from(n) / 2.0 * (1.0 + 1e-9));
            }
        }
    }

    #[test]
    fn triangular_rectangle_rows_stay_centred() {
        let l = rect_lattice(LatticeKind::Triangular, 6, 5, 1.0);
        assert_eq!(l.cell.len(), 30);
        let a = crate::components::TRIANGULAR_PITCH;
        for j in -2..=2 {
            let xs: Vec<f64> = l
                .cell
                .iter()
                .filter(|c| c[1] == j)
                .map(|c| l.position(*c).x)
                .collect();
            assert_eq!(xs.len(), 6);
            // Each row spans 5 pitches, starting within half a pitch of the others.
            assert!((xs[5] - xs[0] - 5.0 * a).abs() < 1e-12);
            assert!(
                (xs[0] + 3.0 * a).abs() <= 0.5 * a + 1e-12,
                "row {j}: {}",
                xs[0]
            );
        }
    }

    #[test]
    fn pitch_constant_is_sqrt_two_over_root_three() {
        let exact = (2.0 / 3.0f64.sqrt()).sqrt();
        assert!((crate::components::TRIANGULAR_PITCH - exact).abs() <= f64::EPSILON);
        // One node per dx²: the cell of a triangular lattice has area a²·√3/2.
        let a = crate::components::TRIANGULAR_PITCH;
        assert!((a * a * 3.0f64.sqrt() / 2.0 - 1.0).abs() < 1e-15);
    }
}
