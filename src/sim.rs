//! The simulation: a `bevy_ecs` world and the `Step` schedule that advances it.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, SingleThreadedExecutor};
use bevy_ecs::system::ScheduleSystem;

use crate::analysis::{self, TestResults};
use crate::components::{Bonds, Lattice, Nodes, Plate};
use crate::resources::{Clock, EndReason, Status};
use crate::scene::{Body, Derived, Scene, SceneError};
pub use crate::schedule::{
    LoadingEnd, LoadingFailure, LoadingRecord, SimBuilder, SimPlugin, Step, StepSystems,
};
use crate::systems::{contact, damping, end_of_test, failure, forces, integrate};

/// Why a simulation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// A world and its step schedule.
pub struct Sim {
    /// The ECS world: bodies, plates, defects and the resources of [`crate::resources`].
    pub world: World,
    step: Schedule,
    scene: Scene,
    derived: Derived,
    /// The body the scene spawns (`scene::spawn` returns it), kept rather than queried.
    body: Entity,
}

/// The step schedule with its sets chained in the order of [`StepSystems`], a single-threaded
/// executor (parallelism lives inside the systems) and ambiguity detection as an error.
pub fn step_schedule() -> Schedule {
    use StepSystems::*;
    let mut s = Schedule::new(Step);
    let strict = ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    };
    s.set_executor(SingleThreadedExecutor::new())
        .set_build_settings(strict)
        .configure_sets(
            (
                KickDrift, Loading, Forces, Failure, Contact, Damping, Kick, Record, EndOfTest,
            )
                .chain(),
        )
        .configure_sets(
            LoadingFailure
                .in_set(Failure)
                .after(failure::break_overstretched_bonds),
        )
        .configure_sets(LoadingRecord.in_set(Record))
        .configure_sets(
            LoadingEnd
                .in_set(EndOfTest)
                .after(end_of_test::detect_end_of_test),
        );
    s
}

/// The engine's own systems: integration, forces, failure, contact, damping, recording, end.
pub struct CorePlugin;

impl SimPlugin for CorePlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        use StepSystems::*;
        sim.add_systems(integrate::kick_and_drift.in_set(KickDrift));
        sim.add_systems(forces::accumulate_bond_forces.in_set(Forces));
        sim.add_systems(failure::break_overstretched_bonds.in_set(Failure));
        sim.add_systems(contact::apply_plate_contact.in_set(Contact));
        sim.add_systems(damping::apply_damping.in_set(Damping));
        sim.add_systems(
            (integrate::kick, integrate::advance_clock)
                .chain()
                .in_set(Kick),
        );
        sim.add_systems(
            (end_of_test::detect_blow_up, end_of_test::detect_end_of_test)
                .chain()
                .in_set(EndOfTest),
        );
    }
}

impl Sim {
    /// Builds the world of `scene` (grid, bonds, defects, plates, resources) and its schedule.
    ///
    /// # Errors
    /// [`SimError::Scene`] if the scene does not validate.
    pub fn from_scene(scene: &Scene) -> Result<Sim, SimError> {
        scene.validate()?;
        let derived = Derived::new(scene);
        let mut sim = Sim {
            world: World::new(),
            step: step_schedule(),
            scene: scene.clone(),
            derived,
            body: Entity::PLACEHOLDER,
        };
        sim.add_plugin(&CorePlugin);
        // Only the scene's loading: the systems of the others would idle on every step.
        scene.loading.spec().build(&mut SimBuilder {
            world: &mut sim.world,
            schedule: &mut sim.step,
        });
        sim.body = crate::scene::spawn(&mut sim.world, scene, &sim.derived);
        Ok(sim)
    }

    /// Lets `plugin` add its systems and resources.
    pub fn add_plugin(&mut self, plugin: &dyn SimPlugin) -> &mut Self {
        plugin.build(&mut SimBuilder {
            world: &mut self.world,
            schedule: &mut self.step,
        });
        self
    }

    /// Adds systems to the step schedule.
    pub fn add_systems<M>(
        &mut self,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        self.step.add_systems(systems);
        self
    }

