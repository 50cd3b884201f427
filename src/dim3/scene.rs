//! The 3D scene format, `Scene3D(…)`: a sphere on a cubic lattice with penny-shaped defects,
//! crushed between two plates or dropped on a wall. Read like the 2D `Scene(…)` (every struct
//! refuses unknown fields; units SI, forces in N), told apart by its name, which ron checks: a
//! 2D scene read as a 3D one fails on the name, and the command line then reads it as 2D.

use std::path::Path;

use glam::{DQuat, DVec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::body::SphereSpec;
use super::lattice::CubicLattice;
use super::material::Material;
use super::penny::{Penny, sample_pennies};
use crate::discretize::{LengthLaw, Normal};
use crate::scene::{ForcePrecision, SceneError, bad, positive};

/// The 3D scene format's version: 2 since 2026-12-25 (the plates meet the sphere's surface by
/// default, [`Surface3::Sphere`]); version 1 is still read, with [`Surface3::Lattice`] its
/// default.
pub const SCENE3D_VERSION: u32 = 2;

/// The horizon of a sphere that gives none, in spacings: the reference study's 3.015, at which
/// the body-centred cubic family has 58 members (docs/DIM3.md).
pub const DEFAULT_HORIZON_FACTOR_3D: f64 = 3.015;

/// One 3D test: a sphere, its material and pennies, how it is loaded and when it ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Scene3D")]
pub struct Scene3D {
    /// Format version: [`SCENE3D_VERSION`].
    pub version: u32,
    /// Name of the output folder (`out/<name>`).
    #[serde(default = "default_name")]
    pub name: String,
    /// Seed of every random draw (pennies, lattice orientation).
    #[serde(default)]
    pub seed: u64,
    /// The particle.
    pub body: Body3,
    /// Its material.
    pub material: Material3,
    /// Its penny-shaped defects.
    #[serde(default)]
    pub defects: Defects3,
    /// How it is loaded.
    pub loading: Loading3,
    /// Contact between the nodes and the plates or the wall.
    #[serde(default)]
    pub contact: Contact3Spec,
    /// Global viscous damping.
    #[serde(default)]
    pub damping: Damping3,
    /// Time step.
    #[serde(default)]
    pub time_step: TimeStep3,
    /// When the test ends.
    #[serde(default)]
    pub stop: Stop3,
    /// What is recorded.
    #[serde(default)]
    pub output: Output3,
    /// Arithmetic of the bond force loop (default `F32`, the padded grid of
    /// [`super::forces_f32`]; `F64` for reference runs). Bond failure is decided in `f64` either
    /// way.
    #[serde(default)]
    pub precision: ForcePrecision,
}

fn default_name() -> String {
    "scene3d".into()
}

/// The 3D particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Body3 {
    /// A sphere centred on the origin: the sites of a cubic lattice of spacing
    /// `dx = diameter/nodes_per_diameter` (one node per `dx³`) within its radius of one of them.
    Sphere {
        /// Diameter `D` (m).
        diameter: f64,
        /// `D/dx`.
        nodes_per_diameter: u32,
        /// Horizon in spacings (default [`DEFAULT_HORIZON_FACTOR_3D`]).
        #[serde(default = "default_horizon_factor")]
        horizon_factor: f64,
        /// The lattice (default `BodyCentred`: the most isotropic of the three at this horizon,
        /// docs/LATTICE.md § A lattice for 3D).
        #[serde(default = "default_lattice")]
        lattice: CubicLattice,
        /// The lattice's orientation to the plates (default `Random`).
        #[serde(default)]
        orientation: Orientation3,
    },
}

fn default_horizon_factor() -> f64 {
    DEFAULT_HORIZON_FACTOR_3D
}

fn default_lattice() -> CubicLattice {
    CubicLattice::BodyCentred
}

/// How the lattice is turned relative to the plates (which press along z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Orientation3 {
    /// A rotation uniform over all orientations, drawn from the scene's seed: a particle has no
    /// preferred direction, so neither should its lattice.
    #[default]
    Random,
    /// The lattice's cube axes along x, y, z.
    Axes,
    /// Turned by these angles about x, then y, then z (degrees, the `XYZ` Euler order).
    Euler(f64, f64, f64),
}

