//! End-of-test detection. Runs in [`StepSystems::EndOfTest`](crate::sim::StepSystems::EndOfTest),
//! last: it reads the recorder and the failure counters of the finished step.

use bevy_ecs::prelude::*;

use crate::components::{Material, Nodes};
use crate::math::Vector;
use crate::resources::{Clock, EndCondition, EndReason, FailureStats, Recorder, Status};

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
    if let Some(frac) = end.force_below_peak_fraction
        && stats.broken_total > 0
        && clock.step > recorder.peak_step
        && recorder.last_force < frac * recorder.peak_force
    {
        status.ended = Some(EndReason::ForceDrop);
        return;
    }
    if let Some(max) = end.max_travel
        && recorder.last_displacement >= max
    {
        status.ended = Some(EndReason::PlateTravel);
        return;
    }
    if clock.step >= end.max_steps {
        status.ended = Some(EndReason::MaxSteps);
    }
}

/// Node speed, as a fraction of the bar wave speed `sqrt(E/ρ)`, above which motion is taken for
/// a numerical blow-up. Brittle fracture moves nodes at about `s0·c` (a few m/s); the fastest
/// debris of the default Brazilian tests, single nodes squeezed out of the crushed zone under a
/// plate, reach 0.05·c (264 m/s). An unstable time step grows the speed fivefold per step and
/// passes 0.5·c within a few steps, before the bonds it breaks can pass it off as fracture.
pub const RUNAWAY_SPEED_FRACTION: f64 = 0.5;

/// Stops the run when the motion runs away (a node faster than [`RUNAWAY_SPEED_FRACTION`] of the
/// bar wave speed) or a velocity is not finite. Checked every step from the largest speed the
/// second half-kick noted ([`Nodes::max_speed2`]); a pass over the velocities only to name the
/// culprit.
pub fn detect_blow_up(
    clock: Res<Clock>,
    mut status: ResMut<Status>,
    bodies: Query<(&Nodes, &Material)>,
) {
    if status.failure.is_some() {
        return;
    }
    for (nodes, material) in &bodies {
        let limit2 = RUNAWAY_SPEED_FRACTION * RUNAWAY_SPEED_FRACTION * material.youngs_modulus
            / material.density;
        // `!(v² < limit²)` is also true for NaN. The kick's largest speed, then the first culprit.
        #[allow(
            clippy::neg_cmp_op_on_partial_ord,
            reason = "the negation is what catches NaN"
        )]
        let runaway = |v: &Vector| !(v.length_squared() < limit2);
        if nodes.max_speed2 < limit2 {
            continue;
        }
        if let Some(i) = nodes.vel.iter().position(runaway) {
            status.ended = Some(EndReason::NumericalFailure);
            status.failure = Some(format!(
                "node {i} moves at {:.3e} m/s, faster than half the bar wave speed ({:.3e} m/s), at step {}: the \
                 time step is probably above the stability limit or the contact stiffness too high",
                nodes.vel[i].length(),
                limit2.sqrt(),
                clock.step
            ));
            return;
        }
    }
}
