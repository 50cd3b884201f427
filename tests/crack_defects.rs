//! Defects with `modulus_ratio: 0` are cracks: every bond crossing one has no stiffness, every
//! other bond keeps the material's, and the stable time step is the intact grid's (cutting only
//! removes stiffness).

mod common;

use perigrain::discretize::segments_cross;
use perigrain::prelude::*;
use perigrain::scene::{DefectSpec, Defects};

#[test]
fn a_zero_ratio_defect_cuts_exactly_the_bonds_crossing_it() {
    let mut scene = common::ok_scene("small_intact.ron");
    // Off the grid lines (dx = 0.3125 mm), so no bond end lies on the segment.
    let (a, b) = ((-0.0021, 0.00016), (0.0019, 0.00047));
    scene.defects = Defects::List(vec![DefectSpec {
        a,
        b,
        modulus_ratio: 0.0,
    }]);
    let intact_dt = Sim::from_scene(&common::ok_scene("small_intact.ron"))
        .unwrap()
        .derived()
        .dt;
    let sim = Sim::from_scene(&scene).unwrap();
    assert_eq!(sim.derived().dt, intact_dt);
    let k = sim.derived().bond_stiffness;
    let (nodes, bonds) = sim.body();
    let (a, b) = (Vector::from(a), Vector::from(b));
    let (mut cut, mut crossing) = (0, 0);
    for i in 0..nodes.len() {
        for h in bonds.row(i) {
            let j = bonds.neighbor[h] as usize;
            let crosses = segments_cross(nodes.ref_pos[i], nodes.ref_pos[j], a, b);
            crossing += usize::from(crosses);
            cut += usize::from(bonds.stiffness[h] == 0.0);
            let want = if crosses { 0.0 } else { k };
            assert_eq!(bonds.stiffness[h], want, "bond {i}-{j}");
            assert!(bonds.intact[h], "a cut bond is not a broken one");
        }
    }
    assert!(bonds.stiffness_is_symmetric());
    // A 4 mm crack across a 3.015·dx horizon cuts about 18 bonds per spacing of its length
    // (12.8 spacings), each counted from both ends.
    assert_eq!(cut, crossing);
    assert!((2 * 180..2 * 280).contains(&cut), "{cut} half-bonds cut");
}

/// `small_defective.ron` with its random population's modulus ratio `N(mean, std)`.
fn with_modulus(mean: f64, std: f64) -> perigrain::scene::Scene {
    let mut scene = common::ok_scene("small_defective.ron");
    let Defects::Random { modulus_ratio, .. } = &mut scene.defects else {
        panic!("small_defective.ron has a random population");
    };
    modulus_ratio.mean = mean;
    modulus_ratio.std = std;
    scene
}

#[test]
fn random_cracks_are_accepted_and_draws_never_stiffen_bonds() {
    let cracks = with_modulus(0.0, 0.0);
    perigrain::scene::from_str(&perigrain::checkpoint::scene_text(&cracks)).unwrap();
    let sim = Sim::from_scene(&cracks).unwrap();
    assert!(sim.body().1.stiffness.contains(&0.0));
    // A mean of 1 with a wide spread: half the draws would exceed 1 and are clamped to it.
    let sim = Sim::from_scene(&with_modulus(1.0, 0.5)).unwrap();
    let k = sim.derived().bond_stiffness;
    let (_, bonds) = sim.body();
    assert!(bonds.stiffness.iter().all(|&s| s <= k));
    assert!(bonds.stiffness.iter().any(|&s| s < k));
}
