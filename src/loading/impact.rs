//! Impact on a rigid wall: a particle thrown at a fixed plate (`Loading::Impact`).
//!
//! The wall is an ordinary [`Plate`] entity with an [`ImpactWall`] component, so the engine's
//! contact and friction system (`contact::apply_plate_contact`) is what stops the particle; this
//! plugin adds no force. Its systems:
//!
//! - [`StepSystems::Contact`]: [`account_energy`] integrates the contact and damping work
//!   (after the contact pass);
//! - [`StepSystems::Record`]: [`record_impact`] makes the wall's normal force the measured force
//!   and the centre of mass's travel towards the wall the displacement (`force.csv`), and samples
//!   the energy budget into `impact.csv`;
//! - [`StepSystems::EndOfTest`]: [`detect_separation`] ends the test once the fragments have
//!   separated: the wall was touched, and then for a window of `settle_transits` wave transit
//!   times no node touched it (so the centre of mass flies free at its rebound velocity) and
//!   fewer than [`SETTLED_BREAK_FRACTION`] of the bonds broke (fracture has stopped, but for the
//!   trickle of a debris cloud). Kinetic energy is not a steadiness test: without damping it keeps
//!   trading with the strain energy of the vibrating fragments, and with damping it decays in
//!   free flight, so the criterion is on contact and failure only.
//!
//! Energy budget (J per unit thickness): the initial kinetic energy `K0` is
//! `K + U + C + D_f + D_d + G_b`: kinetic, bond strain, contact spring, dissipated by friction
//! and by damping ([`EnergyLedger`]), and the work to failure of the broken bonds
//! ([`fracture_energy`]); `energy_balance_error` is the relative mismatch.

use bevy_ecs::prelude::*;

use serde::{Deserialize, Serialize};

use super::energy_ledger::{EnergyLedger, account_energy, fracture_energy};
use super::history::LoadingHistory;
use super::{
    DurationEstimate, Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive,
};
use crate::analysis::{kinetic_energy, strain_energy};
use crate::components::{Bonds, ContactLaw, ContactRadii, Material, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, EndReason, FailureStats, Recorder, Status};
use crate::saved_state::{components_part, state_part};
use crate::schedule::{LoadingEnd, LoadingRecord, SimBuilder, SimPlugin, StepSystems};
use crate::systems::contact::{apply_plate_contact, contact_energy};

/// A particle thrown at a fixed rigid wall. Every node starts with the velocity of one rigid
/// motion: the centre of mass moves at `speed` towards the wall, at `angle` from the wall's
/// normal, and the body spins at `spin`. The wall is a plate below the particle touching its
/// contact surface with zero overlap, so contact begins at once, with the scene's contact law
/// (penalty, Coulomb friction, viscosity). The measured force is the wall's normal force. The
/// test ends when the fragments have separated: once the wall has been touched and then, over a
/// window of `settle_transits` wave transit times `D/c`, no node has touched it and fewer than
/// 0.1% of the bonds have broken ([`SETTLED_BREAK_FRACTION`]); `stop.force_below_peak_fraction`
/// does not apply. Or at the step cap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactSpec {
    /// Impact speed of the centre of mass (m/s).
    pub speed: f64,
    /// Angle between the velocity and the wall's normal (degrees, in `[0, 90)`; default 0,
    /// a normal impact); the tangential part of the velocity is along +x.
    #[serde(default)]
    pub angle: f64,
    /// Spin (rad/s, counter-clockwise; default 0).
    #[serde(default)]
    pub spin: f64,
    /// Quiet window (in wave transit times `D/c`) without wall contact and with fracture
    /// stopped after which the fragments count as separated (default 5: a crack crosses
    /// the particle in about two transit times at the Rayleigh speed, so five leave the
    /// last cracks time to run and the rebound time to clear the wall).
    #[serde(default = "default_settle_transits")]
    pub settle_transits: f64,
}

/// An impact's default quiet time before the fragments count as separated (wave transit times).
fn default_settle_transits() -> f64 {
    5.0
}

