//! A 3D test built from a [`Scene3D`]: the sphere, its pennies and its plates (or wall) as
//! entities of a world stepped by the engine's step schedule, the 3D physics core's systems
//! ([`Dim3Plugin`]) in their sets, and the loading's recording and end of test in theirs
//! ([`Plates3Plugin`]).

use bevy_ecs::prelude::*;
use glam::DVec3;

use super::body::Body;
use super::contact::{Plate3, PlateReaction3};
use super::scene::{Loading3, Scene3D, Surface3, penny_meets_ball};
use super::schedule::{BrokenBonds3, Contact3, Dim3Plugin, PlateSprings3};
use super::step::Integrator;
use super::time_step::lattice_time_step;
use crate::components::{ContactLaw, ContactRadii, Precision};
use crate::scene::ForcePrecision;
use crate::schedule::{SimBuilder, SimPlugin, StepSystems};

/// The plate (or wall) whose force is the test's: the top plate, or the wall.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct RecordedPlate3;

/// Why a 3D test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum End3 {
    /// The force fell below its fraction of the peak after bonds broke.
    ForceDrop,
    /// The plates closed by `stop.max_travel`, or an impact ran its time.
    MaxTravel,
    /// The sphere left the wall after touching it.
    Rebound,
    /// The step cap.
    MaxSteps,
    /// A force or displacement stopped being finite: the step was unstable.
    BlowUp,
}

/// One row of `force.csv`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Row3 {
    /// Step at the end of the interval.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Plates: how far they have closed (m); impact: how far the sphere's centre of mass moved
    /// towards the wall (m).
    pub travel: f64,
    /// The recorded plate's normal force, mean over the interval (N).
    pub force: f64,
    /// Its tangential (friction) force's magnitude, mean over the interval (N).
    pub tangential: f64,
    /// Nodes touching it at the interval's end.
    pub contacts: u32,
    /// Bonds broken so far.
    pub broken_bonds: u64,
}

/// The loading's state: what it records and when it ends.
#[derive(Resource, Clone, Debug)]
pub struct Test3 {
    /// Impact rather than plates.
    pub impact: bool,
    /// Steps per recorded row.
    pub record_every: u64,
    /// The end-of-test force fraction.
    pub force_fraction: Option<f64>,
    /// Plates: the closing at which the test ends (m); impact: the time (s).
    pub max_travel: Option<f64>,
    /// The step cap.
    pub max_steps: u64,
    /// Steps taken.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Sum of the recorded force over the current interval, and of its friction force.
    window: (f64, f64),
    /// The largest interval mean of the force (N), the step and travel of its row.
    pub peak: f64,
    /// Step of the peak row.
    pub peak_step: u64,
    /// Travel at the peak row (m).
    pub peak_travel: f64,
    /// The largest force of a single step (N).
    pub peak_raw: f64,
    /// The step in which the first bond broke.
    pub first_break_step: Option<u64>,
    /// Whether the wall has been touched (impact).
    touched: bool,
    /// Plates: their gap at the start; impact: the sphere's centre-of-mass height at the start (m).
    start_height: f64,
    /// The recorded rows.
    pub history: Vec<Row3>,
    /// Why it ended, once it has.
    pub end: Option<End3>,
}

/// What spawning a [`Scene3D`] gave, for the summary.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Built3 {
    /// Nodes.
    pub nodes: usize,
    /// Bonds (pairs of halves).
    pub bonds: usize,
    /// Pennies drawn or listed.
    pub pennies: usize,
    /// Pennies with some part in the sphere.
    pub pennies_inside: usize,
    /// Bonds weakened by pennies.
    pub bonds_weakened: usize,
    /// Spacing (m).
    pub spacing: f64,
    /// Horizon (m).
    pub horizon: f64,
    /// Critical stretch.
    pub critical_stretch: f64,
    /// Time step (s).
    pub dt: f64,
    /// Seconds spent building the sphere and its bonds.
    pub build_seconds: f64,
}

