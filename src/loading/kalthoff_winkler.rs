//! The Kalthoff–Winkler test (Kalthoff & Winkler 1988; in peridynamics Silling 2003, Ha &
//! Bobaru 2011): a plate with two parallel edge notches, struck on the edge between them. The
//! struck segment is pushed into the plate, the outer parts are not, so each notch tip is sheared
//! (mode II) and a tensile crack leaves it at an angle of about 70° to the notch in the
//! experiment (60–70° in bond-based peridynamics).
//!
//! The scene gives the plate (a `Rect` body) and the notches (its defects, segments of
//! `modulus_ratio: 0` from the struck edge, which cut the bonds crossing them). The loading is
//! the projectile, modelled as a prescribed velocity: the nodes of the struck edge between the
//! notches, `layers` deep, move at `speed` along +x from the first step (their y is free: the
//! projectile's face is taken frictionless). [`drive_impactor`] holds them there each step (in
//! `Loading`), [`measure_impactor_force`] sums the bond forces they carry (in `Failure`, where
//! the force arrays hold the bond forces alone), [`record_impactor`] records the travel `v·t`
//! and that force, and [`watch_notch_tips`] notes the step each crack starts: the first bond
//! broken at a node near a notch tip (the notches' own cut bonds, of zero stiffness, are not
//! cracks). At the end, [`crack_angles`] reads each crack's direction from the damage field.
//! The test ends at the travel `stop.max_travel` (the projectile's speed times the
//! duration, 90 µs in the references).

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use super::{
    DurationEstimate, Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive,
};
use crate::components::{Bonds, Defect, Nodes};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats, Recorder};
use crate::saved_state::{components_part, resource_part};
use crate::schedule::{LoadingRecord, SimBuilder, StepSystems};

/// A projectile striking the edge of a doubly notched plate, modelled as a prescribed
/// velocity of the struck nodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KalthoffWinklerSpec {
    /// The projectile's speed (m/s), along +x, into the plate's left edge.
    pub speed: f64,
    /// Half the struck segment's length (m): nodes with `|y|` below it are driven (the notches
    /// of the experiment are 50 mm apart: 0.025).
    pub half_width: f64,
    /// Node columns of the struck edge driven (default 3: the horizon's depth, so the
    /// prescribed motion reaches past the edge layer whose family is cut short).
    #[serde(default = "default_layers")]
    pub layers: u32,
    /// Distance from a notch tip (m) within which a broken bond counts as the crack's start and
    /// beyond which the crack's direction is read (default 5 mm, five spacings of the coarsest
    /// resolution the references use).
    #[serde(default = "default_tip_radius")]
    pub tip_radius: f64,
}

fn default_layers() -> u32 {
    3
}

fn default_tip_radius() -> f64 {
    0.005
}

/// The projectile: the driven nodes, on the plate's entity.
#[derive(Component, Debug, Clone)]
pub struct Impactor {
    /// Driven nodes.
    pub nodes: Vec<u32>,
    /// Their speed along +x (m/s).
    pub speed: Real,
}

/// The notch tips and when a crack left each (checkpointed: the step is found once).
#[derive(Component, Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotchTips {
    /// Each notch's tip: its end inside the plate, farthest from the struck edge (m).
    pub tips: Vec<Vector>,
    /// Per tip: the nodes within `tip_radius` of it.
    pub near: Vec<Vec<u32>>,
    /// Per tip: the step its crack started, once it has.
    pub crack_start: Vec<Option<u64>>,
}

/// The bond force the driven nodes carry along −x, from the last step (N per m of thickness;
/// checkpointed: the recorder reads it before the next step's measure).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ImpactorForce(pub Real);

