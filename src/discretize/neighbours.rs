//! Bonds within the horizon, from the grid stencil, in CSR form from both ends.

use crate::components::{Bonds, Lattice};

/// Bonds of every node to the nodes at the `stencil` offsets that exist, each of stiffness
/// `stiffness`. Rows are sorted by neighbour index, so the layout (and every sum over a row)
/// is fixed by the lattice alone.
pub fn build_bonds(lattice: &Lattice, stencil: &[(i32, i32)], stiffness: f64) -> Bonds {
    let n = lattice.cell.len();
    let mut offsets = Vec::with_capacity(n + 1);
    let mut neighbor = Vec::with_capacity(n * stencil.len());
    let mut rest_len = Vec::with_capacity(n * stencil.len());
    offsets.push(0u32);
    let mut row: Vec<(u32, f64)> = Vec::with_capacity(stencil.len());
    for c in &lattice.cell {
        row.clear();
        for &(di, dj) in stencil {
            if let Some(j) = lattice.node_at(c[0] + di, c[1] + dj) {
                row.push((j, f64::from(di * di + dj * dj).sqrt() * lattice.spacing));
            }
        }
        row.sort_by_key(|&(j, _)| j);
        for &(j, l) in &row {
            neighbor.push(j);
            rest_len.push(l);
        }
        offsets.push(neighbor.len() as u32);
    }
    let m = neighbor.len();
    // Length classes: the distinct reference lengths, in increasing order.
    let mut lengths: Vec<f64> = rest_len.clone();
    lengths.sort_by(f64::total_cmp);
    lengths.dedup();
    assert!(lengths.len() <= 256, "more than 256 distinct bond lengths");
    let len_class = rest_len.iter().map(|l| lengths.binary_search_by(|x| x.total_cmp(l)).expect("listed") as u8).collect();
    Bonds {
        offsets,
        neighbor,
        rest_len,
        stiffness: vec![stiffness; m],
        intact: vec![true; m],
        active: vec![stiffness as f32; m],
        len_class,
        class_inv_len: lengths.iter().map(|l| 1.0 / l).collect(),
        max_stretch: vec![0.0; n],
        broken: vec![0; n],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::disk_lattice;
    use crate::scene::stencil;

    #[test]
    fn every_bond_is_stored_from_both_ends() {
        let lattice = disk_lattice(16, 1.0);
        let bonds = build_bonds(&lattice, &stencil(3.015), 1.0);
        for i in 0..bonds.node_count() {
            for b in bonds.row(i) {
                let j = bonds.neighbor[b] as usize;
                assert!(bonds.row(j).any(|c| bonds.neighbor[c] as usize == i));
            }
        }
    }
}
