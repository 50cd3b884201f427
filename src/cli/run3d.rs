//! `perigrain run SCENE` for a 3D scene (`Scene3D(…)`): builds the sphere, steps it to the end
//! of its test and writes its outputs into the output folder.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;

use super::run::RunArgs;
use crate::dim3::Sim3;
use crate::dim3::report::write_outputs3;

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 100;

pub use crate::dim3::scene::is_3d_file;
use crate::dim3::scene::load;

/// Runs the 3D scene at `path`.
pub fn run(path: &Path, args: &RunArgs) -> anyhow::Result<i32> {
    let scene = load(path)?;
    if args.checkpoint_every.is_some() {
        anyhow::bail!(crate::scene::SceneError::Invalid {
            path: path.into(),
            field: "--checkpoint-every".into(),
            message: "3D runs do not checkpoint yet; run without it".into(),
        });
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    let pool = super::thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    pool.install(|| {
        std::fs::create_dir_all(&out)
            .with_context(|| format!("cannot create output folder {}", out.display()))?;
        let text = ron::ser::to_string_pretty(&scene, ron::ser::PrettyConfig::default())
            .expect("a scene serializes");
        crate::output::write_atomic(&out.join("scene.ron"), |w| writeln!(w, "{text}"))
            .with_context(|| format!("cannot write {}", out.join("scene.ron").display()))?;
        let mut sim = Sim3::new(&scene);
        let b = sim.built;
        eprintln!(
            "{}: {} nodes, {} bonds, {} pennies ({} in the sphere, {} bonds weakened), dt = {:.3e} s, \
             built in {:.2} s, {} thread(s) -> {}",
            scene.name,
            b.nodes,
            b.bonds,
            b.pennies,
            b.pennies_inside,
            b.bonds_weakened,
            b.dt,
            b.build_seconds,
            threads,
            out.display()
        );
        let bar = super::progress_bar(args.quiet, scene.stop.max_steps);
        let start = Instant::now();
        let end = sim.run_with(PROGRESS_EVERY, |s| {
            let t = s.test();
            bar.set_position(t.step);
            let last = t.history.last().map_or(0.0, |r| r.force);
            bar.set_message(format!("force {last:.4e} N, peak {:.4e} N", t.peak));
        });
        let wall = start.elapsed().as_secs_f64();
        bar.finish_and_clear();
        let summary = write_outputs3(&sim, &out, wall, threads)?;
        println!("end               {end:?} after {} steps", summary.steps);
        println!(
            "peak force        {:.4e} N (single step {:.4e} N) at {:.3e} m",
            summary.peak_force, summary.peak_force_single_step, summary.peak_travel
        );
        if let Some(s) = summary.strength {
            println!("strength          {:.3} MPa (2.8·F/(π·D²))", s / 1e6);
        }
        println!("bonds broken      {}", summary.broken_bonds);
        println!(
            "fragments         {} (T = {}; largest {:.3} of the volume, fines {:.3})",
            summary.fragments,
            summary.damage_threshold,
            summary.largest_fragment_volume_ratio,
            summary.fines_fraction
        );
        println!(
            "wall time         {wall:.2} s, {:.3e} bond updates/s ({threads} thread(s))",
            summary.bond_updates_per_second
        );
        println!("state hash        {}", summary.state_hash);
        Ok(if end == crate::dim3::End3::BlowUp {
            super::EXIT_FAILED
        } else {
            0
        })
    })
}

/// `perigrain check` of a 3D scene: what it builds (the sphere and its bonds are built, not
/// stepped) and the time it implies.
pub fn check(path: &Path) -> anyhow::Result<i32> {
    let scene = load(path)?;
    let (est_nodes, est_halves, bytes) = scene.footprint();
    let sim = Sim3::new(&scene);
    let b = sim.built;
    let body = sim.body();
    let diameter = scene.diameter();
    let wave = (scene.material.youngs_modulus / scene.material.density).sqrt();
    println!("scene            {} ({}, 3D)", scene.name, path.display());
    println!(
        "nodes            {} (estimate {est_nodes:.0}); memory estimate {:.2} GiB",
        b.nodes,
        bytes / 2f64.powi(30)
    );
    println!(
        "bonds            {} ({:.1} bond halves per node; estimate {:.0} halves)",
        b.bonds,
        2.0 * b.bonds as f64 / b.nodes as f64,
        est_halves
    );
    println!(
        "pennies          {} drawn, {} in the sphere, {} bonds weakened",
        b.pennies, b.pennies_inside, b.bonds_weakened
    );
    if let crate::dim3::scene::Defects3::Random {
        d_over_d0,
        length_over_d0: law,
        ..
    } = &scene.defects
    {
        let mean = law.mean() / d_over_d0 * diameter;
        println!(
            "penny diameters  {} D0: mean {:.5} D0; here mean {mean:.4e} m = {:.2} dx = {:.2} h",
            law.label(),
            law.mean(),
            mean / b.spacing,
            mean / b.horizon
        );
    }
    println!("spacing dx       {:.6e} m", b.spacing);
    println!(
        "horizon h        {:.6e} m ({} dx)",
        b.horizon,
        b.horizon / b.spacing
    );
    println!(
        "micromodulus c   {:.6e} N/m^6  (12E/(pi h^4))",
        body.micromodulus
    );
    println!(
        "critical stretch {:.6e}  (sqrt(5G/(9Kh)))",
        b.critical_stretch
    );
    println!(
        "dt used          {:.6e} s ({} of the lattice's stable step)",
        b.dt, scene.time_step.safety
    );
    println!(
        "wave transit     {:.6e} s (D/sqrt(E/rho)) = {:.0} steps",
        diameter / wave,
        diameter / wave / b.dt
    );
    if let crate::dim3::scene::Loading3::Plates { plate_speed } = scene.loading {
        println!(
            "plates           closing at {plate_speed} m/s: 1% of D in {:.0} steps",
            0.01 * diameter / plate_speed / b.dt
        );
    }
    println!(
        "contact          {}",
        match scene.contact_surface() {
            crate::dim3::Surface3::Sphere => format!(
                "the plates meet the sphere of radius D/2 + dx/2 = {:.6e} m (surface: Sphere)",
                0.5 * diameter + 0.5 * b.spacing
            ),
            crate::dim3::Surface3::Lattice =>
                "each node a ball of radius dx/2: the plates meet the lattice's facets (surface: Lattice)"
                    .to_string(),
        }
    );
    println!("built in         {:.2} s", b.build_seconds);
    Ok(0)
}
