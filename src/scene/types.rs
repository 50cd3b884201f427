//! The scene format. Every struct rejects unknown fields, so a typo is an error, not a silent
//! default. Units are SI (m, kg, s, Pa, N; 2D bodies have unit thickness, so forces are N per m
//! of thickness). Defaults are the ones written in each `default_*` function.

use serde::{Deserialize, Serialize};

/// The current scene format version. Version 2 made the triangular lattice the default of a
/// body that names none, version 3 the partial-area weights ([`EdgeWeights::PartialArea`]) of a
/// material that names none; an older scene keeps the discretization it was written for
/// ([`Scene::migrate`]), so it gives the results it gave.
pub const SCENE_VERSION: u32 = 3;

/// One test: a body, its material and defects, how it is loaded and when it ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Format version: [`SCENE_VERSION`], 2 (read with full-cell weights where the material
    /// names none) or 1 (read, besides, as a square-grid body where the body names no lattice).
    pub version: u32,
    /// Name used for the output folder (`out/<name>`).
    #[serde(default = "default_name")]
    pub name: String,
    /// Seed of every random draw (defect population). Same scene and seed, same bits.
    #[serde(default)]
    pub seed: u64,
    /// The particle.
    pub body: Body,
    /// Its material.
    pub material: MaterialSpec,
    /// Its defects (microcracks).
    #[serde(default)]
    pub defects: Defects,
    /// How it is loaded.
    pub loading: Loading,
    /// Penalty contact with friction between nodes and rigid plates.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Global viscous damping.
    #[serde(default)]
    pub damping: DampingSpec,
    /// Time step.
    #[serde(default)]
    pub time_step: TimeStepSpec,
    /// End-of-test condition.
    #[serde(default)]
    pub stop: StopSpec,
    /// What is recorded and written.
    #[serde(default)]
    pub output: OutputSpec,
    /// Arithmetic of the bond force loop (default `F32`; `F64` for reference runs).
    #[serde(default)]
    pub precision: ForcePrecision,
}

/// Arithmetic of the bond force loop. `F32` computes each stretch from the displacement
/// difference (no cancellation, relative error ≈1e-7) and sums in `f32`, at twice the SIMD width
/// of `F64`; bond failure is always decided in `f64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ForcePrecision {
    /// `f32` displacements and sums.
    #[default]
    F32,
    /// `f64` positions and sums.
    F64,
}

fn default_name() -> String {
    "scene".into()
}

pub use crate::components::LatticeKind;

/// The particle's shape and discretization.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Body {
    /// A disk centred on the origin, meshed by a lattice of spacing `dx = diameter /
    /// nodes_per_diameter` (one node per area `dx²`; the lattice points inside or on the circle).
    Disk {
        /// Diameter `D` (m).
        diameter: f64,
        /// `D / dx`; the reference study uses 256.
        nodes_per_diameter: u32,
        /// The lattice (default `Triangular`, elastically isotropic; `Square` is the reference
        /// study's grid). A version-1 scene without it is on the `Square` grid.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        lattice: Option<LatticeKind>,
        /// Horizon `h` in units of the spacing `dx` (default 3.015: 28 bonds per interior node
        /// on the square lattice, 30 on the triangular one).
        #[serde(default = "default_horizon_factor")]
        horizon_factor: f64,
        /// Horizon `h` in metres, instead of `horizon_factor`: fixes the material's length
        /// scale whatever the resolution, so refining the grid at a fixed horizon
        /// (m-convergence) is a `nodes_per_diameter` sweep. Default `None`: `horizon_factor·dx`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        horizon: Option<f64>,
        /// Angle (degrees, counter-clockwise) of the grid relative to the plates and the defects
        /// (default 0). The node set is the grid's disk rotated about the centre, so a rotation
        /// turns the loading direction relative to the grid and leaves the sample (disk, defects,
        /// plates) where it is: the grid-orientation check of the verification suite.
        #[serde(default)]
        grid_rotation: f64,
    },
    /// A rectangle centred on the origin, for the tension and wave tests of the verification
    /// suite. On the square lattice: one node per `spacing²` cell, `width/spacing` columns and
    /// `height/spacing` rows (both whole numbers), at integer multiples of the spacing (so exactly
    /// centred when both counts are odd). On the triangular lattice: rows `a·√3/2` apart, each of
    /// `width/a` nodes `a` apart (`a = 1.0746·spacing`, both counts rounded), alternate rows
    /// shifted by `a/2`.
    Rect {
        /// Extent along x (m).
        width: f64,
        /// Extent along y (m).
        height: f64,
        /// Spacing `dx` (m): one node per `dx²`.
        spacing: f64,
        /// The lattice (default as for a disk).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        lattice: Option<LatticeKind>,
        /// Horizon `h` in units of the spacing (default 3.015).
        #[serde(default = "default_horizon_factor")]
        horizon_factor: f64,
        /// Horizon in metres, instead of `horizon_factor` (default `None`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        horizon: Option<f64>,
    },
}

