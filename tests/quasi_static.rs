//! Rate sensitivity of the defect-free Brazilian disk at the reference resolution: halving the
//! plate speed must change the peak force by under 3% (the quasi-static requirement).
//! Long (about 5 minutes on 2 cores): `cargo test --release --test quasi_static -- --ignored`.
//! `PERIGRAIN_QS_NPD` sets another resolution.

mod common;

use perigrain::prelude::*;
use perigrain::scene::BrazilianSpec;
use perigrain::scene::{Body, Loading};

fn peak(scene: &Scene) -> (f64, u64) {
    let mut sim = Sim::from_scene(scene).unwrap();
    sim.run();
    let r = sim.results();
    (r.peak_force, r.steps)
}

#[test]
#[ignore = "long: two full tests at 256 nodes per diameter"]
fn halving_the_plate_speed_changes_the_peak_force_by_under_3_percent() {
    let mut scene = common::shipped_scene("brazilian_intact.ron");
    if let Ok(n) = std::env::var("PERIGRAIN_QS_NPD") {
        let Body::Disk {
            nodes_per_diameter, ..
        } = &mut scene.body
        else {
            panic!("brazilian_intact.ron has a disk")
        };
        *nodes_per_diameter = n.parse().unwrap();
    }
    let Loading::Brazilian(BrazilianSpec {
        plate_speed,
        approach,
    }) = scene.loading
    else {
        panic!("brazilian_intact.ron is a Brazilian test")
    };
    let (fast, fast_steps) = peak(&scene);
    scene.loading = Loading::Brazilian(BrazilianSpec {
        plate_speed: plate_speed / 2.0,
        approach,
    });
    let (slow, slow_steps) = peak(&scene);
    let change = (fast - slow).abs() / slow;
    eprintln!(
        "peak at v = {plate_speed} m/s: {fast:.6e} N/m ({fast_steps} steps); at v/2: {slow:.6e} N/m \
         ({slow_steps} steps); change {:.2}%",
        100.0 * change
    );
    assert!(
        change < 0.03,
        "halving the speed changed the peak by {:.2}%",
        100.0 * change
    );
}
