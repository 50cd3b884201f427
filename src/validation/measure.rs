//! Measurements on a state, shared by the cases.

use crate::components::{Bonds, Measured, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::sim::Sim;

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

/// Least-squares line `y = a + b·x` through `points`; returns `(a, b)`.
pub fn line_fit(points: &[(Real, Real)]) -> (Real, Real) {
    let n = points.len() as Real;
    let mx = points.iter().map(|p| p.0).sum::<Real>() / n;
    let my = points.iter().map(|p| p.1).sum::<Real>() / n;
    let sxy: Real = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: Real = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// Normal forces on the measured (top) plate and on the others (N per unit thickness), from the
/// last step.
pub fn plate_forces(sim: &Sim) -> (Real, Real) {
    let mut q = sim
        .world
        .try_query::<(&PlateForce, bevy_ecs::query::Has<Measured>)>()
        .expect("registered at spawn");
    let (mut top, mut bottom) = (0.0, 0.0);
    for (f, measured) in q.iter(&sim.world) {
        if measured {
            top += f.normal;
        } else {
            bottom += f.normal;
        }
    }
    (top, bottom)
}

/// Stops every plate.
pub fn stop_plates(sim: &mut Sim) {
    let mut q = sim.world.query::<&mut Plate>();
    for mut p in q.iter_mut(&mut sim.world) {
        p.velocity = Vector::ZERO;
    }
}

/// The measured plate.
pub fn top_plate(sim: &Sim) -> Option<Plate> {
    let mut q = sim
        .world
        .try_query::<(&Plate, bevy_ecs::query::Has<Measured>)>()?;
    q.iter(&sim.world).find(|(_, m)| *m).map(|(p, _)| *p)
}
