//! Bond failure: breaks bonds whose stretch exceeds the critical stretch. Runs in
//! [`StepSystems::Failure`](crate::sim::StepSystems::Failure), after the forces, so a bond that
//! passes `s0` during a step carries its force in that step and none afterwards. Broken bonds never
//! heal.

use bevy_ecs::prelude::*;

use crate::components::{Bonds, Material, Nodes};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats};

/// Breaks every intact bond with stretch above `s0`, both its halves at once, scanning only the
/// nodes whose `max_stretch` (from the force pass: the largest stretch of a node's bonds to later
/// nodes, so every bond is seen from its lower end) exceeds it; returns how many bonds broke.
pub fn break_bonds(pos: &[Vector], bonds: &mut Bonds, s0: Real) -> u64 {
    let mut broken = 0u64;
    // The force loop's max stretch may be computed in f32: scan a little below s0, then decide
    // in f64 from the positions.
    let filter = s0 * (1.0 - 1e-4);
    // Most steps break nothing: the force pass's largest stretch says so without a scan.
    if bonds.top_stretch <= filter {
        return 0;
    }
    for i in 0..pos.len() {
        if bonds.max_stretch[i] <= filter {
            continue;
        }
        for b in bonds.row(i) {
            let j = bonds.neighbor[b] as usize;
            if j < i || !bonds.intact[b] {
                continue;
            }
            let d = pos[j] - pos[i];
            // The same expression as the force pass, so the decision matches its stretch.
            if d.length() * bonds.class_inv_len[bonds.len_class[b] as usize] - 1.0 > s0 {
                let twin = bonds.twin(i, b);
                bonds.break_half(i, b);
                bonds.break_half(j, twin);
                broken += 1;
            }
        }
    }
    broken
}

/// Breaks the over-stretched bonds of every body and counts them.
pub fn break_overstretched_bonds(
    clock: Res<Clock>,
    mut stats: ResMut<FailureStats>,
    mut bodies: Query<(&Nodes, &mut Bonds, &Material)>,
) {
    let mut count = 0;
    for (nodes, mut bonds, material) in &mut bodies {
        let n = break_bonds(&nodes.pos, &mut bonds, material.critical_stretch);
        if n > 0 && stats.first_break.is_none() {
            stats.first_break = mean_damaged_position(&nodes.ref_pos, &bonds.broken, f64::INFINITY)
                .map(|x| (clock.step, x));
        }
        count += n;
    }
    stats.broken_last_step = count;
    stats.broken_total += count;
}

/// Mean reference position of the nodes within `radius` of the origin that lost a bond (`broken`:
/// each node's broken bonds, [`Bonds::broken`]).
pub fn mean_damaged_position(
    ref_pos: &[Vector],
    broken: &[u32],
    radius: Real,
) -> Option<[Real; 2]> {
    let (sum, k) = broken
        .iter()
        .zip(ref_pos)
        .filter(|(b, x)| **b > 0 && x.length() < radius)
        .fold((Vector::ZERO, 0.0), |(s, k), (_, x)| (s + *x, k + 1.0));
    (k > 0.0).then(|| (sum / k).to_array())
}
