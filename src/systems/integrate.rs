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
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(force.par_iter().zip(mass.par_iter()))
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|((x, v), (f, m))| {
            *v += *f * (0.5 * dt / m);
            *x += *v * dt;
        });
}

/// `v += f/m·dt/2` for every node; returns the largest `|v|²` after the kick, or NaN if a
/// velocity is not finite (a maximum does not depend on the order it is taken in, so neither
/// does this on the thread count).
pub fn half_kick(vel: &mut [Vector], force: &[Vector], mass: &[Real], dt: Real) -> Real {
    let (top, finite) = vel
        .par_iter_mut()
        .zip(force.par_iter().zip(mass.par_iter()))
        .with_min_len(MIN_NODES_PER_TASK)
        .fold(
            || (0.0, true),
            |(top, finite): (Real, bool), (v, (f, m))| {
                *v += *f * (0.5 * dt / m);
                let s = v.length_squared();
                (top.max(s), finite && s.is_finite())
            },
        )
        .reduce(|| (0.0, true), |a, b| (a.0.max(b.0), a.1 && b.1));
    if finite { top } else { Real::NAN }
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
