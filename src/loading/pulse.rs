//! An initial velocity pulse and free motion: the wave-speed and energy cases of the verification
//! suite. The pulse is set once, at spawn ([`pulse_velocity`]); with `plane_wave` the
//! [`hold_lateral`] system (in [`StepSystems::Loading`], after the drift) keeps every node at its
//! reference y, so the wave runs in uniaxial strain as in a sheet much wider than the pulse.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive};
use crate::components::Nodes;
use crate::math::{Real, Vector};
use crate::schedule::{SimBuilder, SimPlugin, StepSystems};

/// No loader: an initial velocity pulse `v_x = velocity·exp(−((x − centre)/width)²)` and free
/// motion, for wave-speed and energy checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulseSpec {
    /// Peak initial velocity along x (m/s).
    pub velocity: f64,
    /// Gaussian half-width `w` of the pulse (m).
    pub width: f64,
    /// x of the pulse's centre (m).
    pub centre: f64,
    /// Hold every node at its reference y (default false): a plane wave in uniaxial strain, as
    /// in a sheet much wider than the pulse, instead of a strip with free sides.
    #[serde(default)]
    pub plane_wave: bool,
}

impl LoadingSpec for PulseSpec {
    fn kind(&self) -> &'static str {
        "pulse"
    }

    fn validate(&self, _: &SceneFacts) -> Result<(), Invalid> {
        if !self.velocity.is_finite() {
            return Err(invalid(
                "loading.Pulse.velocity",
                format!("expected a finite speed, got {}", self.velocity),
            ));
        }
        positive("loading.Pulse.width", self.width)?;
        if !self.centre.is_finite() {
            return Err(invalid(
                "loading.Pulse.centre",
                format!("expected a finite position, got {}", self.centre),
            ));
        }
        Ok(())
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        PulsePlugin.build(sim);
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        let mut nodes = world.get_mut::<Nodes>(at.body).expect("the body has nodes");
        let Nodes { ref_pos, vel, .. } = &mut *nodes;
        for (v, x) in vel.iter_mut().zip(ref_pos.iter()) {
            *v = pulse_velocity(*x, self.velocity, self.width, self.centre);
        }
        if self.plane_wave {
            world.insert_resource(PlaneWave);
        }
    }
}

/// Marks a run whose nodes are held at their reference y (plane wave).
#[derive(Resource, Debug, Clone, Copy)]
pub struct PlaneWave;

/// Holds the nodes' y in plane-wave runs. Fills [`StepSystems::Loading`]; inert without
/// [`PlaneWave`].
pub struct PulsePlugin;

impl SimPlugin for PulsePlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.add_systems(
            hold_lateral
                .in_set(StepSystems::Loading)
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
