//! Velocity-Verlet integration, split around the force computation: the first half-kick and the
//! drift run in [`StepSystems::KickDrift`](crate::sim::StepSystems::KickDrift), the second half-kick
//! and the clock in [`StepSystems::Kick`](crate::sim::StepSystems::Kick).

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::Nodes;
use crate::math::{Real, Vector};
use crate::resources::Clock;

/// `v += f/m·dt/2; x += v·dt` for every node.
pub fn half_kick_and_drift(
    pos: &mut [Vector],
    vel: &mut [Vector],
    force: &[Vector],
    mass: &[Real],
    dt: Real,
) {
    pos.par_chunks_mut(MIN_NODES_PER_TASK)
        .zip(vel.par_chunks_mut(MIN_NODES_PER_TASK))
        .zip(force.par_chunks(MIN_NODES_PER_TASK))
        .zip(mass.par_chunks(MIN_NODES_PER_TASK))
        .for_each(|(((x, v), f), m)| kick_and_drift_nodes(x, v, f, m, dt));
}

multiversion! {
    /// [`half_kick_and_drift`] on one task's nodes.
    fn kick_and_drift_nodes(pos: &mut [Vector], vel: &mut [Vector], force: &[Vector], mass: &[Real], dt: Real) {
        for (((x, v), f), m) in pos.iter_mut().zip(vel.iter_mut()).zip(force).zip(mass) {
            *v += *f * (0.5 * dt / m);
            *x += *v * dt;
        }
    }
}

/// `v += f/m·dt/2` for every node; returns the largest `|v|²` after the kick, or NaN if a
/// velocity is not finite (a maximum does not depend on the order it is taken in, so neither
/// does this on the thread count).
pub fn half_kick(vel: &mut [Vector], force: &[Vector], mass: &[Real], dt: Real) -> Real {
    // The largest `|v|²` by its bits: for non-negative doubles the order of the bit patterns as
    // integers is that of the values, and infinities and NaNs (of either sign) lie above every
    // finite value, so one integer maximum, which vectorizes where a float one with its NaN rules
    // does not, gives both the maximum and whether every speed is finite.
    let top = vel
        .par_chunks_mut(MIN_NODES_PER_TASK)
        .zip(force.par_chunks(MIN_NODES_PER_TASK))
        .zip(mass.par_chunks(MIN_NODES_PER_TASK))
        .map(|((v, f), m)| kick_nodes(v, f, m, dt))
        .max()
        .unwrap_or(0);
    if top < Real::INFINITY.to_bits() {
        Real::from_bits(top)
    } else {
        Real::NAN
    }
}

multiversion! {
    /// [`half_kick`] on one task's nodes: the largest `|v|²` after the kick, by its bits.
    fn kick_nodes(vel: &mut [Vector], force: &[Vector], mass: &[Real], dt: Real) -> u64 {
        let mut top = 0u64;
        for ((v, f), m) in vel.iter_mut().zip(force).zip(mass) {
            *v += *f * (0.5 * dt / m);
            top = top.max(v.length_squared().to_bits());
        }
        top
    }
}

/// First half of the step: half-kick with the previous forces, then drift.
pub fn kick_and_drift(clock: Res<Clock>, mut bodies: Query<&mut Nodes>) {
    for mut nodes in &mut bodies {
        let Nodes {
            pos,
            vel,
            force,
            mass,
            ..
        } = &mut *nodes;
        half_kick_and_drift(pos, vel, force, mass, clock.dt);
    }
}

/// Second half of the step: half-kick with the new forces, noting the largest speed.
pub fn kick(clock: Res<Clock>, mut bodies: Query<&mut Nodes>) {
    for mut nodes in &mut bodies {
        let Nodes {
            vel,
            force,
            mass,
            max_speed2,
            ..
        } = &mut *nodes;
        *max_speed2 = half_kick(vel, force, mass, clock.dt);
    }
}

/// Advances the clock by one step (after the second half-kick).
pub fn advance_clock(mut clock: ResMut<Clock>) {
    clock.step += 1;
    clock.time = clock.step as Real * clock.dt;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Velocities and forces of every sign and size, over more nodes than one task takes.
    fn state(n: usize) -> (Vec<Vector>, Vec<Vector>, Vec<Real>) {
        let vel = (0..n)
            .map(|i| {
                let t = i as Real;
                Vector::new(
                    (0.37 * t).sin() * 10f64.powi(i as i32 % 7 - 3),
                    -(0.11 * t).cos(),
                )
            })
            .collect();
        let force = (0..n)
            .map(|i| Vector::new((i % 13) as Real - 6.0, 1e-3 * i as Real))
            .collect();
        let mass = (0..n).map(|i| 1.0 + (i % 5) as Real).collect();
        (vel, force, mass)
    }

    #[test]
    fn half_kick_returns_the_largest_squared_speed_after_the_kick() {
        let n = 3 * MIN_NODES_PER_TASK + 17;
        let (mut vel, force, mass) = state(n);
        let mut expect = vel.clone();
        for ((v, f), m) in expect.iter_mut().zip(&force).zip(&mass) {
            *v += *f * (0.5 * 1e-3 / m);
        }
        let top = half_kick(&mut vel, &force, &mass, 1e-3);
        assert_eq!(vel, expect);
        let want = expect
            .iter()
            .map(|v| v.length_squared())
            .fold(0.0, Real::max);
        assert_eq!(top.to_bits(), want.to_bits());
        assert!(top > 0.0);
        assert_eq!(half_kick(&mut [], &[], &[], 1e-3), 0.0);
    }

    #[test]
    fn half_kick_says_nan_for_any_speed_that_is_not_finite() {
        let n = 2 * MIN_NODES_PER_TASK;
        for bad in [Real::NAN, -Real::NAN, Real::INFINITY, Real::NEG_INFINITY] {
            for at in [0, n / 2, n - 1] {
                let (mut vel, force, mass) = state(n);
                vel[at].y = bad;
                assert!(
                    half_kick(&mut vel, &force, &mass, 1e-3).is_nan(),
                    "{bad} at {at}"
                );
            }
        }
    }
}
