//! The three-dimensional engine's groundwork and physics core: the cubic lattices a sphere can
//! be cut from, the elastic and fracture measures of a bond family on any lattice (2D or 3D, so
//! that the choice of the 3D lattice is made the way the 2D one was), the geometry of
//! penny-shaped microcracks, and the 3D PMB material, bodies (a sphere and a box), force loop,
//! bond failure, stable time step, velocity-Verlet step and contact with rigid plates.
//!
//! The 3D step runs as systems of the step schedule ([`schedule::Dim3Plugin`]); a `Scene3D`
//! file ([`scene`]) builds a test ([`test::Sim3`]: plates or an impact, recorded and ended by
//! [`test::Plates3Plugin`]), which `perigrain run` steps and writes out ([`report`]: summary,
//! force, nodes, fragments by flood fill, VTU, damage sections). Studies, checkpoints and the
//! verification cases are 2D only. Each part is tested on its own (`tests/lattice_family.rs`,
//! `tests/penny.rs`, `tests/dim3_core.rs`, `tests/dim3_contact.rs`, `tests/dim3_schedule.rs`,
//! `tests/dim3_outputs.rs`, `tests/dim3_scene.rs`); `docs/LATTICE.md` § A lattice for 3D has
//! the measured table and `docs/DIM3.md` the checks.

pub mod body;
pub mod bonds;
pub mod contact;
pub mod damage;
pub mod energy;
pub mod family;
pub mod forces;
pub mod forces_f32;
pub mod fragments;
pub mod lattice;
pub mod material;
pub mod penny;
pub mod report;
pub mod scene;
pub mod schedule;
pub mod sections;
pub mod step;
pub mod test;
pub mod time_step;
pub mod verify;
pub mod vtu;

pub use body::{Body, BoxSpec, Nodes, SphereSpec};
pub use bonds::Bonds;
pub use contact::{Plate3, PlateReaction3, plate_contact, tangential_force};
pub use damage::node_damage;
pub use energy::{kinetic_energy, strain_energy, strain_energy_density, virial_stress};
pub use family::{FamilyMeasures, cubic_members, measure_family, planar_members};
pub use forces::bond_forces;
pub use forces_f32::{ForceGrid, StretchError, bond_forces_f32};
pub use fragments::{Fragment3, Fragments3, flood_fill3};
pub use lattice::{CubicLattice, VolumeWeights, cubic_family};
pub use material::{Material, POISSON_RATIO};
pub use penny::{Penny, sample_pennies, segment_crosses_penny};
pub use scene::{Scene3D, Surface3};
pub use schedule::{BrokenBonds3, Contact3, Dim3Plugin, PlateSprings3};
pub use sections::{
    DamagePanel, DamageSections, SECTION_ACROSS, SectionView, damage_sections, sections_figure,
    write_damage_sections,
};
pub use step::{Integrator, break_bonds};
pub use test::{End3, Sim3};
pub use time_step::{lattice_time_step, silling_askari_time_step};
pub use vtu::write_vtu3;