impl LoadingSpec for KalthoffWinklerSpec {
    fn kind(&self) -> &'static str {
        "kalthoff_winkler"
    }

    fn speed(&self) -> Option<f64> {
        Some(self.speed)
    }

    /// The impactor's force rises and falls with the waves it sends; the test runs for a time.
    fn ends_on_force_drop(&self) -> bool {
        false
    }

    fn validate(&self, facts: &SceneFacts) -> Result<(), Invalid> {
        let Some(rect) = facts.rect else {
            return Err(invalid(
                "loading.KalthoffWinkler",
                "the Kalthoff–Winkler test needs a `Rect` body (the plate)",
            ));
        };
        positive("loading.KalthoffWinkler.speed", self.speed)?;
        positive("loading.KalthoffWinkler.half_width", self.half_width)?;
        if 2.0 * self.half_width >= rect.height {
            return Err(invalid(
                "loading.KalthoffWinkler.half_width",
                format!(
                    "expected a struck segment shorter than the plate's edge ({} m), got {} m",
                    rect.height,
                    2.0 * self.half_width
                ),
            ));
        }
        if self.layers == 0 || f64::from(self.layers) * rect.spacing >= 0.5 * rect.width {
            return Err(invalid(
                "loading.KalthoffWinkler.layers",
                format!(
                    "expected at least one node column and less than half the plate, got {}",
                    self.layers
                ),
            ));
        }
        positive("loading.KalthoffWinkler.tip_radius", self.tip_radius)
    }

    /// The projectile travels `speed·t`, so the test ends at the first step past
    /// `stop.max_travel / speed`, or at the step cap; `None` where a force drop may end it
    /// before.
    fn duration(&self, f: &Figures) -> Option<DurationEstimate> {
        if f.facts.force_drop.is_some() {
            return None;
        }
        let cap = f.facts.max_steps;
        let steps = f.facts.max_travel.map_or(cap, |travel| {
            ((travel / (self.speed * f.dt)).ceil() as u64).min(cap)
        });
        Some(DurationEstimate {
            peak: None,
            end_time: steps as Real * f.dt,
            steps,
            at_least: false,
            model: "the projectile's travel to stop.max_travel at its speed",
        })
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        sim.save_part(components_part::<NotchTips>("kalthoff_winkler notch tips"));
        sim.save_part(resource_part::<ImpactorForce>("kalthoff_winkler force"));
        sim.add_systems(drive_impactor.in_set(StepSystems::Loading));
        sim.add_systems(measure_impactor_force.in_set(StepSystems::Failure));
        sim.add_systems((record_impactor, watch_notch_tips).in_set(LoadingRecord));
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        let dx = at.figures.spacing;
        let mut q = world.query::<&Defect>();
        let tips: Vec<Vector> = q
            .iter(world)
            .filter(|d| d.body == at.body && d.modulus_ratio == 0.0 && d.inside)
            .map(|d| if d.a.x > d.b.x { d.a } else { d.b })
            .collect();
        let nodes = world.get::<Nodes>(at.body).expect("the body has nodes");
        let xmin = nodes
            .ref_pos
            .iter()
            .map(|p| p.x)
            .fold(Real::INFINITY, Real::min);
        // Columns of the struck edge: reference x within (layers − ½)·dx of the outermost node
        // (plus a hair against rounding), as a grip takes its columns.
        let depth = (f64::from(self.layers) - 0.5) * dx + 1e-9 * dx;
        let driven: Vec<u32> = (0..nodes.len() as u32)
            .filter(|&i| {
                let p = nodes.ref_pos[i as usize];
                p.x <= xmin + depth && p.y.abs() < self.half_width
            })
            .collect();
        let near: Vec<Vec<u32>> = tips
            .iter()
            .map(|&t| {
                (0..nodes.len() as u32)
                    .filter(|&i| (nodes.ref_pos[i as usize] - t).length() <= self.tip_radius)
                    .collect()
            })
            .collect();
        let crack_start = vec![None; tips.len()];
        world.entity_mut(at.body).insert((
            Impactor {
                nodes: driven,
                speed: self.speed,
            },
            NotchTips {
                tips,
                near,
                crack_start,
            },
        ));
        world.insert_resource(ImpactorForce::default());
    }

    fn results(&self, world: &World) -> Vec<(&'static str, Real)> {
        let Some(mut q) = world.try_query::<(&Nodes, &Bonds, &NotchTips)>() else {
            return Vec::new();
        };
        let Some((nodes, bonds, tips)) = q.iter(world).next() else {
            return Vec::new();
        };
        let dt = world.resource::<Clock>().dt;
        let angles = crack_angles(nodes, bonds, tips, self.tip_radius);
        let mut out = vec![("impactor_speed", self.speed)];
        // Tips in the order of the scene's notches: the first two are named.
        let names = [
            ("crack_angle_deg_0", "crack_start_us_0"),
            ("crack_angle_deg_1", "crack_start_us_1"),
        ];
        for (k, (angle, start)) in angles.iter().zip(&tips.crack_start).enumerate().take(2) {
            out.push((names[k].0, angle.unwrap_or(Real::NAN)));
            out.push((
                names[k].1,
                start.map_or(Real::NAN, |s| s as Real * dt * 1e6),
            ));
        }
        out
    }
}

/// Sets the driven nodes' x and x-velocity to the projectile's at the end of the step being
/// taken.
pub fn drive_impactor(clock: Res<Clock>, mut bodies: Query<(&Impactor, &mut Nodes)>) {
    let t = (clock.step + 1) as Real * clock.dt;
    for (imp, mut nodes) in &mut bodies {
        let Nodes {
            ref_pos, pos, vel, ..
        } = &mut *nodes;
        for &i in &imp.nodes {
            let i = i as usize;
            pos[i].x = ref_pos[i].x + imp.speed * t;
            vel[i].x = imp.speed;
        }
    }
}

