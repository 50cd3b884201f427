//! Uniaxial tension between two grips: the loader of the verification suite's Young's modulus and
//! Poisson's ratio cases (and of tension-to-failure tests).
//!
//! A grip is a strip of nodes at one end of the body along x. [`drive_grips`] (in
//! [`StepSystems::Loading`], after the drift) sets their x to the reference x plus the grip's
//! travel and their x-velocity to the grip's; their y stays free, so the grips are frictionless and
//! the part between them is in uniaxial stress. [`measure_grip_force`] (in
//! [`StepSystems::Failure`], where the force arrays hold the bond forces alone) sums the bond forces
//! each grip holds, and [`record_grip_force`] (in [`StepSystems::Record`], after the plates'
//! recorder) makes them the recorded force (right grip) and reaction (left grip), so `force.csv`,
//! the peak and the end-of-test conditions work as for plates, with the grip travel as the
//! displacement.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive};
use crate::components::Nodes;
use crate::math::Real;
use crate::resources::{Clock, Recorder};
use crate::saved_state::resource_part;
use crate::schedule::{LoadingRecord, SimBuilder, SimPlugin, StepSystems};

/// Uniaxial tension between two grips: the nodes within `grip_length` of each end along x are
/// held at their reference x plus a prescribed travel, the right grip moving at `+grip_speed`,
/// the left one at `−grip_speed`; their y is free (frictionless grips, so the part between them
/// is in uniaxial stress). The measured force is the bond force the right grip holds, the
/// reaction the left one's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensionSpec {
    /// Speed of each grip (m/s).
    pub grip_speed: f64,
    /// Length of each grip along x (m), at least one spacing.
    pub grip_length: f64,
    /// Travel of each grip (m) at which both stop and hold; `None` (default): they never stop.
    #[serde(default)]
    pub hold_at: Option<f64>,
}

impl LoadingSpec for TensionSpec {
    fn kind(&self) -> &'static str {
        "tension"
    }

    fn speed(&self) -> Option<f64> {
        Some(self.grip_speed)
    }

    fn validate(&self, facts: &SceneFacts) -> Result<(), Invalid> {
        let Some(rect) = facts.rect else {
            return Err(invalid(
                "loading.Tension",
                "a tension test needs a `Rect` body (grips at both ends along x)",
            ));
        };
        let (width, spacing) = (rect.width, rect.spacing);
        let grip_length = self.grip_length;
        positive("loading.Tension.grip_speed", self.grip_speed)?;
        positive("loading.Tension.grip_length", grip_length)?;
        if grip_length < spacing * (1.0 - 1e-9) || 2.0 * grip_length > 0.5 * width {
            return Err(invalid(
                "loading.Tension.grip_length",
                format!(
                    "expected at least one spacing ({spacing:e} m) and at most a quarter of the width ({:e} m), got {grip_length:e} m",
                    0.25 * width
                ),
            ));
        }
        if let Some(h) = self.hold_at {
            positive("loading.Tension.hold_at", h)?;
        }
        Ok(())
    }

    /// Each grip moves at `grip_speed`: the strain reaches s0 after s0·L/(2v).
    fn loading_time(&self, f: &Figures) -> Option<f64> {
        Some(f.facts.size * f.critical_stretch / (2.0 * self.grip_speed))
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        TensionPlugin.build(sim);
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        let ref_pos = world
            .get::<Nodes>(at.body)
            .expect("the body has nodes")
            .ref_pos
            .clone();
        spawn_tension(
            world,
            at.body,
            &ref_pos,
            at.figures.spacing,
            self.grip_speed,
            self.grip_length,
            self.hold_at,
        );
    }
}

/// The two grips of a tension test.
#[derive(Resource, Debug, Clone)]
pub struct Grips {
    /// The body they hold.
    pub body: Entity,
    /// Nodes of the left grip (moving towards −x).
    pub left: Vec<u32>,
    /// Nodes of the right grip (moving towards +x).
    pub right: Vec<u32>,
    /// Speed of each grip (m/s).
    pub speed: Real,
    /// Travel (m) at which the grips stop; `None`: never.
    pub hold_at: Option<Real>,
}

impl Grips {
    /// Travel of each grip (m) at time `t` (s).
    pub fn travel(&self, t: Real) -> Real {
        let u = self.speed * t;
        self.hold_at.map_or(u, |h| u.min(h))
    }
    /// Speed of each grip (m/s) at time `t` (s): zero once it holds.
    pub fn velocity(&self, t: Real) -> Real {
        match self.hold_at {
            Some(h) if self.speed * t >= h => 0.0,
            _ => self.speed,
        }
    }
}

