//! How the plates of the Brazilian test move: symmetric closing (no rigid-body motion of the
//! disk), the fast approach's speed program, and what it does to the peak force.

mod common;

use bevy_ecs::prelude::Has;
use common::ok_scene;
use perigrain::components::Measured;
use perigrain::loading::plates::SpeedProgram;
use perigrain::prelude::*;
use perigrain::resources::FailureStats;
use perigrain::scene::BrazilianSpec;
use perigrain::scene::{Approach, Loading};

fn with_approach(mut scene: Scene, plate_speed: f64, approach: Approach) -> Scene {
    scene.loading = Loading::Brazilian(BrazilianSpec {
        plate_speed,
        approach,
    });
    scene
}

/// Velocity of the measured (top) plate and of the other one.
fn plate_velocities(sim: &mut Sim) -> (Vector, Vector) {
    let mut q = sim.world.query::<(&Plate, Has<Measured>)>();
    let (mut top, mut bottom) = (Vector::ZERO, Vector::ZERO);
    for (p, measured) in q.iter(&sim.world) {
        if measured {
            top = p.velocity;
        } else {
            bottom = p.velocity;
        }
    }
    (top, bottom)
}

/// When the first programmed plate began to slow down.
fn slowing_since(sim: &mut Sim) -> Option<(f64, f64)> {
    let mut q = sim.world.query::<&SpeedProgram>();
    q.iter(&sim.world).next().unwrap().slowing_since
}

#[test]
fn plates_close_symmetrically_and_the_disk_does_not_translate() {
    let mut sim = Sim::from_scene(&ok_scene("small_intact.ron")).unwrap();
    let (top, bottom) = plate_velocities(&mut sim);
    // Closing speed 1 m/s, half of it at each plate, towards each other.
    assert_eq!(top, Vector::new(0.0, -0.5));
    assert_eq!(bottom, Vector::new(0.0, 0.5));
    // 700 steps: loaded, before the first bond breaks (before step 900; the test ends at 1 502).
    sim.run_steps(700);
    assert_eq!(sim.world.resource::<FailureStats>().broken_total, 0);
    let (nodes, _) = sim.body();
    let mass: f64 = nodes.mass.iter().sum();
    let momentum = nodes
        .vel
        .iter()
        .zip(&nodes.mass)
        .fold(Vector::ZERO, |p, (v, m)| p + *v * *m);
    // With one plate fixed the disk's centre would move at half the closing speed; here the
    // mean velocity is the residue of the asymmetric grid only (the disk is symmetric in y up to
    // rounding): under 1% of the plate speed.
    let mean = momentum / mass;
    assert!(mean.length() < 5e-3, "centre of mass velocity {mean:?}");
    // The recorded displacement is the plates' closing: both travels.
    let r = sim.world.resource::<Recorder>();
    let closing = r.last_displacement;
    let t = sim.clock().time;
    assert!(
        (closing - t).abs() < 1e-3 * t,
        "closing {closing} vs 1 m/s × {t}"
    );
}

#[test]
fn fast_approach_follows_its_program() {
    let scene = with_approach(
        ok_scene("small_defective.ron"),
        1.0,
        Approach::fast(8.0, 5.0),
    );
    let mut sim = Sim::from_scene(&scene).unwrap();
    let ramp = 5.0 * sim.derived().transit_time;
    let dt = sim.derived().dt;
    // Starts from rest.
    sim.step();
    let (top, bottom) = plate_velocities(&mut sim);
    assert!(top.y < 0.0 && top.y > -0.5, "first step speed {top:?}");
    assert_eq!(top, -bottom);
    // Reaches the approach speed (4 m/s per plate) after one ramp, before any bond breaks.
    sim.run_steps((ramp / dt).ceil() as u64 + 1);
    assert_eq!(sim.world.resource::<FailureStats>().broken_total, 0);
    assert_eq!(plate_velocities(&mut sim).0, Vector::new(0.0, -4.0));
    // Slows down once the first bond breaks (or half the estimated splitting load is reached) …
    while sim.world.resource::<FailureStats>().broken_total == 0 && sim.ended().is_none() {
        sim.step();
    }
    // The program reads the failure count at the start of the next step.
    sim.step();
    let since = slowing_since(&mut sim);
    assert!(since.is_some(), "the slow-down started");
    // … and holds 0.5 m/s per plate from one ramp later on.
    sim.run_steps((ramp / dt).ceil() as u64 + 1);
    if sim.ended().is_none() {
        assert_eq!(plate_velocities(&mut sim).0, Vector::new(0.0, -0.5));
    }
}