/// The bulk material: bond-based PMB, so Poisson's ratio is 1/4 in 3D.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material3 {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Density `ρ` (kg/m³).
    pub density: f64,
    /// Fracture energy `G` (J/m²), from which the critical stretch `s0 = sqrt(5G/(9Kh))`.
    pub fracture_energy: f64,
}

/// The penny-shaped defects of the sphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Defects3 {
    /// A defect-free sphere.
    #[default]
    None,
    /// The 2D reference population carried to 3D: a Poisson count of mean
    /// `count_at_d0·(D/D0)³` in the circumscribing cube, centres uniform in it, normals uniform
    /// on the sphere, diameters from `length_over_d0` (in units of `D0`, times `D/(D/D0)`: a 2D
    /// defect of length `ℓ` is a penny of diameter `ℓ`), moduli `E_d/E` normal, never above 1.
    Random {
        /// `D/D0`.
        d_over_d0: f64,
        /// Mean count in the circumscribing cube at `D = D0`.
        count_at_d0: f64,
        /// The law of the penny diameters in units of `D0`.
        length_over_d0: LengthLaw,
        /// `E_d/E` (mean in `[0, 1]`).
        modulus_ratio: Normal,
    },
    /// Explicit pennies, in metres.
    List(Vec<PennySpec>),
}

/// One explicit penny.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PennySpec {
    /// Centre (m).
    pub centre: (f64, f64, f64),
    /// Normal (any nonzero length).
    pub normal: (f64, f64, f64),
    /// Radius (m).
    pub radius: f64,
    /// `E_d/E` of the bonds through it, in `[0, 1]`.
    pub modulus_ratio: f64,
}

/// How the sphere is loaded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Loading3 {
    /// Between two rigid plates normal to z that start touching the sphere and close at
    /// `plate_speed` (m/s), each moving half of it: the 3D Brazilian (point-load) test, whose
    /// strength is `σ = 2.8·F/(π·D²)` (Hiramatsu and Oka 1966).
    Plates {
        /// Closing speed of the plates (m/s).
        plate_speed: f64,
    },
    /// Thrown at `speed` (m/s) along −z onto a rigid wall it starts touching.
    Impact {
        /// Impact speed (m/s).
        speed: f64,
    },
}

/// Contact of the nodes with a plate or the wall: a normal penalty spring and the elastic–plastic
/// Coulomb law of the 2D engine along the plate's tangent plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact3Spec {
    /// Normal stiffness per node in units of `E·dx` (default 1), the tangential spring's the same.
    #[serde(default = "one")]
    pub stiffness: f64,
    /// Coulomb coefficient (default 0.5).
    #[serde(default = "half")]
    pub friction: f64,
    /// Tangential dashpot as a fraction of the critical damping of a node on its tangential
    /// spring (default 0.8).
    #[serde(default = "viscosity")]
    pub viscosity: f64,
    /// Where the plates meet the body (default [`Surface3::Sphere`] in a version-2 scene,
    /// [`Surface3::Lattice`] in a version-1 one: [`Scene3D::contact_surface`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<Surface3>,
}

impl Default for Contact3Spec {
    fn default() -> Self {
        Contact3Spec {
            stiffness: 1.0,
            friction: 0.5,
            viscosity: 0.8,
            surface: None,
        }
    }
}

/// Where the plates (or the wall) meet a 3D body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Surface3 {
    /// Every node within one spacing of the sphere's surface reaches out to the sphere of radius
    /// `D/2 + dx/2` (its contact radius `D/2 + dx/2 − r` at distance `r` from the centre), the
    /// others `dx/2`: the plates meet the same round outline however the lattice is turned, as
    /// a disk's do in 2D (`surface: Circle`).
    Sphere,
    /// Every node a ball of radius `dx/2`: the plates meet the lattice's own outline, whose poles
    /// are facets or single nodes depending on the lattice's turn.
    Lattice,
}

fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}
fn viscosity() -> f64 {
    0.8
}

/// Global viscous damping: `ratio` of critical at `ω0 = π·sqrt(E/ρ)/D`, as in 2D (default 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Damping3 {
    /// Fraction of critical damping.
    #[serde(default)]
    pub ratio: f64,
}

/// The time step: `safety` times the lattice's stability limit (default 0.5: the contact
/// springs stiffen the highest mode beyond the lattice's own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeStep3 {
    /// Fraction of the stable step, in `(0, 1]`.
    pub safety: f64,
}

