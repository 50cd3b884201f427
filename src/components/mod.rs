//! ECS components. A PD body is one entity whose components are parallel arrays (index `i` is
//! node `i` in every field); plates and defects are ordinary entities, few in number.

mod bonds;
mod defect;
mod material;
mod nodes;
mod plate;
pub mod stencil;

pub use bonds::Bonds;
pub use defect::Defect;
pub use material::{ContactLaw, ContactRadii, ContactSlip, Material, Particle};
pub use nodes::{Lattice, LatticeKind, Nodes, TRIANGULAR_PITCH};
pub use plate::{Measured, Plate, PlateForce};
pub use stencil::{Precision, StencilBonds};
