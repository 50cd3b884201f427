//! Writes `damage_<step>.png` every N steps of a scene, to see where and when the cracks start:
//! `cargo run --release --example crack_history -- SCENE OUT_DIR EVERY`.

use perigrain::components::Lattice;
use perigrain::prelude::*;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let scene = perigrain::cli::load_scene(args.get(1).map(std::path::Path::new))?;
    let out = std::path::PathBuf::from(args.get(2).map_or("out/crack_history", String::as_str));
    let every: u64 = args.get(3).map_or(Ok(1000), |s| s.parse())?;
    std::fs::create_dir_all(&out)?;
    let mut sim = Sim::from_scene(&scene)?;
    while sim.ended().is_none() {
        sim.run_steps(every);
        let step = sim.clock().step;
        let (_, bonds) = sim.body();
        let damage = bonds.damage();
        let mut q = sim.world.try_query::<&Lattice>().expect("registered");
        let lattice = q.iter(&sim.world).next().expect("one body");
        perigrain::output::write_damage_png(
            &out.join(format!("damage_{step:06}.png")),
            lattice,
            &damage,
            &sim.plates(),
        )?;
        let rec = sim.world.resource::<perigrain::resources::Recorder>();
        println!(
            "step {step}: force {:.4e} N/m (peak {:.4e} at step {})",
            rec.last_force, rec.peak_force, rec.peak_step
        );
    }
    Ok(())
}
