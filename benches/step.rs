//! Kernels and one whole step of the reference problem (the default scene: a disk of 256 nodes
//! per diameter, 51 433 nodes, 712 520 bonds), on 1 thread and on all threads. Throughput is in
//! bond updates per second (each bond counted once per step).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use perigrain::components::Precision;
use perigrain::prelude::*;
use perigrain::systems::forces::{bond_forces, bond_forces_csr};

fn reference() -> Sim {
    let scene =
        perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE).expect("default scene is valid");
    let mut sim = Sim::from_scene(&scene).expect("default scene builds");
    // Load the disk a little so bonds carry stretch, as in a real test.
    sim.run_steps(200);
    sim
}

fn thread_counts() -> Vec<usize> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    if all > 1 { vec![1, all] } else { vec![1] }
}

fn bench_forces(c: &mut Criterion) {
    let sim = reference();
    let (nodes, bonds) = sim.body();
    let mut grid = bonds.grid.clone();
    let mut force = vec![Vector::ZERO; nodes.len()];
    let mut smax = vec![0.0; nodes.len()];
    let mut g = c.benchmark_group("bond_forces/256");
    g.throughput(Throughput::Elements(bonds.bond_count() as u64));
    for n in thread_counts() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        for (name, precision) in [("f32", Precision::F32), ("f64", Precision::F64)] {
            grid.precision = precision;
            g.bench_function(format!("grid_{name}_{n}_threads"), |b| {
                pool.install(|| {
                    b.iter(|| bond_forces(&nodes.pos, &mut grid, &mut force, &mut smax))
                })
            });
        }
        g.bench_function(format!("csr_f64_{n}_threads"), |b| {
            pool.install(|| b.iter(|| bond_forces_csr(&nodes.pos, bonds, &mut force, &mut smax)))
        });
    }
    g.finish();
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step/256");
    for n in thread_counts() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        let mut sim = pool.install(reference);
        g.throughput(Throughput::Elements(sim.body().1.bond_count() as u64));
        g.bench_function(format!("{n}_threads"), |b| {
            pool.install(|| b.iter(|| sim.step()))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(5));
    targets = bench_forces, bench_step
}
criterion_main!(benches);
