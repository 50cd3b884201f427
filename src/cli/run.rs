//! `perigrain run [SCENE]`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::components::Lattice;
use crate::loading::history::LoadingHistory;
use crate::output::{self, Summary};
use crate::resources::Recorder;
use crate::sim::Sim;

/// Arguments of `perigrain run`.
#[derive(Debug, Default, clap::Args)]
pub struct RunArgs {
    /// Scene file (RON); default: the built-in reference Brazilian test.
    pub scene: Option<PathBuf>,
    /// Output folder (default `out/<scene name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 200;

/// Runs one test and writes its outputs.
pub fn run(args: &RunArgs) -> anyhow::Result<i32> {
    let scene = super::load_scene(args.scene.as_deref())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let pool = super::thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    pool.install(|| {
        let mut sim = Sim::from_scene(&scene)?;
        let (nodes, bonds) = sim.body();
        eprintln!(
            "{}: {} nodes, {} bonds, dt = {:.3e} s, {} thread(s) -> {}",
            scene.name,
            nodes.len(),
            bonds.bond_count(),
            sim.derived().dt,
            threads,
            out.display()
        );
        let bar = if args.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(scene.stop.max_steps)
        };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} step {pos} ({per_sec}) {msg}")
                .expect("valid template"),
        );
        let snapshot_every = scene.output.snapshot_every;
        let mut snapshot_error = None;
        let start = Instant::now();
        let reason = sim.run_with(PROGRESS_EVERY, |sim| {
            let step = sim.clock().step;
            let rec = sim.world.resource::<Recorder>();
            bar.set_position(step);
            bar.set_message(format!(
                "force {:.4e} N/m, peak {:.4e} N/m",
                rec.last_force, rec.peak_force
            ));
            if let Some(every) = snapshot_every {
                if step % every < PROGRESS_EVERY && snapshot_error.is_none() {
                    let r = sim.results();
                    if let Err(e) = output::write_vtu(
                        &out.join(format!("snapshot_{step:08}.vtu")),
                        sim.body().0,
                        &r,
                    ) {
                        snapshot_error = Some(e);
                    }
                }
            }
        });
        let wall = start.elapsed().as_secs_f64();
        bar.finish_and_clear();
        if let Some(e) = snapshot_error {
            return Err(anyhow::Error::new(e).context("cannot write a snapshot"));
        }
        let r = sim.results();
        let summary = Summary::new(&sim, &r, wall, r.steps, threads);
        write_outputs(&sim, &r, &summary, &out)?;
        println!("end reason        {}", reason.as_str());
        println!("steps             {}", r.steps);
        println!("peak force        {:.6e} N/m", r.peak_force);
        println!(
            "tensile strength  {:.6e} Pa (2F/(pi D))",
            r.tensile_strength
        );
        println!("E s0              {:.6e} Pa", summary.e_s0);
        println!(
            "fragments         {} (T = {}), mean area ratio {:.4}",
            r.fragments.count(),
            summary.damage_threshold,
            summary.mean_fragment_area_ratio
        );
        println!("broken bonds      {}", r.broken_bonds);
        for (name, value) in &summary.loading_results {
            println!("{name:<26} {value:.6e}");
        }
        if let (Some(step), Some(at)) = (summary.first_break_step, summary.first_break_over_radius)
        {
            println!(
                "first break       step {step}, at (x/R, y/R) = ({:.2}, {:.2})",
                at[0], at[1]
            );
        }
        if let Some(step) = summary.first_central_break_step {
            println!(
                "first break r<R/2 step {step} (peak at step {})",
                r.peak_step
            );
        }
        println!("wall time         {:.2} s", wall);
        println!(
            "bond updates/s    {:.3e} ({} thread(s))",
            summary.bond_updates_per_second, threads
        );
        if let Some(f) = &r.failure {
            eprintln!(
                "error: the run failed: {f}; outputs so far are in {} (marked failed)",
                out.display()
            );
            return Ok(super::EXIT_FAILED);
        }
        Ok(0)
    })
}

/// Writes every output of a finished (or failed) run into `out`.
pub fn write_outputs(
    sim: &Sim,
    r: &crate::analysis::TestResults,
    summary: &Summary,
    out: &Path,
) -> anyhow::Result<()> {
    let ctx = |f: &str| format!("cannot write {}", out.join(f).display());
    summary
        .write(&out.join("summary.json"))
        .with_context(|| ctx("summary.json"))?;
    let rec = sim.world.resource::<Recorder>();
    output::write_force_csv(&out.join("force.csv"), &rec.samples)
        .with_context(|| ctx("force.csv"))?;
    if let Some(h) = sim.world.get_resource::<LoadingHistory>() {
        output::write_history_csv(&out.join(h.file), h).with_context(|| ctx(h.file))?;
    }
    let (nodes, _) = sim.body();
    output::write_nodes_csv(&out.join("nodes.csv"), nodes, r).with_context(|| ctx("nodes.csv"))?;
    let lattice = lattice(sim);
    output::write_damage_png(&out.join("damage.png"), lattice, &r.damage)
        .with_context(|| ctx("damage.png"))?;
    output::write_fragments_png(&out.join("fragments.png"), lattice, &r.fragments)
        .with_context(|| ctx("fragments.png"))?;
    output::write_vtu(&out.join("final.vtu"), nodes, r).with_context(|| ctx("final.vtu"))?;
    Ok(())
}

fn lattice(sim: &Sim) -> &Lattice {
    let mut q = sim
        .world
        .try_query::<&Lattice>()
        .expect("registered at spawn");
    q.iter(&sim.world).next().expect("one body")
}
