//! Bonds within the horizon, from the grid stencil: the CSR state of record (every bond from both
//! ends) and its padded-grid mirror for the force loop.

use crate::components::{Bonds, Lattice, StencilBonds};

/// Bonds of every node to the nodes at the `stencil` offsets that exist, each of stiffness
/// `stiffness`. Rows are sorted by neighbour index, so the layout (and every sum over a row)
/// is fixed by the lattice alone. With the row-major lattices of [`crate::discretize`] and the
/// row-major stencil of [`crate::scene::stencil`], that is also the stencil's slot order, so the
/// CSR and grid layouts sum a node's bonds in the same order.
pub fn build_bonds(lattice: &Lattice, stencil: &[(i32, i32)], stiffness: f64) -> Bonds {
    let n = lattice.cell.len();
    let reach = stencil
        .iter()
        .map(|&(i, j)| i.abs().max(j.abs()))
        .max()
        .unwrap_or(0) as usize;
    let pad = reach.max(1);
    let width = lattice.size[0] + 2 * pad;
    let rows = lattice.size[1] + 2 * pad;
    let cells = width * rows;
    let cell_of = |c: [i32; 2]| {
        ((c[1] - lattice.min[1]) as usize + pad) * width + (c[0] - lattice.min[0]) as usize + pad
    };

    // The grid keeps each bond once, in the slot of its "positive" offset (`dj > 0`, or `dj == 0`
    // and `di > 0`) at the cell of its lower end; `opposite[s]` is the positive slot of a
    // negative stencil member `s` (the other end's view of the same bond).
    let positive: Vec<usize> = (0..stencil.len())
        .filter(|&s| is_positive(stencil[s]))
        .collect();
    let slot_of = |(di, dj): (i32, i32)| {
        positive
            .iter()
            .position(|&p| stencil[p] == (di, dj))
            .expect("the stencil is symmetric")
    };
    let half_slot: Vec<(usize, bool)> = stencil
        .iter()
        .map(|&(di, dj)| {
            if is_positive((di, dj)) {
                (slot_of((di, dj)), true)
            } else {
                (slot_of((-di, -dj)), false)
            }
        })
        .collect();
    let slot_offset_of = |(di, dj): (i32, i32)| dj as isize * width as isize + di as isize;

    let mut offsets = Vec::with_capacity(n + 1);
    let mut neighbor = Vec::with_capacity(n * stencil.len());
    let mut rest_len = Vec::with_capacity(n * stencil.len());
    let mut k_index = Vec::with_capacity(n * stencil.len());
    let mut row_span = vec![(0u32, 0u32); rows];
    for c in &lattice.cell {
        let cell = cell_of(*c);
        let (r, q) = (cell / width, (cell % width) as u32);
        let span = &mut row_span[r];
        *span = if span.0 == span.1 {
            (q, q + 1)
        } else {
            (span.0.min(q), span.1.max(q + 1))
        };
    }
    let slot_offset: Vec<isize> = positive
        .iter()
        .map(|&p| slot_offset_of(stencil[p]))
        .collect();
    // An empty grid, laid out, to give each bond its index in `k`.
    let mut layout = StencilBonds {
        width,
        rows,
        row_k: StencilBonds::row_starts(&row_span, positive.len()),
        row_span,
        slot_offset,
        ..Default::default()
    };
    let mut k = vec![0.0f32; *layout.row_k.last().expect("rows + 1 entries")];
    offsets.push(0u32);
    let mut row: Vec<(u32, f64, usize)> = Vec::with_capacity(stencil.len());
    for c in &lattice.cell {
        row.clear();
        for (s, &(di, dj)) in stencil.iter().enumerate() {
            if let Some(j) = lattice.node_at(c[0] + di, c[1] + dj) {
                row.push((j, lattice.kind.offset_len(di, dj) * lattice.spacing, s));
            }
        }
        row.sort_by_key(|&(j, _, _)| j);
        for &(j, l, s) in &row {
            neighbor.push(j);
            rest_len.push(l);
            // Both halves of a bond share one entry: at this cell for a positive offset, at the
            // neighbour's cell (in the opposite slot) for a negative one.
            let (p, own) = half_slot[s];
            let low = if own {
                cell_of(*c)
            } else {
                (cell_of(*c) as isize + slot_offset_of(stencil[s])) as usize
            };
            let idx = layout.k_at(p, low);
            k[idx] = stiffness as f32;
            k_index.push(idx as u32);
        }
        offsets.push(neighbor.len() as u32);
    }
    let m = neighbor.len();
    // Length classes: the distinct reference lengths, in increasing order.
    let mut lengths: Vec<f64> = rest_len.clone();
    lengths.sort_by(f64::total_cmp);
    lengths.dedup();
    assert!(lengths.len() <= 256, "more than 256 distinct bond lengths");
    let len_class = rest_len
        .iter()
        .map(|l| {
            lengths
                .binary_search_by(|x| x.total_cmp(l))
                .expect("listed") as u8
        })
        .collect();

    // Ghost cells sit at their lattice positions, so every cell position is finite and distinct.
    let mut x = vec![0.0; cells];
    let mut y = vec![0.0; cells];
    for r in 0..rows {
        for q in 0..width {
            let i = q as i32 - pad as i32 + lattice.min[0];
            let j = r as i32 - pad as i32 + lattice.min[1];
            let p = lattice.position([i, j]);
            x[r * width + q] = p.x;
            y[r * width + q] = p.y;
        }
    }
    let cell_of_node: Vec<u32> = lattice.cell.iter().map(|c| cell_of(*c) as u32).collect();
    assert!(
        cell_of_node.windows(2).all(|w| w[0] < w[1]),
        "nodes must be numbered in row-major cell order"
    );
    let mut row_nodes = vec![0u32; rows + 1];
    for &c in &cell_of_node {
        row_nodes[c as usize / width + 1] += 1;
    }
    for r in 0..rows {
        row_nodes[r + 1] += row_nodes[r];
    }
    let grid = StencilBonds {
        row_nodes,
        precision: Default::default(),
        slot_xi: positive
            .iter()
            .map(|&p| stencil[p])
            .map(|(di, dj)| {
                let (x, y) = lattice.kind.offset(di, dj);
                [(x * lattice.spacing) as f32, (y * lattice.spacing) as f32]
            })
            .collect(),
        slot_len: positive
            .iter()
            .map(|&p| stencil[p])
            .map(|(di, dj)| (lattice.kind.offset_len(di, dj) * lattice.spacing) as f32)
            .collect(),
        x0: x.clone(),
        y0: y.clone(),
        scratch32: std::array::from_fn(|_| vec![0.0f32; cells]),
        width,
        rows,
        pad,
        slot_offset: std::mem::take(&mut layout.slot_offset),
        slot_inv_len: positive
            .iter()
            .map(|&p| stencil[p])
            .map(|(di, dj)| 1.0 / (lattice.kind.offset_len(di, dj) * lattice.spacing))
            .collect(),
        k,
        cell_of_node,
        row_span: std::mem::take(&mut layout.row_span),
        row_k: std::mem::take(&mut layout.row_k),
        k_index,
        x,
        y,
        fx: vec![0.0; cells],
        fy: vec![0.0; cells],
        smax: vec![0.0; cells],
    };
    Bonds {
        offsets,
        neighbor,
        rest_len,
        stiffness: vec![stiffness; m],
        intact: vec![true; m],
        grid,
        len_class,
        class_inv_len: lengths.iter().map(|l| 1.0 / l).collect(),
        max_stretch: vec![0.0; n],
        top_stretch: f64::INFINITY,
        broken: vec![0; n],
    }
}

