//! An initial velocity pulse and free motion: the wave-speed and energy cases of the verification
//! suite. The pulse is set once, at spawn ([`pulse_velocity`]); with `plane_wave` the
//! [`hold_lateral`] system (in [`StepSystems::Loading`], after the drift) keeps every node at its
//! reference y, so the wave runs in uniaxial strain as in a sheet much wider than the pulse.

use bevy_ecs::prelude::*;

use crate::components::Nodes;
use crate::math::{Real, Vector};
use crate::sim::{Sim, SimPlugin, StepSystems};

/// Marks a run whose nodes are held at their reference y (plane wave).
#[derive(Resource, Debug, Clone, Copy)]
pub struct PlaneWave;

/// Holds the nodes' y in plane-wave runs. Fills [`StepSystems::Loading`]; inert without
/// [`PlaneWave`].
pub struct PulsePlugin;

impl SimPlugin for PulsePlugin {
    fn build(&self, sim: &mut Sim) {
        sim.add_systems(
            hold_lateral
                .in_set(StepSystems::Loading)
                .after(crate::loading::tension::drive_grips)
                .run_if(resource_exists::<PlaneWave>),
        );
    }
}

/// Sets every node's y back to its reference and its y-velocity to zero.
pub fn hold_lateral(mut bodies: Query<&mut Nodes>) {
    for mut nodes in &mut bodies {
        let Nodes {
            ref_pos, pos, vel, ..
        } = &mut *nodes;
        for ((x, v), x0) in pos.iter_mut().zip(vel.iter_mut()).zip(ref_pos.iter()) {
            x.y = x0.y;
            v.y = 0.0;
        }
    }
}

/// The initial velocity `v_x = velocity·exp(−((x − centre)/width)²)` of a node at `x` (m/s).
pub fn pulse_velocity(x: Vector, velocity: Real, width: Real, centre: Real) -> Vector {
    Vector::new(velocity * (-((x.x - centre) / width).powi(2)).exp(), 0.0)
}
