//! The step count `perigrain check` predicts (`scene::estimate_duration`, the loading's
//! `LoadingSpec::duration`: for a Brazilian test the plates' speed program on a model of the
//! force and of the breaking, for an impact an intact rebound, for the Kalthoff–Winkler test the
//! projectile's travel) against real runs.

mod common;

use perigrain::prelude::*;
use perigrain::scene::{Body, Derived, ImpactSpec, Loading, estimate_duration};

/// Steps of `scenes/brazilian.ron` at 256 nodes per diameter, run with this engine (README § What
/// a run prints; a run takes 8 s on 2 cores, too long for the suite).
const DEFAULT_SCENE_STEPS: f64 = 5_204.0;
/// The largest relative error allowed: the estimate assumes the reference population's mean
/// strength, and one sample scatters around it by ±15% (docs/study-256-square).
const TOLERANCE: f64 = 0.3;

fn estimated(scene: &Scene) -> f64 {
    estimate_duration(scene, &Derived::new(scene))
        .expect("a Brazilian test")
        .steps as f64
}

fn at_resolution(mut scene: Scene, n: u32) -> Scene {
    let Body::Disk {
        nodes_per_diameter, ..
    } = &mut scene.body
    else {
        panic!("a disk");
    };
    *nodes_per_diameter = n;
    scene
}

fn assert_close(what: &str, estimate: f64, real: f64) {
    let error = estimate / real - 1.0;
    assert!(
        error.abs() < TOLERANCE,
        "{what}: estimated {estimate} steps, ran {real} ({:+.0}%)",
        100.0 * error
    );
}

#[test]
fn the_default_scene_is_estimated_within_30_percent() {
    let scene = common::shipped_scene("brazilian.ron");
    // 5 075 against 5 204 (4 546 with the earlier post-peak of 5 transit times; at the step of 0.7: 5 844 against 6 612; at 3.015 dx: 8 506 against 8 682); the constant-speed figure, travel over the final speed, said 47 535
    // when the run took 10 043.
    assert_close("brazilian.ron", estimated(&scene), DEFAULT_SCENE_STEPS);
}

#[test]
fn runs_at_64_nodes_per_diameter_take_the_estimated_steps() {
    // The default scene (fast approach, defects) and the defect-free one (constant 1 m/s) at a
    // quarter of the resolution: the same programs in time, under a second each.
    for name in ["brazilian.ron", "brazilian_intact.ron"] {
        let scene = at_resolution(common::shipped_scene(name), 64);
        let mut sim = Sim::from_scene(&scene).unwrap();
        assert_eq!(sim.run(), EndReason::ForceDrop, "{name}");
        assert_close(name, estimated(&scene), sim.clock().step as f64);
    }
}

/// Steps of `scenes/impact.ron` (40 m/s at 64 nodes per diameter), run with this engine: the
/// particle is pulverized, and its debris keeps touching the wall long after the rebound.
const IMPACT_SCENE_STEPS: u64 = 4_275;

/// The steps of an impact's quiet window, as the loading counts them.
fn impact_window(scene: &Scene) -> u64 {
    let Loading::Impact(ImpactSpec {
        settle_transits, ..
    }) = scene.loading
    else {
        panic!("an impact");
    };
    let d = Derived::new(scene);
    (settle_transits * d.transit_time / d.dt).ceil() as u64
}

#[test]
fn an_intact_rebound_runs_the_estimated_steps() {
    // At 1 and 2 m/s the small disk breaks nothing or a few bonds, so the run ends on the first
    // quiet window after the contact. The end moves by whole windows, so one window is the
    // tolerance: the model's contact time is within 8% of the measured one (the doc of
    // `rebound_duration`), which moves the end by a window where the contact ends near a
    // window's end. Both runs end in the estimated window.
    for speed in [1.0, 2.0] {
        let mut scene = common::ok_scene("impact_small.ron");
        let Loading::Impact(ImpactSpec { speed: v, .. }) = &mut scene.loading else {
            panic!("an impact");
        };
        *v = speed;
        let e = estimate_duration(&scene, &Derived::new(&scene)).expect("an impact on a disk");
        assert!(e.at_least, "an impact's estimate is an intact rebound's");
        let mut sim = Sim::from_scene(&scene).unwrap();
        assert_eq!(sim.run(), EndReason::Separated, "{speed} m/s");
        let ran = sim.clock().step;
        let window = impact_window(&scene);
        assert!(
            ran.abs_diff(e.steps) <= window,
            "{speed} m/s: estimated {} steps, ran {ran} (windows of {window})",
            e.steps
        );
    }
}

#[test]
fn the_shipped_impact_scene_runs_at_least_its_estimate() {
    // The estimate is the intact rebound's (675 steps: the contact, then a quiet window); the
    // shipped scene pulverizes its particle, whose debris touches the wall for 4 275 steps. No
    // model of the debris is simple enough to be worth it, so the figure is a lower bound, and
    // `check` says "at least about".
    let scene = common::shipped_scene("impact.ron");
    let e = estimate_duration(&scene, &Derived::new(&scene)).expect("an impact on a disk");
    let window = impact_window(&scene);
    assert!(e.at_least && e.end_time.is_finite());
    assert!(
        (2 * window..=IMPACT_SCENE_STEPS).contains(&e.steps),
        "estimated {} steps: at least the contact's window and a quiet one (windows of {window}), \
         at most the {IMPACT_SCENE_STEPS} run",
        e.steps
    );
}

#[test]
fn a_kalthoff_winkler_test_ends_at_the_estimated_travel() {
    // The projectile moves at its speed from the first step, so the travel fixes the step.
    let scene = common::ok_scene("kalthoff_winkler_small.ron");
    let e = estimate_duration(&scene, &Derived::new(&scene)).expect("a travel to stop at");
    let mut sim = Sim::from_scene(&scene).unwrap();
    assert_eq!(sim.run(), EndReason::PlateTravel);
    assert_eq!(sim.clock().step, e.steps);
}
