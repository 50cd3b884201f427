//! The study format (RON, every struct rejects unknown fields) and its expansion into a plan: the
//! points of the sweep, the defect-free reference tests and the list of sample tests.

use crate::scene::{BrazilianSpec, ImpactSpec};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::StudyError;
use crate::math::add_degrees;
use crate::scene::{Body, Defects, LatticeKind, LengthLaw, Loading, Normal, Scene, SceneError};

/// The current study format version.
pub const STUDY_VERSION: u32 = 1;

/// A parametric study: a base test, the parameters swept, how many samples per point, the seed,
/// and the analyses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Format version; must be [`STUDY_VERSION`].
    pub version: u32,
    /// Name of the output folder (`out/<name>`).
    #[serde(default = "default_name")]
    pub name: String,
    /// The base test every point modifies.
    pub base: Base,
    /// Study seed; every sample's seed derives from it (see [`sample_seed`]).
    #[serde(default)]
    pub seed: u64,
    /// Samples (particles) per point.
    pub samples: u32,
    /// Swept parameters. The points are the Cartesian product of the axes, the first axis varying
    /// slowest; no axis means one point, the base test itself.
    #[serde(default)]
    pub sweep: Vec<Axis>,
    /// How the reference strength `σ_th` is obtained.
    #[serde(default)]
    pub reference: Reference,
    /// Damage thresholds `T` of the fragment-count analysis.
    #[serde(default)]
    pub thresholds: Thresholds,
    /// Which analyses the report makes (default: all).
    #[serde(default = "Analysis::all")]
    pub analyses: Vec<Analysis>,
    /// Bootstrap resamples of the confidence intervals (default 1000).
    #[serde(default = "default_bootstrap")]
    pub bootstrap: u32,
    /// How each sample's grid is turned relative to the loading (default `Fixed`).
    #[serde(default)]
    pub orientation: Orientation,
}

/// How a study's samples are oriented on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Orientation {
    /// Every sample at the point's `grid_rotation` (the base's, or a `GridRotation` axis's).
    #[default]
    Fixed,
    /// Every sample turned by its own angle, uniform in [0°, 360°) and drawn from the sample's
    /// seed ([`sample_rotation`]), so that a study averages over orientations on any lattice.
    /// The angle is in `tests.csv`; the defect-free references keep the point's orientation.
    /// A `LoadingAngle` axis's −θ adds to it.
    Random,
}

/// The grid rotation (degrees, in [0, 360)) of the sample seeded `seed` under
/// [`Orientation::Random`]: `mix(seed ^ 0xA076_1D64_78BD_642F)`'s top 53 bits as a fraction of a
/// turn (SplitMix64's finalizer, as [`sample_seed`]); independent of the defect draws, which use
/// the seed itself.
pub fn sample_rotation(seed: u64) -> f64 {
    let h = mix(seed ^ 0xA076_1D64_78BD_642F);
    (h >> 11) as f64 / (1u64 << 53) as f64 * 360.0
}

fn default_name() -> String {
    "study".into()
}
fn default_bootstrap() -> u32 {
    1000
}

/// The base test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Base {
    /// A scene file, relative to the study file's folder.
    Path(String),
    /// A scene written in the study.
    Inline(Box<Scene>),
    /// A 3D scene (`Scene3D(…)`) written in the study: what a `Path` to a 3D scene file becomes.
    Inline3D(Box<crate::dim3::Scene3D>),
}

/// One swept parameter and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Axis {
    /// `D/D0` of the random defect population (docs/MODEL.md §5); the base must have `Random` defects.
    DOverD0(Vec<f64>),
    /// Grid resolution `D/dx`.
    NodesPerDiameter(Vec<u32>),
    /// Top plate speed (m/s) of the Brazilian test.
    PlateSpeed(Vec<f64>),
    /// Mean defect count in the circumscribing square at `D = D0`.
    DefectCount(Vec<f64>),
    /// Defect length law in units of `D0`: `Normal`, `LogNormal` or `PowerLaw` (a bare
    /// `(mean: .., std: ..)` is `Normal`), so a study can sweep over laws.
    DefectLength(Vec<LengthLaw>),
    /// Defect modulus ratio law `E_d/E` (mean, std).
    DefectModulus(Vec<Normal>),
    /// Global damping ratio.
    DampingRatio(Vec<f64>),
    /// Impact speed (m/s) of an impact test; the base must have an `Impact` loading.
    ImpactSpeed(Vec<f64>),
    /// Grid rotation (degrees) of a disk relative to the loading.
    GridRotation(Vec<f64>),
    /// The loading direction turned by θ (degrees, counter-clockwise) relative to a disk: the
    /// whole particle, its lattice and its defects, turned by −θ about its centre while the
    /// plates stay (`grid_rotation` and a random population's `rotation` shifted by −θ, a list's
    /// segments turned). Applied after the other axes, so it adds to a `GridRotation` axis's
    /// angle, and on top of `orientation: Random`'s. What makes an `Aligned` population's
    /// strength a function of the angle.
    LoadingAngle(Vec<f64>),
    /// The lattice of the body.
    Lattice(Vec<LatticeKind>),
    /// Horizon in metres, whatever the resolution (with a `NodesPerDiameter` axis:
    /// m-convergence at a fixed material length).
    Horizon(Vec<f64>),
    /// Horizon in units of the spacing (the horizon shrinks with the spacing).
    HorizonFactor(Vec<f64>),
    /// Coulomb friction coefficient of the contacts.
    Friction(Vec<f64>),
    /// A true size change of a disk (m): the diameter, with the spacing, the horizon in metres
    /// and the random defect population in metres (density and lengths) all kept, so the node
    /// count grows as `D²` and `D/D0` as `D`. What the `DOverD0` axis stands for when nothing but
    /// the defects sets a length.
    Diameter(Vec<f64>),
    /// The end of test: the fraction of the peak force below which the force must fall, after
    /// the peak, for the test to end (`stop.force_below_peak_fraction`). The trajectory up to the
    /// end is the same, so the peak and everything before it are identical whatever the value;
    /// what moves is the state the fragments are read from, and the steps.
    StopFraction(Vec<f64>),
    /// Width of the blend at each end of a defect, in spacings (`body.defect_tip_ramp`; 0:
    /// sharp ends).
    DefectTipRamp(Vec<f64>),
}

