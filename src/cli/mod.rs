//! Command line: `perigrain run | check | study | report | extract | preview | validate`. The only place that uses
//! `anyhow`; library errors become one message and exit status 2 (bad input: scenes, studies,
//! checkpoints) or 1 (a run that failed).

mod check;
mod extract;
mod preview;
mod report;
mod run;
mod run3d;
mod study;
mod validate;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::checkpoint::CheckpointError;
use crate::scene::{Scene, SceneError};

/// The built-in default scene: the reference Brazilian test (D/D0 = 1, 256 nodes per diameter).
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/brazilian.ron");

/// perigrain: bond-based peridynamics for the fracture of brittle particles.
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one test (default: the reference Brazilian test on one defective disk).
    Run(run::RunArgs),
    /// Validate a scene and print what it implies, without running it.
    Check {
        /// Scene file (RON).
        scene: PathBuf,
    },
    /// Run (or resume) a parametric study: every test's row in DIR/tests.csv, then the report.
    Study(study::StudyArgs),
    /// Merge study folders (shards) and remake the fits, figures and report.
    Report(report::ReportArgs),
    /// Write one test of a study folder as a standalone scene file, to rerun it with `run`.
    Extract(extract::ExtractArgs),
    /// Draw a study's damage field (a 16-bit PNG of `DIR/damage/`) as a picture to look at.
    Preview(preview::PreviewArgs),
    /// Run the verification suite: measured vs expected for seventeen cases (ten 2D, seven 3D),
    /// validation.json and plots.
    Validate(validate::ValidateArgs),
}

/// Exit status of bad input (scene errors, bad arguments).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit status of a run that failed (numerical blow-up, I/O).
pub const EXIT_FAILED: i32 = 1;

/// Loads `path`, or the built-in default scene when `None`.
///
/// # Errors
/// The scene's error.
pub fn load_scene(path: Option<&std::path::Path>) -> Result<Scene, SceneError> {
    match path {
        Some(p) => crate::scene::load(p),
        None => crate::scene::from_str(DEFAULT_SCENE)
            .map_err(|e| e.with_path("<built-in scenes/brazilian.ron>".into())),
    }
}

/// Runs the command line; returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { EXIT_BAD_INPUT } else { 0 };
        }
    };
    let command = cli.command.unwrap_or(Command::Run(run::RunArgs::default()));
    let result = match command {
        Command::Run(args) => match &args.scene {
            Some(path) if args.resume.is_none() && run3d::is_3d_file(path) => {
                run3d::run(path, &args)
            }
            _ => run::run(&args),
        },
        Command::Check { scene } => check::check(&scene),
        Command::Study(args) => study::study(&args),
        Command::Report(args) => report::report(&args),
        Command::Extract(args) => extract::extract(&args),
        Command::Preview(args) => preview::preview(&args),
        Command::Validate(args) => validate::validate(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            if let Some(se) = e.downcast_ref::<SceneError>() {
                // A scene error's message already carries its cause; the chain would repeat it.
                eprintln!("error: {se}");
                return EXIT_BAD_INPUT;
            }
            eprintln!("error: {}", render(&e));
            match e.downcast_ref::<CheckpointError>() {
                Some(ce) if ce.is_bad_input() => EXIT_BAD_INPUT,
                _ => EXIT_FAILED,
            }
        }
    }
}

/// `e` and its causes, joined by `: ` as `{e:#}` does, leaving out a cause whose text the
/// message already holds: errors that name their source in their own message (`cannot read
/// checkpoint …: No such file …`) would otherwise print it twice.
fn render(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// The progress bar of a run of at most `max_steps` steps (hidden with `quiet`).
pub(crate) fn progress_bar(quiet: bool, max_steps: u64) -> indicatif::ProgressBar {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(max_steps)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} step {pos} ({per_sec}) {msg}")
            .expect("valid template"),
    );
    bar
}

/// A rayon pool of `threads` threads (0: one per core).
pub(crate) fn thread_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?)
}
