//! Whole-step throughput of the reference problem (the default scene: a disk of 256 nodes per
//! diameter, 51 433 nodes, 712 520 bonds), for side-by-side comparison with other codes
//! (see `benches/peers/`).
//!
//!     cargo run --release --example throughput -- --threads N --steps S
//!
//! Builds the default scene, runs 200 warm-up steps, then times S steps in a rayon pool of N
//! threads and prints one machine-readable line:
//!
//!     perigrain threads=N steps=S bonds=712520 seconds=... bond_updates_per_second=...
//!
//! The whole step is timed (integration, forces, failure, contact, damping, recording); each bond
//! counts once per step.

use std::time::Instant;

use anyhow::{Context, Result, bail};
use perigrain::sim::Sim;

const WARM_UP_STEPS: u64 = 200;

struct Args {
    threads: usize,
    steps: u64,
    scene: Option<std::path::PathBuf>,
}

fn usage() -> &'static str {
    "usage: throughput [--threads N] [--steps S] [--scene PATH]   (defaults: all cores, 400 steps, the default scene)"
}

fn parse_args() -> Result<Args> {
    let mut args = Args {
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        steps: 400,
        scene: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let (key, inline) = match arg.split_once('=') {
            Some((k, v)) => (k.to_string(), Some(v.to_string())),
            None => (arg.clone(), None),
        };
        let mut value = |name: &str| -> Result<String> {
            match inline.clone() {
                Some(v) => Ok(v),
                None => it
                    .next()
                    .with_context(|| format!("{name} needs a value\n{}", usage())),
            }
        };
        match key.as_str() {
            "--threads" => {
                args.threads = value("--threads")?
                    .parse()
                    .context("--threads must be a positive integer")?;
            }
            "--steps" => {
                args.steps = value("--steps")?
                    .parse()
                    .context("--steps must be a non-negative integer")?;
            }
            "--scene" => args.scene = Some(value("--scene")?.into()),
            "-h" | "--help" => {
                println!("{}", usage());
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?}\n{}", usage()),
        }
    }
    if args.threads == 0 {
        bail!("--threads must be at least 1");
    }
    if args.steps == 0 {
        bail!("--steps must be at least 1");
    }
    Ok(args)
}

fn main() -> Result<()> {
    let args = parse_args()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()?;
    pool.install(|| -> Result<()> {
        let scene = perigrain::cli::load_scene(args.scene.as_deref())?;
        let mut sim = Sim::from_scene(&scene).context("the scene does not build")?;
        sim.run_steps(WARM_UP_STEPS);
        if let Some(reason) = sim.ended() {
            bail!("the test ended during warm-up ({reason:?})");
        }
        let bonds = sim.body().1.bond_count();

        let start = Instant::now();
        for _ in 0..args.steps {
            sim.step();
        }
        let seconds = start.elapsed().as_secs_f64();
        if let Some(reason) = sim.ended() {
            eprintln!("warning: the test ended during the timed steps ({reason:?})");
        }

        let rate = bonds as f64 * args.steps as f64 / seconds;
        println!(
            "perigrain threads={} steps={} bonds={bonds} seconds={seconds:.6} \
             bond_updates_per_second={rate:.6e}",
            args.threads, args.steps
        );
        Ok(())
    })
}
