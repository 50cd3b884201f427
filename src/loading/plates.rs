//! Rigid plates with prescribed motion: the Brazilian test's loader.

use bevy_ecs::prelude::*;

use crate::components::{Lattice, Measured, Plate, PlateForce};
use crate::math::Vector;
use crate::resources::Clock;
use crate::sim::{Sim, SimPlugin, StepSystems};

/// Moves every plate by its velocity each step. Fills [`StepSystems::Loading`].
pub struct PlatesPlugin;

impl SimPlugin for PlatesPlugin {
    fn build(&self, sim: &mut Sim) {
        sim.add_systems(move_plates.in_set(StepSystems::Loading));
    }
}

/// `p += v·dt` for every plate.
pub fn move_plates(clock: Res<Clock>, mut plates: Query<&mut Plate>) {
    for mut plate in &mut plates {
        let v = plate.velocity;
        plate.point += v * clock.dt;
    }
}

/// Spawns the two plates of a Brazilian test on a body meshed by `lattice`: each touches the
/// outermost node row with zero overlap (contact radius `dx/2`); the bottom one is fixed, the top
/// one moves down at `plate_speed` and is the [`Measured`] one.
pub fn spawn_brazilian(world: &mut World, lattice: &Lattice, plate_speed: f64) {
    let dx = lattice.spacing;
    let ymax = f64::from(lattice.cell.iter().map(|c| c[1]).max().unwrap_or(0)) * dx;
    let ymin = f64::from(lattice.cell.iter().map(|c| c[1]).min().unwrap_or(0)) * dx;
    spawn_plates_at(world, ymin, ymax, dx, plate_speed);
}

/// The plates of a Brazilian test on a body whose nodes span `ymin..=ymax` (m), touching its
/// outermost nodes with zero overlap (contact radius `dx/2`).
pub fn spawn_plates_at(world: &mut World, ymin: f64, ymax: f64, dx: f64, plate_speed: f64) {
    let mut upper = Plate::new(Vector::new(0.0, ymax + 0.5 * dx), Vector::new(0.0, -1.0));
    upper.velocity = Vector::new(0.0, -plate_speed);
    world.spawn((
        upper,
        PlateForce::default(),
        Measured,
        Name::new("top plate"),
    ));
    world.spawn((
        Plate::new(Vector::new(0.0, ymin - 0.5 * dx), Vector::new(0.0, 1.0)),
        PlateForce::default(),
        Name::new("bottom plate"),
    ));
}
