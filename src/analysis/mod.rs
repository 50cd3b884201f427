//! Analyses of a finished (or paused) test: pure functions on the state, plus [`results`], which
//! gathers what a run reports.

mod crack;
mod crack_pattern;
mod energy;
mod fragments;
mod stress;

pub use crack::bonds_cut_per_length;
pub use crack_pattern::{CrackInput, CrackPattern, crack_pattern};
pub use energy::{kinetic_energy, strain_energy};
pub use fragments::{Fragments, flood_fill};
pub use stress::virial_stress;

use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;

use crate::components::{Bonds, Defect, Lattice, Nodes, Particle};
use crate::resources::{Clock, EndReason, FailureStats, Recorder, Status};

/// What one test reports: its figures and the final fields.
#[derive(Debug, Clone)]
pub struct TestResults {
    /// Nodes.
    pub node_count: usize,
    /// Bonds, each counted once.
    pub bond_count: usize,
    /// Steps run.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Peak force on the measured plate (N per m of thickness).
    pub peak_force: f64,
    /// Plate travel at the peak (m).
    pub peak_displacement: f64,
    /// Step of the peak.
    pub peak_step: u64,
    /// Bonds broken.
    pub broken_bonds: u64,
    /// Step and place (m) of the first bond failure.
    pub first_break: Option<(u64, [f64; 2])>,
    /// Defects drawn (in the circumscribing square, for random populations).
    pub defects_total: usize,
    /// Defects with some part inside the particle.
    pub defects_in_disk: usize,
    /// Fragments at the scene's damage threshold.
    pub fragments: Fragments,
    /// Damage per node, in `[0, 1]`.
    pub damage: Vec<f64>,
    /// Virial stress per node `[σxx, σyy, σxy]` (Pa).
    pub stress: Vec<[f64; 3]>,
    /// Why the test ended (`None` if it has not).
    pub end_reason: Option<EndReason>,
    /// Details of a numerical failure.
    pub failure: Option<String>,
    /// Mass of the body (kg per unit thickness).
    pub mass: f64,
    /// Energy given to the body up to the peak force (J per unit thickness): the loaders' work
    /// where the loading measures it, the impact energy of an impact; `None` otherwise.
    pub energy_to_peak: Option<f64>,
    /// The same up to the end of the test.
    pub energy_total: Option<f64>,
    /// Length of crack the broken bonds stand for (m): broken bonds over the bonds a straight
    /// cut of unit length crosses, averaged over directions ([`bonds_cut_per_length`]). `NaN`
    /// until [`crate::sim::Sim::results`] fills it in.
    pub crack_length: f64,
    /// The crack's shape ([`crack_pattern`]) for a disk with a crack; `None` otherwise, and
    /// until [`crate::sim::Sim::results`] fills it in.
    pub crack_pattern: Option<CrackPattern>,
}

/// The sizes of the `t_n` family: `t_n` is the mass fraction finer than `1/n` of the original
/// size.
pub const T_N: [u32; 6] = [2, 4, 10, 25, 50, 75];

impl TestResults {
    /// Mean fragment area over the particle area (0 if there is no fragment).
    pub fn mean_fragment_area_ratio(&self) -> f64 {
        self.fragments.mean_area_ratio()
    }
    /// `t_n` for each `n` of [`T_N`].
    pub fn t_n(&self) -> [f64; 6] {
        T_N.map(|n| self.fragments.finer_than(1.0 / f64::from(n)))
    }
    /// [`Self::energy_to_peak`] per unit mass (J/kg).
    pub fn specific_energy_to_peak(&self) -> Option<f64> {
        self.energy_to_peak.map(|e| e / self.mass)
    }
    /// [`Self::energy_total`] per unit mass (J/kg).
    pub fn specific_energy_total(&self) -> Option<f64> {
        self.energy_total.map(|e| e / self.mass)
    }
}

/// Gathers the results of the body `body` of `world` in its current state; fragments are the
/// regions of at least `min_fragment_nodes` nodes separated by nodes of damage above
/// `damage_threshold`.
pub fn results(
    world: &World,
    body: Entity,
    damage_threshold: f64,
    min_fragment_nodes: usize,
) -> TestResults {
    let b = world.entity(body);
    let nodes = b.get::<Nodes>().expect("the body has nodes");
    let bonds = b.get::<Bonds>().expect("the body has bonds");
    let lattice = b.get::<Lattice>().expect("the body has a lattice");
    let particle = b.get::<Particle>().expect("the body has a size");
    let recorder = world.resource::<Recorder>();
    let status = world.resource::<Status>();
    let damage = bonds.damage();
    let fragments = flood_fill(lattice, &damage, damage_threshold).at_least(min_fragment_nodes);
    let (mut total, mut inside) = (0, 0);
    if let Some(mut q) = world.try_query::<&Defect>() {
        for d in q.iter(world) {
            total += 1;
            inside += usize::from(d.inside);
        }
    }
    let clock = *world.resource::<Clock>();
    TestResults {
        node_count: nodes.len(),
        bond_count: bonds.bond_count(),
        steps: clock.step,
        dt: clock.dt,
        peak_force: recorder.peak_force,
        peak_displacement: recorder.peak_displacement,
        peak_step: recorder.peak_step,
        broken_bonds: world.resource::<FailureStats>().broken_total,
        first_break: world.resource::<FailureStats>().first_break,
        defects_total: total,
        defects_in_disk: inside,
        fragments,
        damage,
        stress: virial_stress(&nodes.pos, bonds, particle.spacing * particle.spacing),
        end_reason: status.ended,
        failure: status.failure.clone(),
        mass: nodes.mass.iter().sum(),
        energy_to_peak: recorder.work_at_peak,
        energy_total: recorder.work,
        crack_length: f64::NAN,
        crack_pattern: None,
    }
}
