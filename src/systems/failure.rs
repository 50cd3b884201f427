//! Bond failure: breaks bonds whose stretch exceeds the critical stretch. Runs in
//! [`StepSystems::Failure`](crate::sim::StepSystems::Failure), after the forces, so a bond that
//! passes `s0` during a step carries its force in that step and none afterwards. Broken bonds never
//! heal.

use bevy_ecs::prelude::*;

use crate::components::{Bonds, Material, Nodes};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats};

/// Breaks every intact half-bond with stretch above `s0`, scanning only the nodes whose
/// `max_stretch` (from the force pass) exceeds it; returns how many bonds broke (each counted
/// once). Both halves of a bond see bitwise-equal stretch, so they break in the same step.
pub fn break_bonds(pos: &[Vector], bonds: &mut Bonds, s0: Real) -> u64 {
    let mut broken_halves = 0u64;
    let Bonds { offsets, neighbor, rest_len, intact, max_stretch, broken, .. } = bonds;
    for i in 0..pos.len() {
        if max_stretch[i] <= s0 {
            continue;
        }
        for b in offsets[i] as usize..offsets[i + 1] as usize {
            if !intact[b] {
                continue;
            }
            let d = pos[neighbor[b] as usize] - pos[i];
            if d.length() / rest_len[b] - 1.0 > s0 {
                intact[b] = false;
                broken[i] += 1;
                broken_halves += 1;
            }
        }
    }
    broken_halves / 2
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
            let (sum, k) = bonds.broken.iter().zip(&nodes.ref_pos).filter(|(b, _)| **b > 0).fold((Vector::ZERO, 0.0), |(s, k), (_, x)| (s + *x, k + 1.0));
            stats.first_break = Some((clock.step, (sum / k).to_array()));
        }
        count += n;
    }
    stats.broken_last_step = count;
    stats.broken_total += count;
}
