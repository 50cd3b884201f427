//! Shear between two plates under a constant normal force (`Loading::Shear`).
//!
//! The bottom plate is fixed. The top plate carries a [`ShearPlate`]: [`drive_shear`] (in
//! [`StepSystems::Loading`], before `move_plates`, which then moves every plate by its velocity)
//! sets its velocity each step from a servo on its normal force and, once that force has first
//! come within [`CONFINED`] of the set value, a constant sideways speed. The servo is
//! proportional: normal speed towards the body `v_servo·(F_set − F)/F_set`, clamped to
//! `±v_servo`, with `F` the normal contact force of the last step. It was chosen over a massive
//! plate because it has no plate mass to pick and no oscillation of its own: the force error
//! relaxes with the time constant `F_set/(k·v_servo)`, `k` the stiffness of the particle and its
//! contacts between the plates, to be kept above a few wave transit times.
//!
//! [`record_shear`] (in [`StepSystems::Record`]) makes the shear force on the top plate (the
//! force resisting its sideways motion) the measured force, its sideways travel the displacement
//! and its normal force the reaction (`force.csv`), and samples both plates' forces into
//! `shear.csv`. The generic plate-travel end then reads the sideways travel, and
//! [`detect_shear_failure`] (in [`StepSystems::EndOfTest`]) applies the force-drop fraction to
//! the shear force once shearing has started.

use bevy_ecs::prelude::*;

use serde::{Deserialize, Serialize};

use super::history::LoadingHistory;
use super::plates::{PlatesPlugin, move_plates, program_plate_speed};
use super::{Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, positive};
use crate::components::{Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, EndReason, FailureStats, Recorder, Status};
use crate::saved_state::{components_part, state_part};
use crate::schedule::{LoadingEnd, LoadingRecord, SimBuilder, SimPlugin, StepSystems};

/// Relative normal-force error within which the confinement counts as reached and shearing starts.
pub const CONFINED: Real = 0.01;

/// Shear between two plates: the bottom plate is fixed; the top plate is held at a constant
/// normal force by a servo and, once that force is first reached, moves sideways (+x) at
/// `shear_speed`. The servo sets the top plate's normal speed towards the body to
/// `servo_speed·(F_set − F)/F_set`, clamped to `±servo_speed`, from the normal force `F` of the
/// last step: the force error relaxes with the time constant `F_set/(k·servo_speed)`, `k` the
/// stiffness of the body and contacts between the plates. The measured force is the shear force
/// on the top plate, its displacement the sideways travel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSpec {
    /// Normal (confining) force on the top plate (N per m of thickness).
    pub normal_force: f64,
    /// Sideways speed of the top plate (m/s).
    pub shear_speed: f64,
    /// The servo's largest normal speed (m/s, default 1: the Brazilian test's plate speed).
    #[serde(default = "default_servo_speed")]
    pub servo_speed: f64,
}

/// The shear test's default servo speed (m/s).
fn default_servo_speed() -> f64 {
    1.0
}

impl LoadingSpec for ShearSpec {
    fn kind(&self) -> &'static str {
        "shear"
    }

    fn speed(&self) -> Option<f64> {
        Some(self.shear_speed)
    }

    /// A shear test applies the fraction itself, to the shear force once shearing has started
    /// and bonds have broken since (its confinement may break a few at the contacts while the
    /// shear force is still nil).
    fn ends_on_force_drop(&self) -> bool {
        false
    }

    fn validate(&self, facts: &SceneFacts) -> Result<(), Invalid> {
        positive("loading.Shear.normal_force", self.normal_force)?;
        positive("loading.Shear.shear_speed", self.shear_speed)?;
        positive("loading.Shear.servo_speed", self.servo_speed)?;
        positive("contact.stiffness", facts.contact_stiffness)
    }

    fn loading_time(&self, f: &Figures) -> Option<f64> {
        f.facts.max_travel.map(|travel| travel / self.shear_speed)
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        PlatesPlugin.build(sim);
        ShearPlugin.build(sim);
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        spawn_shear(
            world,
            at.bounds,
            (self.normal_force, self.shear_speed, self.servo_speed),
            at.figures.facts.force_drop,
        );
    }

    fn results(&self, world: &World) -> Vec<(&'static str, Real)> {
        summary(world)
    }
}

/// The loader of a shear test, on the top plate's entity.
#[derive(Component, Debug, Clone)]
pub struct ShearPlate {
    /// Normal force to hold (N per m of thickness).
    pub normal_force: Real,
    /// Sideways speed once confined (m/s, along +x).
    pub shear_speed: Real,
    /// The servo's largest normal speed (m/s).
    pub servo_speed: Real,
    /// `stop.force_below_peak_fraction`, applied to the shear force during shearing.
    pub force_drop: Option<Real>,
}

/// The shear test's phase, beside its [`ShearPlate`]: what its systems carry from step to step
/// (checkpointed).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ShearPhase {
    /// Step at which shearing started (`None` while confining).
    pub shearing_since: Option<u64>,
    /// Bonds broken when shearing started.
    pub broken_before_shearing: u64,
}

/// Marks the fixed bottom plate of a shear test.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct ShearBase;

/// Columns of `shear.csv`.
pub const HISTORY_COLUMNS: &[&str] = &[
    "step",
    "time",
    "shear_travel",
    "normal_travel",
    "shear_force",
    "normal_force",
    "base_shear_force",
    "base_normal_force",
    "shearing",
];

/// The shear test's systems; inert without a [`ShearPlate`].
pub struct ShearPlugin;

