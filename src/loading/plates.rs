//! Rigid plates with prescribed motion: the Brazilian test's loader.

use bevy_ecs::prelude::*;

use crate::components::Plate;
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats, Recorder};
use crate::schedule::{SimBuilder, SimPlugin, StepSystems};

/// Sets the speed of programmed plates, then moves every plate by its velocity each step. Fills
/// [`StepSystems::Loading`].
pub struct PlatesPlugin;

impl SimPlugin for PlatesPlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.add_systems(
            (program_plate_speed, move_plates)
                .chain()
                .in_set(StepSystems::Loading),
        );
    }
}

/// A plate whose speed follows a Brazilian test's fast approach
/// ([`crate::loading::brazilian::Approach::Fast`]): from rest up to `fast`; at the first broken bond
/// or once the measured force has reached `slow_at_force`, down to `between`; and down to `slow`
/// for good once the force has reached `final_at_force` or the bonds broken within the last
/// `window` reach `intense_breaks` (in any stage). Each change of speed is a half-cosine over
/// `ramp`, from the speed of the moment. The speed is along `direction`.
#[derive(Component, Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SpeedProgram {
    /// Unit direction of motion.
    pub direction: Vector,
    /// Approach speed (m/s).
    pub fast: Real,
    /// Speed from the first broken bond until the breaking turns intense (m/s).
    pub between: Real,
    /// Speed near the peak (m/s).
    pub slow: Real,
    /// Duration of each speed change (s).
    pub ramp: Real,
    /// Measured plate force (N/m) at which the plate slows down to `between`, even if no bond
    /// broke.
    pub slow_at_force: Real,
    /// Measured plate force (N/m) at which the plate slows down to `slow`.
    pub final_at_force: Real,
    /// Whether broken bonds slow the plate down.
    pub on_first_break: bool,
    /// Bonds broken within `window` that slow the plate down to `slow` for good.
    pub intense_breaks: u64,
    /// Window of `intense_breaks` (s).
    pub window: Real,
    /// Steps of the last `window` that broke bonds: time and count.
    pub recent: std::collections::VecDeque<(Real, u64)>,
    /// Bonds broken within the last `window`.
    pub recent_sum: u64,
    /// Time and speed at which the first slow-down began.
    pub slowing_since: Option<(Real, Real)>,
    /// Time and speed at which the final slow-down (to `slow`) began.
    pub slow_since: Option<(Real, Real)>,
    /// The current speed change: start time, start speed, target speed.
    pub change: (Real, Real, Real),
}

impl SpeedProgram {
    /// A program at rest at `t = 0`, accelerating towards `fast`, that slows down to `slow` at the
    /// first broken bond or at `slow_at_force` (`between = slow`, no intensity trigger).
    pub fn new(direction: Vector, fast: Real, slow: Real, ramp: Real, slow_at_force: Real) -> Self {
        SpeedProgram {
            direction,
            fast,
            between: slow,
            slow,
            ramp,
            slow_at_force,
            final_at_force: slow_at_force,
            on_first_break: true,
            intense_breaks: u64::MAX,
            window: ramp,
            recent: Default::default(),
            recent_sum: 0,
            slowing_since: None,
            slow_since: None,
            change: (0.0, 0.0, fast),
        }
    }

    /// The speed at time `t` (s).
    pub fn speed(&self, t: Real) -> Real {
        let (t0, v0, v1) = self.change;
        v0 + (v1 - v0) * half_cosine((t - t0) / self.ramp)
    }

