//! The force loop on each instruction set this CPU runs (`portable`, `avx2`, `avx512`), in `f32`
//! and `f64`, on the reference disk's elastic state (the default scene with its plates closing at
//! a constant 0.5 m/s, after 200 steps, as `benches/step.rs` sets it up):
//!
//!     cargo run --release --example simd_paths -- --rounds R --calls N --threads T --across A
//!
//! (`--across`: nodes per diameter instead of the default's 256, e.g. 64 for a disk whose bonds
//! fit a core's L2, where the loop is bound by its arithmetic rather than by memory.)
//!
//! Each round times `N` calls of the loop on every path, precision and thread count (1 and `T`,
//! default all cores) one after the other, so that a machine shared with other work slows every
//! path alike; one line per measurement, then the medians over the rounds:
//!
//!     simd_paths round=1 path=avx2 precision=f32 threads=1 wall_rate=... cpu_rate=...
//!
//! Rates are bond updates per second (each bond once per call): `wall_rate` over the wall-clock
//! time, `cpu_rate` over the time the process's threads spent on a core (Linux's
//! `/proc/self/task/*/schedstat`; it leaves out the waits for a busy core, and on several
//! threads counts rayon's idle spinning too; 0 where it cannot be read).

use std::time::Instant;

use anyhow::{Context, Result, bail};
use perigrain::components::Precision;
use perigrain::prelude::*;
use perigrain::scene::{Approach, BrazilianSpec, Loading};
use perigrain::systems::forces::{Simd, bond_forces_on};

struct Args {
    rounds: usize,
    calls: usize,
    threads: usize,
    across: Option<u32>,
}

fn parse_args() -> Result<Args> {
    let mut args = Args {
        rounds: 5,
        calls: 200,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        across: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(key) = it.next() {
        let mut value = |name: &str| -> Result<u32> {
            it.next()
                .with_context(|| format!("{name} needs a value"))?
                .parse()
                .with_context(|| format!("{name} must be a positive integer"))
        };
        match key.as_str() {
            "--rounds" => args.rounds = value("--rounds")? as usize,
            "--calls" => args.calls = value("--calls")? as usize,
            "--threads" => args.threads = value("--threads")? as usize,
            "--across" => args.across = Some(value("--across")?),
            other => bail!(
                "unknown argument {other:?}; usage: simd_paths [--rounds R] [--calls N] [--threads T] [--across A]"
            ),
        }
    }
    if args.rounds == 0 || args.calls == 0 || args.threads == 0 || args.across == Some(0) {
        bail!("--rounds, --calls, --threads and --across must be at least 1");
    }
    Ok(args)
}

/// Nanoseconds the process's threads have spent on a core, if the system says.
fn cpu_ns() -> Option<u64> {
    let mut total = 0;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        total += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<()> {
    let args = parse_args()?;
    let mut scene = perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE)?;
    scene.loading = Loading::Brazilian(BrazilianSpec {
        plate_speed: 0.5,
        approach: Approach::Constant,
    });
    if let (
        Some(a),
        perigrain::scene::Body::Disk {
            nodes_per_diameter, ..
        },
    ) = (args.across, &mut scene.body)
    {
        *nodes_per_diameter = a;
    }
    let mut sim = Sim::from_scene(&scene).context("the default scene does not build")?;
    sim.run_steps(200);
    let (nodes, bonds) = sim.body();
    let pos = &nodes.pos;
    let bond_count = bonds.bond_count() as f64;
    println!(
        "{} nodes, {} bonds, {} stiffness entries",
        pos.len(),
        bonds.bond_count(),
        bonds.grid.k.len()
    );
    let mut grid = bonds.grid.clone();
    let mut force = vec![Vector::ZERO; pos.len()];
    let mut smax = vec![0.0; pos.len()];

    let mut threads = vec![1];
    if args.threads > 1 {
        threads.push(args.threads);
    }
    let pools = threads
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build())
        .collect::<Result<Vec<_>, _>>()?;
    let paths: Vec<Simd> = Simd::ALL.into_iter().filter(|s| s.available()).collect();
    let precisions = [("f32", Precision::F32), ("f64", Precision::F64)];
    let mut rates = std::collections::BTreeMap::<(usize, &str, Simd), Vec<(f64, f64)>>::new();
    for round in 1..=args.rounds {
        for (&n, pool) in threads.iter().zip(&pools) {
            for &(name, precision) in &precisions {
                grid.precision = precision;
                for &simd in &paths {
                    let (wall, cpu) = pool.install(|| {
                        bond_forces_on(simd, pos, &mut grid, &mut force, &mut smax);
                        let (start, cpu0) = (Instant::now(), cpu_ns());
                        for _ in 0..args.calls {
                            bond_forces_on(simd, pos, &mut grid, &mut force, &mut smax);
                        }
                        let cpu = cpu_ns().zip(cpu0).map_or(0, |(b, a)| b - a);
                        (start.elapsed().as_secs_f64(), cpu as f64 * 1e-9)
                    });
                    let work = bond_count * args.calls as f64;
                    let rate = (work / wall, if cpu > 0.0 { work / cpu } else { 0.0 });
                    println!(
                        "simd_paths round={round} path={} precision={name} threads={n} \
                         wall_rate={:.4e} cpu_rate={:.4e}",
                        simd.name(),
                        rate.0,
                        rate.1
                    );
                    rates.entry((n, name, simd)).or_default().push(rate);
                }
            }
        }
    }
    println!(
        "medians over {} rounds of {} calls:",
        args.rounds, args.calls
    );
    for ((n, name, simd), r) in rates {
        let wall = median(r.iter().map(|r| r.0).collect());
        let cpu = median(r.iter().map(|r| r.1).collect());
        println!(
            "simd_paths median path={} precision={name} threads={n} wall_rate={wall:.4e} cpu_rate={cpu:.4e}",
            simd.name()
        );
    }
    Ok(())
}
