//! Impact on a rigid wall (`loading::impact`), stepped headless on a 32-node disk without
//! damping: breakage below and above the threshold speed, the energy balance, determinism.

mod common;

use common::{ok_scene, shipped_scene, with_threads};
use perigrain::loading::impact;
use perigrain::prelude::*;
use perigrain::scene::ImpactSpec;
use perigrain::scene::Loading;

/// The small impact scene at `speed` (m/s).
fn at_speed(speed: f64) -> Scene {
    let mut s = ok_scene("impact_small.ron");
    let Loading::Impact(ImpactSpec { speed: v, .. }) = &mut s.loading else {
        panic!("an impact scene");
    };
    *v = speed;
    s
}

/// Runs to the end and returns the sim and its summary figures.
fn run(scene: &Scene) -> (Sim, Vec<(&'static str, f64)>) {
    let mut sim = Sim::from_scene(scene).unwrap();
    let reason = sim.run();
    assert_eq!(reason, EndReason::Separated, "{}", scene.name);
    let figures = impact::summary(&sim.world);
    (sim, figures)
}

fn figure(figures: &[(&'static str, f64)], name: &str) -> f64 {
    figures.iter().find(|f| f.0 == name).unwrap().1
}

#[test]
fn below_the_threshold_the_particle_rebounds_whole() {
    // 2 m/s: the contact strain v/c ≈ 4e-4 stays under s0 = 7e-4 of this resolution.
    let (sim, f) = run(&at_speed(2.0));
    let r = sim.results();
    eprintln!(
        "2 m/s: {} fragments, {} broken bonds, restitution {:.5}",
        r.fragments.count(),
        r.broken_bonds,
        figure(&f, "restitution")
    );
    assert_eq!(r.fragments.count(), 1, "the particle broke at 2 m/s");
    // Hardly a bond lost (the first contact row may lose a few): the damage stays local.
    assert!(r.broken_bonds < 20, "{} bonds broke", r.broken_bonds);
    // An elastic rebound off a cushion much slower than the waves keeps nearly all its speed.
    assert!(figure(&f, "restitution") > 0.99, "{f:?}");
}

#[test]
fn well_above_the_threshold_the_particle_shatters() {
    // 20 m/s, five times the largest speed at which this disk survives (measured with the
    // circular contact surface: 9 fragments, mean area ratio 0.015, restitution 0.58; at 40 m/s
    // the disk is mostly dust, 3 fragments above the flood fill's size).
    let (sim, f) = run(&at_speed(20.0));
    let r = sim.results();
    eprintln!(
        "20 m/s: {} fragments, mean area ratio {:.4}, restitution {:.3}",
        r.fragments.count(),
        r.mean_fragment_area_ratio(),
        figure(&f, "restitution")
    );
    assert!(
        r.fragments.count() >= 4,
        "{} fragments",
        r.fragments.count()
    );
    assert!(r.mean_fragment_area_ratio() < 0.1);
    // Fracture and friction take energy: the centre rebounds slower than it came (0.999 below
    // the threshold).
    assert!(figure(&f, "restitution") < 0.75, "{f:?}");
}

#[test]
fn energy_is_balanced_without_damping() {
    // The balance K0 = K + U + C + D_friction + D_damping + G_broken. Without fracture it is the
    // integrator's (trapezoidal work, O(dt²)): within 1e-4. With fracture a bond that passes s0
    // in a step releases its energy at its (larger) stretch of that step, more than the work to
    // failure counted: the error is that overshoot, measured at 0.2–0.7% of K0 from 8 to 40 m/s
    // at 32 and 64 nodes per diameter with the grid's contact outline, 1.2% at 8 m/s with the
    // circular one (more bonds break near the contact); the bound is 2%.
    for (speed, bound) in [(2.0, 1e-4), (8.0, 2e-2), (20.0, 2e-2)] {
        let (sim, f) = run(&at_speed(speed));
        let err = figure(&f, "energy_balance_error");
        let (fracture, friction) = (
            figure(&f, "fracture_energy_dissipated"),
            figure(&f, "friction_dissipated"),
        );
        eprintln!(
            "{speed} m/s: balance error {err:.3e}, K0 {:.4} J/m, K {:.4}, fracture {fracture:.4}, \
             friction {friction:.4}, spring {:.2e}, broken {}",
            figure(&f, "impact_energy"),
            figure(&f, "kinetic_energy"),
            figure(&f, "contact_spring_energy"),
            sim.results().broken_bonds
        );
        assert!(err.abs() < bound, "{speed} m/s: balance error {err:e}");
        assert!(friction >= 0.0 && fracture >= 0.0);
        // Once separated no spring is loaded, and the elastic penalty gave back what it took.
        assert_eq!(figure(&f, "contact_spring_energy"), 0.0);
        assert!(
            figure(&f, "contact_normal_work").abs() < 1e-3 * figure(&f, "impact_energy"),
            "{f:?}"
        );
        if speed > 2.0 {
            assert!(fracture > 0.0, "no fracture energy at {speed} m/s");
        }
    }
}

/// The 8 m/s impact at 30° from the wall's normal, spinning at 2000 rad/s.
fn oblique() -> Scene {
    let mut s = at_speed(8.0);
    if let Loading::Impact(ImpactSpec { angle, spin, .. }) = &mut s.loading {
        *angle = 30.0;
        *spin = 2000.0;
    }
    s
}

#[test]
fn an_oblique_spinning_impact_balances_its_energy_too() {
    // Friction works while the contact sticks and slides: the tangential branch of the ledger,
    // whose springs store energy (counted as contact energy) and give it back. On an unbreakable
    // disk the balance is the integrator's (measured 6e-6; within 1e-4 as at 2 m/s).
    let mut strong = oblique();
    strong.material.fracture = perigrain::scene::Fracture::CriticalStretch(0.5);
    let (_, f) = run(&strong);
    let err = figure(&f, "energy_balance_error");
    eprintln!(
        "oblique, unbreakable: balance error {err:.3e}, friction {:.4} of K0 {:.4}",
        figure(&f, "friction_dissipated"),
        figure(&f, "impact_energy")
    );
    assert!(err.abs() < 1e-4, "balance error {err:e}");
    assert!(figure(&f, "friction_dissipated") > 0.01 * figure(&f, "impact_energy"));
    // With fracture the overshoot of the breaking bonds adds its error, as in the normal impact
    // (measured 1.15% with friction 0.5, 0.78% without): the same 2% bound.
    let (_, f) = run(&oblique());
    let err = figure(&f, "energy_balance_error");
    eprintln!(
        "oblique: balance error {err:.3e}, friction {:.4} of K0 {:.4}",
        figure(&f, "friction_dissipated"),
        figure(&f, "impact_energy")
    );
    assert!(err.abs() < 2e-2, "balance error {err:e}");
    assert!(figure(&f, "friction_dissipated") > 0.01 * figure(&f, "impact_energy"));
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let scene = at_speed(20.0);
    let hash = |n| {
        with_threads(n, || {
            let mut sim = Sim::from_scene(&scene).unwrap();
            sim.run_steps(600);
            (sim.state_hash(), sim.results().broken_bonds)
        })
    };
    let (one, two) = (hash(1), hash(2));
    assert!(one.1 > 0, "nothing broke: the test would not cover failure");
    assert_eq!(one, two, "state hashes differ between 1 and 2 threads");
}

#[test]
fn the_shipped_scene_is_valid_and_small() {
    let s = shipped_scene("impact.ron");
    let sim = Sim::from_scene(&s).unwrap();
    assert!(sim.body().0.len() < 5000);
}

#[test]
fn a_grazing_angle_is_refused_naming_the_field() {
    let mut s = at_speed(8.0);
    if let Loading::Impact(ImpactSpec { angle, .. }) = &mut s.loading {
        *angle = 90.0;
    }
    match s.validate() {
        Err(SceneError::Invalid { field, .. }) => assert_eq!(field, "loading.Impact.angle"),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_disk_meeting_the_wall_with_its_circle_starts_without_overlap() {
    // The shipped impact scene's disk (triangular lattice, `contact.surface: Circle`, so the
    // edge nodes reach out to the circle), defect-free, at 1 m/s and 48 nodes per diameter: an
    // elastic rebound off a wall much softer than the waves. When the wall stood half a spacing
    // below the lowest node (until 2026-12-17), the edge nodes of the bottom chord started
    // inside it and their springs threw the disk off: 96% of its bonds broke, it flew back at 17
    // times its speed and the balance was out by 500 K0.
    let mut s = shipped_scene("impact.ron");
    s.defects = perigrain::scene::Defects::None;
    if let perigrain::scene::Body::Disk {
        nodes_per_diameter, ..
    } = &mut s.body
    {
        *nodes_per_diameter = 48;
    }
    let Loading::Impact(ImpactSpec { speed, .. }) = &mut s.loading else {
        panic!("an impact scene");
    };
    *speed = 1.0;
    let (sim, f) = run(&s);
    let r = sim.results();
    assert_eq!((r.fragments.count(), r.broken_bonds), (1, 0), "{f:?}");
    assert!(figure(&f, "restitution") > 0.99, "{f:?}");
    // The elastic penalty gives back what it took: no work, no energy made.
    let k0 = figure(&f, "impact_energy");
    assert!(figure(&f, "contact_normal_work").abs() < 1e-3 * k0, "{f:?}");
    assert!(figure(&f, "energy_balance_error").abs() < 1e-4, "{f:?}");
}