    /// Updates the program at time `t` from what the last step did (`broke` bonds, `broken_total`
    /// so far, the measured `force`) and returns the speed to use.
    pub fn update(&mut self, t: Real, broke: u64, broken_total: u64, force: Real) -> Real {
        if broke > 0 {
            self.recent.push_back((t, broke));
            self.recent_sum += broke;
        }
        while let Some(&(t0, n)) = self.recent.front() {
            if t - t0 <= self.window {
                break;
            }
            self.recent.pop_front();
            self.recent_sum -= n;
        }
        if self.slowing_since.is_none()
            && ((self.on_first_break && broken_total > 0) || force >= self.slow_at_force)
        {
            self.slowing_since = Some((t, self.speed(t)));
        }
        if self.slow_since.is_none()
            && (force >= self.final_at_force || self.recent_sum >= self.intense_breaks)
        {
            self.slow_since = Some((t, self.speed(t)));
        }
        let target = if self.slow_since.is_some() {
            self.slow
        } else if self.slowing_since.is_some() {
            self.between
        } else {
            self.fast
        };
        if target != self.change.2 {
            self.change = (t, self.speed(t), target);
        }
        self.speed(t)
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
        let v = program.update(
            t,
            stats.broken_last_step,
            stats.broken_total,
            recorder.last_force,
        );
        plate.velocity = program.direction * v;
    }
}

/// `p += v·dt` for every plate.
pub fn move_plates(clock: Res<Clock>, mut plates: Query<&mut Plate>) {
    for mut plate in &mut plates {
        let v = plate.velocity;
        plate.point += v * clock.dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A three-speed program (per plate: 4, 1, 0.25 m/s), ramps of 1 s, a window of 10 s, slow
    /// for good at 10 bonds per window or a force of 100.
    fn program() -> SpeedProgram {
        let mut p = SpeedProgram::new(Vector::new(0.0, -1.0), 4.0, 0.25, 1.0, 50.0);
        p.between = 1.0;
        p.final_at_force = 100.0;
        p.intense_breaks = 10;
        p.window = 10.0;
        p
    }

    #[test]
    fn speeds_change_along_half_cosines_from_the_speed_of_the_moment() {
        let mut p = program();
        assert_eq!(p.update(0.0, 0, 0, 0.0), 0.0);
        assert!((p.update(0.5, 0, 0, 0.0) - 2.0).abs() < 1e-12);
        assert_eq!(p.update(2.0, 0, 0, 0.0), 4.0);
        // A broken bond: from 4 towards the between speed, half-way after half a ramp.
        assert_eq!(p.update(3.0, 1, 1, 10.0), 4.0);
        assert!((p.update(3.5, 0, 1, 10.0) - 2.5).abs() < 1e-12);
        assert_eq!(p.update(4.0, 0, 1, 10.0), 1.0);
        assert_eq!(p.slowing_since, Some((3.0, 4.0)));
        assert!(p.slow_since.is_none());
    }

    #[test]
    fn intense_breaking_within_the_window_slows_the_plate_for_good() {
        let mut p = program();
        p.update(3.0, 1, 1, 10.0);
        // Nine bonds in 12 s, never ten within one window of 10 s: the between speed holds.
        for (k, t) in [5.0, 8.0, 11.0, 14.0].into_iter().enumerate() {
            p.update(t, 2, 2 * k as u64 + 3, 10.0);
        }
        assert!(p.slow_since.is_none());
        assert_eq!(p.update(15.0, 0, 9, 10.0), 1.0);
        // Ten within 10 s (at 8, 11, 14 and now): slow, and it stays so when the breaking stops.
        p.update(16.0, 4, 13, 10.0);
        assert_eq!(p.slow_since.map(|s| s.0), Some(16.0));
        assert_eq!(p.update(40.0, 0, 13, 10.0), 0.25);
    }

    #[test]
    fn the_load_thresholds_slow_the_plate_without_broken_bonds() {
        let mut p = program();
        p.update(2.0, 0, 0, 0.0);
        p.update(3.0, 0, 0, 50.0);
        assert_eq!(p.slowing_since, Some((3.0, 4.0)));
        assert_eq!(p.update(5.0, 0, 0, 60.0), 1.0);
        p.update(6.0, 0, 0, 100.0);
        assert_eq!(p.update(8.0, 0, 0, 90.0), 0.25);
        // Without a between speed (the two-speed program), the first threshold is the last.
        let mut q = SpeedProgram::new(Vector::new(0.0, -1.0), 4.0, 0.25, 1.0, 50.0);
        q.update(2.0, 0, 0, 50.0);
        assert_eq!(q.update(4.0, 0, 0, 50.0), 0.25);
    }
}
