//! How many steps a Brazilian test will take, estimated before it runs (`perigrain check`).
//!
//! The model, in three parts:
//!
//! 1. **Force against closing.** The plates' closing at a force `f·F_s` (`F_s = 0.72·E·s0·D`, the
//!    defect-free splitting estimate of [`Derived::splitting_load`]) is the disk's compression
//!    `2·s0·D·f` plus both cushions' `2·a²/D`, `a = (1.5·f·F_s·(D/2)/K)^(1/3)`: the travel model of
//!    [`Derived::loading_time`], within 1% of `scenes/brazilian_intact.ron`'s measured closing up to
//!    0.6 of `F_s` and 7% high at its peak.
//! 2. **What breaks when**, as fractions of `F_s` (measured at 256 nodes per diameter, README
//!    § Fewer steps): a defect-free disk peaks at [`DEFECT_FREE_PEAK`] and breaks its first bond
//!    there; a disk holding defects (a non-empty list, or a random population with a positive
//!    mean count) peaks at [`DEFECTIVE_STRENGTH`] of that (the reference population's mean
//!    σ_t/σ_th at D/D0 ≥ 1, docs/study-256-square), breaks its first bond at [`FIRST_BREAK`] of its peak
//!    and breaks intensely from [`INTENSE_BREAK`] of its peak. Other populations are weaker or
//!    stronger: the estimate is for the reference one.
//! 3. **The plates' program**: the scene's own [`SpeedProgram`] (the one the run uses) is fed
//!    that force and those breaks and integrated in steps of a twentieth of a transit time; the
//!    test ends [`POST_PEAK_TRANSITS`] transit times after the peak (the crack crossing and the
//!    force dropping), or at `max_travel`, or at the step cap.
//!
//! For `scenes/brazilian.ron` it gives 8 719 steps against 10 043 run (−13%), and 22 840
//! against 21 186 for `scenes/brazilian_intact.ron` (+8%); at 64 nodes per diameter 1 348
//! against 1 573 and 3 435 against 3 637; at 128, 3 632 against 3 950 (`tests/step_estimate.rs`).
//! The constant-speed figure `check` printed before, the travel to `F_s` over the final speed,
//! said 47 535 for the default scene.

use super::{Defects, Derived, Loading, Scene};
use crate::loading::brazilian::PlateSpeed;
use crate::loading::plates::SpeedProgram;
use crate::math::Vector;
use crate::scene::BrazilianSpec;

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
/// Transit times `D/c` from the peak to the end on the force drop (5.2 in the default run, 3.9
/// in the defect-free one).
pub const POST_PEAK_TRANSITS: f64 = 5.0;

/// Integration steps per transit time.
const STEPS_PER_TRANSIT: f64 = 20.0;
/// The most integration steps: the step grows for slow tests so that the estimate stays cheap.
const MAX_STEPS: f64 = 200_000.0;

/// The estimate of one test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DurationEstimate {
    /// Force at the peak (N/m) that the estimate assumes.
    pub peak_force: f64,
    /// Time to the peak (s).
    pub peak_time: f64,
    /// Time to the end (s).
    pub end_time: f64,
    /// Steps to the end (at most the step cap).
    pub steps: u64,
}

/// The estimate for a Brazilian test; `None` for other loadings or values out of range.
pub fn estimate(scene: &Scene, d: &Derived) -> Option<DurationEstimate> {
    let Loading::Brazilian(BrazilianSpec {
        plate_speed,
        approach,
    }) = scene.loading
    else {
        return None;
    };
    let diameter = scene.body.size();
    let fs = d.splitting_load;
    let k = scene.contact.stiffness * scene.material.youngs_modulus / diameter;
    let s0 = d.critical_stretch;
    let travel = |f: f64| {
        let cushion = if k > 0.0 {
            let a = (1.5 * f * fs * 0.5 * diameter / k)
                .cbrt()
                .min(0.5 * diameter);
            2.0 * a * a / diameter
        } else {
            0.0
        };
        2.0 * s0 * diameter * f + cushion
    };
    // The force fraction at a closing `u`: travel is increasing in f.
    let fraction = |u: f64| {
        let (mut lo, mut hi) = (0.0, 4.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if travel(mid) < u { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    };
    let defective = match &scene.defects {
        Defects::None => false,
        Defects::List(list) => !list.is_empty(),
        Defects::Random {
            d_over_d0,
            count_at_d0,
            ..
        } => count_at_d0 * d_over_d0 * d_over_d0 > 0.0,
    };
    let (peak, first_break, intense) = if defective {
        let p = DEFECT_FREE_PEAK * DEFECTIVE_STRENGTH;
        (p, FIRST_BREAK * p, INTENSE_BREAK * p)
    } else {
        (DEFECT_FREE_PEAK, DEFECT_FREE_PEAK, DEFECT_FREE_PEAK)
    };
    let transit = d.transit_time;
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
    let cap = scene.stop.max_steps as f64 * d.dt;
    let max_travel = scene.stop.max_travel.unwrap_or(f64::INFINITY);
    let (mut t, mut u, mut broken, mut intense_fed) = (0.0, 0.0, 0u64, false);
    let mut peak_time = None;
    let end_time = loop {
        if peak_time.is_none() && u >= u_peak {
            peak_time = Some(t);
        }
        let ended_by_drop = scene.stop.force_below_peak_fraction.is_some()
            && peak_time.is_some_and(|tp| t >= tp + POST_PEAK_TRANSITS * transit);
        if ended_by_drop || u >= max_travel || t >= cap {
            break t.min(cap);
        }
        if t > 3.0 * MAX_STEPS * tau {
            return None;
        }
        let f = fraction(u);
        let mut broke = 0;
        if broken == 0 && f >= first_break {
            broke = 1;
        }
        if !intense_fed && f >= intense {
            intense_fed = true;
            // Without a between speed there is no intensity trigger (`u64::MAX`).
            broke += program
                .as_ref()
                .map_or(0, |p| p.intense_breaks.min(1 << 40));
        }
        broken += broke;
        let v = match &mut program {
            Some(p) => p.update(t + 0.5 * tau, broke, broken, f * fs),
            None => plate_speed,
        };
        u += v * tau;
        t += tau;
    };
    Some(DurationEstimate {
        peak_force: peak * fs,
        peak_time: peak_time.unwrap_or(end_time),
        end_time,
        steps: ((end_time / d.dt).ceil() as u64).min(scene.stop.max_steps),
    })
}
