//! The memory a scene's world needs, estimated from the scene alone (before anything is
//! allocated), so that a body too large for the machine is refused with a message instead of
//! dying of an out-of-memory kill minutes into its build.

use std::mem::size_of;

use super::{Body, Scene};
use crate::math::{Real, Vector};

/// Bytes per node: the arrays of `Nodes` (reference and current position, velocity, force,
/// mass), of `Lattice` (cell), of `Bonds` (row offset, max stretch, broken count), the grid cell
/// of each node, and what the end-of-run analyses allocate (damage, virial stress, fragment
/// label, image and table buffers).
pub const BYTES_PER_NODE: usize = 4 * size_of::<Vector>()
    + size_of::<Real>()
    + size_of::<[i32; 2]>()
    + size_of::<u32>()
    + size_of::<Real>()
    + size_of::<u32>()
    + size_of::<u32>()
    + ANALYSIS_BYTES_PER_NODE;

/// Damage (`f64`), stress (`[f64; 3]`), fragment label and flood-fill queue, output buffers.
const ANALYSIS_BYTES_PER_NODE: usize = size_of::<Real>() + size_of::<[Real; 3]>() + 16 + 64;

/// Bytes per CSR half-bond: neighbour (`u32`), reference length and stiffness (`f64`), intact
/// flag and length class (`u8`), index into the grid's stiffnesses (`u32`).
pub const BYTES_PER_HALF_BOND: usize =
    size_of::<u32>() + 2 * size_of::<Real>() + 2 * size_of::<u8>() + size_of::<u32>();

/// Bytes per cell of the padded grid, besides the stiffnesses: reference and scratch positions,
/// forces and max stretch (`f64`), the `f32` loop's five scratch arrays, the lattice's dense map.
pub const BYTES_PER_GRID_CELL: usize =
    7 * size_of::<Real>() + 5 * size_of::<f32>() + size_of::<u32>();

/// Bytes per positive stencil slot (half the stencil: the grid holds each bond once) and grid
/// cell: one `f32` stiffness.
pub const BYTES_PER_GRID_SLOT: usize = size_of::<f32>();

/// What a scene's body occupies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Nodes (exact: the grid points the lattice builder keeps).
    pub nodes: u64,
    /// Half-bonds allocated: every node's full family (what the builder reserves).
    pub half_bonds: u64,
    /// Cells of the padded grid of the force loop.
    pub grid_cells: u64,
    /// Bytes in all.
    pub bytes: f64,
}

