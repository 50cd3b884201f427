//! The Brazilian test: diametral compression of a disk between two rigid plates closing
//! symmetrically (the plates' motion and speed programs are in [`super::plates`]).

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use super::plates::{PlatesPlugin, SpeedProgram};
use super::{
    DurationEstimate, Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive,
};
use crate::components::{Bonds, Measured, Nodes, Particle, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats, ForceSample, Recorder};
use crate::saved_state::{components_part, resource_part};
use crate::schedule::{LoadingFailure, LoadingRecord, SimBuilder, SimPlugin};
use crate::systems::failure::mean_damaged_position;

/// Largest share of the estimated plate travel to the peak that the fast approach's slow-down
/// may cover: beyond it the disk fails while the plates are still fast (measured: an 8 m/s
/// approach at 48 nodes per diameter, whose slow-down covers about the whole travel, peaks 6%
/// high; docs/LOADING.md § Fewer steps).
const MAX_SLOW_DOWN_SHARE: f64 = 0.25;

/// Diametral compression between two rigid horizontal plates closing at `plate_speed`, each
/// moving at half of it (the disk's centre of mass stays at rest).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrazilianSpec {
    /// Closing speed of the plates (m/s) while the particle fractures: from the first broken bond to
    /// the end of the test.
    pub plate_speed: f64,
    /// How the plate gets there (default [`Approach::Constant`]: at `plate_speed` throughout).
    #[serde(default)]
    pub approach: Approach,
}

/// The Brazilian tensile strength `σ_t = 2F/(πD)` of a disk of diameter `diameter` split by the
/// force `force` (Pa for N per m of thickness).
pub fn tensile_strength(force: Real, diameter: Real) -> Real {
    2.0 * force / (std::f64::consts::PI * diameter)
}

