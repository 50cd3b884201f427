//! ECS resources: the clock, damping, end-of-test condition and state, failure counters and the
//! force–displacement recorder.

use bevy_ecs::prelude::Resource;
use serde::{Deserialize, Serialize};

use crate::math::Real;

/// Simulation time.
#[derive(Resource, Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Clock {
    /// Steps completed.
    pub step: u64,
    /// Time (s).
    pub time: Real,
    /// Time step (s).
    pub dt: Real,
}

/// Global viscous damping coefficient `γ` (1/s): every node feels `−γ·m·v`.
#[derive(Resource, Debug, Clone, Copy)]
pub struct Damping {
    /// `γ` (1/s).
    pub gamma: Real,
}

/// The seed the scene's random draws came from.
#[derive(Resource, Debug, Clone, Copy)]
pub struct RunSeed(pub u64);

/// When a test ends.
#[derive(Resource, Debug, Clone, Copy)]
pub struct EndCondition {
    /// End when the force falls below this fraction of the peak, after the peak, once bonds broke.
    pub force_below_peak_fraction: Option<Real>,
    /// End when the measured plate has travelled this far (m).
    pub max_travel: Option<Real>,
    /// Step cap.
    pub max_steps: u64,
}

/// Why a test ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// The plate force fell below the set fraction of its peak.
    ForceDrop,
    /// The plate travelled the set distance.
    PlateTravel,
    /// The step cap was reached.
    MaxSteps,
    /// The fragments of an impact have separated (`loading::impact`).
    Separated,
    /// A non-finite value or runaway motion appeared.
    NumericalFailure,
}

impl EndReason {
    /// The snake-case name used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            EndReason::ForceDrop => "force_drop",
            EndReason::PlateTravel => "plate_travel",
            EndReason::MaxSteps => "max_steps",
            EndReason::Separated => "separated",
            EndReason::NumericalFailure => "numerical_failure",
        }
    }
}

/// Whether the test has ended, and why.
#[derive(Resource, Debug, Clone, Default, Serialize, Deserialize)]
pub struct Status {
    /// `Some` once an end condition was met.
    pub ended: Option<EndReason>,
    /// Details of a numerical failure (step, likely cause).
    pub failure: Option<String>,
}

/// Bond failure counters.
#[derive(Resource, Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct FailureStats {
    /// Bonds broken so far (each counted once).
    pub broken_total: u64,
    /// Bonds broken in the last step.
    pub broken_last_step: u64,
    /// Step of the first bond failure and the mean reference position of the nodes that lost a
    /// bond in it (m): where the fracture started.
    pub first_break: Option<(u64, [Real; 2])>,
}

/// One recorded sample of the loading history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// Step.
    pub step: u64,
    /// Time (s).
    pub time: Real,
    /// Travel of the measured plate (m).
    pub displacement: Real,
    /// Normal force on the measured plate (N per m of thickness).
    pub force: Real,
    /// Normal force on the other plates (N per m of thickness).
    pub reaction: Real,
    /// Net tangential (friction) force on the measured plate along its tangent (N per m).
    pub tangential: Real,
    /// Sum of the magnitudes of the measured plate's tangential contact forces (N per m): in a
    /// Brazilian test the two halves of the contact arc pull the plate both ways and the net
    /// force nearly cancels, this does not.
    pub tangential_abs: Real,
}

/// The force–displacement history and its peak, written by the active loading's recorder alone
/// ([`Recorder::record`]): the Brazilian test's measured plate, the grips, the impact wall, the
/// shear force.
#[derive(Resource, Debug, Clone, Default, Serialize, Deserialize)]
pub struct Recorder {
    /// Record every this many steps.
    pub every: u64,
    /// The samples.
    pub samples: Vec<ForceSample>,
    /// Largest measured force so far, over every step (not only the recorded ones).
    pub peak_force: Real,
    /// Plate travel at the peak (m).
    pub peak_displacement: Real,
    /// Step of the peak.
    pub peak_step: u64,
    /// Measured force at the last step.
    pub last_force: Real,
    /// Measured plate travel at the last step (m).
    pub last_displacement: Real,
    /// Work done on the body by the loaders so far (J per unit thickness), where the loading
    /// measures it ([`Recorder::add_power`]): `None` where it does not.
    #[serde(default)]
    pub work: Option<Real>,
    /// [`Self::work`] at the step of the peak force.
    #[serde(default)]
    pub work_at_peak: Option<Real>,
    /// The loaders' power at the last step (W per unit thickness): the trapezoid's other end.
    #[serde(default)]
    pub last_power: Real,
}

impl Recorder {
    /// Records the measured values of the step `clock` ends: the last values, the peak if
    /// `force` passes it, and a sample every `every` steps. The one writer is the active
    /// loading's recorder, in `LoadingRecord`.
    pub fn record(&mut self, clock: &Clock, displacement: Real, force: Real, reaction: Real) {
        self.record_sample(ForceSample {
            step: clock.step,
            time: clock.time,
            displacement,
            force,
            reaction,
            tangential: 0.0,
            tangential_abs: 0.0,
        });
    }

    /// Adds the step's work from the loaders' power on the body at its end (`power`, W per unit
    /// thickness) by the trapezoid rule over the step `dt`. Called by the active loading's
    /// recorder before [`Self::record_sample`], so the work at the peak is the peak step's.
    pub fn add_power(&mut self, power: Real, dt: Real) {
        let work = self.work.unwrap_or(0.0) + 0.5 * (self.last_power + power) * dt;
        self.work = Some(work);
        self.last_power = power;
    }

    /// [`Self::record`], with the tangential forces of a measured plate.
    pub fn record_sample(&mut self, sample: ForceSample) {
        self.last_force = sample.force;
        self.last_displacement = sample.displacement;
        if sample.force > self.peak_force {
            self.peak_force = sample.force;
            self.peak_displacement = sample.displacement;
            self.peak_step = sample.step;
            self.work_at_peak = self.work;
        }
        if sample.step.is_multiple_of(self.every) {
            self.samples.push(sample);
        }
    }
}
