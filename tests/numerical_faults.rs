//! Numerical faults stop a run with a reason that names the step, and the CLI keeps the outputs,
//! marked failed.

mod common;

use perigrain::prelude::*;

#[test]
fn a_time_step_above_the_stability_limit_is_caught_as_a_numerical_failure() {
    let mut scene = common::ok_scene("small_intact.ron");
    // Bonds that do not break, so the instability cannot pass for fracture (with breakable bonds
    // it breaks them and ends as a force drop: which is why a scene cannot ask for such a dt).
    scene.material.fracture = perigrain::scene::Fracture::CriticalStretch(0.99);
    let mut sim = Sim::from_scene(&scene).unwrap();
    // What a scene can no longer ask for (validation refuses it): 2.5 times the stability limit.
    let dt_crit = sim.derived().dt_critical;
    sim.world.resource_mut::<Clock>().dt = 2.5 * dt_crit;
    let reason = sim.run();
    assert_eq!(reason, EndReason::NumericalFailure);
    let status = sim.world.resource::<Status>();
    let msg = status.failure.clone().unwrap();
    assert!(msg.contains("step") && msg.contains("time step"), "{msg}");
    // Caught long before the step cap: the blow-up is exponential.
    assert!(
        sim.clock().step < 5_000,
        "caught only at step {}",
        sim.clock().step
    );
}

#[test]
fn a_failed_run_exits_1_and_keeps_its_outputs_marked_failed() {
    let out = common::temp_dir("failed-run");
    let scene_path = out.join("runaway.ron");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/ok/small_intact.ron"
    ))
    .unwrap()
    // Nodes launched at 10 km/s, twice the bar wave speed: what only a broken time step or
    // contact produces, caught at the first step as runaway motion.
    .replace(
        "loading: Brazilian(plate_speed: 1.0)",
        "loading: Pulse(velocity: 1e4, width: 0.002, centre: 0.0)",
    );
    std::fs::write(&scene_path, text).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args([
            "run",
            scene_path.to_str().unwrap(),
            "--out",
            out.join("run").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["status"], "failed");
    assert_eq!(summary["end_reason"], "numerical_failure");
    assert!(out.join("run/force.csv").exists() && out.join("run/damage.png").exists());
}

/// A free 41 × 41 block set moving by a velocity pulse, with bonds that cannot break, no damping
/// and no contact: nothing but the bonds and the time step.
fn free_block_on(lattice: &str) -> Scene {
    perigrain::scene::from_str(&format!(
        "Scene(version: 2, name: \"free_block\",
            body: Rect(width: 0.0041, height: 0.0041, spacing: 0.0001, horizon_factor: 3.015,
                lattice: {lattice}),
            material: (youngs_modulus: 70e9, density: 2500.0, fracture: CriticalStretch(0.99)),
            loading: Pulse(velocity: 1.0, width: 0.002, centre: 0.0),
            contact: (stiffness: 0.0), damping: (ratio: 0.0),
            stop: (force_below_peak_fraction: None, max_plate_travel: None, max_steps: 3000))",
    ))
    .unwrap()
}

#[test]
fn the_stability_limit_is_the_grids_own_to_within_three_percent() {
    // `dt_critical` is 2/ω_max of the grid (1.67 times the Silling–Askari bound). Just below it
    // the motion stays bounded; 3% above, the highest mode grows 1.6-fold a step from round-off
    // and passes half the bar wave speed within the 3 000 steps.
    for (lattice, factor, stable) in [
        ("Square", 0.97, true),
        ("Square", 1.03, false),
        ("Triangular", 0.97, true),
        ("Triangular", 1.03, false),
    ] {
        let mut sim = Sim::from_scene(&free_block_on(lattice)).unwrap();
        let d = sim.derived().clone();
        assert!(d.dt_critical > 1.4 * d.dt_silling_askari, "{d:?}");
        sim.world.resource_mut::<Clock>().dt = factor * d.dt_critical;
        let reason = sim.run();
        if stable {
            assert_eq!(
                reason,
                EndReason::MaxSteps,
                "{lattice}: at {factor} dt_crit"
            );
            let vmax = sim
                .body()
                .0
                .vel
                .iter()
                .map(|v| v.length())
                .fold(0.0, f64::max);
            assert!(
                vmax < 2.0,
                "{lattice}: at {factor} dt_crit: {vmax} m/s (the pulse is 1 m/s)"
            );
        } else {
            assert_eq!(
                reason,
                EndReason::NumericalFailure,
                "{lattice}: at {factor} dt_crit"
            );
        }
    }
}