    /// The scene this simulation was built from.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// What the scene implies (dt, micromodulus, …).
    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    /// Advances the world by one time step.
    pub fn step(&mut self) {
        self.step.run(&mut self.world);
    }

    /// Advances the world by `n` steps, or fewer if the test ends first.
    pub fn run_steps(&mut self, n: u64) {
        for _ in 0..n {
            if self.ended().is_some() {
                return;
            }
            self.step();
        }
    }

    /// Steps until an end condition is met, calling `progress` every `every` steps.
    pub fn run_with(&mut self, every: u64, mut progress: impl FnMut(&Sim)) -> EndReason {
        loop {
            if let Some(reason) = self.ended() {
                progress(self);
                return reason;
            }
            self.step();
            if self.clock().step.is_multiple_of(every.max(1)) {
                progress(self);
            }
        }
    }

    /// Steps until an end condition is met.
    pub fn run(&mut self) -> EndReason {
        self.run_with(u64::MAX, |_| {})
    }

    /// Why the test ended, if it did.
    pub fn ended(&self) -> Option<EndReason> {
        self.world.resource::<Status>().ended
    }

    /// The clock.
    pub fn clock(&self) -> Clock {
        *self.world.resource::<Clock>()
    }

    /// The body's entity.
    pub fn body_entity(&self) -> Entity {
        self.body
    }

    /// The body's nodes and bonds.
    pub fn body(&self) -> (&Nodes, &Bonds) {
        let body = self.world.entity(self.body);
        (
            body.get::<Nodes>().expect("the body has nodes"),
            body.get::<Bonds>().expect("the body has bonds"),
        )
    }

    /// The plates (a Brazilian test's or a shear test's loaders, an impact's wall) where they
    /// stand now; none for the loadings that hold the body otherwise.
    pub fn plates(&self) -> Vec<Plate> {
        self.world
            .try_query::<&Plate>()
            .map_or_else(Vec::new, |mut q| q.iter(&self.world).copied().collect())
    }

    /// The loading's own figures for `summary.json` (its `loading_results` object): empty for
    /// the loadings whose figures are the generic ones.
    pub fn loading_results(&self) -> Vec<(&'static str, f64)> {
        self.scene.loading.spec().results(&self.world)
    }

    /// Results of the test so far (peak force, strength, fragments, fields).
    pub fn results(&self) -> TestResults {
        let mut r = analysis::results(
            &self.world,
            self.body,
            self.scene.output.damage_threshold,
            self.scene.output.min_fragment_nodes,
        );
        let d = &self.derived;
        r.crack_length = r.broken_bonds as f64
            / analysis::bonds_cut_per_length(d.lattice, &d.stencil, d.spacing);
        if let Some(e) = self.scene.loading.spec().input_energy(&self.world) {
            r.energy_to_peak = Some(e);
            r.energy_total = Some(e);
        }
        if matches!(self.scene.body, Body::Disk { .. }) {
            let lattice = self
                .world
                .entity(self.body)
                .get::<Lattice>()
                .expect("the body has a lattice");
            r.crack_pattern = analysis::crack_pattern(analysis::CrackInput {
                lattice,
                damage: &r.damage,
                threshold: self.scene.output.damage_threshold,
                rotation: lattice.rotation,
                horizon_over_dx: d.horizon / d.spacing,
            });
        }
        r
    }

    /// A hash of every node position and bond state bit: equal hashes mean (with overwhelming
    /// probability) bit-identical states.
    pub fn state_hash(&self) -> u64 {
        let (nodes, bonds) = self.body();
        let mut h = Fnv::default();
        for (x, v) in nodes.pos.iter().zip(&nodes.vel) {
            for w in [x.x, x.y, v.x, v.y] {
                h.write(w.to_bits());
            }
        }
        for &ok in &bonds.intact {
            h.write(u64::from(ok));
        }
        h.0
    }
}

/// 64-bit FNV-1a, so state hashes (and checkpoint checksums) are the same on every platform and
/// Rust version.
pub(crate) struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, word: u64) {
        self.write_bytes(&word.to_le_bytes());
    }
    pub(crate) fn write_bytes(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}
