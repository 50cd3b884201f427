//! Fines and the smallest fragment: `output.min_fragment_nodes` moves small sets of intact nodes
//! from the fragments to the fines, and nothing else.

mod common;

use common::ok_scene;
use perigrain::prelude::*;

#[test]
fn a_minimum_fragment_size_moves_small_sets_to_the_fines() {
    let mut scene = ok_scene("small_defective.ron");
    let mut sim = Sim::from_scene(&scene).unwrap();
    sim.run();
    // A low damage threshold marks the crack's whole process zone, and leaves islands of
    // intact nodes in it.
    let t = 0.05;
    let body = sim.body_entity();
    let all = perigrain::analysis::results(&sim.world, body, t, 1);
    let big = perigrain::analysis::results(&sim.world, body, t, 5);
    // What the scene's option gives is what the analysis gives with it.
    scene.output.damage_threshold = t;
    scene.output.min_fragment_nodes = 5;
    let mut rerun = Sim::from_scene(&scene).unwrap();
    rerun.run();
    assert_eq!(rerun.results().fragments, big.fragments);
    let small: Vec<usize> = all
        .fragments
        .sizes
        .iter()
        .copied()
        .filter(|&s| s < 5)
        .collect();
    assert!(
        !small.is_empty(),
        "the run should leave some debris: {:?}",
        all.fragments.sizes
    );
    assert_eq!(big.fragments.count(), all.fragments.count() - small.len());
    let moved = small.iter().sum::<usize>() as f64 / all.fragments.node_count as f64;
    let fines = big.fragments.fines_fraction() - all.fragments.fines_fraction();
    assert!((fines - moved).abs() < 1e-12, "{fines} vs {moved}");
    // The fines with every set counted are the crack nodes alone.
    let cracked = all.fragments.label.iter().filter(|&&l| l < 0).count() as f64
        / all.fragments.node_count as f64;
    assert!((all.fragments.fines_fraction() - cracked).abs() < 1e-12);
}
