//! Warnings: scenes that are valid but unlikely to measure what their user wants. Printed by
//! `perigrain check` and, before stepping, by `perigrain run`; never an error.

use super::{Approach, Derived, Loading, Scene};

/// Loading time under which a test cannot be quasi-static, in wave transit times `D/c`.
const MIN_LOADING_TRANSITS: f64 = 10.0;

/// Largest share of the estimated plate travel to the peak that the fast approach's slow-down
/// may cover: beyond it the disk fails while the plates are still fast (measured: an 8 m/s
/// approach at 48 nodes per diameter, whose slow-down covers about the whole travel, peaks 6%
/// high; README § Fewer steps).
const MAX_SLOW_DOWN_SHARE: f64 = 0.25;

/// The warnings of `scene`, whose derived quantities are `d`.
pub fn warnings(scene: &Scene, d: &Derived) -> Vec<String> {
    let mut out = Vec::new();
    let Some(t) = d.loading_time else {
        return out;
    };
    if t / d.transit_time < MIN_LOADING_TRANSITS {
        out.push(format!(
            "the loading time ({:.1} wave transit times at the final speed) is under {MIN_LOADING_TRANSITS}; the test is unlikely to be quasi-static: lower the speed",
            t / d.transit_time
        ));
    }
    if let Loading::Brazilian {
        plate_speed,
        approach: Approach::Fast { speed, ramp, .. },
    } = scene.loading
    {
        let travel = plate_speed * t;
        let slow_down = 0.5 * (speed + plate_speed) * ramp * d.transit_time;
        if slow_down > MAX_SLOW_DOWN_SHARE * travel {
            out.push(format!(
                "the fast approach's slow-down (from {speed} to {plate_speed} m/s over {ramp} transit times) closes the plates by {:.0}% of the estimated travel to the peak; the disk may fail before the plates are slow: lower approach.Fast.speed",
                100.0 * slow_down / travel
            ));
        }
    }
    out
}
