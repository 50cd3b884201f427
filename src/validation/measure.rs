//! Measurements on a state, shared by the cases.

pub use crate::analysis::{kinetic_energy, strain_energy};
use crate::components::{Measured, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::sim::Sim;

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
