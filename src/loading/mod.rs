//! Loadings: one plugin each, adding its systems to [`StepSystems::Loading`](crate::sim::StepSystems::Loading)
//! (and to `Contact` where it touches), and one spawn function called from the scene's match arm.

pub mod plates;
pub mod pulse;
pub mod tension;
