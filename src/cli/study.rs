//! `perigrain study [STUDY]` and `perigrain report DIR...`.

use std::path::{Path, PathBuf};

use crate::study::{self, Study, StudyError, table::StudyLock};

/// The built-in study: the reference study of docs/MODEL.md §5 (7 sizes × 100 particles at 256 nodes
/// per diameter), on the built-in Brazilian test.
pub const DEFAULT_STUDY: &str = include_str!("../../scenes/paper_study.ron");

/// Arguments of `perigrain study`.
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// Study file (RON); default: the built-in reference study (`scenes/paper_study.ron`).
    pub study: Option<PathBuf>,
    /// Output folder (default `out/<study name>`); rerunning into it resumes.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices (1 ≤ K ≤ N), e.g. `--shard 2/8`; merge the shard
    /// folders with `perigrain report`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Threads in all (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Tests run at once, each on threads/jobs threads (default: as many as threads, one
    /// single-threaded test per core; the faster at 64 nodes per diameter, as fast as one test on
    /// every thread at 256 within the measurements' noise).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Do not make the report at the end.
    #[arg(long)]
    pub no_report: bool,
}

/// Arguments of `perigrain report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Study folders (shards of one study, or one folder).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default: the folder, when one is given; required for several, and then
    /// the merged rows and damage fields are written there too).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Loads a study file, or the built-in study.
///
/// # Errors
/// The study's error.
pub fn load_study(path: Option<&Path>) -> Result<Study, StudyError> {
    match path {
        Some(p) => Study::load(p),
        None => Study::from_str(DEFAULT_STUDY, |p| match p {
            "brazilian.ron" => super::load_scene(None).map_err(Box::new),
            other => Err(Box::new(crate::scene::SceneError::Read {
                path: other.into(),
                source: std::io::Error::other("the built-in study has no such scene"),
            })),
        })
        .map_err(|e| e.with_path("<built-in scenes/paper_study.ron>".into())),
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize), StudyError> {
    let bad = || StudyError::Shard(s.into());
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Prints a study error; returns its exit status.
fn fail(e: &StudyError) -> i32 {
    eprintln!("error: {e}");
    if e.is_bad_input() {
        super::EXIT_BAD_INPUT
    } else {
        super::EXIT_FAILED
    }
}

/// Runs `perigrain study`.
pub fn study(args: &StudyArgs) -> anyhow::Result<i32> {
    let s = match load_study(args.study.as_deref()) {
        Ok(s) => s,
        Err(e) => return Ok(fail(&e)),
    };
    let shard = match args.shard.as_deref().map(parse_shard).transpose() {
        Ok(v) => v.unwrap_or((1, 1)),
        Err(e) => return Ok(fail(&e)),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&s.name));
    let opts = study::RunOptions {
        threads: args.threads,
        jobs: args.jobs,
        shard,
        quiet: args.quiet,
    };
    let ran = if s.is_3d() {
        s.plan3()
            .and_then(|plan| study::run_study(&plan, &out, &opts))
    } else {
        s.plan()
            .and_then(|plan| study::run_study(&plan, &out, &opts))
    };
    let r = match ran {
        Ok(r) => r,
        Err(e) => return Ok(fail(&e)),
    };
    println!(
        "tests             {} in this shard, {} already done, {} run now ({} failed)",
        r.total, r.skipped, r.ran, r.failed
    );
    println!("wall time         {:.2} s", r.wall_seconds);
    if shard.1 > 1 || args.no_report {
        println!(
            "results           {} (merge the shards with `perigrain report DIR... --out DIR`)",
            out.display()
        );
        return Ok(0);
    }
    report_into(std::slice::from_ref(&out), &out)
}

/// Runs `perigrain report`.
pub fn report(args: &ReportArgs) -> anyhow::Result<i32> {
    let out = match (&args.out, args.dirs.as_slice()) {
        (Some(o), _) => o.clone(),
        (None, [one]) => one.clone(),
        (None, _) => {
            eprintln!("error: several study folders need --out DIR for the merged result");
            return Ok(super::EXIT_BAD_INPUT);
        }
    };
    report_into(&args.dirs, &out)
}

fn report_into(dirs: &[PathBuf], out: &Path) -> anyhow::Result<i32> {
    if let Err(e) = std::fs::create_dir_all(out) {
        return Ok(fail(&StudyError::io(out, e)));
    }
    let _lock = match StudyLock::acquire(out) {
        Ok(l) => l,
        Err(e) => return Ok(fail(&e)),
    };
    let is_3d = dirs
        .first()
        .and_then(|d| study::runner::read_folder_study(d).ok())
        .is_some_and(|s| s.is_3d());
    if is_3d {
        return Ok(match crate::study::report3d::make_report3(dirs, out) {
            Ok(f) => {
                print_report3(out, &f);
                0
            }
            Err(e) => fail(&e),
        });
    }
    let r = match study::make_report(dirs, out) {
        Ok(r) => r,
        Err(e) => return Ok(fail(&e)),
    };
    let f = &r.fits;
    println!(
        "report            {} ({} of {} tests, {} failed)",
        out.join("report.md").display(),
        f.tests_done,
        f.tests_expected,
        f.tests_failed
    );
    // Strengths and their Weibull fits mean something for a Brazilian study; an impact study
    // asks for fragments and the breakage threshold instead.
    let has = |a: study::Analysis| f.analyses.contains(&a);
    let strength = has(study::Analysis::SizeEffect) || has(study::Analysis::Weibull);
    if strength {
        for rf in &f.references {
            println!(
                "sigma_th          {:.6e} Pa (reference {}, {} nodes/D), E s0 = {:.6e} Pa",
                rf.sigma_th, rf.reference, rf.nodes_per_diameter, rf.e_s0
            );
        }
    }
    if strength {
        print_size_effect(&f.size_effect);
    }
    if let Some(b) = &f.breakage {
        let v = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x}"));
        println!(
            "breakage          {}: none broken up to {}, all broken from {}",
            b.axis,
            v(b.none_broken_up_to),
            v(b.all_broken_from)
        );
    }
    for p in &f.points {
        let m = |w: &Option<study::report::WeibullFit>| {
            w.as_ref()
                .map_or("-".to_string(), |w| format!("{:.2}", w.m))
        };
        let strength_part = if strength {
            format!(
                "sigma_t/sigma_th {:.4}, Weibull m {} (regression) {} (MLE), ",
                p.mean_sigma_ratio,
                m(&p.weibull_regression),
                m(&p.weibull_mle)
            )
        } else {
            String::new()
        };
        println!(
            "{:<17} {strength_part}fragments {:.2}, mean fragment area {:.4}",
            p.label, p.mean_fragment_count, p.mean_fragment_area_ratio
        );
    }
    Ok(0)
}