impl Scene {
    /// The memory its world will take, from the body, the horizon and the sizes of the real
    /// structures. Assumes the body's values are in range ([`Scene::validate`] checks them first).
    pub fn footprint(&self) -> Footprint {
        let hf = self.body.horizon_factor();
        let kind = self.body.lattice();
        let st: Vec<(i32, i32)> = super::family(kind, hf, self.material.edge_weights())
            .into_iter()
            .map(|(o, _)| o)
            .collect();
        let slots = st.len() as u64;
        // The grid keeps one of the two slots `±(di, dj)` of each pair.
        let grid_slots = slots / 2;
        let reach = st
            .iter()
            .map(|&(i, j)| i.abs().max(j.abs()))
            .max()
            .unwrap_or(0)
            .max(1) as u64;
        let (nodes, extent) = match self.body {
            Body::Disk {
                nodes_per_diameter, ..
            } => {
                // The lattice builder's rows, counted without building them.
                let (mut nodes, mut lo, mut hi, mut rows) = (0u64, i32::MAX, i32::MIN, 0u64);
                for (_, first, last) in crate::discretize::disk_rows(kind, nodes_per_diameter) {
                    nodes += (last - first + 1) as u64;
                    (lo, hi) = (lo.min(first), hi.max(last));
                    rows += 1;
                }
                (nodes, ((hi - lo + 1).max(0) as u64, rows))
            }
            Body::Rect { .. } => {
                let (nx, ny) = self.body.rect_cells().unwrap_or((0, 0));
                // A triangular rectangle's rows shift by half a column each, ⌊ny/2⌋ in all.
                let skew = match kind {
                    super::LatticeKind::Square => 0,
                    super::LatticeKind::Triangular => u64::from(ny / 2),
                };
                (
                    u64::from(nx) * u64::from(ny),
                    (u64::from(nx) + skew, u64::from(ny)),
                )
            }
        };
        let grid_cells = (extent.0 + 2 * reach) * (extent.1 + 2 * reach);
        let half_bonds = nodes * slots;
        let bytes = nodes as f64 * BYTES_PER_NODE as f64
            + half_bonds as f64 * BYTES_PER_HALF_BOND as f64
            + grid_cells as f64
                * (BYTES_PER_GRID_CELL as f64 + (grid_slots * BYTES_PER_GRID_SLOT as u64) as f64);
        Footprint {
            nodes,
            half_bonds,
            grid_cells,
            bytes,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::mem::size_of_val;

    use super::*;
    use crate::components::{Bonds, Lattice, LatticeKind, Nodes};
    use crate::sim::Sim;

    fn disk(n: u32, horizon_factor: f64) -> Scene {
        let text = include_str!("../../tests/scenes/ok/base.ron").replace(
            "nodes_per_diameter: 32",
            &format!("nodes_per_diameter: {n}"),
        );
        let mut scene = crate::scene::from_str(&text).unwrap();
        if let Body::Disk {
            horizon_factor: h, ..
        } = &mut scene.body
        {
            *h = Some(horizon_factor);
        }
        scene
    }

    #[test]
    fn node_count_is_the_lattice_builders() {
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            for n in [4, 5, 31, 32, 64, 255, 256, 1001] {
                let mut scene = disk(n, 3.015);
                *scene.body.lattice_mut() = Some(kind);
                let built = crate::discretize::disk_lattice(kind, n, 1.0).cell.len() as u64;
                assert_eq!(scene.footprint().nodes, built, "{kind:?}, n = {n}");
            }
        }
    }

    /// Heap bytes of every array of a built body.
    fn heap_bytes(nodes: &Nodes, bonds: &Bonds, lattice: &Lattice) -> usize {
        let g = &bonds.grid;
        size_of_val(&nodes.ref_pos[..])
            + size_of_val(&nodes.pos[..])
            + size_of_val(&nodes.vel[..])
            + size_of_val(&nodes.force[..])
            + size_of_val(&nodes.mass[..])
            + size_of_val(&bonds.offsets[..])
            + size_of_val(&bonds.neighbor[..])
            + size_of_val(&bonds.rest_len[..])
            + size_of_val(&bonds.stiffness[..])
            + size_of_val(&bonds.intact[..])
            + size_of_val(&bonds.len_class[..])
            + size_of_val(&bonds.max_stretch[..])
            + size_of_val(&bonds.broken[..])
            + size_of_val(&g.k[..])
            + size_of_val(&g.cell_of_node[..])
            + size_of_val(&g.k_index[..])
            + size_of_val(&g.x0[..])
            + size_of_val(&g.y0[..])
            + g.scratch32
                .iter()
                .map(|v| size_of_val(&v[..]))
                .sum::<usize>()
            + size_of_val(&g.x[..])
            + size_of_val(&g.y[..])
            + size_of_val(&g.fx[..])
            + size_of_val(&g.fy[..])
            + size_of_val(&g.smax[..])
            + size_of_val(&lattice.cell[..])
            + size_of_val(&lattice.index[..])
    }

    #[test]
    fn estimate_covers_the_built_body_without_overstating_it() {
        for (n, h, kind) in [
            (48, 3.015, LatticeKind::Square),
            (64, 3.015, LatticeKind::Square),
            (64, 5.0, LatticeKind::Square),
            (48, 3.015, LatticeKind::Triangular),
            (64, 5.0, LatticeKind::Triangular),
        ] {
            let mut scene = disk(n, h);
            *scene.body.lattice_mut() = Some(kind);
            let f = scene.footprint();
            let sim = Sim::from_scene(&scene).unwrap();
            let (nodes, bonds) = sim.body();
            let mut q = sim.world.try_query::<&Lattice>().unwrap();
            let lattice = q.iter(&sim.world).next().unwrap();
            assert_eq!(
                f.grid_cells as usize,
                bonds.grid.cells(),
                "n = {n}, h = {h}"
            );
            assert!(f.half_bonds as usize >= bonds.neighbor.len());
            let built = heap_bytes(nodes, bonds, lattice) as f64;
            // Above what the body's arrays hold (the estimate adds the analyses' buffers), by
            // less than half.
            assert!(
                f.bytes >= built && f.bytes < 1.5 * built,
                "n = {n}, h = {h}: estimate {} B, built {built} B",
                f.bytes
            );
        }
    }
}
