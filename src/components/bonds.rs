//! Bonds of a body, stored from both ends.

use bevy_ecs::prelude::Component;

use super::StencilBonds;
use crate::math::Real;

/// Half-bonds in CSR form: node `i` owns `offsets[i]..offsets[i + 1]`, and every bond appears once
/// from each end, so the reference loop [`bond_forces_csr`](crate::systems::forces::bond_forces_csr)
/// and failure write only to their own node. Rows are sorted by neighbour index. The grid mirror
/// the force loop reads holds each bond once (see [`StencilBonds`]).
#[derive(Component, Debug, Clone, Default)]
pub struct Bonds {
    /// Row starts, `len = nodes + 1`.
    pub offsets: Vec<u32>,
    /// Node `j` of each half-bond.
    pub neighbor: Vec<u32>,
    /// Reference length `|ξ|` (m).
    pub rest_len: Vec<Real>,
    /// Stiffness `k = c·dx⁴·(E_d/E)` (N per unit stretch); defects lower it. Symmetric: both
    /// halves of a bond have the same (defects and edge weights depend on the bond alone), as the
    /// grid stores one stiffness per bond.
    pub stiffness: Vec<Real>,
    /// Whether the bond still holds. Broken bonds never heal.
    pub intact: Vec<bool>,
    /// What the force loop reads: the same bonds on a padded grid (see [`StencilBonds`]).
    pub grid: StencilBonds,
    /// Index of each half-bond's reference length in `class_inv_len` (a grid has a handful of
    /// distinct bond lengths), so failure computes the stretch exactly as the force loop does.
    pub len_class: Vec<u8>,
    /// `1/|ξ|` of each length class (1/m).
    pub class_inv_len: Vec<Real>,
    /// Largest stretch of each node's intact bonds in the last force pass (what failure scans).
    pub max_stretch: Vec<Real>,
    /// The largest of `max_stretch`, from the same pass (`+∞` when unknown, as before the first
    /// pass): failure skips its scan when this is below the critical stretch.
    pub top_stretch: Real,
    /// Broken bonds per node (the damage numerator).
    pub broken: Vec<u32>,
}

impl Bonds {
    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    /// Number of bonds, each counted once.
    pub fn bond_count(&self) -> usize {
        self.neighbor.len() / 2
    }
    /// The half-bond range of node `i`.
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }
    /// Initial bond count of node `i`.
    pub fn initial(&self, i: usize) -> u32 {
        self.offsets[i + 1] - self.offsets[i]
    }
    /// Sets the stiffness of half-bond `b` (and what the force loop reads). The grid's entry is
    /// shared by both halves of the bond: set both to the same value
    /// ([`Bonds::stiffness_is_symmetric`] checks it).
    pub fn set_stiffness(&mut self, b: usize, k: Real) {
        self.stiffness[b] = k;
        self.grid.k[self.grid.k_index[b] as usize] = if self.intact[b] { k as f32 } else { 0.0 };
    }
    /// The other half of half-bond `b` of node `i`: the half of its neighbour that points back
    /// at `i` (rows are sorted by neighbour, so a binary search finds it).
    pub fn twin(&self, i: usize, b: usize) -> usize {
        let j = self.neighbor[b] as usize;
        let row = self.row(j);
        let at = self.neighbor[row.clone()]
            .binary_search(&(i as u32))
            .expect("every bond is stored from both ends");
        row.start + at
    }
    /// Breaks half-bond `b` of node `i`, for good. The grid's entry, shared with the other half,
    /// drops to zero at once; failure breaks the other half ([`Bonds::twin`]) in the same step.
    pub fn break_half(&mut self, i: usize, b: usize) {
        if self.intact[b] {
            self.intact[b] = false;
            self.grid.k[self.grid.k_index[b] as usize] = 0.0;
            self.broken[i] += 1;
        }
    }
    /// Whether the grid mirror agrees with every half-bond: its shared entry holds the half's
    /// stiffness (as `f32`) while the half is intact, zero once it broke. False if the two halves
    /// of a bond were given different stiffnesses (or only one of them broke).
    pub fn stiffness_is_symmetric(&self) -> bool {
        (0..self.neighbor.len()).all(|b| {
            let want = if self.intact[b] {
                self.stiffness[b] as f32
            } else {
                0.0
            };
            self.grid.k[self.grid.k_index[b] as usize] == want
        })
    }
    /// Damage of each node: broken bonds / initial bonds, in `[0, 1]` (0 for a node without bonds).
    pub fn damage(&self) -> Vec<Real> {
        (0..self.node_count())
            .map(|i| {
                let n = self.initial(i);
                if n == 0 {
                    0.0
                } else {
                    f64::from(self.broken[i]) / f64::from(n)
                }
            })
            .collect()
    }
}