/// The command line's summary of a 3D study's report.
fn print_report3(out: &Path, f: &crate::study::report3d::Fits3) {
    println!(
        "report            {} ({} of {} tests, {} failed; 3D)",
        out.join("report.md").display(),
        f.tests_done,
        f.tests_expected,
        f.tests_failed
    );
    for r in &f.references {
        println!(
            "sigma_th          {:.6e} Pa (reference {}, peak force {:.6e} N)",
            r.sigma_th, r.reference, r.peak_force
        );
    }
    print_size_effect(&f.size_effect);
    for p in &f.points {
        let m = |w: &Option<study::report::WeibullFit>| {
            w.as_ref()
                .map_or("-".to_string(), |w| format!("{:.2}", w.m))
        };
        println!(
            "{:<17} sigma_t/sigma_th {:.4}, Weibull m {} (regression) {} (MLE), fragments {:.2}, mean fragment volume {:.4}",
            p.label,
            p.mean_sigma_ratio,
            m(&p.weibull_regression),
            m(&p.weibull_mle),
            p.mean_fragment_count,
            p.mean_fragment_volume_ratio
        );
    }
}

/// The summary's lines of the size-effect power laws.
fn print_size_effect(laws: &[study::report::PowerLaw]) {
    for l in laws {
        println!(
            "size effect       {}: exponent {:.4} [{:.4}, {:.4}] (95%, t), [{:.4}, {:.4}] (bootstrap)",
            l.series,
            l.exponent,
            l.exponent_ci95_t[0],
            l.exponent_ci95_t[1],
            l.exponent_ci95_bootstrap.lo,
            l.exponent_ci95_bootstrap.hi
        );
    }
}
