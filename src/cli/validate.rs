//! `perigrain validate [--out DIR] [--quick] [--only N,..] [--threads N]`: the verification suite.

use std::path::PathBuf;

use anyhow::Context;

use crate::validation::{self, Mode};

/// Arguments of `perigrain validate`.
#[derive(Debug, Default, clap::Args)]
pub struct ValidateArgs {
    /// Output folder: validation.json, table.md, one PNG per case, extra images (default
    /// out/validation).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Small, fast versions of the cases (what the test suite runs).
    #[arg(long)]
    pub quick: bool,
    /// Run only these cases (numbers 1–17, comma-separated; 11–17 are the 3D engine's).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<u32>,
    /// Threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// Runs the suite, prints the table, writes the files; exit status 1 if a case failed.
pub fn validate(args: &ValidateArgs) -> anyhow::Result<i32> {
    let last = validation::CASES.len() as u32;
    if let Some(bad) = args.only.iter().find(|n| !(1..=last).contains(*n)) {
        anyhow::bail!("--only: there is no case {bad} (cases are 1 to {last})");
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/validation"));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output folder {}", out.display()))?;
    let mode = if args.quick { Mode::Quick } else { Mode::Full };
    let pool = super::thread_pool(args.threads)?;
    let report = pool.install(|| {
        validation::run(mode, &args.only, |id, key| {
            eprintln!("case {id}: {key} ...");
        })
    });
    for c in &report.cases {
        if let Some(plot) = &c.plot {
            let name = format!("case{}_{}.png", c.id, c.key);
            let png = validation::plot::png(plot)
                .map_err(|e| anyhow::anyhow!("cannot draw {name}: {e}"))?;
            write(&out.join(&name), &png)?;
        }
        for (name, bytes) in &c.images {
            write(&out.join(format!("case{}_{name}", c.id)), bytes)?;
        }
    }
    let json = serde_json::to_string_pretty(&report)?;
    write(&out.join("validation.json"), json.as_bytes())?;
    write(&out.join("table.md"), report.markdown_table().as_bytes())?;
    print!("{}", report.table());
    for c in &report.cases {
        println!();
        println!(
            "case {} {} ({}, {:.1} s): {}",
            c.id,
            c.key,
            if c.pass() { "pass" } else { "FAIL" },
            c.wall_seconds,
            c.title
        );
        for n in &c.notes {
            println!("  - {n}");
        }
    }
    println!();
    println!(
        "{} of {} cases pass; wall time {:.1} s on {} thread(s); outputs in {}",
        report.cases.iter().filter(|c| c.pass()).count(),
        report.cases.len(),
        report.wall_seconds,
        report.threads,
        out.display()
    );
    Ok(if report.all_pass {
        0
    } else {
        super::EXIT_FAILED
    })
}

fn write(path: &std::path::Path, bytes: &[u8]) -> anyhow::Result<()> {
    use crate::atomic_file::{Durability, write_atomic};
    write_atomic(path, Durability::Renamed, |w| w.write_all(bytes))
        .with_context(|| format!("cannot write {}", path.display()))
}