impl LoadingSpec for ImpactSpec {
    fn kind(&self) -> &'static str {
        "impact"
    }

    fn speed(&self) -> Option<f64> {
        Some(self.speed)
    }

    /// An impact's force falls to zero at every rebound whether or not the particle broke, so
    /// it ends on separation instead.
    fn ends_on_force_drop(&self) -> bool {
        false
    }

    fn validate(&self, facts: &SceneFacts) -> Result<(), Invalid> {
        let (angle, spin) = (self.angle, self.spin);
        positive("loading.Impact.speed", self.speed)?;
        if !(angle.is_finite() && (0.0..90.0).contains(&angle)) {
            return Err(invalid(
                "loading.Impact.angle",
                format!("expected an angle from the wall's normal in [0, 90) degrees, got {angle}"),
            ));
        }
        if !spin.is_finite() {
            return Err(invalid(
                "loading.Impact.spin",
                format!("expected a finite spin, got {spin}"),
            ));
        }
        positive("loading.Impact.settle_transits", self.settle_transits)?;
        // Without a contact spring the particle would fly through the wall.
        positive("contact.stiffness", facts.contact_stiffness)
    }

    fn duration(&self, f: &Figures) -> Option<DurationEstimate> {
        rebound_duration(self, f)
    }

    fn warnings(&self, f: &Figures, _: Option<f64>) -> Vec<String> {
        let ratio = f.facts.damping_ratio;
        if ratio > 0.0 {
            return vec![format!(
                "damping is on (ratio {ratio}) in an impact: mass-proportional damping brakes the particle's flight and takes energy from the impact; use `damping: (ratio: 0.0)`"
            )];
        }
        Vec::new()
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        ImpactPlugin.build(sim);
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        let f = at.figures;
        spawn_impact(
            world,
            at.body,
            (self.speed, self.angle, self.spin),
            (self.settle_transits * f.transit_time / f.dt).ceil() as u64,
            at.bounds.0,
        );
    }

    fn input_energy(&self, world: &World) -> Option<Real> {
        let mut walls = world.try_query::<&ImpactWall>()?;
        walls.iter(world).next().map(|w| w.initial_kinetic)
    }

    fn results(&self, world: &World) -> Vec<(&'static str, Real)> {
        summary(world)
    }
}

/// `2·∫₀¹ dx/√(1 − x^(5/2))`: the time a body stays in a contact whose force grows as the
/// indentation to the power 3/2, in units of the largest indentation over the arrival speed
/// (Hertz).
const HERTZ_TIME: Real = 2.9432;

/// How long an impact runs if its particle rebounds intact, estimated from the scene: a lower
/// bound for one that breaks.
///
/// The wall's cushion presses the disk as a Brazilian plate does
/// ([`super::brazilian::closing`]): an arc of half-width `a` carries `F = K·a³/(0.75·D)` and is
/// flattened by `δ = a²/D`, so `F = C·δ^(3/2)` with `C = (4/3)·K·√D`, `K` the contact
/// stiffness. A disk of mass `m = ρ·πD²/4` arriving at the normal speed `v = speed·cos(angle)`
/// stays `T = 2.943·δ_max/v` in such a contact, `δ_max = (5·m·v²/(4·C))^(2/5)` (Hertz; the
/// disk's own compliance left out), and the force peaks at `C·δ_max^(3/2)` halfway. The run then
/// ends at the end of the first window without contact ([`detect_separation`]: windows of
/// `settle_transits` transit times, counted from the start).
///
/// On `tests/scenes/ok/impact_small.ron` (32 nodes per diameter, square lattice) the contact
/// lasts about 505, 415, 365 and 305 steps at 1, 2, 4 and 8 m/s (the force is recorded every 10
/// steps), against 468, 408, 354 and 308 here, and at 1 and 2 m/s the run takes the 696 and 580
/// steps estimated (`tests/step_estimate.rs`). A particle that breaks runs longer: its bonds
/// keep breaking after the contact (at 4 and 8 m/s one and four windows more), and a pulverized
/// one's debris keeps touching the wall (`scenes/impact.ron` at 40 m/s: 4 275 steps against 675
/// here). `None` for a rectangle (no arc) or values out of range.
pub fn rebound_duration(spec: &ImpactSpec, f: &Figures) -> Option<DurationEstimate> {
    if f.facts.rect.is_some() {
        return None;
    }
    let d = f.facts.size;
    let c = 4.0 / 3.0 * f.facts.contact_stiffness * f.facts.youngs_modulus / d * d.sqrt();
    let mass = f.facts.density * std::f64::consts::FRAC_PI_4 * d * d;
    let v = spec.speed * spec.angle.to_radians().cos();
    let depth = (5.0 * mass * v * v / (4.0 * c)).powf(0.4);
    let contact = HERTZ_TIME * depth / v;
    // The window as `spawn` counts it.
    let window = (spec.settle_transits * f.transit_time / f.dt).ceil();
    let steps = ((contact / f.dt / window).ceil() + 1.0) * window;
    if !(steps.is_finite() && steps > 0.0) {
        return None;
    }
    let steps = (steps as u64).min(f.facts.max_steps);
    Some(DurationEstimate {
        peak: Some((0.5 * contact, c * depth.powf(1.5))),
        end_time: steps as Real * f.dt,
        steps,
        at_least: true,
        model: "an intact particle's rebound: the cushion's contact time, then a quiet window; a particle that breaks runs longer",
    })
}

