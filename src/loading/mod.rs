//! Loadings: one file each, holding everything about it — its scene type (what the scene's
//! `loading:` field holds, parsed by serde), its checks, the figures it derives, how it spawns
//! its loaders into a built body, its systems and their sets, and its own results. The scene's
//! [`Loading`](crate::scene::Loading) enum names them and hands every question to the
//! [`LoadingSpec`] of its variant; `docs/ADDING_A_LOADING.md` walks through adding one.
//!
//! Nothing here reads the scene or the simulation: what a loading needs of the rest of the scene
//! comes in [`SceneFacts`], [`Figures`] and [`SpawnAt`], so the module sits below both.

pub mod brazilian;
pub mod energy_ledger;
pub mod history;
pub mod impact;
pub mod kalthoff_winkler;
pub mod plates;
pub mod pulse;
pub mod shear;
pub mod tension;

use bevy_ecs::prelude::{Entity, World};

use crate::math::Real;
use crate::schedule::SimBuilder;

/// Every column `force.csv` can have, in order; a loading writes a prefix.
pub const FORCE_COLUMNS: [&str; 7] = [
    "step",
    "time",
    "displacement",
    "force",
    "reaction",
    "tangential",
    "tangential_abs",
];

/// A value out of range in a loading's scene fields: the field's path in the scene
/// (`loading.Impact.speed`) and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// The field, as a path from the scene's root.
    pub field: String,
    /// What was expected, and what was found.
    pub message: String,
}

/// An [`Invalid`] for `field`.
pub fn invalid(field: &str, message: impl Into<String>) -> Invalid {
    Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// `v` must be finite and above zero.
///
/// # Errors
/// An [`Invalid`] naming `field` otherwise.
pub fn positive(field: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("expected a finite number > 0, got {v}"),
        ))
    }
}

/// A rectangular body's sides and spacing (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectFacts {
    /// Extent along x.
    pub width: f64,
    /// Extent along y.
    pub height: f64,
    /// Node spacing.
    pub spacing: f64,
}

/// What a loading's checks and figures may read of the rest of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneFacts {
    /// The body's size (m): a disk's diameter, a rectangle's longer side.
    pub size: f64,
    /// The body's sides, if it is a rectangle.
    pub rect: Option<RectFacts>,
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// The contact's normal stiffness factor (`contact.stiffness`, in units of `E/D`).
    pub contact_stiffness: f64,
    /// The global damping ratio (`damping.ratio`).
    pub damping_ratio: f64,
    /// `stop.force_below_peak_fraction`.
    pub force_drop: Option<f64>,
    /// `stop.max_travel`: the loading's displacement that ends the test.
    pub max_travel: Option<f64>,
    /// `stop.max_steps`: the step cap.
    pub max_steps: u64,
    /// The density (kg/m³).
    pub density: f64,
    /// Whether the body holds defects (a non-empty list, or a random population with a positive
    /// mean count).
    pub defective: bool,
}

/// The figures a scene implies that a loading's derived figures and warnings read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// The scene's facts.
    pub facts: SceneFacts,
    /// Node spacing (m).
    pub spacing: f64,
    /// Time step (s).
    pub dt: f64,
    /// Transit time `D/c` of the plane-stress wave across the body (s).
    pub transit_time: f64,
    /// Critical stretch `s0`.
    pub critical_stretch: f64,
    /// Estimated splitting load of the defect-free disk, `0.72·E·s0·D` (N/m).
    pub splitting_load: f64,
}

/// Where a loading spawns its loaders: the built body and where its contact surface ends.
#[derive(Debug, Clone, Copy)]
pub struct SpawnAt<'a> {
    /// The scene's figures.
    pub figures: &'a Figures,
    /// The body entity (with its `Nodes`, `Bonds`, … in place, grid rotation applied).
    pub body: Entity,
    /// Lowest and highest y of the body's contact surface (m): plates placed there start with
    /// zero overlap.
    pub bounds: (f64, f64),
    /// Bonds that a straight crack across the body's diameter cuts.
    pub diametral_cut: usize,
}

/// How long a test will run, estimated from the scene before it runs (`perigrain check`, and
/// the cost of a study).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DurationEstimate {
    /// When the model puts the peak force (s) and the force (N/m), where it has one.
    pub peak: Option<(f64, f64)>,
    /// Time to the end (s).
    pub end_time: f64,
    /// Steps to the end (at most the step cap).
    pub steps: u64,
    /// Whether the model leaves out what can only make the test longer, so that the test may
    /// run well past the estimate (an impact's breaking).
    pub at_least: bool,
    /// The model in a few words, for `check` to print beside the figure.
    pub model: &'static str,
}

/// One loading: what the scene's `Loading` variant hands every question to.
pub trait LoadingSpec {
    /// The loading's name in outputs (`brazilian`, `impact`, …).
    fn kind(&self) -> &'static str;
    /// The speed a study sweeps and a results row reports (m/s), if the loading has one.
    fn speed(&self) -> Option<f64> {
        None
    }
    /// Whether the generic `stop.force_below_peak_fraction` check applies to the recorded force.
    fn ends_on_force_drop(&self) -> bool {
        true
    }
    /// Range checks of the loading's fields, naming the field (`loading.Impact.speed`).
    ///
    /// # Errors
    /// The first field out of range.
    fn validate(&self, facts: &SceneFacts) -> Result<(), Invalid>;
    /// The time to load the body to failure at the loading's rate (s), to compare with the wave
    /// transit time; `None` without a loading rate.
    fn loading_time(&self, figures: &Figures) -> Option<f64> {
        let _ = figures;
        None
    }
    /// The test's length estimated from the scene ([`DurationEstimate`]); `None` where the
    /// loading has no model of it (`check` then prints "about ? steps").
    fn duration(&self, figures: &Figures) -> Option<DurationEstimate> {
        let _ = figures;
        None
    }
    /// Warnings about the loading's parameters (`loading_time`: what [`Self::loading_time`]
    /// gave).
    fn warnings(&self, figures: &Figures, loading_time: Option<f64>) -> Vec<String> {
        let _ = (figures, loading_time);
        Vec::new()
    }
    /// Adds the loading's systems (and nothing else's) to the simulation being built.
    fn build(&self, sim: &mut SimBuilder<'_>);
    /// Spawns the loading's loaders (entities, components, resources) into a world whose body
    /// is built.
    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>);
    /// The columns of `force.csv`: a prefix of [`FORCE_COLUMNS`] (the tangential forces are a
    /// measured plate's, which only the Brazilian test has).
    fn force_columns(&self) -> &'static [&'static str] {
        &FORCE_COLUMNS[..5]
    }
    /// The energy the loading gives the body at the start (J per unit thickness), for loadings
    /// that do not work on it step by step: an impact's kinetic energy. `None` where the
    /// loaders' work is measured as the test runs ([`crate::resources::Recorder::add_power`]).
    fn input_energy(&self, world: &World) -> Option<Real> {
        let _ = world;
        None
    }
    /// The loading's own figures for `summary.json` (its `loading_results` object).
    fn results(&self, world: &World) -> Vec<(&'static str, Real)> {
        let _ = world;
        Vec::new()
    }
}
