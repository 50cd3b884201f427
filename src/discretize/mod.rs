//! Sample building, run once before stepping: the grid of nodes, the bonds within the horizon,
//! and the defects applied to the bonds they cross.

mod defect_spec;
mod defects;
mod lattice;
mod neighbours;

pub use defect_spec::{
    DefectSpec, Defects, LengthLaw, MAX_POWER_LAW_RANGE, Normal, OrientationLaw,
};
pub use defects::{
    Segment, apply_defects, positive_normal, sample_defects, segment_meets_disk, segments_cross,
};
pub use lattice::{disk_lattice, disk_rows, lattice_from_cells, rect_lattice};
pub use neighbours::build_bonds;
