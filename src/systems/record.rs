//! Recording the loading history. Runs in [`StepSystems::Record`](crate::sim::StepSystems::Record).

use bevy_ecs::prelude::*;

use crate::components::{Measured, Plate, PlateForce};
use crate::resources::{Clock, ForceSample, Recorder};

/// Tracks the measured plate's force and the plates' closing (the sum of every plate's travel
/// along its normal: the measured plate's own travel when the others are fixed) every step, so
/// the peak is exact, and keeps a sample every `Recorder::every` steps.
pub fn record_plate_force(
    clock: Res<Clock>,
    mut recorder: ResMut<Recorder>,
    plates: Query<(&Plate, &PlateForce, Has<Measured>)>,
) {
    let (mut force, mut reaction, mut travel) = (0.0, 0.0, 0.0);
    let (mut tangential, mut tangential_abs) = (0.0, 0.0);
    for (plate, f, measured) in &plates {
        travel += plate.travel();
        if measured {
            force += f.normal;
            tangential += f.tangential;
            tangential_abs += f.tangential_abs;
        } else {
            reaction += f.normal;
        }
    }
    recorder.last_force = force;
    recorder.last_displacement = travel;
    if force > recorder.peak_force {
        recorder.peak_force = force;
        recorder.peak_displacement = travel;
        recorder.peak_step = clock.step;
    }
    if clock.step.is_multiple_of(recorder.every) {
        recorder.samples.push(ForceSample {
            step: clock.step,
            time: clock.time,
            displacement: travel,
            force,
            reaction,
            tangential,
            tangential_abs,
        });
    }
}
