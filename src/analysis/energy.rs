//! Energies of a body's state, from its components: what loadings' energy budgets, validation
//! cases and studies all measure.

use crate::components::{Bonds, Nodes};
use crate::math::Real;

/// Elastic energy of the intact bonds, `Σ ½·k·s²·|ξ|` over bonds counted once (J per unit
/// thickness): the potential whose gradient is the PMB bond force `k·s` along the bond.
pub fn strain_energy(nodes: &Nodes, bonds: &Bonds) -> Real {
    let mut e = 0.0;
    for i in 0..nodes.len() {
        for b in bonds.row(i) {
            if !bonds.intact[b] {
                continue;
            }
            let j = bonds.neighbor[b] as usize;
            let l0 = bonds.rest_len[b];
            let s = (nodes.pos[j] - nodes.pos[i]).length() / l0 - 1.0;
            e += 0.5 * bonds.stiffness[b] * s * s * l0;
        }
    }
    // Every bond is stored from both ends.
    0.5 * e
}

/// Kinetic energy `Σ ½·m·v²` (J per unit thickness).
pub fn kinetic_energy(nodes: &Nodes) -> Real {
    nodes
        .vel
        .iter()
        .zip(&nodes.mass)
        .map(|(v, m)| 0.5 * m * v.length_squared())
        .sum()
}