/// Sums the bond forces on the driven nodes (run where the force arrays hold only them).
pub fn measure_impactor_force(
    bodies: Query<(&Impactor, &Nodes)>,
    mut force: ResMut<ImpactorForce>,
) {
    for (imp, nodes) in &bodies {
        // The plate pushes the projectile back (−x).
        force.0 = -imp
            .nodes
            .iter()
            .map(|&i| nodes.force[i as usize].x)
            .sum::<Real>();
    }
}

/// Records the projectile's travel and force.
pub fn record_impactor(
    clock: Res<Clock>,
    force: Res<ImpactorForce>,
    mut recorder: ResMut<Recorder>,
    bodies: Query<&Impactor>,
) {
    for imp in &bodies {
        let travel = imp.speed * clock.time;
        recorder.record(&clock, travel, force.0, 0.0);
    }
}

/// Whether bond `b` is a crack's: broken, and not one the notches cut (zero stiffness).
fn cracked(bonds: &Bonds, b: usize) -> bool {
    !bonds.intact[b] && bonds.stiffness[b] > 0.0
}

/// Notes the step of the first crack bond broken at a node near each notch tip.
pub fn watch_notch_tips(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    mut bodies: Query<(&Bonds, &mut NotchTips)>,
) {
    if stats.broken_last_step == 0 {
        return;
    }
    for (bonds, mut tips) in &mut bodies {
        let NotchTips {
            near, crack_start, ..
        } = &mut *tips;
        for (start, near) in crack_start.iter_mut().zip(near.iter()) {
            if start.is_none()
                && near
                    .iter()
                    .any(|&i| bonds.row(i as usize).any(|b| cracked(bonds, b)))
            {
                *start = Some(clock.step);
            }
        }
    }
}

/// Share of a node's own (uncut) bonds that a crack through it breaks, at least: a straight
/// crack through a node breaks about half its family; a quarter keeps the nodes on either face.
const CRACKED_NODE: Real = 0.25;

/// Half-width of the angular window that picks a crack among the cracked nodes (degrees): wide
/// enough to hold a crack band several spacings thick seen from `tip_radius` away, narrow
/// enough to leave out a second crack branching off at a different angle.
const WINDOW_DEG: Real = 7.5;

/// Per notch tip, the direction of its main crack (degrees from the notch, +x, positive away
/// from the plate's centre line). Seen from the tip, every cracked node (a quarter of its uncut
/// bonds broken or more) ahead of the tip (x beyond it) between `tip_radius` and six times it
/// has a direction; the window of ±[`WINDOW_DEG`] holding the most of them is the main crack
/// (a secondary crack, or the damage of the wave's reflections, holds fewer), and its mean
/// direction is the angle. `None` where no such node is cracked.
pub fn crack_angles(
    nodes: &Nodes,
    bonds: &Bonds,
    tips: &NotchTips,
    tip_radius: Real,
) -> Vec<Option<Real>> {
    let damage: Vec<Real> = (0..nodes.len())
        .map(|i| {
            let (mut total, mut broken) = (0u32, 0u32);
            for b in bonds.row(i) {
                if bonds.stiffness[b] > 0.0 {
                    total += 1;
                    broken += u32::from(cracked(bonds, b));
                }
            }
            if total == 0 {
                0.0
            } else {
                Real::from(broken) / Real::from(total)
            }
        })
        .collect();
    tips.tips
        .iter()
        .map(|&tip| {
            let outward = if tip.y >= 0.0 { 1.0 } else { -1.0 };
            let angles: Vec<Real> = nodes
                .ref_pos
                .iter()
                .enumerate()
                .filter_map(|(i, x)| {
                    let r = *x - tip;
                    let d = r.length();
                    (damage[i] >= CRACKED_NODE
                        && r.x > 0.0
                        && (tip_radius..=6.0 * tip_radius).contains(&d))
                    .then(|| (r.y * outward).atan2(r.x).to_degrees())
                })
                .collect();
            let within = |centre: Real| {
                angles
                    .iter()
                    .filter(move |a| (*a - centre).abs() <= WINDOW_DEG)
            };
            // Candidate windows every degree; the first of equal counts wins.
            let best = (-90..=90).map(Real::from).max_by(|a, b| {
                within(*a)
                    .count()
                    .cmp(&within(*b).count())
                    .then(b.total_cmp(a))
            })?;
            let hits: Vec<Real> = within(best).copied().collect();
            (!hits.is_empty()).then(|| hits.iter().sum::<Real>() / hits.len() as Real)
        })
        .collect()
}
