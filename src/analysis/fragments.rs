//! Fragments: connected sets of intact nodes on the grid (docs/MODEL.md §4).

use crate::components::Lattice;

/// The fragments of a body at one damage threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragments {
    /// Fragment of each node (`-1` for crack nodes, damage ≥ threshold). Fragments are numbered
    /// in the order of their lowest node index.
    pub label: Vec<i32>,
    /// Nodes in each fragment.
    pub sizes: Vec<usize>,
    /// Nodes of the body.
    pub node_count: usize,
}

impl Fragments {
    /// Number of fragments.
    pub fn count(&self) -> usize {
        self.sizes.len()
    }
    /// Each fragment's area over the particle's (node counts, since every node has area `dx²`).
    pub fn area_ratios(&self) -> Vec<f64> {
        self.sizes
            .iter()
            .map(|&s| s as f64 / self.node_count as f64)
            .collect()
    }
    /// The fragments of at least `min_nodes` nodes; the nodes of the smaller ones become
    /// unlabelled (`-1`), like crack nodes. Labels keep their order.
    pub fn at_least(self, min_nodes: usize) -> Fragments {
        if min_nodes <= 1 {
            return self;
        }
        let mut new_id = vec![-1i32; self.sizes.len()];
        let mut sizes = Vec::new();
        for (id, &s) in self.sizes.iter().enumerate() {
            if s >= min_nodes {
                new_id[id] = sizes.len() as i32;
                sizes.push(s);
            }
        }
        let label = self
            .label
            .iter()
            .map(|&l| if l < 0 { -1 } else { new_id[l as usize] })
            .collect();
        Fragments {
            label,
            sizes,
            node_count: self.node_count,
        }
    }
    /// The fines: the part of the particle's area in no fragment (crack nodes, and the sets
    /// dropped by [`Fragments::at_least`]), `1 − Σ fragment areas / A`.
    pub fn fines_fraction(&self) -> f64 {
        if self.node_count == 0 {
            return 0.0;
        }
        1.0 - self.sizes.iter().sum::<usize>() as f64 / self.node_count as f64
    }
    /// The mass fraction of the particle finer than `ratio` of its size: the fines, and every
    /// fragment whose equivalent diameter `sqrt(4A/π)` is below `ratio·D` (for a disk of
    /// diameter `D`, a fragment of area ratio `a` has `d/D = sqrt(a)`). `t_n` is
    /// `finer_than(1/n)`.
    pub fn finer_than(&self, ratio: f64) -> f64 {
        if self.node_count == 0 {
            return 0.0;
        }
        let cut = ratio * ratio * self.node_count as f64;
        let finer: usize = self.sizes.iter().filter(|&&s| (s as f64) < cut).sum();
        self.fines_fraction() + finer as f64 / self.node_count as f64
    }
    /// Mean fragment area over the particle area (0 with no fragment).
    pub fn mean_area_ratio(&self) -> f64 {
        if self.sizes.is_empty() {
            0.0
        } else {
            self.sizes.iter().sum::<usize>() as f64
                / self.sizes.len() as f64
                / self.node_count as f64
        }
    }
}

/// Flood fill of the nodes with damage below `threshold`, connecting nearest neighbours only: 4
/// on the square grid (a crack one node wide and diagonal still separates two fragments), 6 on
/// the triangular lattice ([`crate::components::LatticeKind::nearest`]). Every connected set
/// counts, single nodes included.
pub fn flood_fill(lattice: &Lattice, damage: &[f64], threshold: f64) -> Fragments {
    let intact: Vec<bool> = damage.iter().map(|&d| d < threshold).collect();
    let (label, sizes) = connected_sets(lattice, &intact, lattice.kind.nearest());
    Fragments {
        label,
        sizes,
        node_count: damage.len(),
    }
}