/// The horizon factor a body gets without one: 3.015 spacings.
pub const DEFAULT_HORIZON_FACTOR: f64 = 3.015;

fn default_horizon_factor() -> f64 {
    DEFAULT_HORIZON_FACTOR
}

impl Body {
    /// The grid spacing `dx` (m).
    pub fn spacing(&self) -> f64 {
        match self {
            Body::Disk {
                diameter,
                nodes_per_diameter,
                ..
            } => diameter / f64::from(*nodes_per_diameter),
            Body::Rect { spacing, .. } => *spacing,
        }
    }
    /// The horizon factor `h / dx`: the given factor, or the horizon in metres over the spacing.
    pub fn horizon_factor(&self) -> f64 {
        let (horizon, factor) = self.horizon_fields();
        horizon.map_or(factor, |h| h / self.spacing())
    }
    /// The horizon as given: `(horizon in metres, horizon_factor)`.
    pub fn horizon_fields(&self) -> (Option<f64>, f64) {
        match self {
            Body::Disk {
                horizon_factor,
                horizon,
                ..
            }
            | Body::Rect {
                horizon_factor,
                horizon,
                ..
            } => (*horizon, *horizon_factor),
        }
    }
    /// The horizon fields, to set them.
    pub fn horizon_fields_mut(&mut self) -> (&mut Option<f64>, &mut f64) {
        match self {
            Body::Disk {
                horizon_factor,
                horizon,
                ..
            }
            | Body::Rect {
                horizon_factor,
                horizon,
                ..
            } => (horizon, horizon_factor),
        }
    }
    /// The lattice (the default where the body names none).
    pub fn lattice(&self) -> LatticeKind {
        match self {
            Body::Disk { lattice, .. } | Body::Rect { lattice, .. } => lattice.unwrap_or_default(),
        }
    }
    /// The lattice field itself, to set it.
    pub fn lattice_mut(&mut self) -> &mut Option<LatticeKind> {
        match self {
            Body::Disk { lattice, .. } | Body::Rect { lattice, .. } => lattice,
        }
    }
    /// A characteristic size (m): the disk's diameter, the rectangle's longer side. It sets the
    /// damping's reference frequency, the wave transit time and the side of the square that a
    /// random defect population is drawn in.
    pub fn size(&self) -> f64 {
        match self {
            Body::Disk { diameter, .. } => *diameter,
            Body::Rect { width, height, .. } => width.max(*height),
        }
    }
    /// The grid's rotation relative to the loading (radians; 0 for a rectangle).
    pub fn grid_rotation(&self) -> f64 {
        match self {
            Body::Disk { grid_rotation, .. } => grid_rotation.to_radians(),
            Body::Rect { .. } => 0.0,
        }
    }
    /// Grid columns and rows of a rectangle (`None` for a disk): its extents over the column
    /// pitch and the row pitch of its lattice.
    pub fn rect_cells(&self) -> Option<(u32, u32)> {
        match self {
            Body::Rect {
                width,
                height,
                spacing,
                ..
            } => {
                let (cx, cy) = match self.lattice() {
                    LatticeKind::Square => (*spacing, *spacing),
                    LatticeKind::Triangular => {
                        let a = crate::components::TRIANGULAR_PITCH * spacing;
                        (a, 0.5 * 3.0f64.sqrt() * a)
                    }
                };
                Some(((width / cx).round() as u32, (height / cy).round() as u32))
            }
            Body::Disk { .. } => None,
        }
    }
}

