//! The benchmark suite, on 1 thread and on all threads: the force kernels and one whole step of
//! the reference problem (the default scene: a disk of 256 nodes per diameter, 51 475 nodes,
//! 915 807 bonds on the triangular lattice with partial areas) with the memory per bond; one whole test at 128 and at 256 nodes per diameter;
//! a small study (tests in parallel against threads in each test). Throughput is in bond updates
//! per second (each bond counted once per step), or tests per second for the study. The force
//! loop is measured on the default path and on each instruction set the CPU runs; the rest run on
//! the default, which `PERIGRAIN_SIMD` sets (`portable`, `avx2`, `avx512`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use perigrain::components::Precision;
use perigrain::prelude::*;
use perigrain::scene::BrazilianSpec;
use perigrain::systems::forces::{Simd, bond_forces, bond_forces_csr, bond_forces_on};

fn reference() -> Sim {
    let mut scene =
        perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE).expect("default scene is valid");
    // The plates close at a constant 0.5 m/s: criterion takes thousands of steps from one state,
    // and with the default's 8 m/s approach they would run the test into fracture, where each
    // step's cost depends on how far it got. Over 5 000 steps this closes the plates by 17 µm,
    // an elastic state in which bonds carry stretch but none breaks.
    scene.loading = perigrain::scene::Loading::Brazilian(BrazilianSpec {
        plate_speed: 0.5,
        approach: perigrain::scene::Approach::Constant,
    });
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
            // Every instruction set this CPU runs (the default above is the widest, or the one
            // `PERIGRAIN_SIMD` names).
            for simd in Simd::ALL.into_iter().filter(|s| s.available()) {
                g.bench_function(format!("grid_{name}_{}_{n}_threads", simd.name()), |b| {
                    pool.install(|| {
                        b.iter(|| {
                            bond_forces_on(simd, &nodes.pos, &mut grid, &mut force, &mut smax)
                        })
                    })
                });
            }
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

/// Bytes the bond state takes per bond (CSR of record + the grid mirror), printed once.
fn report_memory(sim: &Sim) {
    let (nodes, b) = sim.body();
    let csr = b.offsets.capacity() * 4
        + b.neighbor.capacity() * 4
        + b.rest_len.capacity() * 8
        + b.stiffness.capacity() * 8
        + b.intact.capacity()
        + b.len_class.capacity()
        + b.max_stretch.capacity() * 8
        + b.broken.capacity() * 4;
    let g = &b.grid;
    let grid = g.k.capacity() * 4
        + g.k_index.capacity() * 4
        + g.cell_of_node.capacity() * 4
        + (g.x.capacity() + g.y.capacity() + g.x0.capacity() + g.y0.capacity()) * 8
        + (g.fx.capacity() + g.fy.capacity() + g.smax.capacity()) * 8
        + g.scratch32.iter().map(|v| v.capacity() * 4).sum::<usize>();
    let bonds = b.bond_count() as f64;
    eprintln!(
        "memory: {:.1} bytes per bond in all ({:.1} CSR of record, {:.1} grid mirror; the force loop streams {:.1}), {} nodes",
        (csr + grid) as f64 / bonds,
        csr as f64 / bonds,
        grid as f64 / bonds,
        g.k.len() as f64 * 4.0 / bonds,
        nodes.len()
    );
}

/// One whole Brazilian test (the defect-free disk of `scenes/brazilian_intact.ron`) at 128 nodes
/// per diameter: steps per second and bond updates per second of a real run to its end.
fn bench_whole_test(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/brazilian_intact.ron");
    let mut scene = perigrain::scene::load(&path).expect("shipped scene");
    let perigrain::scene::Body::Disk {
        nodes_per_diameter, ..
    } = &mut scene.body
    else {
        unreachable!("a disk")
    };
    *nodes_per_diameter = 128;
    report_memory(&Sim::from_scene(&scene).unwrap());
    whole_test(c, "whole_test/128", &scene, 30);
}

/// One whole reference test at 256 nodes per diameter: the built-in default scene (the defective
/// disk of `scenes/brazilian.ron`, fast approach then 0.5 m/s, about 19 000 steps), as
/// `cargo run --release` runs it. About 20 s an iteration on 2 threads: 10 samples each.
fn bench_whole_reference_test(c: &mut Criterion) {
    let scene = perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE).expect("built-in scene");
    whole_test(c, "whole_test/256", &scene, 60);
}

/// Benchmarks `scene` run to its end on each thread count, 10 samples of about `seconds` in all.
fn whole_test(c: &mut Criterion, group: &str, scene: &perigrain::scene::Scene, seconds: u64) {
    let probe = {
        let mut sim = Sim::from_scene(scene).unwrap();
        sim.run();
        (sim.clock().step, sim.body().1.bond_count() as u64)
    };
    eprintln!("{group}: {} steps, {} bonds", probe.0, probe.1);
    let mut g = c.benchmark_group(group);
    g.sample_size(10)
        .measurement_time(std::time::Duration::from_secs(seconds));
    // Elements = bond updates of the whole test, so criterion's rate is bond updates per second.
    g.throughput(Throughput::Elements(probe.0 * probe.1));
    for n in thread_counts() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        g.bench_function(format!("{n}_threads"), |b| {
            pool.install(|| {
                b.iter(|| {
                    let mut sim = Sim::from_scene(scene).unwrap();
                    sim.run()
                })
            })
        });
    }
    g.finish();
}

/// A small study (`benches/scenes/study_small.ron`: 3 sizes × 2 particles + the reference, 64
/// nodes per diameter): the whole study as a user runs it, with its tests spread over the cores
/// one thread each (`jobs = threads`, the default) or run one after the other with all threads
/// inside each test.
fn bench_small_study(c: &mut Criterion) {
    use perigrain::study::{self, RunOptions, Study};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/study_small.ron");
    let plan = Study::load(&path).unwrap().plan().unwrap();
    let dir = std::env::temp_dir().join(format!("perigrain-bench-study-{}", std::process::id()));
    let cores = thread_counts().into_iter().max().unwrap_or(1);
    let mut g = c.benchmark_group("study/small");
    g.sample_size(10)
        .measurement_time(std::time::Duration::from_secs(20));
    g.throughput(Throughput::Elements(plan.tests().len() as u64));
    for (name, jobs) in [("tests_in_parallel", cores), ("threads_in_each_test", 1)] {
        g.bench_function(format!("{name}_{cores}_threads"), |b| {
            b.iter(|| {
                let _ = std::fs::remove_dir_all(&dir);
                let opts = RunOptions {
                    threads: cores,
                    jobs,
                    quiet: true,
                    ..RunOptions::default()
                };
                study::run_study(&plan, &dir, &opts).unwrap()
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(5));
    targets = bench_forces, bench_step
}
criterion_group! {
    name = whole;
    config = Criterion::default();
    targets = bench_whole_test, bench_whole_reference_test, bench_small_study
}
criterion_main!(benches, whole);