/// The loader of an impact: on the wall's entity, beside its [`Plate`] and [`PlateForce`].
#[derive(Component, Debug, Clone)]
pub struct ImpactWall {
    /// The body thrown at it.
    pub body: Entity,
    /// Steps without contact and without failure after which the fragments count as separated.
    pub settle_steps: u64,
    /// Kinetic energy at the start (J per unit thickness): the impact energy.
    pub initial_kinetic: Real,
    /// Centre of mass at the start (m).
    pub centre_start: Vector,
    /// Velocity of the centre of mass at the start (m/s).
    pub velocity_start: Vector,
    /// Bonds of the body, each counted once.
    pub bond_count: usize,
}

/// The impact's end-of-test state, beside its [`ImpactWall`]: what [`detect_separation`]
/// carries from step to step (checkpointed).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SeparationWindow {
    /// Whether a node has touched the wall yet.
    pub touched: bool,
    /// First step of the current quiet-check window.
    pub window_start: u64,
    /// Bonds broken before the window.
    pub broken_at_window_start: u64,
    /// Whether a node touched the wall during the window.
    pub contact_in_window: bool,
}

/// Bonds that may break within one window of a separated impact, as a fraction of the body's
/// bonds: a pulverized particle's debris cloud keeps stretching the last long bonds between
/// diverging nodes for a long time (about 0.1% of the bonds per five transit times at 40 m/s on
/// the shipped scene), without changing its fragments.
pub const SETTLED_BREAK_FRACTION: Real = 1e-3;

/// Columns of `impact.csv`.
pub const HISTORY_COLUMNS: &[&str] = &[
    "step",
    "time",
    "kinetic",
    "strain",
    "contact_spring",
    "friction_dissipated",
    "damping_dissipated",
    "fracture",
    "balance_error",
    "wall_force",
    "centre_vx",
    "centre_vy",
    "broken_bonds",
];

/// The impact's systems; inert without an [`ImpactWall`].
pub struct ImpactPlugin;

impl SimPlugin for ImpactPlugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.save_part(components_part::<SeparationWindow>(
            "impact separation window",
        ));
        sim.save_part(state_part::<EnergyLedger>("impact energy ledger"));
        sim.save_part(state_part::<LoadingHistory>("impact history"));
        sim.add_systems(
            account_energy
                .in_set(StepSystems::Contact)
                .after(apply_plate_contact)
                .run_if(resource_exists::<EnergyLedger>),
        );
        sim.add_systems(record_impact.in_set(LoadingRecord));
        sim.add_systems(detect_separation.in_set(LoadingEnd));
    }
}

/// The initial velocity of a node at `x`: the rigid motion of centre velocity `v` and spin
/// `spin` (rad/s, counter-clockwise) about `centre`.
pub fn rigid_velocity(x: Vector, centre: Vector, v: Vector, spin: Real) -> Vector {
    v + spin * (x - centre).perp()
}

/// Mass-weighted centre and velocity of the nodes.
pub fn centre_of_mass(nodes: &Nodes) -> (Vector, Vector) {
    let (mut m, mut x, mut v) = (0.0, Vector::ZERO, Vector::ZERO);
    for i in 0..nodes.len() {
        m += nodes.mass[i];
        x += nodes.mass[i] * nodes.pos[i];
        v += nodes.mass[i] * nodes.vel[i];
    }
    (x / m, v / m)
}