/// The connected sets of the marked nodes through the grid offsets `neighbours`: each node's set
/// (`-1` where unmarked) and the sets' sizes, numbered in the order of their lowest node.
pub(crate) fn connected_sets(
    lattice: &Lattice,
    marked: &[bool],
    neighbours: &[(i32, i32)],
) -> (Vec<i32>, Vec<usize>) {
    let mut label = vec![-1i32; marked.len()];
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for seed in 0..marked.len() {
        if label[seed] != -1 || !marked[seed] {
            continue;
        }
        let id = sizes.len() as i32;
        label[seed] = id;
        stack.push(seed as u32);
        let mut size = 0;
        while let Some(u) = stack.pop() {
            size += 1;
            let [i, j] = lattice.cell[u as usize];
            for &(di, dj) in neighbours {
                if let Some(v) = lattice.node_at(i + di, j + dj) {
                    let v = v as usize;
                    if label[v] == -1 && marked[v] {
                        label[v] = id;
                        stack.push(v as u32);
                    }
                }
            }
        }
        sizes.push(size);
    }
    (label, sizes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::LatticeKind;
    use crate::discretize::{disk_lattice, lattice_from_cells};

    #[test]
    fn a_damaged_column_splits_a_square_in_two() {
        let cells: Vec<[i32; 2]> = (0..5).flat_map(|j| (0..5).map(move |i| [i, j])).collect();
        let lattice = lattice_from_cells(LatticeKind::Square, cells.clone(), 1.0);
        let damage: Vec<f64> = cells
            .iter()
            .map(|c| if c[0] == 2 { 0.5 } else { 0.1 })
            .collect();
        let f = flood_fill(&lattice, &damage, 0.3);
        assert_eq!(f.sizes, vec![10, 10]);
        assert!((f.mean_area_ratio() - 0.4).abs() < 1e-12);
        // Raising the threshold above every damage heals the crack: one fragment.
        assert_eq!(flood_fill(&lattice, &damage, 0.6).count(), 1);
    }

    #[test]
    fn t_n_counts_the_fines_and_the_fragments_below_the_size() {
        // 1000 nodes: 101 of crack (fines), fragments of 600, 240, 50 and 9 nodes, whose
        // equivalent diameters over D are sqrt(0.6) = 0.77, 0.49, 0.22 and 0.095.
        let f = Fragments {
            label: Vec::new(),
            sizes: vec![600, 240, 50, 9],
            node_count: 1000,
        };
        assert!((f.fines_fraction() - 0.101).abs() < 1e-12);
        assert!((f.finer_than(0.5) - 0.4).abs() < 1e-12, "t2");
        assert!((f.finer_than(0.25) - 0.16).abs() < 1e-12, "t4");
        assert!((f.finer_than(0.1) - 0.11).abs() < 1e-12, "t10");
        assert!(
            (f.finer_than(0.05) - 0.101).abs() < 1e-12,
            "t20: the fines alone"
        );
        assert!(
            (f.finer_than(1.0) - 1.0).abs() < 1e-12,
            "everything is finer than D"
        );
    }

    #[test]
    fn small_sets_join_the_fines() {
        // A 5×5 square cut by a damaged column (5 crack nodes) into two 10-node halves, and a
        // single loose node cut off the right half's corner by damaging its two neighbours.
        let cells: Vec<[i32; 2]> = (0..5).flat_map(|j| (0..5).map(move |i| [i, j])).collect();
        let lattice = lattice_from_cells(LatticeKind::Square, cells.clone(), 1.0);
        let damage: Vec<f64> = cells
            .iter()
            .map(|c| match (c[0], c[1]) {
                (2, _) | (3, 4) | (4, 3) => 0.5,
                _ => 0.1,
            })
            .collect();
        let all = flood_fill(&lattice, &damage, 0.3);
        assert_eq!(all.sizes, vec![10, 7, 1]);
        // Crack nodes only: 7 of 25.
        assert!((all.fines_fraction() - 7.0 / 25.0).abs() < 1e-12);
        let big = all.clone().at_least(2);
        assert_eq!(big.sizes, vec![10, 7]);
        assert!((big.fines_fraction() - 8.0 / 25.0).abs() < 1e-12);
        // The loose node is unlabelled now, the others keep their fragments.
        let corner = cells.iter().position(|&c| c == [4, 4]).unwrap();
        assert_eq!((all.label[corner], big.label[corner]), (2, -1));
        assert_eq!(big.label[0], 0);
        assert_eq!(all.clone().at_least(1), all);
    }

    #[test]
    fn diagonal_contact_does_not_connect() {
        let lattice = lattice_from_cells(LatticeKind::Square, vec![[0, 0], [1, 1]], 1.0);
        assert_eq!(flood_fill(&lattice, &[0.0, 0.0], 0.3).count(), 2);
    }

    #[test]
    fn triangular_neighbours_connect_across_a_diagonal_that_square_ones_do_not() {
        // (0, 0) and (1, −1) are nearest neighbours on the triangular lattice (a₁ − a₂ has
        // length a); (0, 0) and (1, 1) are not (√3·a).
        let tri = |cells| lattice_from_cells(LatticeKind::Triangular, cells, 1.0);
        assert_eq!(
            flood_fill(&tri(vec![[0, 0], [1, -1]]), &[0.0, 0.0], 0.3).count(),
            1
        );
        assert_eq!(
            flood_fill(&tri(vec![[0, 0], [1, 1]]), &[0.0, 0.0], 0.3).count(),
            2
        );
    }

    #[test]
    fn a_damaged_diameter_splits_a_triangular_disk_in_two() {
        // Nodes within half a pitch of the vertical diameter are crack nodes: a band one node
        // wide in every row, which the 6 neighbours cannot cross.
        let l = disk_lattice(LatticeKind::Triangular, 40, 1.0);
        let damage: Vec<f64> = l
            .cell
            .iter()
            .map(|&c| {
                if l.position(c).x.abs() < 0.54 {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let f = flood_fill(&l, &damage, 0.3);
        assert_eq!(f.count(), 2, "{:?}", f.sizes);
        assert!(f.sizes[0].abs_diff(f.sizes[1]) <= 40);
    }
}