impl SimPlugin for ShearPlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.save_part(components_part::<ShearPhase>("shear phase"));
        sim.save_part(state_part::<LoadingHistory>("shear history"));
        sim.add_systems(
            drive_shear
                .in_set(StepSystems::Loading)
                .after(program_plate_speed)
                .before(move_plates),
        );
        sim.add_systems(record_shear.in_set(LoadingRecord));
        sim.add_systems(detect_shear_failure.in_set(LoadingEnd));
    }
}

/// The servo's normal speed towards the body (m/s) at normal force `force`.
pub fn servo_speed(plate: &ShearPlate, force: Real) -> Real {
    let error = (plate.normal_force - force) / plate.normal_force;
    plate.servo_speed * error.clamp(-1.0, 1.0)
}

/// Sets the top plate's velocity: the servo along its normal, the shear speed along +x once
/// confined.
pub fn drive_shear(
    clock: Res<Clock>,
    mut plates: Query<(&ShearPlate, &mut ShearPhase, &mut Plate, &PlateForce)>,
) {
    for (shear, mut phase, mut plate, force) in &mut plates {
        if phase.shearing_since.is_none()
            && (force.normal - shear.normal_force).abs() <= CONFINED * shear.normal_force
        {
            phase.shearing_since = Some(clock.step);
        }
        let sideways = if phase.shearing_since.is_some() {
            shear.shear_speed
        } else {
            0.0
        };
        let n = plate.normal;
        plate.velocity = n * servo_speed(shear, force.normal) + Vector::new(sideways, 0.0);
    }
}

/// Sideways travel of a plate (m, along +x).
fn sideways_travel(plate: &Plate) -> Real {
    plate.point.x - plate.start.x
}

/// Records the shear force, the sideways travel and the normal force every step, and both
/// plates' forces every `record_every` steps.
pub fn record_shear(
    clock: Res<Clock>,
    mut recorder: ResMut<Recorder>,
    mut history: Option<ResMut<LoadingHistory>>,
    tops: Query<(&ShearPhase, &Plate, &PlateForce)>,
    bases: Query<&PlateForce, With<ShearBase>>,
) {
    for (phase, plate, force) in &tops {
        // The body pulls the top plate back (−x) while it is dragged along +x; the plate's tangent
        // `n.perp()` is +x for a downward normal.
        let shear_force = -force.tangential * plate.normal.perp().x;
        let travel = sideways_travel(plate);
        recorder.record(&clock, travel, shear_force, force.normal);
        let Some(history) = history.as_deref_mut() else {
            continue;
        };
        if !clock.step.is_multiple_of(recorder.every) {
            continue;
        }
        let (mut base_t, mut base_n) = (0.0, 0.0);
        for b in &bases {
            base_t += b.tangential;
            base_n += b.normal;
        }
        history.rows.push(vec![
            clock.step as Real,
            clock.time,
            travel,
            plate.travel(),
            shear_force,
            force.normal,
            base_t,
            base_n,
            Real::from(u8::from(phase.shearing_since.is_some())),
        ]);
    }
}

/// Ends the test once, during shearing and with bonds broken since it started, the shear force
/// has fallen below `force_drop` of its peak after the peak.
pub fn detect_shear_failure(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    recorder: Res<Recorder>,
    mut status: ResMut<Status>,
    plates: Query<(&ShearPlate, &ShearPhase)>,
) {
    for (shear, phase) in &plates {
        let (Some(frac), Some(_)) = (shear.force_drop, phase.shearing_since) else {
            continue;
        };
        if status.ended.is_none()
            && stats.broken_total > phase.broken_before_shearing
            && clock.step > recorder.peak_step
            && recorder.last_force < frac * recorder.peak_force
        {
            status.ended = Some(EndReason::ForceDrop);
        }
    }
}

/// Spawns the plates of a shear test, their surfaces at heights `bottom` and `top` (m): where the
/// body's contact surface ends, so they start with zero overlap.
pub fn spawn_shear(
    world: &mut World,
    (bottom, top): (Real, Real),
    (normal_force, shear_speed, servo_speed): (Real, Real, Real),
    force_drop: Option<Real>,
) {
    world.spawn((
        Plate::new(Vector::new(0.0, top), Vector::new(0.0, -1.0)),
        PlateForce::default(),
        ShearPlate {
            normal_force,
            shear_speed,
            servo_speed,
            force_drop,
        },
        ShearPhase::default(),
        Name::new("top plate"),
    ));
    world.spawn((
        Plate::new(Vector::new(0.0, bottom), Vector::new(0.0, 1.0)),
        PlateForce::default(),
        ShearBase,
        Name::new("bottom plate"),
    ));
    world.insert_resource(LoadingHistory::new("shear.csv", HISTORY_COLUMNS));
}

/// The shear test's figures for `summary.json`.
pub fn summary(world: &World) -> Vec<(&'static str, Real)> {
    let Some(mut tops) = world.try_query::<(&ShearPlate, &ShearPhase, &Plate)>() else {
        return Vec::new();
    };
    let Some((shear, phase, plate)) = tops.iter(world).next() else {
        return Vec::new();
    };
    let recorder = world.resource::<Recorder>();
    let start = phase.shearing_since.map_or(Real::NAN, |s| s as Real);
    vec![
        ("normal_force_set", shear.normal_force),
        ("shear_speed", shear.shear_speed),
        ("peak_shear_force", recorder.peak_force),
        ("peak_shear_travel", recorder.peak_displacement),
        (
            "peak_shear_over_normal",
            recorder.peak_force / shear.normal_force,
        ),
        ("shear_travel", sideways_travel(plate)),
        ("normal_travel", plate.travel()),
        ("shearing_start_step", start),
    ]
}
