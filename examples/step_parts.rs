//! Where one step of the reference problem goes: the default disk (256 nodes per diameter,
//! 915 807 bonds) in the elastic state `benches/step.rs` steps (plates closing at a constant
//! 0.5 m/s, after 200 steps), each pass of the step timed alone on a copy of that state:
//!
//!     cargo run --release --example step_parts -- --rounds R --calls N --threads T
//!
//! Each round times `N` calls of every pass one after the other (so that a machine shared with
//! other work slows every pass alike), then `N` whole steps; the medians over the rounds, in
//! microseconds per call and as a share of the whole step, one line per pass:
//!
//!     step_parts threads=1 part=bond_forces us=... share=...
//!
//! The passes: `bond_forces` (copy into the grid, the sweep, copy back: the force loop as the
//! step calls it), `half_kick_and_drift`, `plate_contact` (both plates, one pass), `damping`,
//! `half_kick`, `failure` (the check a step makes when nothing is near breaking); "rest" is the
//! whole step less their sum (the schedule, the plates' motion, recording, end of test).

use std::time::Instant;

use anyhow::{Context, Result, bail};
use perigrain::components::{ContactLaw, ContactRadii, ContactSlip, Nodes, PlateForce};
use perigrain::prelude::*;
use perigrain::resources::{Clock, Damping};
use perigrain::scene::{Approach, BrazilianSpec, Loading};
use perigrain::systems::contact::plates_contact;
use perigrain::systems::damping::viscous_damping;
use perigrain::systems::failure::break_bonds;
use perigrain::systems::forces::bond_forces;
use perigrain::systems::integrate::{half_kick, half_kick_and_drift};

struct Args {
    rounds: usize,
    calls: usize,
    threads: usize,
}

fn parse_args() -> Result<Args> {
    let mut args = Args {
        rounds: 7,
        calls: 200,
        threads: 1,
    };
    let mut it = std::env::args().skip(1);
    while let Some(key) = it.next() {
        let mut value = |name: &str| -> Result<usize> {
            it.next()
                .with_context(|| format!("{name} needs a value"))?
                .parse()
                .with_context(|| format!("{name} must be a positive integer"))
        };
        match key.as_str() {
            "--rounds" => args.rounds = value("--rounds")?,
            "--calls" => args.calls = value("--calls")?,
            "--threads" => args.threads = value("--threads")?,
            other => bail!(
                "unknown argument {other:?}; usage: step_parts [--rounds R] [--calls N] [--threads T]"
            ),
        }
    }
    if args.rounds == 0 || args.calls == 0 || args.threads == 0 {
        bail!("--rounds, --calls and --threads must be at least 1");
    }
    Ok(args)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Microseconds per call of `f`, over `calls` calls.
fn time(calls: usize, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..calls {
        f();
    }
    t.elapsed().as_secs_f64() * 1e6 / calls as f64
}

fn main() -> Result<()> {
    let args = parse_args()?;
    let mut scene = perigrain::scene::from_str(perigrain::cli::DEFAULT_SCENE)?;
    scene.loading = Loading::Brazilian(BrazilianSpec {
        plate_speed: 0.5,
        approach: Approach::Constant,
    });
    let mut sim = Sim::from_scene(&scene)?;
    sim.run_steps(200);
    let world = &sim.world;
    let body = sim.body_entity();
    let e = world.entity(body);
    let mut nodes: Nodes = e.get::<Nodes>().context("nodes")?.clone();
    let mut bonds = sim.body().1.clone();
    let law = *e.get::<ContactLaw>().context("contact law")?;
    let radii = e.get::<ContactRadii>().map(|r| r.0.clone());
    let mut slip = e
        .get::<ContactSlip>()
        .context("contact springs")?
        .xi
        .clone();
    let plates = sim.plates();
    slip.resize(nodes.pos.len() * plates.len(), 0.0);
    let dt = world.resource::<Clock>().dt;
    let gamma = world.resource::<Damping>().gamma;
    let s0 = sim.derived().critical_stretch;
    let bond_count = bonds.bond_count() as f64;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()?;
    let names = [
        "bond_forces",
        "half_kick_and_drift",
        "plate_contact",
        "damping",
        "half_kick",
        "failure",
        "whole_step",
    ];
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut out = vec![PlateForce::default(); plates.len()];
    let mut scratch = Vec::new();
    pool.install(|| {
        for _ in 0..args.rounds {
            let n = args.calls;
            let Nodes {
                pos,
                vel,
                force,
                mass,
                ..
            } = &mut nodes;
            let mut top = 0.0;
            let t = [
                time(n, || {
                    top = bond_forces(pos, &mut bonds.grid, force, &mut bonds.max_stretch);
                }),
                // Half a step's drift each way, so the state stays where it was.
                time(n, || {
                    half_kick_and_drift(pos, vel, force, mass, 0.5 * dt);
                    half_kick_and_drift(pos, vel, force, mass, -0.5 * dt);
                }) / 2.0,
                time(n, || {
                    plates_contact(
                        pos,
                        vel,
                        force,
                        &mut slip,
                        dt,
                        &law,
                        radii.as_deref(),
                        &plates,
                        &mut out,
                        &mut scratch,
                    );
                }),
                time(n, || viscous_damping(force, vel, mass, gamma)),
                time(n, || {
                    half_kick(vel, force, mass, dt);
                    half_kick(vel, force, mass, -dt);
                }) / 2.0,
                time(n, || {
                    bonds.top_stretch = top;
                    break_bonds(pos, &mut bonds, s0);
                }),
                time(n, || sim.step()),
            ];
            for (s, t) in samples.iter_mut().zip(t) {
                s.push(t);
            }
        }
    });
    let med: Vec<f64> = samples.into_iter().map(median).collect();
    let whole = med[names.len() - 1];
    let parts: f64 = med[..names.len() - 1].iter().sum();
    for (name, us) in names.iter().zip(&med) {
        println!(
            "step_parts threads={} part={name} us={us:.1} share={:.3}",
            args.threads,
            us / whole
        );
    }
    println!(
        "step_parts threads={} part=rest us={:.1} share={:.3}",
        args.threads,
        whole - parts,
        (whole - parts) / whole
    );
    println!(
        "step_parts threads={} whole_step_bond_updates_per_second={:.4e} force_loop_bond_updates_per_second={:.4e}",
        args.threads,
        bond_count / (whole * 1e-6),
        bond_count / (med[0] * 1e-6)
    );
    Ok(())
}