/// Sets the body's initial motion and spawns the wall below it, its surface at height `wall`:
/// the lowest point of the body's contact surface ([`SpawnAt::bounds`]), so contact begins with
/// zero overlap. (Until 2026-12-17 the wall stood half a spacing below the lowest node, which on
/// a disk meeting the plates with its circle, `contact.surface: Circle`, left the edge nodes of
/// the bottom chord overlapping the wall by up to a spacing: their springs pushed the particle
/// off with about 4 J/m, 40 times a 1 m/s impact's energy.) `angle` in degrees from the wall's
/// normal.
pub fn spawn_impact(
    world: &mut World,
    body: Entity,
    (speed, angle, spin): (Real, Real, Real),
    settle_steps: u64,
    wall: Real,
) {
    let bond_count = world.get::<Bonds>(body).map_or(0, Bonds::bond_count);
    let mut nodes = world.get_mut::<Nodes>(body).expect("the body has nodes");
    let (centre, _) = centre_of_mass(&nodes);
    let a = angle.to_radians();
    let v = speed * Vector::new(a.sin(), -a.cos());
    let Nodes { pos, vel, .. } = &mut *nodes;
    for (u, x) in vel.iter_mut().zip(pos.iter()) {
        *u = rigid_velocity(*x, centre, v, spin);
    }
    let initial_kinetic = kinetic_energy(&nodes);
    let ledger = EnergyLedger::new(body, &nodes.pos);
    world.spawn((
        Plate::new(Vector::new(0.0, wall), Vector::new(0.0, 1.0)),
        PlateForce::default(),
        ImpactWall {
            body,
            settle_steps,
            initial_kinetic,
            centre_start: centre,
            velocity_start: v,
            bond_count,
        },
        SeparationWindow::default(),
        Name::new("wall"),
    ));
    world.insert_resource(ledger);
    world.insert_resource(LoadingHistory::new("impact.csv", HISTORY_COLUMNS));
}

/// Where the impact's energy went (J per unit thickness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBudget {
    /// Kinetic energy at the start.
    pub initial_kinetic: Real,
    /// Kinetic energy now.
    pub kinetic: Real,
    /// Strain energy of the intact bonds.
    pub strain: Real,
    /// Energy in the contact springs, normal and tangential.
    pub contact_spring: Real,
    /// Work of the normal contact forces on the body (≈ − the normal springs' energy: the
    /// penalty is elastic).
    pub contact_normal_work: Real,
    /// Dissipated by friction and its dashpot (the tangential springs' energy left out).
    pub friction_dissipated: Real,
    /// Dissipated by the global damping.
    pub damping_dissipated: Real,
    /// Work to failure of the broken bonds.
    pub fracture: Real,
}

impl EnergyBudget {
    /// `(K + U + C + D_f + D_d + G_b − K0)/K0`.
    pub fn balance_error(&self) -> Real {
        (self.kinetic
            + self.strain
            + self.contact_spring
            + self.friction_dissipated
            + self.damping_dissipated
            + self.fracture
            - self.initial_kinetic)
            / self.initial_kinetic
    }
}

/// The energy budget of `nodes` and `bonds` against `wall`.
pub fn energy_budget(
    nodes: &Nodes,
    bonds: &Bonds,
    material: &Material,
    law: (&ContactLaw, Option<&ContactRadii>),
    wall: (&ImpactWall, &Plate),
    ledger: &EnergyLedger,
) -> EnergyBudget {
    EnergyBudget {
        initial_kinetic: wall.0.initial_kinetic,
        kinetic: kinetic_energy(nodes),
        strain: strain_energy(nodes, bonds),
        // The tangential springs' energy is stored, not dissipated: it comes back if they unload.
        contact_spring: contact_energy(&nodes.pos, law.0, law.1.map(|r| &r.0[..]), wall.1)
            + ledger.tangential_spring,
        contact_normal_work: ledger.contact_normal_work,
        friction_dissipated: ledger.friction_dissipated(),
        damping_dissipated: ledger.damping_dissipated,
        fracture: fracture_energy(bonds, material.critical_stretch),
    }
}