/// The bulk material (PMB, so Poisson's ratio is 1/3 in 2D).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Density `ρ` (kg/m³).
    pub density: f64,
    /// Bond failure: from a fracture energy or a critical stretch.
    pub fracture: Fracture,
    /// How the micromodulus `c` is set from `E` (default `Analytic`).
    #[serde(default)]
    pub micromodulus: Micromodulus,
    /// Quadrature weights of the bonds near the horizon's edge. Absent: `PartialArea` in a
    /// version-3 scene, `Full` in the versions before it (the weights they were run with). Read
    /// it with [`MaterialSpec::edge_weights`].
    #[serde(default)]
    pub edge_weights: Option<EdgeWeights>,
}

impl MaterialSpec {
    /// The scene's quadrature weights, its default filled in ([`Scene::migrate`] fills it for
    /// the older versions).
    pub fn edge_weights(&self) -> EdgeWeights {
        self.edge_weights.unwrap_or(EdgeWeights::PartialArea)
    }
}

/// How the micromodulus `c` follows from Young's modulus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Micromodulus {
    /// The continuum value `c = 9E/(πh³)` (docs/MODEL.md §1), the engine's default. On a square grid
    /// with `h = 3.015·dx` the discrete family then has a Young's modulus 4.9% above `E` (a
    /// quadrature error of the family, see docs/VERIFICATION.md).
    #[default]
    Analytic,
    /// `c = 9E/(πh³) · E/E_family`, with `E_family` the Young's modulus (uniaxial stress along a
    /// grid axis) that the analytic `c` gives on the discrete family, computed from the stencil
    /// (and the edge weights): `C11 = (c/2)·Σ_j w_j|ξ_j|cos⁴θ_j·dx²`, `C12 = (c/2)·Σ_j
    /// w_j|ξ_j|cos²θ_j sin²θ_j·dx²`, `E_family = C11 − C12²/C11`. The bulk of a grid body then has
    /// the input `E` along the grid axes; the fracture energy of `Fracture::Energy` is still turned
    /// into `s0` by the continuum formula.
    Calibrated,
}

/// Weights of the bonds whose length is near the horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum EdgeWeights {
    /// Full weight for every node within the horizon, none for the others (the default before
    /// scene version 3; read from the older name `None` too).
    #[serde(alias = "None")]
    Full,
    /// The partial-volume weight of LAMMPS's `peri/pmb` (Parks et al. 2008): a bond of length `ℓ`
    /// with `|ℓ − h| ≤ dx/2` gets `(h + dx/2 − ℓ)/dx`. With it the engine solves the same discrete
    /// equations as LAMMPS on a one-layer slab (`tests/peers/`).
    Linear,
    /// Exact partial areas: each neighbour weighted by the fraction of its cell (its Voronoi
    /// cell: a square on the square lattice, a hexagon on the triangular one) that lies inside
    /// the horizon, so nodes just beyond the horizon take part with their sliver (Seleson 2014).
    /// The family then follows the continuum as the horizon grows instead of jumping at each
    /// shell of neighbours: its moduli and fracture energy come within ~1% of the continuum's at
    /// `h = 3.015·dx`, at the cost of the extra shell's bonds (36 against 30 a node on the
    /// triangular lattice).
    PartialArea,
}

/// How the critical stretch `s0` is set; `G = 9 E h s0² / (4π)` ties the two.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Fracture {
    /// Fracture energy `G` (J/m²); `s0` is derived.
    Energy(f64),
    /// Critical stretch `s0` (dimensionless); `G` is derived.
    CriticalStretch(f64),
}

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