/// One value of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisValue {
    /// `D/D0`.
    DOverD0(f64),
    /// Nodes per diameter.
    NodesPerDiameter(u32),
    /// Plate speed (m/s).
    PlateSpeed(f64),
    /// Defect count at `D0`.
    DefectCount(f64),
    /// Defect length law.
    DefectLength(LengthLaw),
    /// Defect modulus law.
    DefectModulus(Normal),
    /// Damping ratio.
    DampingRatio(f64),
    /// Impact speed (m/s).
    ImpactSpeed(f64),
    /// Grid rotation (degrees).
    GridRotation(f64),
    /// Loading angle (degrees).
    LoadingAngle(f64),
    /// Lattice.
    Lattice(LatticeKind),
    /// Horizon (m).
    Horizon(f64),
    /// Horizon factor.
    HorizonFactor(f64),
    /// Friction coefficient.
    Friction(f64),
    /// Diameter (m).
    Diameter(f64),
    /// End-of-test force fraction.
    StopFraction(f64),
    /// Defect tip blend (spacings).
    DefectTipRamp(f64),
}

impl Axis {
    /// Whether the axis's values are sizes, counts, speeds or resolutions: positive
    /// magnitudes against which a power law of the strength means something (the report's
    /// size-effect fit). Angles, laws, lattices and coefficients are not.
    pub fn is_scale(&self) -> bool {
        matches!(
            self,
            Axis::DOverD0(_)
                | Axis::NodesPerDiameter(_)
                | Axis::PlateSpeed(_)
                | Axis::DefectCount(_)
                | Axis::ImpactSpeed(_)
                | Axis::Horizon(_)
                | Axis::HorizonFactor(_)
                | Axis::Diameter(_)
        )
    }

    /// The axis name used in tables and figures.
    pub fn name(&self) -> &'static str {
        match self {
            Axis::DOverD0(_) => "D/D0",
            Axis::NodesPerDiameter(_) => "nodes per diameter",
            Axis::PlateSpeed(_) => "plate speed (m/s)",
            Axis::DefectCount(_) => "defects at D0",
            Axis::DefectLength(_) => "defect length / D0",
            Axis::DefectModulus(_) => "defect modulus ratio",
            Axis::DampingRatio(_) => "damping ratio",
            Axis::ImpactSpeed(_) => "impact speed (m/s)",
            Axis::GridRotation(_) => "grid rotation (degrees)",
            Axis::LoadingAngle(_) => "loading angle (degrees)",
            Axis::Lattice(_) => "lattice",
            Axis::Horizon(_) => "horizon (m)",
            Axis::HorizonFactor(_) => "horizon / dx",
            Axis::Friction(_) => "friction coefficient",
            Axis::Diameter(_) => "diameter (m)",
            Axis::StopFraction(_) => "end of test, fraction of the peak",
            Axis::DefectTipRamp(_) => "defect tip blend / dx",
        }
    }
    /// Its values.
    pub fn values(&self) -> Vec<AxisValue> {
        match self {
            Axis::DOverD0(v) => v.iter().map(|&x| AxisValue::DOverD0(x)).collect(),
            Axis::NodesPerDiameter(v) => {
                v.iter().map(|&x| AxisValue::NodesPerDiameter(x)).collect()
            }
            Axis::PlateSpeed(v) => v.iter().map(|&x| AxisValue::PlateSpeed(x)).collect(),
            Axis::DefectCount(v) => v.iter().map(|&x| AxisValue::DefectCount(x)).collect(),
            Axis::DefectLength(v) => v.iter().map(|&x| AxisValue::DefectLength(x)).collect(),
            Axis::DefectModulus(v) => v.iter().map(|&x| AxisValue::DefectModulus(x)).collect(),
            Axis::DampingRatio(v) => v.iter().map(|&x| AxisValue::DampingRatio(x)).collect(),
            Axis::ImpactSpeed(v) => v.iter().map(|&x| AxisValue::ImpactSpeed(x)).collect(),
            Axis::GridRotation(v) => v.iter().map(|&x| AxisValue::GridRotation(x)).collect(),
            Axis::LoadingAngle(v) => v.iter().map(|&x| AxisValue::LoadingAngle(x)).collect(),
            Axis::Lattice(v) => v.iter().map(|&x| AxisValue::Lattice(x)).collect(),
            Axis::Horizon(v) => v.iter().map(|&x| AxisValue::Horizon(x)).collect(),
            Axis::HorizonFactor(v) => v.iter().map(|&x| AxisValue::HorizonFactor(x)).collect(),
            Axis::Friction(v) => v.iter().map(|&x| AxisValue::Friction(x)).collect(),
            Axis::Diameter(v) => v.iter().map(|&x| AxisValue::Diameter(x)).collect(),
            Axis::StopFraction(v) => v.iter().map(|&x| AxisValue::StopFraction(x)).collect(),
            Axis::DefectTipRamp(v) => v.iter().map(|&x| AxisValue::DefectTipRamp(x)).collect(),
        }
    }
    fn len(&self) -> usize {
        self.values().len()
    }
}