impl Default for TimeStep3 {
    fn default() -> Self {
        TimeStep3 { safety: 0.5 }
    }
}

/// When the test ends: the first of these.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop3 {
    /// Plates: once bonds broke and the force, averaged over a record interval, has fallen
    /// below this fraction of its peak (default 0.3).
    #[serde(default = "stop_fraction")]
    pub force_below_peak_fraction: Option<f64>,
    /// Plates: closing (m); impact: time in units of the sphere's wave transit `D/c` (default
    /// none for plates, 20 transits for an impact).
    #[serde(default)]
    pub max_travel: Option<f64>,
    /// Step cap (default 200 000).
    #[serde(default = "max_steps")]
    pub max_steps: u64,
}

impl Default for Stop3 {
    fn default() -> Self {
        Stop3 {
            force_below_peak_fraction: stop_fraction(),
            max_travel: None,
            max_steps: max_steps(),
        }
    }
}

fn stop_fraction() -> Option<f64> {
    Some(0.3)
}
fn max_steps() -> u64 {
    200_000
}

/// What is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output3 {
    /// Steps per row of `force.csv`; the peak force is that of these rows (the mean force over
    /// each interval: with a few nodes on each plate, one step's force is noisy).
    #[serde(default = "record_every")]
    pub record_every: u64,
    /// Damage threshold `T` of the fragment flood fill, in `(0, 1)`.
    #[serde(default = "threshold")]
    pub damage_threshold: f64,
    /// Fragments of fewer nodes are not counted.
    #[serde(default = "min_fragment_nodes")]
    pub min_fragment_nodes: usize,
}

impl Default for Output3 {
    fn default() -> Self {
        Output3 {
            record_every: record_every(),
            damage_threshold: threshold(),
            min_fragment_nodes: min_fragment_nodes(),
        }
    }
}

fn record_every() -> u64 {
    10
}
fn threshold() -> f64 {
    0.3
}
fn min_fragment_nodes() -> usize {
    2
}

/// The largest sphere built (nodes per diameter): about 8.8 million nodes, and a memory check
/// ([`Scene3D::footprint`]) refuses what the machine cannot hold well below it.
const MAX_NODES_PER_DIAMETER_3D: u32 = 256;

/// Bytes per bond half while a body is built and run: neighbour (`u32`), family member (`u16`),
/// stiffness (`f64`), broken flag, and the `f64` ratio the pennies are applied through.
pub const BYTES_PER_BOND_HALF_3D: usize = 4 + 2 + 8 + 1 + 8;
/// Bytes per node: reference, displacement, velocity, force (`DVec3`), largest stretch, volume,
/// mass, row offset, the plates' tangential springs (two `DVec3`), and the outputs' damage,
/// fragment label and flood-fill queue.
pub const BYTES_PER_NODE_3D: usize = 4 * 24 + 3 * 8 + 4 + 2 * 24 + 8 + 8 + 8;

fn fraction(field: &str, v: f64, lo_open: bool) -> Result<(), SceneError> {
    let ok = v.is_finite() && v <= 1.0 && if lo_open { v > 0.0 } else { v >= 0.0 };
    if ok {
        Ok(())
    } else {
        let range = if lo_open { "(0, 1]" } else { "[0, 1]" };
        Err(bad(field, format!("expected a number in {range}, got {v}")))
    }
}

impl Scene3D {
    /// The sphere's diameter (m).
    pub fn diameter(&self) -> f64 {
        match self.body {
            Body3::Sphere { diameter, .. } => diameter,
        }
    }

    /// The spacing `dx` (m).
    pub fn spacing(&self) -> f64 {
        match self.body {
            Body3::Sphere {
                diameter,
                nodes_per_diameter,
                ..
            } => diameter / f64::from(nodes_per_diameter),
        }
    }