impl LoadingSpec for BrazilianSpec {
    fn kind(&self) -> &'static str {
        "brazilian"
    }

    fn speed(&self) -> Option<f64> {
        Some(self.plate_speed)
    }

    fn force_columns(&self) -> &'static [&'static str] {
        &super::FORCE_COLUMNS
    }

    fn validate(&self, _: &SceneFacts) -> Result<(), Invalid> {
        let plate_speed = self.plate_speed;
        positive("loading.Brazilian.plate_speed", plate_speed)?;
        if let Approach::Fast {
            speed,
            ramp,
            slow_at_load,
            between,
            intense,
            final_at_load,
            ..
        } = self.approach
        {
            positive("loading.Brazilian.approach.Fast.speed", speed)?;
            if let Some(v) = between {
                positive("loading.Brazilian.approach.Fast.between", v)?;
                positive("loading.Brazilian.approach.Fast.intense", intense)?;
                positive(
                    "loading.Brazilian.approach.Fast.final_at_load",
                    final_at_load,
                )?;
            }
            positive("loading.Brazilian.approach.Fast.ramp", ramp)?;
            positive("loading.Brazilian.approach.Fast.slow_at_load", slow_at_load)?;
            if speed < plate_speed {
                return Err(invalid(
                    "loading.Brazilian.approach.Fast.speed",
                    format!(
                        "expected at least the plate speed ({plate_speed} m/s): the approach is the fast part, got {speed} m/s"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The plates' [`closing`] at the defect-free splitting load over the plate speed.
    fn loading_time(&self, f: &Figures) -> Option<f64> {
        Some(closing(f, 1.0) / self.plate_speed)
    }

    fn duration(&self, f: &Figures) -> Option<DurationEstimate> {
        self.estimate_duration(f)
    }

    fn warnings(&self, f: &Figures, loading_time: Option<f64>) -> Vec<String> {
        let (Some(t), Approach::Fast { speed, ramp, .. }) = (loading_time, self.approach) else {
            return Vec::new();
        };
        let plate_speed = self.plate_speed;
        let travel = plate_speed * t;
        let slow_down = 0.5 * (speed + plate_speed) * ramp * f.transit_time;
        if slow_down > MAX_SLOW_DOWN_SHARE * travel {
            return vec![format!(
                "the fast approach's slow-down (from {speed} to {plate_speed} m/s over {ramp} transit times) closes the plates by {:.0}% of the estimated travel to the peak; the disk may fail before the plates are slow: lower approach.Fast.speed",
                100.0 * slow_down / travel
            )];
        }
        Vec::new()
    }

    fn build(&self, sim: &mut SimBuilder<'_>) {
        PlatesPlugin.build(sim);
        sim.save_part(components_part::<SpeedProgram>("brazilian speed programs"));
        sim.save_part(resource_part::<FirstCentralBreak>(
            "brazilian first central break",
        ));
        sim.add_systems(watch_central_break.in_set(LoadingFailure));
        sim.add_systems(record_plates.in_set(LoadingRecord));
    }

    /// The tensile strength of the peak force, and the step of the first bond broken within
    /// half a radius of the centre (compare with the peak step: a splitting crack starts there
    /// before the peak; NaN if none broke there).
    fn results(&self, world: &World) -> Vec<(&'static str, Real)> {
        let Some(mut q) = world.try_query::<&Particle>() else {
            return Vec::new();
        };
        let Some(particle) = q.iter(world).next() else {
            return Vec::new();
        };
        let peak = world.resource::<Recorder>().peak_force;
        let central = world.get_resource::<FirstCentralBreak>().and_then(|c| c.0);
        vec![
            (
                "tensile_strength",
                tensile_strength(peak, particle.diameter),
            ),
            (
                "first_central_break_step",
                central.map_or(Real::NAN, |(step, _)| step as Real),
            ),
        ]
    }

    fn spawn(&self, world: &mut World, at: &SpawnAt<'_>) {
        let speed = PlateSpeed {
            plate_speed: self.plate_speed,
            approach: self.approach,
            transit_time: at.figures.transit_time,
            splitting_load: at.figures.splitting_load,
            diametral_cut: at.diametral_cut,
        };
        spawn_plates_at(world, at.bounds.0, at.bounds.1, speed);
        world.insert_resource(FirstCentralBreak::default());
    }
}

/// The first failure within half a radius (`D/4`) of the disk's centre, where a splitting crack
/// should start: its step and the mean reference position (m) of the nodes within that circle
/// that had lost a bond by then. Carried from step to step, so checkpointed.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct FirstCentralBreak(pub Option<(u64, [Real; 2])>);

/// Notes the [`FirstCentralBreak`] at the first step that breaks a bond while a node within
/// `D/4` of the centre has lost one (the body's only, so the step's breaking is the body's).
pub fn watch_central_break(
    clock: Res<Clock>,
    stats: Res<FailureStats>,
    mut central: ResMut<FirstCentralBreak>,
    bodies: Query<(&Nodes, &Bonds, &Particle)>,
) {
    if central.0.is_some() || stats.broken_last_step == 0 {
        return;
    }
    for (nodes, bonds, particle) in &bodies {
        let r = 0.25 * particle.diameter;
        central.0 =
            mean_damaged_position(&nodes.ref_pos, &bonds.broken, r).map(|x| (clock.step, x));
    }
}

/// The plates' closing (m) at the force `fraction·F_s`, `F_s = 0.72·E·s0·D` the defect-free
/// splitting estimate ([`Figures::splitting_load`]): the disk's elastic compression
/// `2·s0·D·fraction` plus the flattening `2·a²/D` of the two contact arcs, Hertz-like,
/// `a = (1.5·fraction·F_s·(D/2)/K)^(1/3)` the half-width of an arc under the contact stiffness
/// `K`. Within 1% of `scenes/brazilian_intact.ron`'s measured closing up to 0.6 of `F_s` and 7%
/// high at its peak.
pub fn closing(f: &Figures, fraction: f64) -> f64 {
    let diameter = f.facts.size;
    let k = f.facts.contact_stiffness * f.facts.youngs_modulus / diameter;
    let cushion = if k > 0.0 {
        let a = (1.5 * fraction * f.splitting_load * 0.5 * diameter / k)
            .cbrt()
            .min(0.5 * diameter);
        2.0 * a * a / diameter
    } else {
        0.0
    };
    2.0 * f.critical_stretch * diameter * fraction + cushion
}

/// Peak force of a defect-free disk over the splitting estimate `0.72·E·s0·D` (0.89 measured
/// at 256 nodes per diameter, 0.98 at 128).
pub const DEFECT_FREE_PEAK: f64 = 0.89;
/// Strength of a defective disk over the defect-free one's (the reference population at
/// D/D0 = 1–8: 0.72–0.57, docs/study-256-square; the default sample: 0.62).
pub const DEFECTIVE_STRENGTH: f64 = 0.6;
/// Force of the first broken bond of a defective disk over its peak (docs/LOADING.md § Fewer steps:
/// about 0.4; 0.29 in the default run).
pub const FIRST_BREAK: f64 = 0.4;
/// Force from which a defective disk breaks bonds intensely, over its peak (0.76 in the
/// default run: where the plates slow down to the final speed).
pub const INTENSE_BREAK: f64 = 0.75;
/// Transit times `D/c` from the peak to the end on the force drop: 9.9 on average over 14 tests
/// of `docs/study-256` (two of each size, 7.5–12.5; docs/PERFORMANCE.md § Where the reference
/// study's steps go), 13 in the default run.
pub const POST_PEAK_TRANSITS: f64 = 10.0;

/// Integration steps of the step estimate per transit time.
const STEPS_PER_TRANSIT: f64 = 20.0;
/// The most integration steps of the step estimate: the step grows for slow tests so that the
/// estimate stays cheap.
const MAX_STEPS: f64 = 200_000.0;

impl BrazilianSpec {
    /// How many steps the test will take, estimated before it runs. The model, in three parts:
    ///
    /// 1. **Force against closing**: the plates' [`closing`] at a force `f·F_s`.
    /// 2. **What breaks when**, as fractions of `F_s` (measured at 256 nodes per diameter, README
    ///    § Fewer steps): a defect-free disk peaks at [`DEFECT_FREE_PEAK`] and breaks its first
    ///    bond there; a disk holding defects ([`SceneFacts::defective`]) peaks at
    ///    [`DEFECTIVE_STRENGTH`] of that (the reference population's mean σ_t/σ_th at
    ///    D/D0 ≥ 1, docs/study-256-square), breaks its first bond at [`FIRST_BREAK`] of its
    ///    peak and breaks intensely from [`INTENSE_BREAK`] of its peak. Other populations are
    ///    weaker or stronger: the estimate is for the reference one.
    /// 3. **The plates' program**: the scene's own [`SpeedProgram`] (the one the run uses) is
    ///    fed that force and those breaks and integrated in steps of a twentieth of a transit
    ///    time; the test ends [`POST_PEAK_TRANSITS`] transit times after the peak (the crack
    ///    crossing and the force dropping), or at `max_travel`, or at the step cap.
    ///
    /// For `scenes/brazilian.ron` it gives 5 075 steps against 5 204 run (−2.5%), and 12 493
    /// against 10 618 for `scenes/brazilian_intact.ron` (+18%); at 64 nodes per diameter 836
    /// against 968 and 2 046 against 2 112; at 128, 2 051 against 2 278 and 5 035 against 5 057
    /// (measured 2026-12-25; `tests/step_estimate.rs`). The constant-speed figure `check`
    /// printed before, the travel to `F_s` over the final speed, said 47 535 for the default
    /// scene. `None` for values out of range.
    pub fn estimate_duration(&self, f: &Figures) -> Option<DurationEstimate> {
        let BrazilianSpec {
            plate_speed,
            approach,
        } = *self;
        let fs = f.splitting_load;
        let travel = |x: f64| closing(f, x);
        // The force fraction at a closing `u`: travel is increasing in f.
        let fraction = |u: f64| {
            let (mut lo, mut hi) = (0.0, 4.0);
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if travel(mid) < u { lo = mid } else { hi = mid }
            }
            0.5 * (lo + hi)
        };
        let (peak, first_break, intense) = if f.facts.defective {
            let p = DEFECT_FREE_PEAK * DEFECTIVE_STRENGTH;
            (p, FIRST_BREAK * p, INTENSE_BREAK * p)
        } else {
            (DEFECT_FREE_PEAK, DEFECT_FREE_PEAK, DEFECT_FREE_PEAK)
        };
        let transit = f.transit_time;
        let speed = PlateSpeed {
            plate_speed,
            approach,
            transit_time: transit,
            splitting_load: fs,
            // Large enough that the one bond fed as the first break stays far below the intensity
            // trigger, which is fed its own count at once.
            diametral_cut: 1 << 20,
        };
        let mut program = SpeedProgram::of_approach(&speed, Vector::new(0.0, -1.0), 1.0);
        let u_peak = travel(peak);
        let tau = (transit / STEPS_PER_TRANSIT).max(u_peak / plate_speed / MAX_STEPS);
        if !(tau.is_finite() && tau > 0.0 && u_peak.is_finite()) {
            return None;
        }
        let cap = f.facts.max_steps as f64 * f.dt;
        let max_travel = f.facts.max_travel.unwrap_or(f64::INFINITY);
        let (mut t, mut u, mut broken, mut intense_fed) = (0.0, 0.0, 0u64, false);
        let mut peak_time = None;
        let end_time = loop {
            if peak_time.is_none() && u >= u_peak {
                peak_time = Some(t);
            }
            let ended_by_drop = f.facts.force_drop.is_some()
                && peak_time.is_some_and(|tp| t >= tp + POST_PEAK_TRANSITS * transit);
            if ended_by_drop || u >= max_travel || t >= cap {
                break t.min(cap);
            }
            if t > 3.0 * MAX_STEPS * tau {
                return None;
            }
            let force = fraction(u);
            let mut broke = 0;
            if broken == 0 && force >= first_break {
                broke = 1;
            }
            if !intense_fed && force >= intense {
                intense_fed = true;
                // Without a between speed there is no intensity trigger (`u64::MAX`).
                broke += program
                    .as_ref()
                    .map_or(0, |p| p.intense_breaks.min(1 << 40));
            }
            broken += broke;
            let v = match &mut program {
                Some(p) => p.update(t + 0.5 * tau, broke, broken, force * fs),
                None => plate_speed,
            };
            u += v * tau;
            t += tau;
        };
        Some(DurationEstimate {
            peak: Some((peak_time.unwrap_or(end_time), peak * fs)),
            end_time,
            steps: ((end_time / f.dt).ceil() as u64).min(f.facts.max_steps),
            at_least: false,
            model: "the plates' speed program on a model of the force and the breaking; README § Scenes",
        })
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
        /// until the force reaches `slow_at_load`, whatever breaks before (docs/LOADING.md § Fewer steps
        /// measures what that costs).
        #[serde(default = "default_on_first_break")]
        on_first_break: bool,
        /// Closing speed (m/s) from the first broken bond until the breaking turns intense
        /// (`intense`), then `plate_speed`; default `None`: `plate_speed` from the first broken
        /// bond. Defective disks break bonds at their defects long before the peak, in a slow
        /// stable growth that does not need the final speed (docs/LOADING.md § Fewer steps).
        #[serde(default)]
        between: Option<f64>,
        /// With `between`: the bonds broken within one transit time `D/c`, as a fraction of
        /// those a crack across the diameter cuts, that slow the plates down to `plate_speed`
        /// for good (default 0.015: at 2 m/s the sparse breaking at defects stays under about
        /// 1% per transit, the growth that leads to the peak runs at 1.5–5%, a running crack
        /// at over 30%; docs/LOADING.md § Fewer steps measures 0.04 and 0.025 too).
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

/// How the plates of a Brazilian test move: the scene's `plate_speed` and `approach`, and the
/// transit time (s) the approach's ramps are counted in.
#[derive(Debug, Clone, Copy)]
pub struct PlateSpeed {
    /// Closing speed of the plates while bonds break (m/s).
    pub plate_speed: f64,
    /// How the plates get there.
    pub approach: Approach,
    /// `D/c` (s).
    pub transit_time: f64,
    /// Estimated splitting load of the defect-free disk (N/m), [`crate::scene::Derived::splitting_load`].
    pub splitting_load: f64,
    /// Bonds a crack across the diameter cuts (what [`Approach::Fast`]'s `intense` is a
    /// fraction of).
    pub diametral_cut: usize,
}

/// The plates of a Brazilian test, their surfaces at heights `bottom` and `top` (m): where the
/// body's contact surface ends, so they start with zero overlap. They close symmetrically, each at
/// half the closing speed: the disk's centre of mass stays at rest, so the test carries no
/// rigid-body momentum to stop when the plates slow down, and the global (mass-proportional)
/// damping does not push back on a translating disk, which with one plate fixed added
/// `γ·M·v/2` to the measured force (2.7% of the defective reference sample's peak at 1 m/s).
pub fn spawn_plates_at(world: &mut World, bottom: f64, top: f64, speed: PlateSpeed) {
    let down = Vector::new(0.0, -1.0);
    for (point, normal, name, measured) in [
        (top, down, "top plate", true),
        (bottom, -down, "bottom plate", false),
    ] {
        let mut plate = Plate::new(Vector::new(0.0, point), normal);
        plate.velocity = normal * 0.5 * speed.plate_speed;
        let mut e = world.spawn((plate, PlateForce::default(), Name::new(name)));
        if measured {
            e.insert(Measured);
        }
        if let Some(program) = SpeedProgram::of_approach(&speed, normal, 0.5) {
            plate.velocity = Vector::ZERO;
            e.insert((plate, program));
        }
    }
}

impl SpeedProgram {
    /// The program of `speed`'s approach (`None` for [`Approach::Constant`]) for a plate along
    /// `direction` that moves at `share` of the closing speeds: one half for each of the two
    /// Brazilian plates, 1 for the closing itself (the step estimate of `perigrain check`).
    pub fn of_approach(speed: &PlateSpeed, direction: Vector, share: Real) -> Option<Self> {
        let Approach::Fast {
            speed: fast,
            ramp,
            slow_at_load,
            on_first_break,
            between,
            final_at_load,
            intense,
        } = speed.approach
        else {
            return None;
        };
        let mut program = SpeedProgram::new(
            direction,
            share * fast,
            share * speed.plate_speed,
            ramp * speed.transit_time,
            slow_at_load * speed.splitting_load,
        );
        program.on_first_break = on_first_break;
        if let Some(v) = between {
            program.between = share * v;
            program.intense_breaks = (intense * speed.diametral_cut as f64).ceil().max(1.0) as u64;
            program.window = speed.transit_time;
            program.final_at_force = final_at_load * speed.splitting_load;
        }
        Some(program)
    }
}

/// Records the measured plate's normal force, the other plates' as the reaction, and the plates'
/// closing (the sum of every plate's travel along its normal) every step, so the peak is exact;
/// and the plates' work on the body, from their power `Σ F_n·(v·n)` (each plate moves along its
/// normal, so the tangential forces do no work on the body through it).
pub fn record_plates(
    clock: Res<Clock>,
    mut recorder: ResMut<Recorder>,
    plates: Query<(&Plate, &PlateForce, Has<Measured>)>,
) {
    let (mut force, mut reaction, mut travel) = (0.0, 0.0, 0.0);
    let (mut tangential, mut tangential_abs, mut power) = (0.0, 0.0, 0.0);
    for (plate, f, measured) in &plates {
        travel += plate.travel();
        power += f.normal * plate.velocity.dot(plate.normal);
        if measured {
            force += f.normal;
            tangential += f.tangential;
            tangential_abs += f.tangential_abs;
        } else {
            reaction += f.normal;
        }
    }
    recorder.add_power(power, clock.dt);
    recorder.record_sample(ForceSample {
        step: clock.step,
        time: clock.time,
        displacement: travel,
        force,
        reaction,
        tangential,
        tangential_abs,
    });
}
