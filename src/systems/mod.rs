//! The step's systems. Each file pairs a pure kernel on slices (tested and benchmarked without a
//! `World`) with the thin system that hands it a body's components.

#[macro_use]
mod multiversion;

pub mod contact;
pub mod damping;
pub mod end_of_test;
pub mod failure;
pub mod forces;
pub mod integrate;

/// Nodes per rayon task: large enough that scheduling costs little, small enough to balance.
pub(crate) const MIN_NODES_PER_TASK: usize = 1024;