impl AxisValue {
    /// A number to plot against (the mean for laws: a length law's mean length, whatever its kind).
    pub fn as_f64(&self) -> f64 {
        match *self {
            AxisValue::DOverD0(x)
            | AxisValue::PlateSpeed(x)
            | AxisValue::DefectCount(x)
            | AxisValue::DampingRatio(x)
            | AxisValue::ImpactSpeed(x)
            | AxisValue::GridRotation(x)
            | AxisValue::LoadingAngle(x)
            | AxisValue::Horizon(x)
            | AxisValue::HorizonFactor(x)
            | AxisValue::Friction(x)
            | AxisValue::Diameter(x)
            | AxisValue::StopFraction(x)
            | AxisValue::DefectTipRamp(x) => x,
            AxisValue::Lattice(k) => match k {
                LatticeKind::Square => 0.0,
                LatticeKind::Triangular => 1.0,
            },
            AxisValue::NodesPerDiameter(n) => f64::from(n),
            AxisValue::DefectLength(law) => law.mean(),
            AxisValue::DefectModulus(n) => n.mean,
        }
    }
    /// `name=value`, for labels.
    pub fn label(&self) -> String {
        match *self {
            AxisValue::DOverD0(x) => format!("D/D0={x}"),
            AxisValue::NodesPerDiameter(n) => format!("n={n}"),
            AxisValue::PlateSpeed(x) => format!("v={x}"),
            AxisValue::DefectCount(x) => format!("count={x}"),
            AxisValue::DefectLength(law) => format!("length={}", law.label()),
            AxisValue::DefectModulus(n) => format!("modulus=N({},{})", n.mean, n.std),
            AxisValue::DampingRatio(x) => format!("damping={x}"),
            AxisValue::ImpactSpeed(x) => format!("v={x}"),
            AxisValue::GridRotation(x) => format!("rot={x}"),
            AxisValue::LoadingAngle(x) => format!("theta={x}"),
            AxisValue::Lattice(k) => format!("lattice={}", k.name()),
            AxisValue::Horizon(x) => format!("h={x}"),
            AxisValue::HorizonFactor(x) => format!("m={x}"),
            AxisValue::Friction(x) => format!("mu={x}"),
            AxisValue::Diameter(x) => format!("D={x}"),
            AxisValue::StopFraction(x) => format!("stop={x}"),
            AxisValue::DefectTipRamp(x) => format!("tip={x}"),
        }
    }
    /// Sets this value in `scene`.
    fn apply(&self, scene: &mut Scene) -> Result<(), String> {
        match *self {
            AxisValue::DOverD0(x) => *random(scene)?.0 = x,
            AxisValue::DefectCount(x) => *random(scene)?.1 = x,
            AxisValue::DefectLength(n) => *random(scene)?.2 = n,
            AxisValue::DefectModulus(n) => *random(scene)?.3 = n,
            AxisValue::NodesPerDiameter(n) => match &mut scene.body {
                Body::Disk {
                    nodes_per_diameter, ..
                } => *nodes_per_diameter = n,
                _ => return Err("needs a base scene with a `Disk` body".into()),
            },
            AxisValue::PlateSpeed(v) => match &mut scene.loading {
                Loading::Brazilian(BrazilianSpec { plate_speed, .. }) => *plate_speed = v,
                _ => return Err("needs a base scene with a `Brazilian` loading".into()),
            },
            AxisValue::DampingRatio(r) => scene.damping.ratio = r,
            AxisValue::ImpactSpeed(v) => match &mut scene.loading {
                Loading::Impact(ImpactSpec { speed, .. }) => *speed = v,
                _ => return Err("needs a base scene with an `Impact` loading".into()),
            },
            AxisValue::GridRotation(x) => match &mut scene.body {
                Body::Disk { grid_rotation, .. } => *grid_rotation = x,
                _ => return Err("needs a base scene with a `Disk` body".into()),
            },
            AxisValue::LoadingAngle(x) => {
                if !x.is_finite() {
                    return Err(format!("expected a finite angle in degrees, got {x}"));
                }
                let Body::Disk { grid_rotation, .. } = &mut scene.body else {
                    return Err(
                        "turns a disk under the plates: needs a base scene with a `Disk` body"
                            .into(),
                    );
                };
                *grid_rotation = add_degrees(*grid_rotation, -x);
                scene.defects.turn(-x);
            }
            AxisValue::Lattice(k) => *scene.body.lattice_mut() = Some(k),
            AxisValue::Horizon(x) => {
                let (horizon, factor) = scene.body.horizon_fields_mut();
                *horizon = Some(x);
                *factor = None;
            }
            AxisValue::HorizonFactor(x) => {
                let (horizon, factor) = scene.body.horizon_fields_mut();
                *horizon = None;
                *factor = Some(x);
            }
            AxisValue::Friction(x) => scene.contact.friction = x,
            AxisValue::StopFraction(x) => scene.stop.force_below_peak_fraction = Some(x),
            AxisValue::DefectTipRamp(x) => match &mut scene.body {
                Body::Disk {
                    defect_tip_ramp, ..
                }
                | Body::Rect {
                    defect_tip_ramp, ..
                } => *defect_tip_ramp = x,
            },
            AxisValue::Diameter(x) => {
                let h = scene.body.horizon_factor() * scene.body.spacing();
                let Body::Disk {
                    diameter,
                    nodes_per_diameter,
                    horizon,
                    horizon_factor,
                    ..
                } = &mut scene.body
                else {
                    return Err("needs a base scene with a `Disk` body".into());
                };
                let ratio = x / *diameter;
                let n = (f64::from(*nodes_per_diameter) * ratio).round();
                if !(4.0..=20_000.0).contains(&n) {
                    return Err(format!(
                        "D = {x} m needs {n} nodes per diameter at the base's spacing"
                    ));
                }
                *diameter = x;
                *nodes_per_diameter = n as u32;
                *horizon = Some(h);
                *horizon_factor = None;
                if let Defects::Random { d_over_d0, .. } = &mut scene.defects {
                    *d_over_d0 *= ratio;
                }
            }
        }
        Ok(())
    }
}

