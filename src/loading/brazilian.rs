//! The Brazilian test: diametral compression of a disk between two rigid plates closing
//! symmetrically (the plates' motion and speed programs are in [`super::plates`]).

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use super::plates::{PlatesPlugin, SpeedProgram};
use super::{Figures, Invalid, LoadingSpec, SceneFacts, SpawnAt, invalid, positive};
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

    /// The plate travel to the defect-free splitting load over the plate speed: the disk's
    /// elastic closing `2·s0·D` plus the flattening of the two contact arcs (Hertz-like, `a` the
    /// half-width of the arc under the splitting load).
    fn loading_time(&self, f: &Figures) -> Option<f64> {
        let (diameter, e) = (f.facts.size, f.facts.youngs_modulus);
        let s0 = f.critical_stretch;
        let force = f.splitting_load;
        let k = f.facts.contact_stiffness * e / diameter;
        let travel = if k > 0.0 {
            let a = (1.5 * force * 0.5 * diameter / k)
                .cbrt()
                .min(0.5 * diameter);
            2.0 * s0 * diameter + 2.0 * a * a / diameter
        } else {
            2.0 * s0 * diameter
        };
        Some(travel / self.plate_speed)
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
