//! End-of-test detection. Runs in [`StepSystems::EndOfTest`](crate::sim::StepSystems::EndOfTest),
//! last: it reads the recorder and the failure counters of the finished step.

use bevy_ecs::prelude::*;

use crate::components::Nodes;
use crate::resources::{Clock, EndCondition, EndReason, FailureStats, Recorder, Status};

/// How often the (whole-body) finiteness check runs, in steps.
const BLOW_UP_CHECK_EVERY: u64 = 100;

/// Sets [`Status::ended`] when a condition of [`EndCondition`] is met.
pub fn detect_end_of_test(
    clock: Res<Clock>,
    end: Res<EndCondition>,
    recorder: Res<Recorder>,
    stats: Res<FailureStats>,
    mut status: ResMut<Status>,
) {
    if status.ended.is_some() {
        return;
    }
    if !recorder.last_force.is_finite() {
        status.ended = Some(EndReason::NumericalFailure);
        status.failure = Some(format!(
            "the plate force is not finite at step {}: the time step or the contact stiffness is too large",
            clock.step
        ));
        return;
    }
    if let Some(frac) = end.force_below_peak_fraction {
        if stats.broken_total > 0
            && clock.step > recorder.peak_step
            && recorder.last_force < frac * recorder.peak_force
        {
            status.ended = Some(EndReason::ForceDrop);
            return;
        }
    }
    if let Some(max) = end.max_plate_travel {
        if recorder.last_displacement >= max {
            status.ended = Some(EndReason::PlateTravel);
            return;
        }
    }
    if clock.step >= end.max_steps {
        status.ended = Some(EndReason::MaxSteps);
    }
}

/// Stops the run if a node position stops being finite.
pub fn detect_blow_up(clock: Res<Clock>, mut status: ResMut<Status>, bodies: Query<&Nodes>) {
    if clock.step % BLOW_UP_CHECK_EVERY != 0 || status.failure.is_some() {
        return;
    }
    for nodes in &bodies {
        if let Some(i) = nodes.pos.iter().position(|x| !x.is_finite()) {
            status.ended = Some(EndReason::NumericalFailure);
            status.failure = Some(format!(
                "node {i} has a non-finite position at step {}: the time step is probably above the stability limit \
                 or the contact stiffness too high",
                clock.step
            ));
            return;
        }
    }
}
