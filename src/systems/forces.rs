//! Bond force accumulation (PMB, Silling 2000). Runs in
//! [`StepSystems::Forces`](crate::sim::StepSystems::Forces); it is the first writer of the step's
//! forces, so it overwrites them.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::{Bonds, Nodes};
use crate::math::{Real, Vector};

/// Sets `force[i] = Σ_j k_ij · s_ij · (x_j − x_i)/|x_j − x_i|` over the intact bonds of `i`, with
/// `s_ij = |x_j − x_i| / |ξ_ij| − 1`, and `max_stretch[i]` to the largest `s_ij`.
/// Each task writes only its own node, so the result does not depend on the thread count; a
/// bond's stretch is computed bit-identically from both ends (negation is exact).
pub fn bond_forces(pos: &[Vector], bonds: &Bonds, force: &mut [Vector], max_stretch: &mut [Real]) {
    let n = pos.len();
    assert_eq!(force.len(), n);
    assert_eq!(max_stretch.len(), n);
    assert_eq!(bonds.offsets.len(), n + 1);
    let Bonds {
        offsets,
        neighbor,
        rest_len,
        stiffness,
        intact,
        ..
    } = bonds;
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|(i, (f, smax))| {
            let xi = pos[i];
            let mut acc = Vector::ZERO;
            let mut top = Real::NEG_INFINITY;
            for b in offsets[i] as usize..offsets[i + 1] as usize {
                if !intact[b] {
                    continue;
                }
                let d = pos[neighbor[b] as usize] - xi;
                let len = d.length();
                let s = len / rest_len[b] - 1.0;
                top = top.max(s);
                acc += d * (stiffness[b] * s / len);
            }
            *f = acc;
            *smax = top;
        });
}

/// Overwrites every body's forces with its bond forces.
pub fn accumulate_bond_forces(mut bodies: Query<(&mut Nodes, &mut Bonds)>) {
    for (mut nodes, mut bonds) in &mut bodies {
        let Nodes { pos, force, .. } = &mut *nodes;
        let mut max_stretch = std::mem::take(&mut bonds.max_stretch);
        bond_forces(pos, &bonds, force, &mut max_stretch);
        bonds.max_stretch = max_stretch;
    }
}