/// Records the wall force and the centre's travel every step, and the energy budget every
/// `record_every` steps.
#[allow(clippy::type_complexity, reason = "one query per kind of entity")]
pub fn record_impact(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    mut recorder: ResMut<Recorder>,
    ledger: Option<Res<EnergyLedger>>,
    mut history: Option<ResMut<LoadingHistory>>,
    walls: Query<(&ImpactWall, &Plate, &PlateForce)>,
    bodies: Query<(
        &Nodes,
        &Bonds,
        &Material,
        &ContactLaw,
        Option<&ContactRadii>,
    )>,
) -> Result {
    for (wall, plate, force) in &walls {
        let (nodes, bonds, material, law, radii) = bodies.get(wall.body)?;
        let (centre, velocity) = centre_of_mass(nodes);
        let travel = (wall.centre_start - centre).dot(plate.normal);
        recorder.record(&clock, travel, force.normal, force.tangential);
        let (Some(ledger), Some(history)) = (ledger.as_deref(), history.as_deref_mut()) else {
            continue;
        };
        if !clock.step.is_multiple_of(recorder.every) {
            continue;
        }
        let e = energy_budget(nodes, bonds, material, (law, radii), (wall, plate), ledger);
        history.rows.push(vec![
            clock.step as Real,
            clock.time,
            e.kinetic,
            e.strain,
            e.contact_spring,
            e.friction_dissipated,
            e.damping_dissipated,
            e.fracture,
            e.balance_error(),
            force.normal,
            velocity.x,
            velocity.y,
            stats.broken_total as Real,
        ]);
    }
    Ok(())
}

/// Ends the test once the fragments have separated (see the module's doc): checked at the end
/// of every window of `settle_steps`, so it ends within two windows of the separation.
pub fn detect_separation(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    mut status: ResMut<Status>,
    mut walls: Query<(&ImpactWall, &mut SeparationWindow, &PlateForce)>,
) {
    for (wall, mut window, force) in &mut walls {
        if force.contacts > 0 {
            window.touched = true;
            window.contact_in_window = true;
        }
        if clock.step < window.window_start + wall.settle_steps {
            continue;
        }
        let broke = stats.broken_total - window.broken_at_window_start;
        if status.ended.is_none()
            && window.touched
            && !window.contact_in_window
            && broke as Real <= SETTLED_BREAK_FRACTION * wall.bond_count as Real
        {
            status.ended = Some(EndReason::Separated);
        }
        window.window_start = clock.step;
        window.broken_at_window_start = stats.broken_total;
        window.contact_in_window = false;
    }
}

/// The impact's figures for `summary.json`: speeds, the energy budget, the restitution.
pub fn summary(world: &World) -> Vec<(&'static str, Real)> {
    let Some(mut walls) = world.try_query::<(&ImpactWall, &Plate)>() else {
        return Vec::new();
    };
    let Some((wall, plate)) = walls.iter(world).next() else {
        return Vec::new();
    };
    let Some(mut bodies) = world.try_query::<(
        &Nodes,
        &Bonds,
        &Material,
        &ContactLaw,
        Option<&ContactRadii>,
    )>() else {
        return Vec::new();
    };
    let Ok((nodes, bonds, material, law, radii)) = bodies.get(world, wall.body) else {
        return Vec::new();
    };
    let Some(ledger) = world.get_resource::<EnergyLedger>() else {
        return Vec::new();
    };
    let e = energy_budget(nodes, bonds, material, (law, radii), (wall, plate), ledger);
    let (_, v) = centre_of_mass(nodes);
    let v0 = wall.velocity_start;
    let n = plate.normal;
    let mut out = vec![
        ("impact_speed", v0.length()),
        ("impact_energy", e.initial_kinetic),
        ("kinetic_energy", e.kinetic),
        ("strain_energy", e.strain),
        ("contact_spring_energy", e.contact_spring),
        ("contact_normal_work", e.contact_normal_work),
        ("friction_dissipated", e.friction_dissipated),
        ("damping_dissipated", e.damping_dissipated),
        ("fracture_energy_dissipated", e.fracture),
        ("energy_balance_error", e.balance_error()),
        ("rebound_speed", v.length()),
    ];
    // Normal coefficient of restitution of the centre of mass.
    out.push(("restitution", -v.dot(n) / v0.dot(n)));
    out
}
