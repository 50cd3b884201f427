//! perigrain: bond-based (PMB) peridynamics on `bevy_ecs` for the fracture of brittle particles.
//!
//! A scene file ([`scene::Scene`]) becomes a [`sim::Sim`]: a `bevy_ecs` world holding one entity per
//! body (its nodes and bonds as structure-of-arrays components), one per plate and one per defect,
//! and a `Step` schedule whose systems run in the explicit order of [`sim::StepSystems`].
//! See `docs/ARCHITECTURE.md` for the map.

#![allow(
    clippy::result_large_err,
    reason = "SceneError carries RON's spanned error and the file path; it is returned once per \
              scene, never in a hot loop, so boxing it would buy nothing"
)]

pub mod analysis;
pub mod atomic_file;
pub mod checkpoint;
pub mod cli;
pub mod components;
pub mod dim3;
pub mod discretize;
pub mod fit;
pub mod loading;
pub mod math;
pub mod output;
pub mod plot;
pub mod resources;
pub mod saved_state;
pub mod scene;
pub mod schedule;
pub mod sim;
pub mod study;
pub mod systems;
pub mod validation;

/// The names most users of the library need.
pub mod prelude {
    pub use crate::analysis::TestResults;
    pub use crate::components::{Bonds, Lattice, Material, Nodes, Plate, PlateForce};
    pub use crate::math::{Real, Vector};
    pub use crate::resources::{Clock, EndReason, Recorder, Status};
    pub use crate::scene::{Scene, SceneError};
    pub use crate::sim::{Sim, SimError, StepSystems};
}