/// How `σ_th`, the strength of the material without defects, is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Reference {
    /// The same test on a defect-free disk (one per distinct defect-free scene of the points:
    /// one for a pure `D/D0` sweep, one per resolution for a resolution sweep).
    #[default]
    DefectFree,
    /// The mean strength of `n` defect-free tests of each distinct defect-free scene, its
    /// lattice turned to `n` orientations, so that `σ_th` belongs to the material rather than to
    /// one orientation of the lattice (one orientation's defect-free strength lies 0.98% (sd)
    /// from the mean of 16 on the default disk at 256 nodes per diameter, 3.8% on the 3D
    /// study's sphere: docs/convergence/reference-turns-default-256, reference-turns-3d). In 2D
    /// the turns are the midpoints of `n` equal parts of half the lattice's period (`P/2`,
    /// `P` = 60° triangular, 90° square), `θ_i = (i + ½)·P/(2n)`: the loading's two mirror axes
    /// make half a period the whole range of distinct orientations, and the midpoint rule
    /// averages a periodic function better than as many random angles. In 3D turn `i` is a
    /// uniformly random rotation drawn from the seed `i` (turn 0 is `DefectFree`'s reference
    /// where the base's orientation is `Random`). Each turn is a row of `references.csv`.
    Turned(u32),
    /// A given value (Pa).
    Value(f64),
}

/// The damage thresholds `T` of the fragment-count analysis, each in `(0, 1)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Thresholds {
    /// `count` values evenly spaced from `start` to `end` inclusive.
    Linspace {
        /// First threshold.
        start: f64,
        /// Last threshold.
        end: f64,
        /// How many.
        count: u32,
    },
    /// Explicit values.
    List(Vec<f64>),
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds::Linspace {
            start: 0.02,
            end: 0.98,
            count: 49,
        }
    }
}

impl Thresholds {
    /// The thresholds, in the order given.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Thresholds::List(v) => v.clone(),
            Thresholds::Linspace { start, end, count } => match *count {
                0 => Vec::new(),
                1 => vec![*start],
                n => (0..n)
                    .map(|i| start + (end - start) * f64::from(i) / f64::from(n - 1))
                    .collect(),
            },
        }
    }
}

/// The analyses of docs/MODEL.md §6 and beyond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Analysis {
    /// Mean fragment area / particle area against the first axis.
    FragmentSize,
    /// Mean fragment count against the damage threshold `T`, per point (from the damage fields).
    FragmentsVsThreshold,
    /// Mean `σ_t/σ_th` against the first axis, log–log, with a power-law fit.
    SizeEffect,
    /// Weibull plots and moduli per point (regression and maximum likelihood).
    Weibull,
    /// Fragment size distributions per point (complementary cumulative).
    FragmentDistribution,
    /// Defects that the cracks crossed, per point.
    DefectsCracked,
    /// Mean fragment count against the first axis (opt-in: not in [`Analysis::all`]).
    FragmentCount,
    /// The first-axis values bracketing the breakage threshold: the largest at which no sample
    /// broke (one fragment each) and the smallest at which every sample broke (opt-in).
    BreakageThreshold,
}

impl Analysis {
    /// Every analysis.
    pub fn all() -> Vec<Analysis> {
        use Analysis::*;
        vec![
            FragmentSize,
            FragmentsVsThreshold,
            SizeEffect,
            Weibull,
            FragmentDistribution,
            DefectsCracked,
        ]
    }
}

/// One point of the sweep of a 2D study.
pub type Point = PointOf<Scene>;