/// Records the interval means of the recorded plate's force, the peaks and the first break.
pub fn record_3d(
    mut test: ResMut<Test3>,
    integrator: Res<Integrator>,
    broken: Res<BrokenBonds3>,
    bodies: Query<&Body>,
    recorded: Query<(&Plate3, &PlateReaction3), With<RecordedPlate3>>,
    others: Query<&Plate3, Without<RecordedPlate3>>,
) {
    let t = &mut *test;
    t.step += 1;
    t.time = t.step as f64 * integrator.dt;
    if t.first_break_step.is_none() && broken.0 > 0 {
        t.first_break_step = Some(t.step);
    }
    let Ok((plate, reaction)) = recorded.single() else {
        return;
    };
    t.peak_raw = t.peak_raw.max(reaction.normal);
    t.window.0 += reaction.normal;
    t.window.1 += reaction.tangential.length();
    if reaction.contacts > 0 {
        t.touched = true;
    }
    if !t.step.is_multiple_of(t.record_every) {
        return;
    }
    let travel = if t.impact {
        bodies
            .iter()
            .next()
            .map_or(0.0, |b| t.start_height - centre_of_mass(b).z)
    } else {
        others.iter().next().map_or(0.0, |bottom| {
            t.start_height - (plate.point.z - bottom.point.z)
        })
    };
    let n = t.record_every as f64;
    let row = Row3 {
        step: t.step,
        time: t.time,
        travel,
        force: t.window.0 / n,
        tangential: t.window.1 / n,
        contacts: reaction.contacts,
        broken_bonds: broken.0,
    };
    t.window = (0.0, 0.0);
    if row.force > t.peak {
        (t.peak, t.peak_step, t.peak_travel) = (row.force, row.step, row.travel);
    }
    t.history.push(row);
}

/// The mass-weighted mean position.
fn centre_of_mass(b: &Body) -> DVec3 {
    let n = &b.nodes;
    let (mut sum, mut mass) = (DVec3::ZERO, 0.0);
    for i in 0..n.len() {
        sum += n.mass[i] * n.position(i);
        mass += n.mass[i];
    }
    sum / mass
}

/// Ends the test at the step cap, or on the first condition of the scene's `stop` met at a
/// recorded row.
pub fn end_of_test_3d(mut test: ResMut<Test3>, bodies: Query<&Body>) {
    let t = &mut *test;
    if t.end.is_some() {
        return;
    }
    if t.step >= t.max_steps {
        t.end = Some(End3::MaxSteps);
    }
    let Some(row) = t.history.last().copied() else {
        return;
    };
    if row.step != t.step {
        return;
    }
    let finite = row.force.is_finite()
        && bodies
            .iter()
            .all(|b| b.nodes.displacement.iter().all(|u| u.is_finite()));
    if !finite {
        t.end = Some(End3::BlowUp);
        return;
    }
    if let Some(f) = t.force_fraction
        && !t.impact
        && t.first_break_step.is_some()
        && t.peak > 0.0
        && row.force < f * t.peak
    {
        t.end = Some(End3::ForceDrop);
    } else if t.impact && t.touched && row.contacts == 0 {
        t.end = Some(End3::Rebound);
    } else if let Some(limit) = t.max_travel
        && if t.impact {
            row.time >= limit
        } else {
            row.travel >= limit
        }
    {
        t.end = Some(End3::MaxTravel);
    }
}

/// The 3D loadings' recording and end of test, in the Record and EndOfTest sets.
pub struct Plates3Plugin;

impl SimPlugin for Plates3Plugin {
    fn build(&self, sim: &mut SimBuilder<'_>) {
        use StepSystems::*;
        sim.add_systems(record_3d.in_set(Record));
        sim.add_systems(end_of_test_3d.in_set(EndOfTest));
    }
}

/// A 3D test: its world and step schedule.
pub struct Sim3 {
    /// The world: the body entity, the plates', and the resources.
    pub world: World,
    step: Schedule,
    /// The scene it was built from.
    pub scene: Scene3D,
    /// What the build gave.
    pub built: Built3,
}

