//! Bond failure, the stable time step and the velocity-Verlet step of a 3D body.
//!
//! A step is half-kick, drift, forces, failure, half-kick: a bond that passes the critical
//! stretch during a step carries its force in that step and none afterwards, as in the 2D
//! engine. Every part is the same bits with any number of threads: the kicks and the drift act
//! on each node alone, the force loop sums each node's row in order, and the failure scan runs
//! in node order.

use rayon::prelude::*;

use super::body::{Body, Nodes};
use super::bonds::Bonds;
use super::forces::{NODES_PER_TASK, bond_stretch};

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

/// The Silling–Askari bound on the step (s): `min_i sqrt(2·m_i / Σ_j k_ij/|ξ_ij|)` over the
/// nodes, with their intact bonds (Silling & Askari 2005, in this engine's bond
/// stiffnesses). The linearized stiffness of bond `ij` is the block `k_ij/|ξ_ij|·n nᵀ`, of norm
/// `k_ij/|ξ_ij|`, so by Gershgorin's theorem (mass-scaled) no eigenvalue of `M⁻¹K` exceeds
/// `max_i 2·Σ_j k_ij/(|ξ_ij|·m_i)`, and leapfrog is stable while `ω_max·dt < 2`: the bound holds
/// for any arrangement of bonds, damaged or not. It leaves out the geometric stiffness of
/// stretched bonds, `k·s/|η|`, a fraction `s` of the elastic one. On an infinite lattice it is
/// conservative (the 2D engine measures the square grid's own limit 1.67 times longer).
pub fn silling_askari_time_step(nodes: &Nodes, bonds: &Bonds) -> f64 {
    (0..nodes.len())
        .into_par_iter()
        .with_min_len(NODES_PER_TASK)
        .map(|i| {
            let sum: f64 = bonds
                .row(i)
                .filter(|&b| !bonds.broken[b])
                .map(|b| bonds.stiffness[b] * bonds.inverse_length[bonds.member[b] as usize])
                .sum();
            if sum > 0.0 {
                (2.0 * nodes.mass[i] / sum).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| f64::INFINITY, f64::min)
}

/// The time step and the damping of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrator {
    /// The step (s).
    pub dt: f64,
    /// Global viscous damping `γ` (1/s): each node feels `−γ·m·v`.
    pub damping: f64,
}

impl Integrator {
    /// `safety` times the Silling–Askari bound of `body`, undamped.
    pub fn stable(body: &Body, safety: f64) -> Integrator {
        Integrator {
            dt: safety * silling_askari_time_step(&body.nodes, &body.bonds),
            damping: 0.0,
        }
    }

    /// One velocity-Verlet step of `body`, whose forces must be those of its current
    /// displacements ([`Body::update_forces`]; a body at rest at its reference has none). The
    /// damping force of each half-kick is taken at the velocity it starts from. Returns the
    /// number of bonds that broke.
    pub fn step(&self, body: &mut Body) -> u64 {
        let (dt, gamma) = (self.dt, self.damping);
        let nodes = &mut body.nodes;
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
        body.update_forces();
        let broken = break_bonds(&body.nodes, &mut body.bonds, body.critical_stretch);
        let nodes = &mut body.nodes;
        nodes
            .velocity
            .par_iter_mut()
            .zip(nodes.force.par_iter().zip(nodes.mass.par_iter()))
            .with_min_len(NODES_PER_TASK)
            .for_each(|(v, (f, m))| {
                *v += (*f / *m - gamma * *v) * (0.5 * dt);
            });
        broken
    }
}