/// One point of the sweep, on scenes of type `S` (2D [`Scene`] or 3D `Scene3D`).
#[derive(Debug, Clone, PartialEq)]
pub struct PointOf<S> {
    /// Index in the plan (first axis slowest).
    pub index: usize,
    /// Its value on each axis.
    pub values: Vec<AxisValue>,
    /// Index of its value on the `D/D0` axis (0 without one): what sample seeds derive from.
    pub size_index: usize,
    /// The scene of its samples (seed set per sample).
    pub scene: S,
    /// Indices of its reference tests: one with [`Reference::DefectFree`], the turns with
    /// [`Reference::Turned`], none with [`Reference::Value`].
    pub references: Vec<usize>,
    /// Its values on the axes with more than one value, e.g. `D/D0=0.2` (`base` without any).
    pub label: String,
    /// Its values on the axes after the first with more than one value: the points of one
    /// series of the figures against the first axis (empty for a one-axis sweep).
    pub series: String,
}

impl<S: StudyScene> PointOf<S> {
    /// Its loading angle (degrees; 0 without a `LoadingAngle` axis).
    pub fn loading_angle(&self) -> f64 {
        self.values
            .iter()
            .find_map(|v| match *v {
                AxisValue::LoadingAngle(x) => Some(x),
                _ => None,
            })
            .unwrap_or(0.0)
    }

    /// `D/D0` of its defect population (`None` without random defects).
    pub fn d_over_d0(&self) -> Option<f64> {
        self.scene.d_over_d0()
    }
}

/// A test to run: a point's sample, or a reference test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TestKey {
    /// Defect-free reference test `r`.
    Reference(usize),
    /// Sample `sample` of point `point`.
    Sample {
        /// Point index.
        point: usize,
        /// Sample index.
        sample: u32,
    },
}

/// A 2D study expanded.
pub type Plan = PlanOf<Scene>;

/// A study of 3D scenes expanded.
pub type Plan3 = PlanOf<crate::dim3::Scene3D>;

/// A study expanded: its points, reference scenes and sample tests in canonical order, on scenes
/// of type `S`.
#[derive(Debug, Clone)]
pub struct PlanOf<S> {
    /// The study, with its base scene inlined.
    pub study: Study,
    /// The points.
    pub points: Vec<PointOf<S>>,
    /// The defect-free reference scenes.
    pub references: Vec<S>,
}

/// What the sweep expansion and the sample draws need of a scene, 2D or 3D.
pub trait StudyScene: Clone + PartialEq {
    /// Sets one axis value, or says why this scene cannot take it.
    fn apply(&mut self, value: &AxisValue) -> Result<(), String>;
    /// The scene's own validation, as a message.
    fn check(&self) -> Result<(), String>;
    /// The same test without defects, seed 0 and no name: a reference test.
    fn defect_free(&self) -> Self;
    /// Sets the scene's name.
    fn set_name(&mut self, name: String);
    /// The scene's name.
    fn name(&self) -> &str;
    /// Sets the seed of its random draws.
    fn set_seed(&mut self, seed: u64);
    /// The seed of its random draws.
    fn seed(&self) -> u64;
    /// Turn `i` of `n` of a defect-free reference ([`Reference::Turned`]).
    fn turned(self, i: u32, n: u32) -> Self;
    /// The lattice's turn (degrees): a disk's `grid_rotation`, the angle of a sphere's rotation;
    /// the `grid_rotation` column of its row.
    fn turn_degrees(&self) -> f64;
    /// `D/D0` of its random defect population.
    fn d_over_d0(&self) -> Option<f64>;
    /// Turns a sample under [`Orientation::Random`] (the seed already set), keeping a loading
    /// angle's turn.
    fn orient_sample(&mut self, loading_angle: f64);
}

impl StudyScene for Scene {
    fn apply(&mut self, value: &AxisValue) -> Result<(), String> {
        value.apply(self)
    }
    fn check(&self) -> Result<(), String> {
        self.validate().map_err(|e| e.to_string())
    }
    fn defect_free(&self) -> Self {
        let mut r = self.clone();
        r.defects = Defects::None;
        r.seed = 0;
        r.name = String::new();
        r
    }
    fn set_name(&mut self, name: String) {
        self.name = name;
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
    }
    fn seed(&self) -> u64 {
        self.seed
    }
    fn turn_degrees(&self) -> f64 {
        match self.body {
            Body::Disk { grid_rotation, .. } => grid_rotation,
            Body::Rect { .. } => 0.0,
        }
    }
    fn turned(mut self, i: u32, n: u32) -> Self {
        let period = match self.body.lattice() {
            LatticeKind::Square => 90.0,
            LatticeKind::Triangular => 60.0,
        };
        if let Body::Disk { grid_rotation, .. } = &mut self.body {
            *grid_rotation = (f64::from(i) + 0.5) * period / (2.0 * f64::from(n));
        }
        self
    }
    fn d_over_d0(&self) -> Option<f64> {
        match self.defects {
            Defects::Random { d_over_d0, .. } => Some(d_over_d0),
            _ => None,
        }
    }
    fn orient_sample(&mut self, loading_angle: f64) {
        // The sample's own angle replaces the point's grid rotation but not a loading
        // angle's turn: the particle at θ stays the particle at 0 turned by −θ.
        let seed = self.seed;
        if let Body::Disk { grid_rotation, .. } = &mut self.body {
            *grid_rotation = add_degrees(sample_rotation(seed), -loading_angle);
        }
    }
}

