//! The bond force loop: `f_i = Σ_j k_ij·s_ij·η_ij/|η_ij|` over node `i`'s intact bonds, with
//! `η = ξ + u_j − u_i` the bond now and `s = |η|/|ξ| − 1` its stretch, computed as
//! `(|η| − |ξ|)/|ξ|` so that a bond at its reference length has no stretch to the bit.
//!
//! Each node sums its own row in its stored order, and the nodes are shared among threads in
//! fixed chunks, so every force is the same bits with any number of threads. The bond is built
//! from the displacements rather than the positions: a rigid translation then stretches nothing
//! to the bit, small strains lose no digits to the body's size, and a bond across a periodic
//! face needs no image shift.

use glam::DVec3;
use rayon::prelude::*;

use super::bonds::Bonds;

/// Nodes per task of the force loop (fixed, so the split never depends on the thread count;
/// it does not change the result in any case, since no sum crosses a node).
pub const NODES_PER_TASK: usize = 512;

/// The bond `η = ξ + (u_j − u_i)` of half `b` from node `i`, and its stretch. Both halves of a bond
/// give `±η` and the same stretch to the bit (`ξ` and `−ξ` are exact negations, and so are
/// `u_j − u_i` and `u_i − u_j`).
#[inline(always)]
pub fn bond_stretch(displacement: &[DVec3], bonds: &Bonds, i: usize, b: usize) -> (DVec3, f64) {
    let j = bonds.neighbour[b] as usize;
    let m = bonds.member[b] as usize;
    let eta = bonds.members[m] + (displacement[j] - displacement[i]);
    (
        eta,
        (eta.length() - bonds.length[m]) * bonds.inverse_length[m],
    )
}

/// Writes every node's bond force (N) into `force` and the largest stretch of its intact bonds
/// (`−∞` with none) into `max_stretch`, at the displacements `displacement`. Broken bonds carry
/// nothing; a bond over the critical stretch still carries its force here (it breaks after the
/// force pass, [`super::step::break_bonds`]).
pub fn bond_forces(
    displacement: &[DVec3],
    bonds: &Bonds,
    force: &mut [DVec3],
    max_stretch: &mut [f64],
) {
    assert_eq!(displacement.len(), bonds.nodes());
    assert_eq!(force.len(), bonds.nodes());
    assert_eq!(max_stretch.len(), bonds.nodes());
    force
        .par_chunks_mut(NODES_PER_TASK)
        .zip(max_stretch.par_chunks_mut(NODES_PER_TASK))
        .enumerate()
        .for_each(|(chunk, (force, max_stretch))| {
            let first = chunk * NODES_PER_TASK;
            for (k, (f, top)) in force.iter_mut().zip(max_stretch.iter_mut()).enumerate() {
                let i = first + k;
                let ui = displacement[i];
                let mut sum = DVec3::ZERO;
                let mut largest = f64::NEG_INFINITY;
                for b in bonds.row(i) {
                    if bonds.broken[b] {
                        continue;
                    }
                    let j = bonds.neighbour[b] as usize;
                    let m = bonds.member[b] as usize;
                    let eta = bonds.members[m] + (displacement[j] - ui);
                    let l = eta.length();
                    let s = (l - bonds.length[m]) * bonds.inverse_length[m];
                    sum += eta * (bonds.stiffness[b] * s / l);
                    largest = largest.max(s);
                }
                *f = sum;
                *top = largest;
            }
        });
}
