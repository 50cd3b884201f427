//! Loadings: one plugin each, adding its systems to [`StepSystems::Loading`](crate::sim::StepSystems::Loading)
//! (and to `Contact`, `Record` or `EndOfTest` where it touches), and one spawn function called
//! from the scene's match arm. `docs/ADDING_A_LOADING.md` walks through adding one.

pub mod energy_ledger;
pub mod history;
pub mod impact;
pub mod plates;
pub mod pulse;
pub mod shear;
pub mod tension;

use crate::math::Real;
use crate::scene::Loading;
use crate::sim::Sim;

/// The loading's own figures for `summary.json` (its `loading_results` object): empty for the
/// loadings whose figures are the generic ones.
pub fn summary(sim: &Sim) -> Vec<(&'static str, Real)> {
    match sim.scene().loading {
        Loading::Impact { .. } => impact::summary(sim),
        Loading::Shear { .. } => shear::summary(sim),
        Loading::Brazilian { .. } | Loading::Tension { .. } | Loading::Pulse { .. } => Vec::new(),
    }
}