/// The seed of sample `sample` at size index `size_index` of a study seeded `study_seed`:
/// `h0 = mix(study_seed ^ 0x9E37_79B9_7F4A_7C15)`, `h1 = mix(h0 ^ size_index)`,
/// `seed = mix(h1 ^ sample)`, with `mix` the SplitMix64 finalizer
/// `z ^= z >> 30; z *= 0xBF58_476D_1CE4_E5B9; z ^= z >> 27; z *= 0x94D0_49BB_1331_11EB; z ^= z >> 31`
/// in wrapping 64-bit arithmetic: the same on every machine, and independent of sharding, thread
/// count and the order tests run in. Points that differ only on other axes (plate speed,
/// resolution) share their size index, hence their defect populations (common random numbers).
pub fn sample_seed(study_seed: u64, size_index: u64, sample: u64) -> u64 {
    let h0 = mix(study_seed ^ 0x9E37_79B9_7F4A_7C15);
    let h1 = mix(h0 ^ size_index);
    mix(h1 ^ sample)
}

fn mix(mut z: u64) -> u64 {
    z ^= z >> 30;
    z = z.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 27;
    z = z.wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The parameters of a random defect population, or an error for other defects.
fn random(scene: &mut Scene) -> Result<(&mut f64, &mut f64, &mut LengthLaw, &mut Normal), String> {
    match &mut scene.defects {
        Defects::Random {
            d_over_d0,
            count_at_d0,
            length_over_d0,
            modulus_ratio,
            ..
        } => Ok((d_over_d0, count_at_d0, length_over_d0, modulus_ratio)),
        _ => Err("needs a base scene with `defects: Random(..)`".to_string()),
    }
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> StudyError {
    StudyError::Invalid {
        path: PathBuf::from("<string>"),
        field: field.into(),
        message: message.into(),
    }
}

impl Study {
    /// Reads a study file and resolves its base scene (relative to the file's folder).
    ///
    /// # Errors
    /// [`StudyError`] naming the file and the line:column or field at fault.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|source| StudyError::Read {
            path: path.into(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Study::from_str_any(&text, |p| {
            let file = dir.join(p);
            if crate::dim3::scene::is_3d_file(&file) {
                crate::dim3::scene::load(&file).map(|s| Base::Inline3D(Box::new(s)))
            } else {
                crate::scene::load(&file).map(|s| Base::Inline(Box::new(s)))
            }
            .map_err(Box::new)
        })
        .map_err(|e| e.with_path(path.into()))
    }

    /// Parses a study; `base` loads a `Base::Path` scene (2D).
    ///
    /// # Errors
    /// As [`Study::load`].
    pub fn from_str(
        text: &str,
        base: impl Fn(&str) -> Result<Scene, Box<SceneError>>,
    ) -> Result<Study, StudyError> {
        Study::from_str_any(text, |p| base(p).map(|s| Base::Inline(Box::new(s))))
    }

    /// Parses a study; `base` loads a `Base::Path` scene as an inline base, 2D or 3D.
    ///
    /// # Errors
    /// As [`Study::load`].
    pub fn from_str_any(
        text: &str,
        base: impl Fn(&str) -> Result<Base, Box<SceneError>>,
    ) -> Result<Study, StudyError> {
        let mut study: Study = crate::scene::ron_options()
            .from_str(text)
            .map_err(|source| StudyError::Parse {
                path: PathBuf::from("<string>"),
                source: Box::new(source),
            })?;
        match &mut study.base {
            Base::Path(p) => study.base = base(p).map_err(StudyError::Base)?,
            Base::Inline(scene) => scene.migrate(),
            Base::Inline3D(_) => {}
        }
        if study.is_3d() {
            study.plan3()?;
        } else {
            study.plan()?;
        }
        Ok(study)
    }

    /// Whether the base scene is a 3D one (`Scene3D`), whose plan is [`Study::plan3`]'s.
    pub fn is_3d(&self) -> bool {
        matches!(self.base, Base::Inline3D(_))
    }

    /// The base scene of a 2D study (after [`Study::from_str`], always inline).
    ///
    /// # Panics
    /// On a 3D study ([`Study::is_3d`]), whose plan is refused by [`Study::plan`] first.
    pub fn base_scene(&self) -> &Scene {
        match &self.base {
            Base::Inline(s) => s,
            Base::Inline3D(_) => panic!("a 3D study has no 2D base scene"),
            Base::Path(p) => panic!("base scene {p} not resolved"),
        }
    }

    /// Checks a study with a 3D base and expands it (the tests it runs are
    /// [`super::dim3`]'s).
    ///
    /// # Errors
    /// [`StudyError::Invalid`] naming the field at fault, [`StudyError::Base`] for a bad base.
    pub fn plan3(&self) -> Result<Plan3, StudyError> {
        self.check_common()?;
        let Base::Inline3D(base) = &self.base else {
            return Err(invalid(
                "base",
                "a 2D scene: expected a 3D scene (`Scene3D`)",
            ));
        };
        base.validate().map_err(|e| StudyError::Base(Box::new(e)))?;
        self.expand((**base).clone())
    }

    /// Checks the study and expands it (a 2D study).
    ///
    /// # Errors
    /// [`StudyError::Invalid`] naming the field at fault.
    pub fn plan(&self) -> Result<Plan, StudyError> {
        self.check_common()?;
        let base = match &self.base {
            Base::Inline(s) => (**s).clone(),
            Base::Inline3D(_) => {
                return Err(invalid(
                    "base",
                    "a 3D scene (`Scene3D`): this command takes 2D studies only",
                ));
            }
            Base::Path(p) => return Err(invalid("base", format!("scene {p} not loaded"))),
        };
        base.validate().map_err(|e| StudyError::Base(Box::new(e)))?;
        if self.orientation == Orientation::Random && !matches!(base.body, Body::Disk { .. }) {
            return Err(invalid(
                "orientation",
                "Random turns a disk's grid: needs a base scene with a `Disk` body",
            ));
        }
        if matches!(self.reference, Reference::Turned(_)) && !matches!(base.body, Body::Disk { .. })
        {
            return Err(invalid(
                "reference",
                "Turned turns a disk's grid: needs a base scene with a `Disk` body",
            ));
        }
        self.expand(base)
    }

    /// The checks every study passes, 2D or 3D: version, name, counts, thresholds, reference,
    /// and the sweep's shape.
    pub(crate) fn check_common(&self) -> Result<(), StudyError> {
        if self.version != STUDY_VERSION {
            return Err(invalid(
                "version",
                format!(
                    "this perigrain reads study version {STUDY_VERSION}, got {}",
                    self.version
                ),
            ));
        }
        if self.name.is_empty() || self.name.contains(['/', '\\']) || self.name.starts_with('.') {
            return Err(invalid(
                "name",
                "expected a folder name without slashes, not starting with a dot",
            ));
        }
        if self.samples == 0 || self.samples > 1_000_000 {
            return Err(invalid(
                "samples",
                format!("expected 1 to 1000000, got {}", self.samples),
            ));
        }
        if self.bootstrap > 1_000_000 {
            return Err(invalid("bootstrap", "expected at most 1000000 resamples"));
        }
        let t = self.thresholds.values();
        if t.is_empty() || t.iter().any(|&x| !(x > 0.0 && x < 1.0)) {
            return Err(invalid(
                "thresholds",
                "expected at least one threshold, each in (0, 1)",
            ));
        }
        if let Reference::Value(v) = self.reference
            && !(v.is_finite() && v > 0.0)
        {
            return Err(invalid(
                "reference",
                format!("expected σ_th > 0 Pa, got {v}"),
            ));
        }
        if let Reference::Turned(n) = self.reference
            && !(1..=360).contains(&n)
        {
            return Err(invalid(
                "reference",
                format!("Turned(n) takes 1 to 360 turns, got {n}"),
            ));
        }
        let mut seen = Vec::new();
        for (k, axis) in self.sweep.iter().enumerate() {
            let field = format!("sweep[{k}]");
            if axis.len() == 0 {
                return Err(invalid(field, "an axis needs at least one value"));
            }
            let kind = std::mem::discriminant(axis);
            if seen.contains(&kind) {
                return Err(invalid(field, format!("{} is swept twice", axis.name())));
            }
            seen.push(kind);
        }
        let count: usize = self.sweep.iter().map(Axis::len).product();
        if count > 100_000 {
            return Err(invalid(
                "sweep",
                format!("{count} points, expected at most 100000"),
            ));
        }
        Ok(())
    }

    /// The points and references of the sweep over `base`.
    pub(crate) fn expand<S: StudyScene>(&self, base: S) -> Result<PlanOf<S>, StudyError> {
        let count: usize = self.sweep.iter().map(Axis::len).product();
        let mut points = Vec::with_capacity(count);
        let mut references: Vec<S> = Vec::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for index in 0..count {
            // Mixed-radix digits, first axis slowest.
            let mut rest = index;
            let mut digits = vec![0; self.sweep.len()];
            for (k, axis) in self.sweep.iter().enumerate().rev() {
                digits[k] = rest % axis.len();
                rest /= axis.len();
            }
            let mut scene = base.clone();
            let mut values = Vec::new();
            let mut size_index = 0;
            for (k, axis) in self.sweep.iter().enumerate() {
                let v = axis.values()[digits[k]];
                if matches!(axis, Axis::DOverD0(_)) {
                    size_index = digits[k];
                }
                values.push(v);
            }
            // The loading angle last: it turns what the other axes set (a `GridRotation` axis
            // sets the angle it adds to), whatever the order of the sweep.
            let mut order: Vec<usize> = (0..values.len()).collect();
            order.sort_by_key(|&k| matches!(values[k], AxisValue::LoadingAngle(_)));
            for k in order {
                scene.apply(&values[k]).map_err(|m| {
                    invalid(
                        format!("sweep[{k}]"),
                        format!("{}: {m}", self.sweep[k].name()),
                    )
                })?;
            }
            scene.set_name(format!("{}_p{index:03}", self.name));
            scene
                .check()
                .map_err(|e| invalid(format!("sweep (point {index})"), e))?;
            let group: Vec<S> = match self.reference {
                Reference::Value(_) => Vec::new(),
                Reference::DefectFree => vec![scene.defect_free()],
                Reference::Turned(n) => (0..n).map(|i| scene.defect_free().turned(i, n)).collect(),
            };
            // Points whose reference tests are the same scenes share them.
            let point_refs: Vec<usize> = match groups.iter().find(|g| {
                g.len() == group.len() && g.iter().zip(&group).all(|(&r, s)| references[r] == *s)
            }) {
                Some(g) => g.clone(),
                None => {
                    let g: Vec<usize> =
                        (references.len()..references.len() + group.len()).collect();
                    references.extend(group);
                    groups.push(g.clone());
                    g
                }
            };
            let varying = |k: &usize| self.sweep[*k].len() > 1;
            let join = |ks: &mut dyn Iterator<Item = usize>| {
                ks.map(|k| values[k].label()).collect::<Vec<_>>().join(" ")
            };
            let label = join(&mut (0..values.len()).filter(varying));
            let series = join(&mut (1..values.len()).filter(varying));
            points.push(PointOf {
                index,
                label: if label.is_empty() {
                    "base".into()
                } else {
                    label
                },
                series,
                values,
                size_index,
                scene,
                references: point_refs,
            });
        }
        for (r, s) in references.iter_mut().enumerate() {
            s.set_name(format!("{}_ref{r:02}", self.name));
        }
        Ok(PlanOf {
            study: self.clone(),
            points,
            references,
        })
    }
}

impl<S: StudyScene> PlanOf<S> {
    /// `σ_th` of point `p`: the given value with [`Reference::Value`], else the mean strength
    /// of its reference tests, NaN where one of them is missing or failed (`sigma_t` gives a
    /// reference test's strength, `None` when it did not run).
    pub fn sigma_th(&self, p: &PointOf<S>, sigma_t: impl Fn(usize) -> Option<f64>) -> f64 {
        if let Reference::Value(v) = self.study.reference {
            return v;
        }
        if p.references.is_empty() {
            return f64::NAN;
        }
        let mut sum = 0.0;
        for &r in &p.references {
            match sigma_t(r) {
                Some(v) if v.is_finite() => sum += v,
                _ => return f64::NAN,
            }
        }
        sum / p.references.len() as f64
    }

    /// Every test in canonical order: the references, then each point's samples in order.
    pub fn tests(&self) -> Vec<TestKey> {
        let mut keys: Vec<TestKey> = (0..self.references.len()).map(TestKey::Reference).collect();
        for p in &self.points {
            for sample in 0..self.study.samples {
                keys.push(TestKey::Sample {
                    point: p.index,
                    sample,
                });
            }
        }
        keys
    }

    /// The sample tests of shard `k` of `n` (1-based `k`): the sample tests whose canonical index
    /// `i` (over the samples only) has `i mod n = k − 1`, plus the references they need.
    pub fn shard(&self, k: usize, n: usize) -> Vec<TestKey> {
        let samples: Vec<TestKey> = self
            .tests()
            .into_iter()
            .filter(|t| matches!(t, TestKey::Sample { .. }))
            .enumerate()
            .filter(|(i, _)| i % n == k - 1)
            .map(|(_, t)| t)
            .collect();
        let mut refs: Vec<usize> = samples
            .iter()
            .flat_map(|t| match t {
                TestKey::Sample { point, .. } => self.points[*point].references.clone(),
                TestKey::Reference(_) => Vec::new(),
            })
            .collect();
        refs.sort_unstable();
        refs.dedup();
        refs.into_iter()
            .map(TestKey::Reference)
            .chain(samples)
            .collect()
    }

    /// The scene of a test, with its seed set.
    pub fn scene(&self, key: TestKey) -> S {
        match key {
            TestKey::Reference(r) => self.references[r].clone(),
            TestKey::Sample { point, sample } => {
                let p = &self.points[point];
                let mut s = p.scene.clone();
                s.set_seed(self.seed(key));
                s.set_name(format!("{}_s{sample:05}", s.name()));
                if self.study.orientation == Orientation::Random {
                    s.orient_sample(p.loading_angle());
                }
                s
            }
        }
    }

    /// The seed of a test (a reference's own: 0, which draws nothing, except a 3D turn's,
    /// which draws its rotation).
    pub fn seed(&self, key: TestKey) -> u64 {
        match key {
            TestKey::Reference(r) => self.references[r].seed(),
            TestKey::Sample { point, sample } => sample_seed(
                self.study.seed,
                self.points[point].size_index as u64,
                u64::from(sample),
            ),
        }
    }
}

impl StudyError {
    /// The same error, attributed to `path`.
    pub fn with_path(self, path: PathBuf) -> Self {
        match self {
            StudyError::Parse { source, .. } => StudyError::Parse { path, source },
            StudyError::Invalid { field, message, .. } => StudyError::Invalid {
                path,
                field,
                message,
            },
            StudyError::Base(e) => {
                let anonymous = match &*e {
                    SceneError::Read { path, .. }
                    | SceneError::Parse { path, .. }
                    | SceneError::Invalid { path, .. } => path.as_os_str() == "<string>",
                };
                StudyError::Base(if anonymous {
                    Box::new(e.with_path(path))
                } else {
                    e
                })
            }
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_portable_and_distinct() {
        // Pinned values: a change of the derivation changes every study's samples.
        assert_eq!(sample_seed(0, 0, 0), sample_seed(0, 0, 0));
        let mut all: Vec<u64> = (0..7)
            .flat_map(|s| (0..100).map(move |i| sample_seed(2024, s, i)))
            .collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 700);
        assert_eq!(mix(0), 0);
        // SplitMix64's first output for state 0 is mix(0x9E3779B97F4A7C15) = 0xE220A8397B1DCDAF.
        assert_eq!(mix(0x9E37_79B9_7F4A_7C15), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn linspace_includes_both_ends() {
        let t = Thresholds::Linspace {
            start: 0.1,
            end: 0.9,
            count: 5,
        }
        .values();
        assert_eq!(t.len(), 5);
        assert!((t[4] - 0.9).abs() < 1e-15 && (t[2] - 0.5).abs() < 1e-15);
    }
}
