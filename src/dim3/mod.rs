//! Groundwork of the three-dimensional engine: the cubic lattices a sphere can be cut from, the
//! elastic and fracture measures of a bond family on any lattice (2D or 3D, so that the choice of
//! the 3D lattice is made the way the 2D one was), and the geometry of penny-shaped microcracks.
//!
//! Nothing here is scheduled yet: the engine's nodes, kernels and loadings are 2D. These are the
//! parts whose correctness does not depend on how the engine becomes dimension-generic, each
//! tested on its own (`tests/lattice_family.rs`, `tests/penny.rs`); `docs/LATTICE.md` § A lattice
//! for 3D has the measured table.

pub mod family;
pub mod lattice;
pub mod penny;

pub use family::{FamilyMeasures, cubic_members, measure_family, planar_members};
pub use lattice::{CubicLattice, VolumeWeights, cubic_family};
pub use penny::{Penny, sample_pennies, segment_crosses_penny};