#[test]
fn fast_approach_keeps_the_peak_force_of_the_slow_test() {
    // The defective small disk at 48 nodes per diameter, eight particles (seeds 1–8), each loaded
    // at 1 m/s throughout and with a 4 m/s approach. Each speed change lasts 5 transit times; at
    // this size the peak comes after only ~50 transits, so an 8 m/s approach is still slowing
    // down when the disk fails (+6%): the approach must end well before the peak (README § Fewer
    // steps). One particle's peak moves by up to 3.5% between any two loadings (fracture is
    // path-dependent; measured sd 1.9%), so the limit is on the mean: measured +0.4% ± 0.7%
    // (s.e.), limit 2% (three standard errors); each particle within 5%.
    let run = |s: &Scene| {
        let mut sim = Sim::from_scene(s).unwrap();
        sim.run();
        let r = sim.results();
        (r.peak_force, sim.clock().step)
    };
    let (mut changes, mut slow_steps, mut fast_steps) = (Vec::new(), 0, 0);
    for seed in 1..=8 {
        let mut base = ok_scene("small_defective.ron");
        base.stop.max_steps = 100_000;
        base.seed = seed;
        let (slow, s_steps) = run(&with_approach(base.clone(), 1.0, Approach::Constant));
        let (fast, f_steps) = run(&with_approach(base, 1.0, Approach::fast(4.0, 5.0)));
        changes.push((fast - slow) / slow);
        (slow_steps, fast_steps) = (slow_steps + s_steps, fast_steps + f_steps);
    }
    let mean = changes.iter().sum::<f64>() / changes.len() as f64;
    eprintln!("peak changes {changes:.4?}, mean {mean:.4}, steps {slow_steps} → {fast_steps}");
    assert!(mean.abs() < 0.02, "mean peak change {mean} ({changes:?})");
    assert!(changes.iter().all(|c| c.abs() < 0.05), "{changes:?}");
    assert!(
        (fast_steps as f64) < 0.75 * slow_steps as f64,
        "steps {slow_steps} → {fast_steps}"
    );
}

#[test]
fn an_approach_slower_than_the_plate_speed_is_refused() {
    let scene = with_approach(ok_scene("small_intact.ron"), 2.0, Approach::fast(1.0, 5.0));
    let e = scene.validate().unwrap_err().to_string();
    assert!(e.contains("approach.Fast.speed"), "{e}");
    assert!(e.contains("at least the plate speed"), "{e}");
}

#[test]
fn scenes_that_cannot_be_quasi_static_are_warned_about() {
    // The 48-node disk does not resolve its defects (1.7 dx long, under the horizon): that
    // warning has its own tests (src/scene/warnings.rs) and is left out here.
    let warnings = |s: &Scene| {
        let mut w = perigrain::scene::warnings(s, Sim::from_scene(s).unwrap().derived());
        w.retain(|m| !m.contains("shorter than the horizon"));
        w
    };
    let fast = |speed: f64| Approach::fast(speed, 5.0);
    let small = ok_scene("small_defective.ron");
    // The 48-node disk: an 8 m/s approach peaks 6% high (its slow-down covers about a third of
    // the estimated travel), 4 m/s does not (measured, above).
    let w = warnings(&with_approach(small.clone(), 1.0, fast(8.0)));
    assert!(w.len() == 1 && w[0].contains("slow-down"), "{w:?}");
    assert!(warnings(&with_approach(small.clone(), 1.0, fast(4.0))).is_empty());
    // 200 m/s closes the plates in a few transit times.
    let w = warnings(&with_approach(small, 200.0, Approach::Constant));
    assert!(w.len() == 1 && w[0].contains("quasi-static"), "{w:?}");
    // The shipped default has nothing to warn about.
    let default = perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE).unwrap();
    assert!(warnings(&default).is_empty());
}

#[test]
fn without_the_first_break_trigger_the_approach_holds_until_the_load_threshold() {
    let scene = with_approach(ok_scene("small_defective.ron"), 1.0, {
        let mut a = Approach::fast(4.0, 5.0);
        if let Approach::Fast {
            slow_at_load,
            on_first_break,
            ..
        } = &mut a
        {
            (*slow_at_load, *on_first_break) = (0.3, false);
        }
        a
    });
    let mut sim = Sim::from_scene(&scene).unwrap();
    let threshold = 0.3 * sim.derived().splitting_load;
    while sim.world.resource::<FailureStats>().broken_total == 0 && sim.ended().is_none() {
        sim.step();
    }
    sim.step();
    // This defective disk breaks its first bonds below 30% of the defect-free splitting load.
    assert!(sim.world.resource::<Recorder>().last_force < threshold);
    assert!(
        slowing_since(&mut sim).is_none(),
        "slowed down at the first break"
    );
    while sim.world.resource::<Recorder>().last_force < threshold && sim.ended().is_none() {
        sim.step();
    }
    sim.step();
    assert!(
        slowing_since(&mut sim).is_some(),
        "no slow-down at the load threshold"
    );
}