    /// Every value in range, with the field path of the first that is not.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SceneError> {
        if !(1..=SCENE3D_VERSION).contains(&self.version) {
            return Err(bad(
                "version",
                format!(
                    "expected 1 to {SCENE3D_VERSION} (version 1: the plates meet the lattice's outline by default), got {}",
                    self.version
                ),
            ));
        }
        if self.name.is_empty()
            || self.name.len() > 100
            || self.name.starts_with('.')
            || self.name.contains(['/', '\\'])
            || self.name.chars().any(char::is_control)
        {
            return Err(bad(
                "name",
                format!(
                    "expected a name usable as a folder name, got {:?}",
                    self.name
                ),
            ));
        }
        let Body3::Sphere {
            diameter,
            nodes_per_diameter,
            horizon_factor,
            orientation,
            ..
        } = self.body;
        positive("body.diameter", diameter)?;
        if !(4..=MAX_NODES_PER_DIAMETER_3D).contains(&nodes_per_diameter) {
            return Err(bad(
                "body.nodes_per_diameter",
                format!(
                    "expected 4 to {MAX_NODES_PER_DIAMETER_3D} (about 12 GB of bonds at the \
                     largest), got {nodes_per_diameter}"
                ),
            ));
        }
        if !(horizon_factor.is_finite() && (1.0..=6.0).contains(&horizon_factor)) {
            return Err(bad(
                "body.horizon_factor",
                format!("expected 1 to 6 spacings, got {horizon_factor}"),
            ));
        }
        if let Orientation3::Euler(x, y, z) = orientation
            && !(x.is_finite() && y.is_finite() && z.is_finite())
        {
            return Err(bad(
                "body.orientation",
                format!("expected finite angles in degrees, got ({x}, {y}, {z})"),
            ));
        }
        let (nodes, halves, bytes) = self.footprint();
        if let Some(avail) = crate::scene::available_memory()
            && bytes > 0.8 * avail
        {
            return Err(bad(
                "body.nodes_per_diameter",
                format!(
                    "this sphere needs about {:.1} GiB ({nodes:.3e} nodes, {:.3e} bonds), more \
                     than this machine can give ({:.1} GiB available)",
                    bytes / 2f64.powi(30),
                    halves / 2.0,
                    avail / 2f64.powi(30)
                ),
            ));
        }
        let m = &self.material;
        positive("material.youngs_modulus", m.youngs_modulus)?;
        positive("material.density", m.density)?;
        positive("material.fracture_energy", m.fracture_energy)?;
        match &self.defects {
            Defects3::None => {}
            Defects3::Random {
                d_over_d0,
                count_at_d0,
                length_over_d0,
                modulus_ratio,
            } => {
                positive("defects.d_over_d0", *d_over_d0)?;
                if !(count_at_d0.is_finite() && *count_at_d0 >= 0.0) {
                    return Err(bad(
                        "defects.count_at_d0",
                        format!("expected a finite number ≥ 0, got {count_at_d0}"),
                    ));
                }
                // A mean count whose draw would not fit in memory is refused before drawing.
                let mean = count_at_d0 * d_over_d0.powi(3);
                if mean > 1e7 {
                    return Err(bad(
                        "defects.count_at_d0",
                        format!("count_at_d0·(D/D0)³ = {mean:e} pennies: expected at most 1e7"),
                    ));
                }
                if length_over_d0.mean() <= 0.0 || !length_over_d0.mean().is_finite() {
                    return Err(bad(
                        "defects.length_over_d0",
                        format!("expected a positive mean, got {}", length_over_d0.mean()),
                    ));
                }
                fraction("defects.modulus_ratio.mean", modulus_ratio.mean, false)?;
                if !(modulus_ratio.std.is_finite() && modulus_ratio.std >= 0.0) {
                    return Err(bad(
                        "defects.modulus_ratio.std",
                        format!("expected a finite number ≥ 0, got {}", modulus_ratio.std),
                    ));
                }
            }
            Defects3::List(list) => {
                for (k, p) in list.iter().enumerate() {
                    let field = |f: &str| format!("defects[{k}].{f}");
                    let (c, n) = (DVec3::from(p.centre), DVec3::from(p.normal));
                    if !c.is_finite() {
                        return Err(bad(&field("centre"), "expected finite coordinates (m)"));
                    }
                    if !(n.is_finite() && n.length_squared() > 0.0) {
                        return Err(bad(&field("normal"), "expected a finite, nonzero vector"));
                    }
                    positive(&field("radius"), p.radius)?;
                    fraction(&field("modulus_ratio"), p.modulus_ratio, false)?;
                }
            }
        }
        match self.loading {
            Loading3::Plates { plate_speed } => positive("loading.plate_speed", plate_speed)?,
            Loading3::Impact { speed } => positive("loading.speed", speed)?,
        }
        let c = &self.contact;
        positive("contact.stiffness", c.stiffness)?;
        if c.stiffness > 10.0 {
            return Err(bad(
                "contact.stiffness",
                format!(
                    "expected at most 10 (units of E·dx: stiffer springs would govern the time \
                     step), got {}",
                    c.stiffness
                ),
            ));
        }
        if !(c.friction.is_finite() && c.friction >= 0.0) {
            return Err(bad(
                "contact.friction",
                format!("expected a finite number ≥ 0, got {}", c.friction),
            ));
        }
        fraction("contact.viscosity", c.viscosity, false)?;
        if !(self.damping.ratio.is_finite() && (0.0..=1.0).contains(&self.damping.ratio)) {
            return Err(bad(
                "damping.ratio",
                format!("expected a number in [0, 1], got {}", self.damping.ratio),
            ));
        }
        fraction("time_step.safety", self.time_step.safety, true)?;
        if let Some(f) = self.stop.force_below_peak_fraction
            && !(f.is_finite() && f > 0.0 && f < 1.0)
        {
            return Err(bad(
                "stop.force_below_peak_fraction",
                format!("expected a number in (0, 1), got {f}"),
            ));
        }
        if let Some(t) = self.stop.max_travel {
            positive("stop.max_travel", t)?;
        }
        if self.stop.max_steps == 0 || self.stop.max_steps > 100_000_000 {
            return Err(bad(
                "stop.max_steps",
                format!("expected 1 to 1e8, got {}", self.stop.max_steps),
            ));
        }
        if self.output.record_every == 0 {
            return Err(bad("output.record_every", "expected at least 1 step"));
        }
        let t = self.output.damage_threshold;
        if !(t.is_finite() && t > 0.0 && t < 1.0) {
            return Err(bad(
                "output.damage_threshold",
                format!("expected a number in (0, 1), got {t}"),
            ));
        }
        Ok(())
    }

    /// Nodes, bond halves and bytes the sphere will take, from its volume and its family
    /// (`π/6·n³` nodes, each with the whole family: an upper bound near the surface).
    pub fn footprint(&self) -> (f64, f64, f64) {
        let Body3::Sphere {
            nodes_per_diameter,
            horizon_factor,
            lattice,
            ..
        } = self.body;
        let n = f64::from(nodes_per_diameter);
        let nodes = std::f64::consts::FRAC_PI_6 * n * n * n;
        let family = super::lattice::cubic_family(
            lattice,
            horizon_factor,
            super::lattice::VolumeWeights::PartialVolume,
        )
        .len() as f64;
        let halves = nodes * family;
        let bytes = nodes * BYTES_PER_NODE_3D as f64 + halves * BYTES_PER_BOND_HALF_3D as f64;
        (nodes, halves, bytes)
    }

    /// Where the plates meet the body: `contact.surface`, or its version's default.
    pub fn contact_surface(&self) -> Surface3 {
        self.contact.surface.unwrap_or(if self.version >= 2 {
            Surface3::Sphere
        } else {
            Surface3::Lattice
        })
    }

    /// The lattice's orientation in the plates' frame.
    pub fn rotation(&self) -> DQuat {
        let Body3::Sphere { orientation, .. } = self.body;
        match orientation {
            Orientation3::Axes => DQuat::IDENTITY,
            Orientation3::Euler(x, y, z) => DQuat::from_euler(
                glam::EulerRot::XYZ,
                x.to_radians(),
                y.to_radians(),
                z.to_radians(),
            ),
            Orientation3::Random => {
                // A stream of its own, so the pennies drawn from the seed do not depend on
                // whether the lattice is turned. Shoemake's uniform unit quaternion.
                let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
                rng.set_stream(1);
                let (u1, u2, u3): (f64, f64, f64) = (
                    rng.random(),
                    rng.random_range(0.0..std::f64::consts::TAU),
                    rng.random_range(0.0..std::f64::consts::TAU),
                );
                let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                DQuat::from_xyzw(a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos()).normalize()
            }
        }
    }

    /// The sphere's discretization and material.
    pub fn sphere(&self) -> SphereSpec {
        let Body3::Sphere {
            diameter,
            nodes_per_diameter,
            horizon_factor,
            lattice,
            ..
        } = self.body;
        SphereSpec {
            diameter,
            nodes_per_diameter,
            horizon_factor,
            lattice,
            rotation: self.rotation(),
            material: Material {
                youngs_modulus: self.material.youngs_modulus,
                density: self.material.density,
                fracture_energy: self.material.fracture_energy,
            },
        }
    }

    /// The pennies, in the plates' frame.
    pub fn pennies(&self) -> Vec<Penny> {
        match &self.defects {
            Defects3::None => Vec::new(),
            Defects3::Random {
                d_over_d0,
                count_at_d0,
                length_over_d0,
                modulus_ratio,
            } => sample_pennies(
                *d_over_d0,
                *count_at_d0,
                length_over_d0,
                modulus_ratio,
                self.diameter(),
                self.seed,
            ),
            Defects3::List(list) => list
                .iter()
                .map(|p| Penny {
                    centre: DVec3::from(p.centre),
                    normal: DVec3::from(p.normal).normalize(),
                    radius: p.radius,
                    modulus_ratio: p.modulus_ratio,
                })
                .collect(),
        }
    }
}

