//! The scene's description of a defect population (what `scene` files hold under `defects`):
//! kept here, with the code that draws and applies it, so that discretizing needs nothing from
//! the scene module.

use serde::{Deserialize, Serialize};

/// A normally distributed quantity, truncated to positive values by redrawing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (≥ 0).
    pub std: f64,
}

/// The defect population of the particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Defects {
    /// A defect-free particle.
    #[default]
    None,
    /// The reference study's random population (docs/MODEL.md §2, §5), scaled with the particle size
    /// `D/D0`: the count in the circumscribing square is Poisson with mean `count_at_d0·(D/D0)²`,
    /// centres uniform in the square, orientations uniform, lengths `Normal` in units of `D0`
    /// (so `ℓ/D = (ℓ/D0)/(D/D0)`), modulus ratios `E_d/E` `Normal`.
    Random {
        /// Particle size relative to the reference size, `D/D0`.
        d_over_d0: f64,
        /// Mean defect count in the circumscribing square at `D = D0` (reference: 100).
        count_at_d0: f64,
        /// Defect length in units of `D0` (reference: mean 0.035, std 0.005).
        length_over_d0: Normal,
        /// Defect modulus ratio `E_d/E` (reference: mean 0.2, std 0.005): the mean in `[0, 1]`
        /// (0 with std 0: cracks), draws above 1 clamped to 1, since the time step's bound assumes
        /// defects only weaken bonds.
        modulus_ratio: Normal,
    },
    /// Explicit segments, in metres.
    List(Vec<DefectSpec>),
}

/// One straight defect segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectSpec {
    /// One end (m).
    pub a: (f64, f64),
    /// The other end (m).
    pub b: (f64, f64),
    /// `E_d/E` given to every bond that crosses it, in `[0, 1]`: 0 cuts those bonds (a crack);
    /// above 1 is refused, since the time step's bound assumes defects only weaken bonds.
    pub modulus_ratio: f64,
}
