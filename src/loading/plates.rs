//! Rigid plates with prescribed motion: the Brazilian test's loader.

use bevy_ecs::prelude::*;

use crate::components::{Measured, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats, Recorder};
use crate::scene::Approach;
use crate::sim::{Sim, SimPlugin, StepSystems};

/// Sets the speed of programmed plates, then moves every plate by its velocity each step. Fills
/// [`StepSystems::Loading`].
pub struct PlatesPlugin;

impl SimPlugin for PlatesPlugin {
    fn build(&self, sim: &mut Sim) {
        sim.add_systems(
            (program_plate_speed, move_plates)
                .chain()
                .in_set(StepSystems::Loading),
        );
    }
}

/// A plate whose speed follows [`Approach::Fast`]: from rest up to `fast`, then down to `slow`
/// from the first broken bond or the first step at which the measured force reached
/// `slow_at_force`, whichever comes first. Each change of speed is a half-cosine over `ramp`. The
/// speed is along `direction`.
#[derive(Component, Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct SpeedProgram {
    /// Unit direction of motion.
    pub direction: Vector,
    /// Approach speed (m/s).
    pub fast: Real,
    /// Speed while bonds break (m/s).
    pub slow: Real,
    /// Duration of each speed change (s).
    pub ramp: Real,
    /// Measured plate force (N/m) at which the plate slows down even if no bond broke yet.
    pub slow_at_force: Real,
    /// Whether the first broken bond starts the slow-down.
    pub on_first_break: bool,
    /// Time and speed at which the slow-down began.
    pub slowing_since: Option<(Real, Real)>,
}

impl SpeedProgram {
    /// The speed at time `t` (s).
    pub fn speed(&self, t: Real) -> Real {
        match self.slowing_since {
            None => self.fast * half_cosine(t / self.ramp),
            Some((t1, v1)) => v1 + (self.slow - v1) * half_cosine((t - t1) / self.ramp),
        }
    }
}

/// 0 at `x ≤ 0`, 1 at `x ≥ 1`, `(1 − cos πx)/2` between: a speed change with no jump in
/// acceleration's sign and none in speed.
fn half_cosine(x: Real) -> Real {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * x).cos())
    }
}

/// Sets the velocity of every [`SpeedProgram`] plate for the coming step: the speed at mid-step
/// (so the travel over the step is the program's integral to second order), starting the
/// slow-down in the step after a bond broke or the force reached the program's threshold.
pub fn program_plate_speed(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    recorder: Res<Recorder>,
    mut plates: Query<(&mut Plate, &mut SpeedProgram)>,
) {
    let t = clock.time + 0.5 * clock.dt;
    for (mut plate, mut program) in &mut plates {
        if program.slowing_since.is_none()
            && ((program.on_first_break && stats.broken_total > 0)
                || recorder.last_force >= program.slow_at_force)
        {
            program.slowing_since = Some((t, program.speed(t)));
        }
        plate.velocity = program.direction * program.speed(t);
    }
}

/// `p += v·dt` for every plate.
pub fn move_plates(clock: Res<Clock>, mut plates: Query<&mut Plate>) {
    for mut plate in &mut plates {
        let v = plate.velocity;
        plate.point += v * clock.dt;
    }
}

/// How the plates of a Brazilian test move: the scene's `plate_speed` and `approach`, and the
/// transit time (s) the approach's ramps are counted in.
#[derive(Debug, Clone, Copy)]
pub struct PlateSpeed {
    /// Closing speed of the plates while bonds break (m/s).
    pub plate_speed: f64,
    /// How the plates get there.
    pub approach: Approach,
    /// `D/c` (s).
    pub transit_time: f64,
    /// Estimated splitting load of the defect-free disk (N/m), [`crate::scene::Derived::splitting_load`].
    pub splitting_load: f64,
}

/// The plates of a Brazilian test, their surfaces at heights `bottom` and `top` (m): where the
/// body's contact surface ends, so they start with zero overlap. They close symmetrically, each at
/// half the closing speed: the disk's centre of mass stays at rest, so the test carries no
/// rigid-body momentum to stop when the plates slow down, and the global (mass-proportional)
/// damping does not push back on a translating disk, which with one plate fixed added
/// `γ·M·v/2` to the measured force (2.7% of the defective reference sample's peak at 1 m/s).
pub fn spawn_plates_at(world: &mut World, bottom: f64, top: f64, speed: PlateSpeed) {
    let down = Vector::new(0.0, -1.0);
    for (point, normal, name, measured) in [
        (top, down, "top plate", true),
        (bottom, -down, "bottom plate", false),
    ] {
        let mut plate = Plate::new(Vector::new(0.0, point), normal);
        plate.velocity = normal * 0.5 * speed.plate_speed;
        let mut e = world.spawn((plate, PlateForce::default(), Name::new(name)));
        if measured {
            e.insert(Measured);
        }
        if let Approach::Fast {
            speed: fast,
            ramp,
            slow_at_load,
            on_first_break,
        } = speed.approach
        {
            plate.velocity = Vector::ZERO;
            e.insert((
                plate,
                SpeedProgram {
                    direction: normal,
                    fast: 0.5 * fast,
                    slow: 0.5 * speed.plate_speed,
                    ramp: ramp * speed.transit_time,
                    slow_at_force: slow_at_load * speed.splitting_load,
                    on_first_break,
                    slowing_since: None,
                },
            ));
        }
    }
}
