//! The 3D step as systems of the engine's step schedule ([`crate::sim::step_schedule`]): a 3D
//! body is an entity holding a [`Body`], each plate an entity holding a [`Plate3`], its springs
//! on the body's nodes ([`PlateSprings3`]) and its last reaction ([`PlateReaction3`]); the
//! [`Integrator`] and the contact law ([`Contact3`]) are resources. [`Dim3Plugin`] puts the
//! physics core's phases in the schedule's sets, in the order of [`StepSystems`]: half-kick and
//! drift, the plates' motion, bond forces, failure, contact, half-kick. Each system runs the
//! core's own function, so a scheduled step is the same bits as those functions called in that
//! order (tests/dim3_schedule.rs).

use bevy_ecs::prelude::*;
use glam::DVec3;

use super::body::Body;
use super::contact::{Plate3, PlateReaction3, plate_contact};
use super::step::{Integrator, break_bonds};
use crate::components::{ContactLaw, ContactRadii};
use crate::schedule::{SimBuilder, SimPlugin, StepSystems};

/// The contact law between the 3D bodies and the plates.
#[derive(Resource, Clone, Copy, Debug)]
pub struct Contact3(pub ContactLaw);

/// A plate's tangential springs, one per node of the (one) 3D body.
#[derive(Component, Clone, Debug, Default)]
pub struct PlateSprings3(pub Vec<DVec3>);

/// Bonds broken so far, over every 3D body.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct BrokenBonds3(pub u64);

/// The 3D body's first half-kick and drift.
pub fn kick_and_drift_3d(integrator: Res<Integrator>, mut bodies: Query<&mut Body>) {
    for mut body in &mut bodies {
        integrator.kick_and_drift(&mut body.nodes);
    }
}

/// Moves each plate by its velocity over the step.
pub fn move_plates_3d(integrator: Res<Integrator>, mut plates: Query<&mut Plate3>) {
    for mut plate in &mut plates {
        let v = plate.velocity;
        plate.point += v * integrator.dt;
    }
}

/// Bond forces at the drifted displacements.
pub fn bond_forces_3d(mut bodies: Query<&mut Body>) {
    for mut body in &mut bodies {
        body.update_forces();
    }
}

/// Breaks the bonds past the critical stretch.
pub fn break_bonds_3d(mut bodies: Query<&mut Body>, mut broken: ResMut<BrokenBonds3>) {
    for mut body in &mut bodies {
        let body = &mut *body;
        broken.0 += break_bonds(&body.nodes, &mut body.bonds, body.critical_stretch);
    }
}

/// Contact of the body with every plate, the plates in the query's order (their spawn order),
/// each plate's reaction stored on it.
pub fn plate_contact_3d(
    integrator: Res<Integrator>,
    law: Res<Contact3>,
    mut bodies: Query<(&mut Body, Option<&ContactRadii>)>,
    mut plates: Query<(&Plate3, &mut PlateSprings3, &mut PlateReaction3)>,
) {
    for (mut body, radii) in &mut bodies {
        let radii = radii.map(|r| r.0.as_slice());
        for (plate, mut springs, mut reaction) in &mut plates {
            let springs = &mut springs.0;
            springs.resize(body.nodes.len(), DVec3::ZERO);
            *reaction = plate_contact(
                &mut body.nodes,
                springs,
                integrator.dt,
                &law.0,
                radii,
                plate,
            );
        }
    }
}

/// The 3D body's second half-kick.
pub fn kick_3d(integrator: Res<Integrator>, mut bodies: Query<&mut Body>) {
    for mut body in &mut bodies {
        integrator.kick(&mut body.nodes);
    }
}

/// The 3D physics core's systems, each in its set of [`StepSystems`].
pub struct Dim3Plugin;

impl SimPlugin for Dim3Plugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        use StepSystems::*;
        sim.world.init_resource::<BrokenBonds3>();
        sim.add_systems(kick_and_drift_3d.in_set(KickDrift));
        sim.add_systems(move_plates_3d.in_set(Loading));
        sim.add_systems(bond_forces_3d.in_set(Forces));
        sim.add_systems(break_bonds_3d.in_set(Failure));
        sim.add_systems(plate_contact_3d.in_set(Contact));
        sim.add_systems(kick_3d.in_set(Kick));
    }
}