impl Sim3 {
    /// Builds the sphere, weakens the bonds through its pennies, and places the plates touching
    /// it (or the wall under it, the sphere moving at the impact speed).
    pub fn new(scene: &Scene3D) -> Sim3 {
        let start = std::time::Instant::now();
        let mut body = scene.sphere().build();
        let pennies = scene.pennies();
        let r = 0.5 * scene.diameter();
        let pennies_inside = pennies.iter().filter(|p| penny_meets_ball(p, r)).count();
        let bonds_weakened = body.weaken(&pennies);
        // After the pennies, whose ratios then are no longer held beside the f32 grid's copy
        // of the stiffnesses.
        body.set_precision(match scene.precision {
            ForcePrecision::F32 => Precision::F32,
            ForcePrecision::F64 => Precision::F64,
        });
        let dx = body.spacing;
        let e = scene.material.youngs_modulus;
        let k = scene.contact.stiffness * e * dx;
        let mass = body.nodes.mass.first().copied().unwrap_or(0.0);
        let law = ContactLaw {
            stiffness: k,
            tangential_stiffness: k,
            friction: scene.contact.friction,
            viscosity: scene.contact.viscosity * 2.0 * (k * mass).sqrt(),
            radius: 0.5 * dx,
        };
        let omega0 = std::f64::consts::PI * (e / scene.material.density).sqrt() / scene.diameter();
        let integrator = Integrator {
            dt: scene.time_step.safety * lattice_time_step(&body),
            damping: 2.0 * scene.damping.ratio * omega0,
        };
        let radii = match scene.contact_surface() {
            Surface3::Sphere => Some(sphere_contact_radii(
                &body.nodes.reference,
                0.5 * scene.diameter(),
                dx,
            )),
            Surface3::Lattice => None,
        };
        // The plates start where the outline the contact sees is highest and lowest, and
        // `start_height` is their distance (the lattice outline's in the arithmetic it always had).
        let reach = |i: usize| radii.as_ref().map_or(0.0, |r| r[i]);
        let (t, b) = body
            .nodes
            .reference
            .iter()
            .enumerate()
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(t, b), (i, x)| {
                (t.max(x.z + reach(i)), b.min(x.z - reach(i)))
            });
        let (top, bottom, height) = if radii.is_some() {
            (t, b, t - b)
        } else {
            (t + law.radius, b - law.radius, t - b + 2.0 * law.radius)
        };
        let mut world = World::new();
        let mut step = crate::sim::step_schedule();
        for plugin in [&Dim3Plugin as &dyn SimPlugin, &Plates3Plugin] {
            plugin.build(&mut SimBuilder {
                world: &mut world,
                schedule: &mut step,
            });
        }
        let (impact, start_height) = match scene.loading {
            Loading3::Plates { plate_speed } => {
                let half = 0.5 * plate_speed;
                world.spawn((
                    Plate3 {
                        point: DVec3::new(0.0, 0.0, top),
                        normal: -DVec3::Z,
                        velocity: -DVec3::Z * half,
                    },
                    PlateSprings3::default(),
                    PlateReaction3::default(),
                    RecordedPlate3,
                ));
                world.spawn((
                    Plate3 {
                        point: DVec3::new(0.0, 0.0, bottom),
                        normal: DVec3::Z,
                        velocity: DVec3::Z * half,
                    },
                    PlateSprings3::default(),
                    PlateReaction3::default(),
                ));
                (false, height)
            }
            Loading3::Impact { speed } => {
                for v in &mut body.nodes.velocity {
                    *v = -DVec3::Z * speed;
                }
                world.spawn((
                    Plate3 {
                        point: DVec3::new(0.0, 0.0, bottom),
                        normal: DVec3::Z,
                        velocity: DVec3::ZERO,
                    },
                    PlateSprings3::default(),
                    PlateReaction3::default(),
                    RecordedPlate3,
                ));
                (true, centre_of_mass(&body).z)
            }
        };
        let wave = (e / scene.material.density).sqrt();
        let max_travel = if impact {
            Some(scene.stop.max_travel.unwrap_or(20.0) * scene.diameter() / wave)
        } else {
            scene.stop.max_travel
        };
        let built = Built3 {
            nodes: body.nodes.len(),
            bonds: body.bonds.halves() / 2,
            pennies: pennies.len(),
            pennies_inside,
            bonds_weakened,
            spacing: dx,
            horizon: body.horizon,
            critical_stretch: body.critical_stretch,
            dt: integrator.dt,
            build_seconds: 0.0,
        };
        match radii {
            Some(r) => world.spawn((body, ContactRadii(r))),
            None => world.spawn(body),
        };
        world.insert_resource(integrator);
        world.insert_resource(Contact3(law));
        world.insert_resource(Test3 {
            impact,
            record_every: scene.output.record_every,
            force_fraction: scene.stop.force_below_peak_fraction,
            max_travel,
            max_steps: scene.stop.max_steps,
            step: 0,
            time: 0.0,
            window: (0.0, 0.0),
            peak: 0.0,
            peak_step: 0,
            peak_travel: 0.0,
            peak_raw: 0.0,
            first_break_step: None,
            touched: false,
            start_height,
            history: Vec::new(),
            end: None,
        });
        Sim3 {
            world,
            step,
            scene: scene.clone(),
            built: Built3 {
                build_seconds: start.elapsed().as_secs_f64(),
                ..built
            },
        }
    }

    /// One step of the schedule.
    pub fn step(&mut self) {
        self.step.run(&mut self.world);
    }

    /// Steps until the test ends, calling `progress` every `every` steps; returns why it ended.
    pub fn run_with(&mut self, every: u64, mut progress: impl FnMut(&Sim3)) -> End3 {
        loop {
            self.step();
            let t = self.test();
            if let Some(end) = t.end {
                return end;
            }
            if t.step.is_multiple_of(every) {
                progress(self);
            }
        }
    }

    /// The loading's state.
    pub fn test(&self) -> &Test3 {
        self.world.resource::<Test3>()
    }

    /// The sphere.
    pub fn body(&self) -> &Body {
        let mut q = self
            .world
            .try_query::<&Body>()
            .expect("the body is spawned");
        q.iter(&self.world).next().expect("one body")
    }

    /// The strength of the sphere between plates, `σ = 2.8·F/(π·D²)` at the peak force
    /// (Hiramatsu and Oka 1966), Pa.
    pub fn strength(&self) -> f64 {
        let d = self.scene.diameter();
        2.8 * self.test().peak / (std::f64::consts::PI * d * d)
    }

    /// A hash of every displacement, velocity and bond state bit.
    pub fn state_hash(&self) -> u64 {
        let b = self.body();
        let mut h = crate::sim::Fnv::default();
        for (u, v) in b.nodes.displacement.iter().zip(&b.nodes.velocity) {
            for w in [u.x, u.y, u.z, v.x, v.y, v.z] {
                h.write_bytes(&w.to_bits().to_le_bytes());
            }
        }
        for &broken in &b.bonds.broken {
            h.write_bytes(&[u8::from(broken)]);
        }
        h.finish()
    }
}

/// The contact radii of [`Surface3::Sphere`]: a node within one spacing of the surface of the
/// sphere of radius `r` reaches out to radius `r + dx/2`, the others `dx/2`. A plate touching
/// that sphere meets the node nearest its pole within `s²/(2r)` of the sphere, `s` the node's
/// distance from the pole's axis (under a hundredth of a spacing at 32 nodes per diameter), so
/// the contact starts and spreads as on a round body whatever the lattice's turn.
pub fn sphere_contact_radii(reference: &[DVec3], r: f64, dx: f64) -> Vec<f64> {
    reference
        .iter()
        .map(|x| ContactRadii::to_outline(x.length(), r, dx))
        .collect()
}
