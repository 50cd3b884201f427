//! Spawn time and step rate of a 3D sphere (src/dim3/): body-centred cubic lattice, partial
//! volumes, `h = 3.015·dx`, the lattice turned off its axes.
//!
//!     cargo run --release --example sphere_step -- [NODES_PER_DIAMETER] [STEPS]
//!
//! (defaults 64 and 50). Builds the sphere and times it, then gives it a small radial velocity and
//! times STEPS whole steps (kicks, drift, forces, failure) in rayon pools of 1 and 2 threads,
//! checking that both end on the same bits. A bond update is one bond half visited by the force
//! loop (each bond is summed from both of its nodes).

use std::time::Instant;

use glam::{DQuat, DVec3};
use perigrain::dim3::{Body, CubicLattice, Integrator, Material, SphereSpec};

fn run(body: &Body, steps: u32, threads: usize) -> (Body, f64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let mut body = body.clone();
        let integrator = Integrator::stable(&body, 0.8);
        let start = Instant::now();
        for _ in 0..steps {
            integrator.step(&mut body);
        }
        (body, start.elapsed().as_secs_f64())
    })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let nodes_per_diameter: u32 = args.next().map_or(64, |a| a.parse().expect("a count"));
    let steps: u32 = args.next().map_or(50, |a| a.parse().expect("a count"));
    let material = Material {
        youngs_modulus: 70e9,
        density: 2500.0,
        fracture_energy: 20.0,
    };
    let diameter = 0.01;
    let start = Instant::now();
    let mut body = SphereSpec {
        diameter,
        nodes_per_diameter,
        horizon_factor: 3.015,
        lattice: CubicLattice::BodyCentred,
        rotation: DQuat::from_euler(glam::EulerRot::ZYX, 0.4, -1.1, 2.3),
        material,
    }
    .build();
    let spawn = start.elapsed().as_secs_f64();
    let halves = body.bonds.halves();
    println!(
        "sphere of {nodes_per_diameter} nodes per diameter: {} nodes, {} bonds ({halves} halves), \
         spawned in {spawn:.2} s",
        body.nodes.len(),
        halves / 2
    );
    let v0 = 0.5 * body.critical_stretch * material.p_wave_speed();
    for i in 0..body.nodes.len() {
        body.nodes.velocity[i] = body.nodes.reference[i] / (0.5 * diameter) * v0;
    }
    let mut last: Option<Body> = None;
    for threads in [1, 2] {
        let (end, seconds) = run(&body, steps, threads);
        println!(
            "{threads} thread(s): {steps} steps in {seconds:.2} s, {:.3e} bond updates/s",
            f64::from(steps) * halves as f64 / seconds
        );
        if let Some(prev) = &last {
            let same = prev
                .nodes
                .displacement
                .iter()
                .zip(&end.nodes.displacement)
                .all(|(a, b): (&DVec3, &DVec3)| {
                    a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits)
                });
            println!("same bits as 1 thread: {same}");
        }
        last = Some(end);
    }
}