/// How the particle is loaded: one variant per loading plugin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Loading {
    /// Diametral compression between two rigid horizontal plates closing at `plate_speed`, each
    /// moving at half of it (the disk's centre of mass stays at rest).
    Brazilian {
        /// Closing speed of the plates (m/s) while the particle fractures: from the first broken bond to
        /// the end of the test.
        plate_speed: f64,
        /// How the plate gets there (default [`Approach::Constant`]: at `plate_speed` throughout).
        #[serde(default)]
        approach: Approach,
    },
    /// Uniaxial tension between two grips (`loading::tension`): the nodes within `grip_length` of
    /// each end along x are held at their reference x plus a prescribed travel, the right grip
    /// moving at `+grip_speed`, the left one at `−grip_speed`; their y is free (frictionless grips,
    /// so the part between them is in uniaxial stress). The measured force is the bond force the
    /// right grip holds, the reaction the left one's.
    Tension {
        /// Speed of each grip (m/s).
        grip_speed: f64,
        /// Length of each grip along x (m), at least one spacing.
        grip_length: f64,
        /// Travel of each grip (m) at which both stop and hold; `None` (default): they never stop.
        #[serde(default)]
        hold_at: Option<f64>,
    },
    /// No loader: an initial velocity pulse `v_x = velocity·exp(−((x − centre)/width)²)` and free
    /// motion (`loading::pulse`), for wave-speed and energy checks.
    Pulse {
        /// Peak initial velocity along x (m/s).
        velocity: f64,
        /// Gaussian half-width `w` of the pulse (m).
        width: f64,
        /// x of the pulse's centre (m).
        centre: f64,
        /// Hold every node at its reference y (default false): a plane wave in uniaxial strain, as
        /// in a sheet much wider than the pulse, instead of a strip with free sides.
        #[serde(default)]
        plane_wave: bool,
    },
    /// A particle thrown at a fixed rigid wall (`loading::impact`). Every node starts with the
    /// velocity of one rigid motion: the centre of mass moves at `speed` towards the wall, at
    /// `angle` from the wall's normal, and the body spins at `spin`. The wall is a plate below the
    /// particle touching its lowest node row with zero overlap, so contact begins at once, with
    /// the scene's contact law (penalty, Coulomb friction, viscosity). The measured force is the
    /// wall's normal force. The test ends when the fragments have separated: once the wall has
    /// been touched and then, over a window of `settle_transits` wave transit times `D/c`, no node
    /// has touched it and fewer than 0.1% of the bonds have broken
    /// (`loading::impact::SETTLED_BREAK_FRACTION`); `stop.force_below_peak_fraction` does not
    /// apply. Or at the step cap.
    Impact {
        /// Impact speed of the centre of mass (m/s).
        speed: f64,
        /// Angle between the velocity and the wall's normal (degrees, in `[0, 90)`; default 0,
        /// a normal impact); the tangential part of the velocity is along +x.
        #[serde(default)]
        angle: f64,
        /// Spin (rad/s, counter-clockwise; default 0).
        #[serde(default)]
        spin: f64,
        /// Quiet window (in wave transit times `D/c`) without wall contact and with fracture
        /// stopped after which the fragments count as separated (default 5: a crack crosses
        /// the particle in about two transit times at the Rayleigh speed, so five leave the
        /// last cracks time to run and the rebound time to clear the wall).
        #[serde(default = "default_settle_transits")]
        settle_transits: f64,
    },
    /// Shear between two plates (`loading::shear`): the bottom plate is fixed; the top plate is
    /// held at a constant normal force by a servo and, once that force is first reached, moves
    /// sideways (+x) at `shear_speed`. The servo sets the top plate's normal speed towards the
    /// body to `servo_speed·(F_set − F)/F_set`, clamped to `±servo_speed`, from the normal force
    /// `F` of the last step: the force error relaxes with the time constant
    /// `F_set/(k·servo_speed)`, `k` the stiffness of the body and contacts between the plates.
    /// The measured force is the shear force on the top plate, its displacement the sideways
    /// travel.
    Shear {
        /// Normal (confining) force on the top plate (N per m of thickness).
        normal_force: f64,
        /// Sideways speed of the top plate (m/s).
        shear_speed: f64,
        /// The servo's largest normal speed (m/s, default 1: the Brazilian test's plate speed).
        #[serde(default = "default_servo_speed")]
        servo_speed: f64,
    },
}