/// Whether any part of `penny` lies within distance `r` of the origin: the point of its disk
/// nearest the origin is the origin's projection on its plane, pulled back to the rim.
pub fn penny_meets_ball(penny: &Penny, r: f64) -> bool {
    let n = penny.normal.normalize();
    let foot = penny.centre.dot(n) * n;
    let in_plane = foot - penny.centre;
    let nearest = if in_plane.length() <= penny.radius {
        foot
    } else {
        penny.centre + in_plane.normalize() * penny.radius
    };
    nearest.length() <= r
}

/// Reads a 3D scene from RON text.
///
/// # Errors
/// [`SceneError::Parse`] with line and column, [`SceneError::Invalid`] with the field.
pub fn from_str(text: &str) -> Result<Scene3D, SceneError> {
    let scene: Scene3D = crate::scene::ron_options()
        .from_str(text)
        .map_err(|source| SceneError::Parse {
            path: "<string>".into(),
            source,
        })?;
    scene.validate()?;
    Ok(scene)
}

/// Whether `text` is a 3D scene, `Scene3D(…)`, rather than a 2D one: its first word after
/// comments and blanks. A malformed file of either kind is reported by its own reader.
pub fn is_3d(text: &str) -> bool {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(line) = rest.strip_prefix("//") {
            rest = line.split_once('\n').map_or("", |(_, r)| r);
        } else if let Some(block) = rest.strip_prefix("/*") {
            rest = block.split_once("*/").map_or("", |(_, r)| r);
        } else if rest.starts_with("#!") {
            rest = rest.split_once('\n').map_or("", |(_, r)| r);
        } else {
            break;
        }
    }
    rest.strip_prefix("Scene3D")
        .is_some_and(|r| r.trim_start().starts_with('('))
}

