//! Global viscous damping `f −= γ·m·v`, on the half-step velocity. Runs in
//! [`StepSystems::Damping`](crate::sim::StepSystems::Damping).

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::Nodes;
use crate::math::{Real, Vector};
use crate::resources::Damping;

/// Adds `−γ·m·v` to every node's force.
pub fn viscous_damping(force: &mut [Vector], vel: &[Vector], mass: &[Real], gamma: Real) {
    force
        .par_chunks_mut(MIN_NODES_PER_TASK)
        .zip(vel.par_chunks(MIN_NODES_PER_TASK))
        .zip(mass.par_chunks(MIN_NODES_PER_TASK))
        .for_each(|((f, v), m)| damp_nodes(f, v, m, gamma));
}

multiversion! {
    /// [`viscous_damping`] on one task's nodes.
    fn damp_nodes(force: &mut [Vector], vel: &[Vector], mass: &[Real], gamma: Real) {
        for ((f, v), m) in force.iter_mut().zip(vel).zip(mass) {
            *f -= *v * (gamma * m);
        }
    }
}

/// Damps every body.
pub fn apply_damping(damping: Res<Damping>, mut bodies: Query<&mut Nodes>) {
    if damping.gamma == 0.0 {
        return;
    }
    for mut nodes in &mut bodies {
        let Nodes {
            vel, force, mass, ..
        } = &mut *nodes;
        viscous_damping(force, vel, mass, damping.gamma);
    }
}