/// An impact's default quiet time before the fragments count as separated (wave transit times).
fn default_settle_transits() -> f64 {
    5.0
}

/// The shear test's default servo speed (m/s).
fn default_servo_speed() -> f64 {
    1.0
}

impl Loading {
    /// The loading's name in outputs (`brazilian`, `tension`, `pulse`, `impact`, `shear`).
    pub fn kind(&self) -> &'static str {
        match self {
            Loading::Brazilian { .. } => "brazilian",
            Loading::Tension { .. } => "tension",
            Loading::Pulse { .. } => "pulse",
            Loading::Impact { .. } => "impact",
            Loading::Shear { .. } => "shear",
        }
    }
    /// The speed a study sweeps and a results row reports (m/s): the plate speed of a Brazilian
    /// test, the grip speed of a tension test, the impact speed, the shear speed.
    pub fn speed(&self) -> Option<f64> {
        match *self {
            Loading::Brazilian { plate_speed, .. } => Some(plate_speed),
            Loading::Tension { grip_speed, .. } => Some(grip_speed),
            Loading::Impact { speed, .. } => Some(speed),
            Loading::Shear { shear_speed, .. } => Some(shear_speed),
            Loading::Pulse { .. } => None,
        }
    }
    /// Whether the generic `stop.force_below_peak_fraction` check applies. An impact's force drops
    /// to zero at every rebound whether or not the particle broke, so it ends on separation
    /// instead; a shear test applies the fraction itself, to the shear force once shearing has
    /// started and bonds have broken since (its confinement may break a few at the contacts
    /// while the shear force is still nil).
    pub fn ends_on_force_drop(&self) -> bool {
        !matches!(self, Loading::Impact { .. } | Loading::Shear { .. })
    }
}

/// How a Brazilian test's top plate approaches the load at which bonds start to break.
///
/// The elastic part of the test holds no information but costs most of the steps at a
/// quasi-static speed. `Fast` crosses it quickly and slows down to `plate_speed` as soon as the
/// first bond breaks, with smooth (half-cosine) speed changes so the plate sends no shock into
/// the particle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Approach {
    /// `plate_speed` from the first step (the reference: what the verification cases use).
    #[default]
    Constant,
    /// Accelerate from rest to `speed` over `ramp` transit times, hold it until the first bond
    /// breaks (or the force reaches `slow_at_load` of the defect-free estimate), then slow down
    /// to `plate_speed` over `ramp` transit times.
    Fast {
        /// Approach speed (m/s), at least `plate_speed`.
        speed: f64,
        /// Duration of each speed change, in transit times `D/c` of the plane-stress wave
        /// (default 5: between two and three periods of the disk's lowest mode,
        /// `2D/c_bar`).
        #[serde(default = "default_ramp_transits")]
        ramp: f64,
        /// Slow down also once the plate force reaches this fraction of the estimated splitting
        /// load of the defect-free disk, `0.72·E·s0·D` (default 0.5): a disk without defects
        /// breaks its first bond only at its peak.
        #[serde(default = "default_slow_at_load")]
        slow_at_load: f64,
        /// Slow down at the first broken bond (default true). `false` keeps the approach speed
        /// until the force reaches `slow_at_load`, whatever breaks before (README § Fewer steps
        /// measures what that costs).
        #[serde(default = "default_on_first_break")]
        on_first_break: bool,
        /// Closing speed (m/s) from the first broken bond until the breaking turns intense
        /// (`intense`), then `plate_speed`; default `None`: `plate_speed` from the first broken
        /// bond. Defective disks break bonds at their defects long before the peak, in a slow
        /// stable growth that does not need the final speed (README § Fewer steps).
        #[serde(default)]
        between: Option<f64>,
        /// With `between`: the bonds broken within one transit time `D/c`, as a fraction of
        /// those a crack across the diameter cuts, that slow the plates down to `plate_speed`
        /// for good (default 0.015: at 2 m/s the sparse breaking at defects stays under about
        /// 1% per transit, the growth that leads to the peak runs at 1.5–5%, a running crack
        /// at over 30%; README § Fewer steps measures 0.04 and 0.025 too).
        #[serde(default = "default_intense")]
        intense: f64,
        /// With `between`: the fraction of the defect-free splitting load estimate at which the
        /// plates slow down to `plate_speed` for good even without intense breaking (default
        /// 0.75: the defect-free disk's peak is at 0.89 of the estimate at 256 nodes per
        /// diameter and 0.98 at 128).
        #[serde(default = "default_final_at_load")]
        final_at_load: f64,
    },
}