/// Bytes read to tell a 3D scene from a 2D one: its first word follows at most the comments of
/// its head.
const SNIFF_BYTES: u64 = 64 << 10;

/// Whether the scene file at `path` is a 3D scene, from its first [`SNIFF_BYTES`] (so a device
/// or a huge file given by mistake is not read whole here). A file that cannot be read is left
/// to the 2D reader, which reports it.
pub fn is_3d_file(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(SNIFF_BYTES).read_to_end(&mut head))
        .is_ok_and(|_| {
            let valid = match std::str::from_utf8(&head) {
                Ok(t) => t,
                // A multi-byte character cut at the end of the head.
                Err(e) => std::str::from_utf8(&head[..e.valid_up_to()]).expect("valid prefix"),
            };
            crate::dim3::scene::is_3d(valid)
        })
}

/// Reads the 3D scene at `path`, with the 2D reader's size limit.
///
/// # Errors
/// [`SceneError::Read`] for a file that cannot be read or is too large or not text, and
/// [`from_str`]'s errors.
pub fn load(path: &Path) -> Result<Scene3D, SceneError> {
    use std::io::Read;
    let read_error = |source| crate::scene::SceneError::Read {
        path: path.into(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            f.take(crate::scene::MAX_SCENE_BYTES + 1)
                .read_to_end(&mut bytes)
        })
        .map_err(read_error)?;
    if bytes.len() as u64 > crate::scene::MAX_SCENE_BYTES {
        return Err(read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "larger than 16 MiB, expected a scene of a few kB",
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text ({e})"),
        ))
    })?;
    crate::dim3::scene::from_str(&text).map_err(|e| e.with_path(path.into()))
}