/// Whether a stencil offset is the one of its pair `±(di, dj)` that the grid stores: `dj > 0`, or
/// `dj == 0` and `di > 0`. Its neighbour lies in the same or a later row, to the right in the same.
fn is_positive((di, dj): (i32, i32)) -> bool {
    dj > 0 || (dj == 0 && di > 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::LatticeKind;
    use crate::discretize::disk_lattice;
    use crate::scene::stencil;

    #[test]
    fn every_bond_is_stored_from_both_ends() {
        let lattice = disk_lattice(LatticeKind::Square, 16, 1.0);
        let bonds = build_bonds(&lattice, &stencil(LatticeKind::Square, 3.015), 1.0);
        for i in 0..bonds.node_count() {
            for b in bonds.row(i) {
                let j = bonds.neighbor[b] as usize;
                assert!(bonds.row(j).any(|c| bonds.neighbor[c] as usize == i));
            }
        }
    }

    #[test]
    fn grid_mirror_holds_exactly_the_csr_bonds_once() {
        let lattice = disk_lattice(LatticeKind::Square, 16, 0.5);
        let st = stencil(LatticeKind::Square, 3.015);
        let bonds = build_bonds(&lattice, &st, 2.0);
        let g = &bonds.grid;
        assert_eq!(g.slot_offset.len(), st.len() / 2);
        let span_cells: usize = g.row_span.iter().map(|&(a, b)| (b - a) as usize).sum();
        assert_eq!(g.k.len(), g.slot_offset.len() * span_cells);
        assert_eq!(
            g.k.iter().filter(|&&k| k != 0.0).count(),
            bonds.bond_count()
        );
        let mut halves = vec![0u32; g.k.len()];
        for i in 0..bonds.node_count() {
            let ci = g.cell_of_node[i] as usize;
            assert!((g.x[ci] - f64::from(lattice.cell[i][0]) * 0.5).abs() < 1e-12);
            for b in bonds.row(i) {
                let idx = g.k_index[b] as usize;
                halves[idx] += 1;
                let cj = g.cell_of_node[bonds.neighbor[b] as usize] as usize;
                // The entry sits at the bond's lower end, its slot pointing at the other end.
                let (lo, hi) = (ci.min(cj), ci.max(cj));
                let s = (0..g.slot_offset.len())
                    .find(|&s| (lo as isize + g.slot_offset[s]) as usize == hi)
                    .expect("a positive slot joins the two cells");
                assert_eq!(idx, g.k_at(s, lo));
                assert!((g.slot_inv_len[s] * bonds.rest_len[b] - 1.0).abs() < 1e-14);
            }
        }
        // The layout gives every body cell and slot its own entry, and fills `k`.
        let mut seen = vec![false; g.k.len()];
        for (r, &(a, b)) in g.row_span.iter().enumerate() {
            for col in a as usize..b as usize {
                for s in 0..g.slot_offset.len() {
                    let idx = g.k_at(s, r * g.width + col);
                    assert!(!seen[idx], "entry {idx} given twice");
                    seen[idx] = true;
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        // Both halves of every bond, and nothing else, share each nonzero entry.
        for (idx, &h) in halves.iter().enumerate() {
            assert_eq!(h, if g.k[idx] != 0.0 { 2 } else { 0 });
        }
    }
}