/// What the grips hold, from the last step (checkpointed: the recorder reads it before the
/// next step's measure).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GripForce {
    /// Bond force the right grip holds, along +x (N per unit thickness; tension positive).
    pub right: Real,
    /// Bond force the left grip holds, along −x (tension positive).
    pub left: Real,
    /// Travel of each grip (m).
    pub travel: Real,
}

/// Drives the grips and records their force. Fills [`StepSystems::Loading`],
/// [`StepSystems::Failure`] and [`StepSystems::Record`]; inert without a [`Grips`] resource.
pub struct TensionPlugin;

impl SimPlugin for TensionPlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.save_part(resource_part::<GripForce>("tension grip force"));
        let on = resource_exists::<Grips>;
        sim.add_systems(drive_grips.in_set(StepSystems::Loading).run_if(on));
        sim.add_systems(measure_grip_force.in_set(StepSystems::Failure).run_if(on));
        sim.add_systems(record_grip_force.in_set(LoadingRecord).run_if(on));
    }
}

/// Sets the grip nodes' x and x-velocity to the grips' at the end of the step being taken.
pub fn drive_grips(
    clock: Res<Clock>,
    grips: Res<Grips>,
    mut force: ResMut<GripForce>,
    mut bodies: Query<&mut Nodes>,
) -> Result {
    let t = (clock.step + 1) as Real * clock.dt;
    let (u, v) = (grips.travel(t), grips.velocity(t));
    let mut nodes = bodies.get_mut(grips.body)?;
    let Nodes {
        ref_pos, pos, vel, ..
    } = &mut *nodes;
    for (&i, sign) in grips
        .right
        .iter()
        .map(|i| (i, 1.0))
        .chain(grips.left.iter().map(|i| (i, -1.0)))
    {
        let i = i as usize;
        pos[i].x = ref_pos[i].x + sign * u;
        vel[i].x = sign * v;
    }
    force.travel = u;
    Ok(())
}

/// Sums the bond forces on each grip's nodes (run where the force arrays hold only them).
pub fn measure_grip_force(
    grips: Res<Grips>,
    bodies: Query<&Nodes>,
    mut force: ResMut<GripForce>,
) -> Result {
    let nodes = bodies.get(grips.body)?;
    let sum = |set: &[u32]| -> Real { set.iter().map(|&i| nodes.force[i as usize].x).sum() };
    // The body pulls the right grip towards −x and the left one towards +x under tension.
    force.right = -sum(&grips.right);
    force.left = sum(&grips.left);
    Ok(())
}

/// Makes the right grip's force the recorded force and the left grip's the reaction.
pub fn record_grip_force(clock: Res<Clock>, force: Res<GripForce>, mut recorder: ResMut<Recorder>) {
    recorder.record(&clock, force.travel, force.right, force.left);
}

/// Inserts the grips of a tension test on `body`: the nodes within `grip_length` (plus a hair, so
/// a length of whole spacings takes whole columns) of the smallest and largest reference x.
pub fn spawn_tension(
    world: &mut World,
    body: Entity,
    ref_pos: &[crate::math::Vector],
    spacing: Real,
    grip_speed: Real,
    grip_length: Real,
    hold_at: Option<Real>,
) {
    let xmin = ref_pos.iter().map(|p| p.x).fold(Real::INFINITY, Real::min);
    let xmax = ref_pos
        .iter()
        .map(|p| p.x)
        .fold(Real::NEG_INFINITY, Real::max);
    // A grip of length g covers the columns whose cells lie within g of the end: reference x
    // within g − dx/2 of the outermost node (plus a hair against rounding).
    let reach = grip_length - 0.5 * spacing + 1e-9 * spacing;
    let pick = |f: &dyn Fn(Real) -> bool| -> Vec<u32> {
        (0..ref_pos.len() as u32)
            .filter(|&i| f(ref_pos[i as usize].x))
            .collect()
    };
    let left = pick(&|x| x <= xmin + reach);
    let right = pick(&|x| x >= xmax - reach);
    world.insert_resource(Grips {
        body,
        left,
        right,
        speed: grip_speed,
        hold_at,
    });
    world.insert_resource(GripForce::default());
}