fn default_ramp_transits() -> f64 {
    5.0
}

impl Approach {
    /// `Fast` at `speed` with `ramp` transit times and every other field at its default: two
    /// stages, slowing down to the plate speed at the first broken bond or half the splitting
    /// estimate.
    pub fn fast(speed: f64, ramp: f64) -> Approach {
        Approach::Fast {
            speed,
            ramp,
            slow_at_load: default_slow_at_load(),
            on_first_break: default_on_first_break(),
            between: None,
            intense: default_intense(),
            final_at_load: default_final_at_load(),
        }
    }
}

fn default_final_at_load() -> f64 {
    0.75
}

fn default_intense() -> f64 {
    0.015
}

fn default_slow_at_load() -> f64 {
    0.5
}

fn default_on_first_break() -> bool {
    true
}

/// Penalty contact with regularized Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal penalty stiffness as a foundation modulus `K` in units of `E/D` (`D` the body's
    /// size): each node in contact is a spring of stiffness `K·dx`, so a given value gives the same
    /// contact arc at every resolution. The default 0.5 makes the plates act like the cushions or
    /// curved jaws of a real Brazilian test: the load spreads over an arc of about ±10° at failure,
    /// and the disk splits from its centre instead of being crushed at a point contact (stiff
    /// contacts, ≳ 4, crush the contact zone at a fifth of the splitting load; README).
    #[serde(default = "default_contact_stiffness")]
    pub stiffness: f64,
    /// Coulomb friction coefficient `μ` (default 0.5) of the regularized (elastic–plastic,
    /// Cundall–Strack) law: every node in contact carries a tangential spring `k_t` stretched by
    /// its slip along the plate, with a dashpot in parallel; the node sticks while
    /// `|−k_t·ξ − η_t·v_t| ≤ μ·f_n` and slides at `μ·f_n` beyond, its spring set back to
    /// `k_t·|ξ| = μ·f_n`. The spring is reset when the node leaves the plate.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Viscosity `η_t` of the tangential dashpot as a fraction of the critical damping
    /// `2·sqrt(k_t·m)` of a node on its tangential spring (default 0.8): it damps the spring's
    /// vibration, not the sliding, which Coulomb's cap governs at any speed.
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    /// The tangential spring per node `k_t` as a fraction of the normal one `k_c` (default 0.8,
    /// Mindlin's ratio `2(1−ν)/(2−ν)` of tangential to normal contact stiffness at the PMB
    /// Poisson's ratio `ν = 1/3`). At most 1: the stable step bounds each contact's stiffness by
    /// `k_c`. It sets how far a sticking node moves before it slides, `μ·f_n/k_t`: `μ/0.8` of
    /// its overlap `f_n/k_c`, a fraction of a spacing.
    #[serde(default = "default_tangential_stiffness")]
    pub tangential_stiffness: f64,
    /// Where a disk's surface is for the contact (default [`ContactSurface::Circle`]).
    #[serde(default)]
    pub surface: ContactSurface,
}

/// Where the plates meet a body.
///
/// A square grid cut by a circle has flat facets: at 0° each pole is a single node standing one
/// spacing proud of a flat row of `≈ 2·sqrt(n)` nodes (23 at 128 nodes per diameter), at other
/// orientations a staircase. With `Grid` the plates touch that outline, so the contact arc, and
/// with it the strength of a Brazilian disk, depends on how the grid is turned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ContactSurface {
    /// Every node is a disk of radius `dx/2`: the plates touch the grid's outline.
    Grid,
    /// The plates touch the particle's circle of radius `D/2 + dx/2`: a node of a disk at a
    /// distance `r` from its centre within one spacing of the edge (`r > D/2 − dx`: one node per
    /// spacing along the edge) has the contact radius `D/2 + dx/2 − r`, deeper nodes `dx/2`
    /// (they touch once the edge layer is pushed in). Other bodies keep `Grid`.
    #[default]
    Circle,
}

