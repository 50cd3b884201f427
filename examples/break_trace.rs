//! Prints, every N steps, the bonds broken over the last N steps, the force and the plate speed:
//! `cargo run --release --example break_trace -- SCENE EVERY`.

use perigrain::loading::plates::SpeedProgram;
use perigrain::prelude::*;
use perigrain::resources::{FailureStats, Recorder};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let scene = perigrain::cli::load_scene(args.get(1).map(std::path::Path::new))?;
    let every: u64 = args.get(2).map_or(Ok(100), |s| s.parse())?;
    let mut sim = Sim::from_scene(&scene)?;
    let mut last = 0;
    while sim.ended().is_none() {
        let mut active = 0;
        for _ in 0..every {
            if sim.ended().is_some() {
                break;
            }
            sim.step();
            active += u64::from(sim.world.resource::<FailureStats>().broken_last_step > 0);
        }
        let total = sim.world.resource::<FailureStats>().broken_total;
        let rec = sim.world.resource::<Recorder>();
        let (force, peak) = (rec.last_force, rec.peak_force);
        let mut q = sim.world.query::<&SpeedProgram>();
        let v = q
            .iter(&sim.world)
            .next()
            .map_or(0.0, |p| 2.0 * p.speed(sim.clock().time));
        println!(
            "{:7} broke {:6} in {:4} steps  force {:.4e} peak {:.4e}  speed {:.3}",
            sim.clock().step,
            total - last,
            active,
            force,
            peak,
            v
        );
        last = total;
    }
    Ok(())
}
