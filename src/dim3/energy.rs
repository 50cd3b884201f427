//! What a 3D body's bonds hold: each node's strain energy density and virial stress, and the
//! body's strain and kinetic energies.
//!
//! A bond of stiffness `k` (its force is `k·s`) stretched to `s` stores `½·k·s²·|ξ|`, the work of
//! its force over the elongation `s·|ξ|`; each of its nodes owns half of it. Under a uniform
//! strain an interior node's energy density is then `½·C_ijkl·ε_ij·ε_kl` with the family's own
//! `C_ijkl = ½·c·V·Σ_j w_j ξ_iξ_jξ_kξ_l/|ξ|³` (`docs/LATTICE.md` § A lattice for 3D).

use glam::{DMat3, DVec3};
use rayon::prelude::*;

use super::body::Body;
use super::forces::{NODES_PER_TASK, bond_stretch};

/// Node `i`'s strain energy density `W_i = Σ_j ½·(½·k_ij·s_ij²·|ξ_ij|) / V_i` (J/m³) over its
/// intact bonds.
pub fn strain_energy_density(body: &Body, i: usize) -> f64 {
    let bonds = &body.bonds;
    let sum: f64 = bonds
        .row(i)
        .filter(|&b| !bonds.broken[b])
        .map(|b| {
            let (_, s) = bond_stretch(&body.nodes.displacement, bonds, i, b);
            0.25 * bonds.stiffness[b] * s * s * bonds.reference_length(b)
        })
        .sum();
    sum / body.nodes.volume[i]
}

/// The body's strain energy (J): every intact bond's `½·k·s²·|ξ|`, summed node by node in a
/// fixed order.
pub fn strain_energy(body: &Body) -> f64 {
    let w: Vec<f64> = (0..body.nodes.len())
        .into_par_iter()
        .with_min_len(NODES_PER_TASK)
        .map(|i| strain_energy_density(body, i) * body.nodes.volume[i])
        .collect();
    w.iter().sum()
}

/// The body's kinetic energy (J), summed in node order.
pub fn kinetic_energy(body: &Body) -> f64 {
    let n = &body.nodes;
    n.velocity
        .iter()
        .zip(&n.mass)
        .map(|(v, m)| 0.5 * m * v.length_squared())
        .sum()
}

/// Node `i`'s virial stress `σ_i = 1/(2V_i) Σ_j f_ij ⊗ η_ij` (Pa) over its intact bonds, `f_ij`
/// the bond's force on `i` and `η_ij` the bond now. Under a uniform strain an interior node's is
/// `C_ijkl·ε_kl` with the family's `C_ijkl`.
pub fn virial_stress(body: &Body, i: usize) -> DMat3 {
    let bonds = &body.bonds;
    let mut sigma = DMat3::ZERO;
    for b in bonds.row(i) {
        if bonds.broken[b] {
            continue;
        }
        let (eta, s) = bond_stretch(&body.nodes.displacement, bonds, i, b);
        let f: DVec3 = eta * (bonds.stiffness[b] * s / eta.length());
        sigma += DMat3::from_cols(f * eta.x, f * eta.y, f * eta.z);
    }
    sigma * (0.5 / body.nodes.volume[i])
}
