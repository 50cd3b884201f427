//! The step count `perigrain check` predicts (`scene::estimate_duration`: the plates' speed
//! program on a model of the force and of the breaking) against real runs.

mod common;

use perigrain::prelude::*;
use perigrain::scene::{Body, Derived, estimate_duration};

/// Steps of `scenes/brazilian.ron` at 256 nodes per diameter, run with this engine (README § What
/// a run prints; a run takes 8 s on 2 quiet cores, too long for the suite).
const DEFAULT_SCENE_STEPS: f64 = 10_043.0;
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
    // 8 719 against 10 043; the constant-speed figure, travel over the final speed, said 47 535.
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
