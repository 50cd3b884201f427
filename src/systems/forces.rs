//! Bond force accumulation (PMB, Silling 2000). Runs in
//! [`StepSystems::Forces`](crate::sim::StepSystems::Forces); it is the first writer of the step's
//! forces, so it overwrites them.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::{Bonds, Nodes};
use crate::math::{Real, Vector};

/// Sets `force[i] = Σ_j k_ij · s_ij · (x_j − x_i)/|x_j − x_i|` over the intact bonds of `i`, with
/// `s_ij = |x_j − x_i| · (1/|ξ_ij|) − 1`, and `max_stretch[i]` to the largest `s_ij`. The
/// stiffness is read as `f32` (relative error 6e-8, far below every tolerance of the suite).
/// Each task writes only its own node, so the result does not depend on the thread count; a
/// bond's stretch is computed bit-identically from both ends (negation is exact).
pub fn bond_forces(pos: &[Vector], bonds: &Bonds, force: &mut [Vector], max_stretch: &mut [Real]) {
    let n = pos.len();
    assert_eq!(force.len(), n);
    assert_eq!(max_stretch.len(), n);
    assert_eq!(bonds.offsets.len(), n + 1);
    let Bonds { offsets, neighbor, active, len_class, class_inv_len, .. } = bonds;
    let inv_len: &[Real] = class_inv_len;
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|(i, (f, smax))| {
            let xi = pos[i];
            let mut acc = Vector::ZERO;
            let mut top = Real::NEG_INFINITY;
            let row = offsets[i] as usize..offsets[i + 1] as usize;
            for ((&j, &k), &c) in neighbor[row.clone()].iter().zip(&active[row.clone()]).zip(&len_class[row]) {
                // Broken bonds have k = 0: no branch, no force, and no say in the max stretch.
                let k = Real::from(k);
                let d = pos[j as usize] - xi;
                let len = d.length();
                let s = len * inv_len[c as usize] - 1.0;
                top = if k > 0.0 { top.max(s) } else { top };
                acc += d * (k * s / len);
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