fn default_contact_stiffness() -> f64 {
    0.5
}
fn default_friction() -> f64 {
    0.5
}
fn default_viscosity() -> f64 {
    0.8
}
fn default_tangential_stiffness() -> f64 {
    0.8
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self {
            stiffness: default_contact_stiffness(),
            friction: default_friction(),
            viscosity: default_viscosity(),
            tangential_stiffness: default_tangential_stiffness(),
            surface: ContactSurface::default(),
        }
    }
}

/// Global viscous damping `f = −γ·m·v` with `γ = 2·ratio·ω0` and `ω0 = π·c/D`, the fundamental
/// angular frequency of a free bar of the particle's size (`c = sqrt(E/ρ)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Fraction of critical damping for `ω0` (default 0.02; 0 turns damping off). Light on
    /// purpose: mass-proportional damping resists every motion, crack opening included, and on a
    /// body that translates (a loading with one plate fixed) it pushes back with about
    /// `γ·M·v/2`, a quarter of the Brazilian peak force at ratio 0.5 (README).
    #[serde(default = "default_damping_ratio")]
    pub ratio: f64,
}

fn default_damping_ratio() -> f64 {
    0.02
}

impl Default for DampingSpec {
    fn default() -> Self {
        Self {
            ratio: default_damping_ratio(),
        }
    }
}

/// The time step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TimeStepSpec {
    /// `dt = safety × dt_crit`, with `dt_crit` the stability limit of the bonds and contact springs.
    Auto {
        /// Safety factor in `(0, 1]` (default 0.7; README § The model).
        safety: f64,
    },
    /// A fixed `dt` (s); refused if above the stability limit.
    Fixed(f64),
}

impl Default for TimeStepSpec {
    fn default() -> Self {
        TimeStepSpec::Auto { safety: 0.7 }
    }
}

/// When the test ends (the first condition met).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// End once, after the peak and with at least one bond broken, the measured force (plate, grip
    /// or shear force) has fallen below this fraction of its peak (default 0.3). `None` disables
    /// it. An impact ignores it; a shear test applies it from the start of shearing (see
    /// [`Loading::ends_on_force_drop`]).
    #[serde(default = "default_force_drop")]
    pub force_below_peak_fraction: Option<f64>,
    /// End once the loading's displacement reaches this (m): the measured plate's travel (Brazilian),
    /// the grip travel (tension), the centre of mass's travel towards the wall (impact), the top
    /// plate's sideways travel (shear). `None` disables it (default).
    #[serde(default)]
    pub max_plate_travel: Option<f64>,
    /// Hard cap on the step count (default 200 000).
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

fn default_force_drop() -> Option<f64> {
    Some(0.3)
}
fn default_max_steps() -> u64 {
    200_000
}

impl Default for StopSpec {
    fn default() -> Self {
        Self {
            force_below_peak_fraction: default_force_drop(),
            max_plate_travel: None,
            max_steps: default_max_steps(),
        }
    }
}

/// What the run records and writes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Record the plate force every this many steps (default 10).
    #[serde(default = "default_record_every")]
    pub record_every: u64,
    /// Write a VTK snapshot every this many steps (default `None`: only the final state).
    #[serde(default)]
    pub snapshot_every: Option<u64>,
    /// Damage threshold `T` of the fragment flood fill (default 0.3).
    #[serde(default = "default_threshold")]
    pub damage_threshold: f64,
}

fn default_record_every() -> u64 {
    10
}
fn default_threshold() -> f64 {
    0.3
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            record_every: default_record_every(),
            snapshot_every: None,
            damage_threshold: default_threshold(),
        }
    }
}
