//! The Kalthoff–Winkler loading on a coarse plate (dx = 1 mm, 100 × 200 nodes): a crack leaves
//! each notch tip, after the compressive wave from the struck edge has reached it, at an angle
//! in the experiment's neighbourhood, and the two cracks mirror each other.

use std::path::Path;

use perigrain::prelude::*;

fn scene() -> Scene {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/ok/kalthoff_winkler_small.ron");
    perigrain::scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn figure(results: &[(&str, f64)], name: &str) -> f64 {
    results
        .iter()
        .find(|(k, _)| *k == name)
        .unwrap_or_else(|| panic!("no {name} in {results:?}"))
        .1
}

#[test]
fn a_crack_leaves_each_notch_tip_at_a_steep_angle() {
    let mut sim = Sim::from_scene(&scene()).unwrap();
    let reason = sim.run();
    assert_eq!(reason, EndReason::PlateTravel, "runs its 90 µs");
    let r = sim.loading_results();
    let (a0, a1) = (
        figure(&r, "crack_angle_deg_0"),
        figure(&r, "crack_angle_deg_1"),
    );
    let (t0, t1) = (
        figure(&r, "crack_start_us_0"),
        figure(&r, "crack_start_us_1"),
    );
    // The struck edge is 50 mm from the tips, and the strip between the notches carries the
    // push at the bar speed sqrt(E/ρ) = 4873 m/s: the tips are loaded after 10.3 µs (measured:
    // the cracks start at 10.4 µs; a rigid projectile held at 32 m/s loads them at once).
    for t in [t0, t1] {
        assert!(t > 9.5 && t < 30.0, "crack start {t} µs ({r:?})");
    }
    // Experiments: about 70°; bond-based peridynamics: 60–70°. The angle grows with the
    // resolution (measured: 36° at dx = 2 mm, 55° here, 67° at 0.5 mm, docs/ADDING_A_LOADING.md),
    // so the band is that of this grid.
    for a in [a0, a1] {
        assert!(a > 45.0 && a < 80.0, "crack angle {a}° ({r:?})");
    }
    // The scene is symmetric about y = 0 up to the lattice's rows.
    assert!((a0 - a1).abs() < 8.0, "{a0}° and {a1}°");
    assert!((t0 - t1).abs() < 3.0, "{t0} and {t1} µs");
}

#[test]
fn the_loading_reads_and_checks_its_fields() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/ok/kalthoff_winkler_small.ron"),
    )
    .unwrap();
    let bad = text.replace("speed: 32.0", "speed: -1.0");
    let e = perigrain::scene::from_str(&bad).unwrap_err().to_string();
    assert!(e.contains("loading.KalthoffWinkler.speed"), "{e}");
    let unknown = text.replace("speed: 32.0", "speed: 32.0, sped: 1.0");
    assert!(perigrain::scene::from_str(&unknown).is_err());
}

#[test]
fn a_resumed_run_has_the_bits_and_the_crack_starts_of_a_straight_run() {
    let scene = scene();
    let mut straight = Sim::from_scene(&scene).unwrap();
    straight.run();
    // Stopped after the cracks started (step 38 of 339), so the saved tips hold their steps.
    let mut first = Sim::from_scene(&scene).unwrap();
    first.run_steps(150);
    let bytes = perigrain::checkpoint::encode(&mut first, 150, 0.0);
    let mut resumed = Sim::from_scene(&scene).unwrap();
    perigrain::checkpoint::decode(&bytes, &mut resumed, Path::new("mem")).unwrap();
    resumed.run();
    assert_eq!(resumed.state_hash(), straight.state_hash());
    assert_eq!(resumed.loading_results(), straight.loading_results());
}
