//! Bond failure and the velocity-Verlet step of a 3D body.
//!
//! A step is half-kick, drift, forces, failure, half-kick: a bond that passes the critical
//! stretch during a step carries its force in that step and none afterwards, as in the 2D
//! engine. Every part is the same bits with any number of threads: the kicks and the drift act
//! on each node alone, the force loop sums each node's row in order, and the failure scan runs
//! in node order.

use bevy_ecs::prelude::Resource;
use rayon::prelude::*;

use super::body::{Body, Nodes};
use super::bonds::Bonds;
use super::forces::{NODES_PER_TASK, bond_stretch};
use super::time_step::lattice_time_step;

/// Breaks every intact bond whose stretch exceeds `s0`, both halves at once, scanning only the
/// nodes whose largest stretch (from the last force pass) exceeds it; returns how many bonds
/// broke. The stretch is recomputed with the force loop's own expression, so the decision is
/// the one its stretch would give.
pub fn break_bonds(nodes: &Nodes, bonds: &mut Bonds, s0: f64) -> u64 {
    let mut count = 0;
    for i in 0..nodes.len() {
        if nodes.max_stretch[i] <= s0 {
            continue;
        }
        for b in bonds.row(i) {
            if bonds.broken[b] {
                continue;
            }
            let (_, s) = bond_stretch(&nodes.displacement, bonds, i, b);
            if s > s0 {
                let t = bonds.twin(i, b);
                bonds.broken[b] = true;
                bonds.broken[t] = true;
                count += 1;
            }
        }
    }
    count
}

/// The time step and the damping of a run (in a world, a resource).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Integrator {
    /// The step (s).
    pub dt: f64,
    /// Global viscous damping `γ` (1/s): each node feels `−γ·m·v`.
    pub damping: f64,
}

impl Integrator {
    /// `safety` times the stability limit of `body`'s lattice ([`lattice_time_step`]), undamped.
    pub fn stable(body: &Body, safety: f64) -> Integrator {
        Integrator {
            dt: safety * lattice_time_step(body),
            damping: 0.0,
        }
    }

    /// One velocity-Verlet step of `body`, whose forces must be those of its current
    /// displacements ([`Body::update_forces`]; a body at rest at its reference has none). The
    /// damping force of each half-kick is taken at the velocity it starts from. Returns the
    /// number of bonds that broke.
    pub fn step(&self, body: &mut Body) -> u64 {
        self.step_with(body, |_| {})
    }

    /// [`Integrator::step`] with `external` adding forces (contact, loads) to the nodes after
    /// the bond forces and the failure pass, before the second half-kick.
    pub fn step_with(&self, body: &mut Body, mut external: impl FnMut(&mut Nodes)) -> u64 {
        self.kick_and_drift(&mut body.nodes);
        body.update_forces();
        let broken = break_bonds(&body.nodes, &mut body.bonds, body.critical_stretch);
        external(&mut body.nodes);
        self.kick(&mut body.nodes);
        broken
    }

    /// The step's first half-kick, from the forces the last step left, and the drift.
    pub fn kick_and_drift(&self, nodes: &mut Nodes) {
        let (dt, gamma) = (self.dt, self.damping);
        nodes
            .displacement
            .par_iter_mut()
            .zip(nodes.velocity.par_iter_mut())
            .zip(nodes.force.par_iter().zip(nodes.mass.par_iter()))
            .with_min_len(NODES_PER_TASK)
            .for_each(|((u, v), (f, m))| {
                *v += (*f / *m - gamma * *v) * (0.5 * dt);
                *u += *v * dt;
            });
    }

    /// The step's second half-kick, from the forces at the drifted displacements.
    pub fn kick(&self, nodes: &mut Nodes) {
        let (dt, gamma) = (self.dt, self.damping);
        nodes
            .velocity
            .par_iter_mut()
            .zip(nodes.force.par_iter().zip(nodes.mass.par_iter()))
            .with_min_len(NODES_PER_TASK)
            .for_each(|(v, (f, m))| {
                *v += (*f / *m - gamma * *v) * (0.5 * dt);
            });
    }
}
