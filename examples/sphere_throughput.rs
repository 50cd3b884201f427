//! The 3D step rate on the peer problem of `benches/peers/lammps.sh` (`SHAPE=sphere`): a sphere
//! of `N` spacings across on the body-centred cubic lattice on its axes, a node at the centre,
//! `dx` = 0.5 mm, horizon 3.015·dx, moving (a small radial velocity) but not breaking.
//!
//!     cargo run --release --example sphere_throughput -- --threads 2 --steps 40 --n 64
//!     # perigrain threads=2 steps=40 nodes=... bonds=... seconds=... bond_updates_per_second=...
//!
//! Times `STEPS` whole steps (kicks, drift, the `f32` force loop, the failure scan) after 10 of
//! warm-up, in a rayon pool of `--threads` threads. The rate counts each bond once per step, as
//! the peer script counts LAMMPS's (which visits every bond from both ends, as this loop does).

use std::time::Instant;

use glam::DQuat;
use perigrain::dim3::{CubicLattice, Integrator, Material, SphereSpec};

fn main() {
    let (mut threads, mut steps, mut n) = (1_usize, 40_u32, 64_u32);
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--threads" => threads = value.parse().expect("--threads takes a count"),
            "--steps" => steps = value.parse().expect("--steps takes a count"),
            "--n" => n = value.parse().expect("--n takes a count"),
            other => panic!("unknown flag {other} (--threads, --steps, --n)"),
        }
    }
    let dx = 0.0005;
    let material = Material {
        youngs_modulus: 70e9,
        density: 2500.0,
        fracture_energy: 20.0,
    };
    let mut body = SphereSpec {
        diameter: f64::from(n) * dx,
        nodes_per_diameter: n,
        horizon_factor: 3.015,
        lattice: CubicLattice::BodyCentred,
        rotation: DQuat::IDENTITY,
        material,
    }
    .build();
    let radius = 0.5 * f64::from(n) * dx;
    let v0 = 0.05 * body.critical_stretch * material.p_wave_speed();
    for i in 0..body.nodes.len() {
        body.nodes.velocity[i] = body.nodes.reference[i] / radius * v0;
    }
    let bonds = body.bonds.halves() / 2;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let seconds = pool.install(|| {
        let integrator = Integrator::stable(&body, 0.8);
        for _ in 0..10 {
            integrator.step(&mut body);
        }
        let start = Instant::now();
        for _ in 0..steps {
            integrator.step(&mut body);
        }
        start.elapsed().as_secs_f64()
    });
    println!(
        "perigrain threads={threads} steps={steps} nodes={} bonds={bonds} seconds={seconds:.4} \
         bond_updates_per_second={:.6e}",
        body.nodes.len(),
        bonds as f64 * f64::from(steps) / seconds
    );
}
