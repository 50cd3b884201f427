//! The step schedule's vocabulary: its label, its sets in run order, and the plugin interface
//! through which the engine and the loadings add systems. Kept apart from `sim` (which builds a
//! world from a scene) so that loadings can name the sets without depending on the scene or
//! the simulation that contain them.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use bevy_ecs::system::ScheduleSystem;

use crate::saved_state::{SavedPart, SavedParts};

/// Label of the schedule that advances the world by one time step.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Step;

/// Phases of one velocity-Verlet step, in run order. Every system of the engine and of the
/// scene's loading sits in one of them; the loadings' systems are in `src/loading/<name>.rs`.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepSystems {
    /// First half-kick and drift (`systems::integrate::kick_and_drift`).
    KickDrift,
    /// Prescribed motion of the loaders: plates, grips, a held plane wave, a servoed plate, a
    /// projectile.
    Loading,
    /// Bond forces (`systems::forces::accumulate_bond_forces`); overwrites the force arrays.
    Forces,
    /// Bond failure (`systems::failure::break_overstretched_bonds`), then [`LoadingFailure`];
    /// and what a loading measures of the bond forces alone (the grips' force).
    Failure,
    /// Contact with rigid plates, with friction (`systems::contact::apply_plate_contact`); the
    /// contact and damping work of an impact.
    Contact,
    /// Global viscous damping (`systems::damping::apply_damping`).
    Damping,
    /// Second half-kick and the clock (`systems::integrate::{kick, advance_clock}`).
    Kick,
    /// The loading history: [`LoadingRecord`].
    Record,
    /// End-of-test and blow-up detection (`systems::end_of_test`), then [`LoadingEnd`].
    EndOfTest,
}

/// The active loading's recorder, in [`StepSystems::Record`]: the one system that writes the
/// recorded displacement, force and reaction (`Recorder::record`), and the loading's own history.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LoadingRecord;

/// What a loading notes of the bonds broken in the step (a Brazilian test's first central
/// break): in [`StepSystems::Failure`], after the breaking.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LoadingFailure;

/// The end conditions of the loadings that have their own (an impact's separation, a shear
/// test's force drop): in [`StepSystems::EndOfTest`], after the generic checks, which win on the
/// same step.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LoadingEnd;

/// A piece of engine behaviour that adds its systems (and resources) to a simulation being
/// built: the idea of bevy_app's `Plugin`, without the app.
pub trait SimPlugin {
    /// Adds the plugin's systems to `sim`.
    fn build(&self, sim: &mut SimBuilder<'_>);
}

/// What a [`SimPlugin`] builds into: the world (for resources it registers) and the step
/// schedule.
pub struct SimBuilder<'a> {
    /// The world being built.
    pub world: &'a mut World,
    /// The step schedule.
    pub schedule: &'a mut Schedule,
}

impl SimBuilder<'_> {
    /// Adds systems to the step schedule.
    pub fn add_systems<M>(
        &mut self,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        self.schedule.add_systems(systems);
        self
    }

    /// Registers state that the plugin's systems carry from one step to the next, for
    /// checkpoints (the constructors are in [`crate::saved_state`]).
    pub fn save_part(&mut self, part: SavedPart) -> &mut Self {
        self.world
            .get_resource_or_insert_with(SavedParts::default)
            .0
            .push(part);
        self
    }
}
