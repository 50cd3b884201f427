//! Shear between two plates (`loading::shear`), stepped headless: the servo holds the normal
//! force, a strong block slides at Coulomb's force at a fast and a slow speed, determinism.

mod common;

use common::{ok_scene, shipped_scene, with_threads};
use perigrain::loading::history::LoadingHistory;
use perigrain::loading::shear::{ShearPhase, ShearPlate};
use perigrain::prelude::*;
use perigrain::scene::Loading;
use perigrain::scene::ShearSpec;

/// Column `name` of the rows of `shear.csv` recorded while shearing, over the last `fraction`
/// of the shearing (the start-up transient left out).
fn shearing_column(sim: &Sim, name: &str, fraction: f64) -> Vec<f64> {
    let h = sim.world.resource::<LoadingHistory>();
    let col = |n: &str| h.columns.iter().position(|c| *c == n).unwrap();
    let (k, on) = (col(name), col("shearing"));
    let rows: Vec<&Vec<f64>> = h.rows.iter().filter(|r| r[on] == 1.0).collect();
    let skip = ((1.0 - fraction) * rows.len() as f64) as usize;
    rows[skip..].iter().map(|r| r[k]).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn block(shear_speed: f64) -> Scene {
    let mut s = ok_scene("shear_block.ron");
    let Loading::Shear(ShearSpec { shear_speed: v, .. }) = &mut s.loading else {
        panic!("a shear scene");
    };
    *v = shear_speed;
    s
}

#[test]
fn the_normal_force_holds_its_set_value_while_shearing() {
    let scene = ok_scene("shear_small.ron");
    let Loading::Shear(ShearSpec { normal_force, .. }) = scene.loading else {
        panic!("a shear scene");
    };
    let mut sim = Sim::from_scene(&scene).unwrap();
    assert_eq!(sim.run(), EndReason::PlateTravel);
    let normal = shearing_column(&sim, "normal_force", 1.0);
    assert!(
        normal.len() > 100,
        "{} samples while shearing",
        normal.len()
    );
    let worst = normal
        .iter()
        .map(|f| (f / normal_force - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "normal force while shearing: {} samples, largest deviation {:.3}%",
        normal.len(),
        100.0 * worst
    );
    // The servo corrects the force within a few transit times (measured: 1.0% at worst on this
    // rolling disk); 2.5% leaves room for the waves without hiding a servo that does not hold.
    assert!(
        worst < 0.025,
        "normal force off its set value by {worst:.4}"
    );
}

#[test]
fn a_strong_block_slides_at_mu_times_the_normal_force() {
    // At 4 m/s each interface slips at about 2 m/s: every node in contact past its spring's
    // elastic range (μ·f_n/k_t, a fraction of a micrometre) carries μ·f_n.
    let scene = block(4.0);
    let mut sim = Sim::from_scene(&scene).unwrap();
    let x0 = centre_x(&sim);
    assert_eq!(sim.run(), EndReason::PlateTravel);
    let shear = shearing_column(&sim, "shear_force", 0.5);
    let normal = shearing_column(&sim, "normal_force", 0.5);
    let ratio = mean(&shear) / mean(&normal);
    let travel = shearing_column(&sim, "shear_travel", 1.0);
    let slid = centre_x(&sim) - x0;
    let plate = *travel.last().unwrap();
    eprintln!(
        "block at 4 m/s: shear/normal {ratio:.4} (μ = {}), block moved {slid:.3e} m of the plate's {plate:.3e} m",
        scene.contact.friction
    );
    // Steady sliding: the shear force is μ·F_n; 2% covers the waves the sliding excites.
    assert!(
        (ratio / scene.contact.friction - 1.0).abs() < 0.02,
        "shear/normal = {ratio}"
    );
    // The same μ and normal force on both faces: the block slides on both, sticking to neither.
    assert!(
        slid > 0.1 * plate && slid < 0.9 * plate,
        "block moved {slid} of {plate}"
    );
    assert_eq!(sim.results().broken_bonds, 0);
}

#[test]
fn slow_sliding_is_coulomb_too() {
    // At 1 m/s each face slips at about 0.5 m/s. The purely viscous law this engine had before
    // carried η·2·sqrt(k_c·m)·v/2 per node there, 0.27·F_n in all (5.5 of 20 kN/m), since its
    // Coulomb cap needed each face to slip at about 0.9 m/s; with the tangential springs every
    // sliding node carries μ·f_n at any speed.
    let scene = block(1.0);
    let mut sim = Sim::from_scene(&scene).unwrap();
    assert_eq!(sim.run(), EndReason::PlateTravel);
    let shear = mean(&shearing_column(&sim, "shear_force", 0.5));
    let normal = mean(&shearing_column(&sim, "normal_force", 0.5));
    let (contacts, sliding) = {
        let mut q = sim.world.query::<(&ShearPlate, &PlateForce)>();
        let f = q.iter(&sim.world).next().unwrap().1;
        (f.contacts, f.sliding)
    };
    let ratio = shear / normal;
    eprintln!("block at 1 m/s: shear/normal {ratio:.4}, {sliding} of {contacts} contacts sliding");
    // The same 2% as at 4 m/s (the waves the sliding excites).
    assert!(
        (ratio / scene.contact.friction - 1.0).abs() < 0.02,
        "shear/normal = {ratio}"
    );
}

fn centre_x(sim: &Sim) -> f64 {
    let (nodes, _) = sim.body();
    nodes.pos.iter().map(|p| p.x).sum::<f64>() / nodes.len() as f64
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let scene = ok_scene("shear_small.ron");
    let hash = |n| {
        with_threads(n, || {
            let mut sim = Sim::from_scene(&scene).unwrap();
            sim.run_steps(3500);
            let shearing = {
                let mut q = sim.world.query::<&ShearPhase>();
                q.iter(&sim.world).next().unwrap().shearing_since.is_some()
            };
            (sim.state_hash(), shearing)
        })
    };
    let (one, two) = (hash(1), hash(2));
    assert!(
        one.1,
        "not shearing yet: the test would not cover the shear phase"
    );
    assert_eq!(one, two, "state hashes differ between 1 and 2 threads");
}

#[test]
fn the_shipped_scene_is_valid_and_small() {
    let s = shipped_scene("shear.ron");
    let sim = Sim::from_scene(&s).unwrap();
    assert!(sim.body().0.len() < 5000);
}
