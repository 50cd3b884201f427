//! Running a study: the tests of a shard in parallel, one row per finished test appended to the
//! results files, resumable.
//!
//! `jobs` tests run at once, each on its own rayon pool of `threads / jobs` threads. A worker runs
//! its test, writes its damage field (atomically), then hands its row to the main thread, which
//! appends it to `tests.csv` and fsyncs: a row on disk implies a complete damage field, and a kill
//! loses only the tests in flight. A rerun skips every test already in the file.

use std::collections::{HashMap, HashSet, VecDeque};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, mpsc};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::StudyError;
use super::damage::DamageField;
use super::spec::{Plan, PlanOf, Study, StudyScene, TestKey};
use super::table::{self, Appender, REFERENCES_CSV, StudyLock, TESTS_CSV, TestRow};
use crate::components::{Defect, Lattice};
use crate::discretize::segments_cross;
use crate::loading::brazilian::tensile_strength;
use crate::resources::EndReason;
use crate::scene::Body;
use crate::sim::Sim;

/// The copy of the study a folder was made by.
pub const STUDY_RON: &str = "study.ron";
/// Which shard a folder holds (`K/N`).
pub const SHARD_FILE: &str = "shard";
/// The folder of the damage fields.
pub const DAMAGE_DIR: &str = "damage";

/// How to run a study.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Threads in all (0: one per core).
    pub threads: usize,
    /// Tests at once (0: as many as threads, each single-threaded, the faster on this machine).
    pub jobs: usize,
    /// Shard `(k, n)`, 1-based `k`.
    pub shard: (usize, usize),
    /// No progress output.
    pub quiet: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            threads: 0,
            jobs: 0,
            shard: (1, 1),
            quiet: false,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunReport {
    /// Tests of the shard (references included).
    pub total: usize,
    /// Already done before this run.
    pub skipped: usize,
    /// Run now.
    pub ran: usize,
    /// Run now and failed.
    pub failed: usize,
    /// Torn last lines dropped on opening.
    pub torn_lines_dropped: usize,
    /// Wall time of this run (s).
    pub wall_seconds: f64,
}

/// What the runner needs of a study's scenes, 2D or 3D: how to run one test and keep the
/// damage field it leaves.
pub trait StudyTest: StudyScene + Send + Sync {
    /// The damage field a test leaves.
    type Field: Send;
    /// Runs one test on the current rayon pool; returns its row and its damage field (none if
    /// the test could not be built). A panic in the engine becomes a failed row.
    fn run_test(
        plan: &PlanOf<Self>,
        key: TestKey,
        sigma_th: f64,
        threads: usize,
    ) -> (TestRow, Option<Self::Field>);
    /// Writes a test's damage field into the study folder `dir`, atomically.
    ///
    /// # Errors
    /// I/O errors.
    fn write_field(field: &Self::Field, dir: &Path, key: TestKey) -> Result<(), StudyError>;
}

impl StudyTest for crate::scene::Scene {
    type Field = DamageField;
    fn run_test(
        plan: &Plan,
        key: TestKey,
        sigma_th: f64,
        threads: usize,
    ) -> (TestRow, Option<DamageField>) {
        run_test(plan, key, sigma_th, threads)
    }
    fn write_field(field: &DamageField, dir: &Path, key: TestKey) -> Result<(), StudyError> {
        field.write_png(&dir.join(damage_path(key)))
    }
}

/// The damage-field file of a test, relative to the study folder.
pub fn damage_path(key: TestKey) -> PathBuf {
    let name = match key {
        TestKey::Reference(r) => format!("ref{r:02}.png"),
        TestKey::Sample { point, sample } => format!("p{point:03}_s{sample:05}.png"),
    };
    Path::new(DAMAGE_DIR).join(name)
}

/// The study as written to `study.ron`.
pub fn study_text(study: &Study) -> String {
    let pretty = ron::ser::PrettyConfig::new().struct_names(true);
    ron::ser::to_string_pretty(study, pretty).expect("a study serializes")
}

/// Reads the study a folder was made by.
///
/// # Errors
/// I/O and parse errors.
pub fn read_folder_study(dir: &Path) -> Result<Study, StudyError> {
    let path = dir.join(STUDY_RON);
    let text = std::fs::read_to_string(&path).map_err(|e| StudyError::io(&path, e))?;
    Study::from_str(&text, |p| {
        Err(Box::new(crate::scene::SceneError::Invalid {
            path: path.clone(),
            field: "base".into(),
            message: format!("expected an inline base, got the path {p}"),
        }))
    })
    .map_err(|e| e.with_path(path.clone()))
}

/// Runs (or resumes) the tests of `opts.shard` of `plan` in `dir`.
///
/// # Errors
/// [`StudyError::Locked`] if another study holds the folder, [`StudyError::Mismatch`] if the
/// folder holds another study or shard, I/O errors. Failed tests are rows, not errors.
pub fn run_study<S: StudyTest>(
    plan: &PlanOf<S>,
    dir: &Path,
    opts: &RunOptions,
) -> Result<RunReport, StudyError> {
    let start = Instant::now();
    let (k, n) = opts.shard;
    if n == 0 || k == 0 || k > n {
        return Err(StudyError::Shard(format!("{k}/{n}")));
    }
    std::fs::create_dir_all(dir.join(DAMAGE_DIR)).map_err(|e| StudyError::io(dir, e))?;
    let _lock = StudyLock::acquire(dir)?;
    check_or_write(dir, STUDY_RON, &study_text(&plan.study), |old| {
        let parsed = read_folder_study(dir).ok();
        parsed.as_ref() == Some(&plan.study) || old == study_text(&plan.study)
    })?;
    check_or_write(dir, SHARD_FILE, &format!("{k}/{n}\n"), |_| false)?;

    let keys = plan.shard(k, n);
    let mut report = RunReport {
        total: keys.len(),
        ..RunReport::default()
    };
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism().map_or(1, |p| p.get())
    } else {
        opts.threads
    };
    let jobs = if opts.jobs == 0 { threads } else { opts.jobs }.clamp(1, threads.max(1));
    let progress = Progress::new(opts.quiet);

    // References first: every sample's σ_t/σ_th needs its reference.
    let (mut refs_out, read) = Appender::open(&dir.join(REFERENCES_CSV))?;
    report.torn_lines_dropped += usize::from(read.torn_bytes > 0);
    let mut sigma_th: HashMap<usize, f64> = HashMap::new();
    for r in &read.rows {
        if let TestKey::Reference(i) = r.key() {
            check_reference_row(plan, dir, r, i)?;
            sigma_th.insert(i, if r.ok() { r.sigma_t } else { f64::NAN });
        }
    }
    let todo: Vec<TestKey> = keys
        .iter()
        .copied()
        .filter(|t| matches!(t, TestKey::Reference(i) if !sigma_th.contains_key(i)))
        .collect();
    report.skipped += keys
        .iter()
        .filter(|t| matches!(t, TestKey::Reference(_)))
        .count()
        - todo.len();
    let ref_jobs = jobs.min(todo.len()).max(1);
    progress.start(todo.len());
    run_parallel(
        plan,
        dir,
        &todo,
        ref_jobs,
        threads / ref_jobs,
        &HashMap::new(),
        &progress,
        |row| {
            if let TestKey::Reference(i) = row.key() {
                sigma_th.insert(i, if row.ok() { row.sigma_t } else { f64::NAN });
            }
            report.ran += 1;
            report.failed += usize::from(!row.ok());
            refs_out.append(row)
        },
    )?;

    let (mut tests_out, read) = Appender::open(&dir.join(TESTS_CSV))?;
    report.torn_lines_dropped += usize::from(read.torn_bytes > 0);
    if read.torn_bytes > 0 && !opts.quiet {
        eprintln!(
            "warning: dropped a torn last line ({} bytes) of {}",
            read.torn_bytes,
            dir.join(TESTS_CSV).display()
        );
    }
    let done: HashSet<TestKey> = read.rows.iter().map(TestRow::key).collect();
    // Each point's σ_th from the reference tests done (NaN where one did not run or failed).
    let th: HashMap<usize, f64> = plan
        .points
        .iter()
        .map(|p| (p.index, plan.sigma_th(p, |r| sigma_th.get(&r).copied())))
        .collect();
    let restated = restate_sigma_th(&read.rows, &th);
    if !restated.is_empty() {
        // Rows done against other reference tests (the folder's `reference` was changed and its
        // references.csv removed): σ_th enters nothing of a test but its two σ_th columns, so
        // they take the present references' value instead of the test being rerun.
        drop(tests_out);
        let rows: Vec<TestRow> = read
            .rows
            .iter()
            .map(|r| restated.get(&r.key()).cloned().unwrap_or_else(|| r.clone()))
            .collect();
        table::write_rows(&dir.join(TESTS_CSV), &rows)?;
        tests_out = Appender::open(&dir.join(TESTS_CSV))?.0;
        if !opts.quiet {
            eprintln!(
                "{}: {} rows of {} took σ_th from other references; their sigma_th and sigma_t_over_sigma_th now hold the present references' σ_th",
                plan.study.name,
                restated.len(),
                dir.join(TESTS_CSV).display()
            );
        }
    }
    let todo: Vec<TestKey> = keys
        .iter()
        .copied()
        .filter(|t| matches!(t, TestKey::Sample { .. }) && !done.contains(t))
        .collect();
    report.skipped += keys
        .iter()
        .filter(|t| matches!(t, TestKey::Sample { .. }))
        .count()
        - todo.len();
    if !opts.quiet {
        eprintln!(
            "{}: {} tests in this shard ({k}/{n}), {} done, {} to run, {jobs} at once x {} thread(s) -> {}",
            plan.study.name,
            report.total,
            report.skipped,
            todo.len(),
            (threads / jobs).max(1),
            dir.display()
        );
    }
    progress.start(todo.len());
    run_parallel(
        plan,
        dir,
        &todo,
        jobs,
        threads / jobs,
        &th,
        &progress,
        |row| {
            report.ran += 1;
            report.failed += usize::from(!row.ok());
            tests_out.append(row)
        },
    )?;
    progress.finish();
    report.wall_seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// The sample rows whose `sigma_th` is not their point's present one (to the bit; NaN equal to
/// NaN), with both σ_th columns restated.
fn restate_sigma_th(rows: &[TestRow], th: &HashMap<usize, f64>) -> HashMap<TestKey, TestRow> {
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    rows.iter()
        .filter(|r| matches!(r.key(), TestKey::Sample { .. }))
        .filter_map(|r| {
            let v = *th.get(&r.point)?;
            (!same(r.sigma_th, v)).then(|| {
                let mut r = r.clone();
                r.sigma_th = v;
                r.sigma_t_over_sigma_th = r.sigma_t / v;
                (r.key(), r)
            })
        })
        .collect()
}

/// Refuses a row of references.csv that another reference test gave: one whose seed or
/// lattice turn is not that of the plan's reference `i` (an older file without the turn passes
/// on its seed), which a change of the study's `reference` leaves behind.
fn check_reference_row<S: StudyScene>(
    plan: &PlanOf<S>,
    dir: &Path,
    row: &TestRow,
    i: usize,
) -> Result<(), StudyError> {
    let key = TestKey::Reference(i);
    let mismatch = |what: String| {
        Err(StudyError::Mismatch {
            dir: dir.into(),
            message: format!(
                "row {i} of its {REFERENCES_CSV} is another reference test than this study's reference {i} ({what}); remove {REFERENCES_CSV} to run the study's references (the samples are kept, and their σ_th columns restated)"
            ),
        })
    };
    let Some(scene) = plan.references.get(i) else {
        return mismatch(format!(
            "the study has {} reference tests",
            plan.references.len()
        ));
    };
    if row.seed != plan.seed(key) {
        return mismatch(format!("seed {} against {}", row.seed, plan.seed(key)));
    }
    let turn = scene.turn_degrees();
    if row.grid_rotation.is_finite() && (row.grid_rotation - turn).abs() > 1e-9 {
        return mismatch(format!(
            "the lattice turned by {}° against {turn}°",
            row.grid_rotation
        ));
    }
    Ok(())
}

/// Writes `name` in `dir` with `text` if missing; if present and `same(old)` is false and the
/// text differs, refuses.
fn check_or_write(
    dir: &Path,
    name: &str,
    text: &str,
    same: impl Fn(&str) -> bool,
) -> Result<(), StudyError> {
    let path = dir.join(name);
    match std::fs::read_to_string(&path) {
        Ok(old) if old == text || same(&old) => Ok(()),
        Ok(old) => Err(StudyError::Mismatch {
            dir: dir.into(),
            message: format!(
                "its {name} differs from this run's {}; use another --out folder (or run the study in the folder's {name})",
                first_difference(&old, text)
            ),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            table::write_atomic(&path, text.as_bytes())
        }
        Err(e) => Err(StudyError::io(&path, e)),
    }
}

/// Where two texts first differ, for a message: the line number and both lines, with the field
/// the line sits in when the texts are pretty RON (the nearest line above it that opens a
/// struct or list, `name: Type(` or `name: [`).
fn first_difference(folder: &str, run: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (folder.lines().collect(), run.lines().collect());
    let k = (0..a.len().max(b.len()))
        .find(|&k| a.get(k) != b.get(k))
        .unwrap_or(0);
    let line = |v: &[&str]| {
        v.get(k)
            .map_or("(nothing)".to_string(), |l| format!("`{}`", l.trim()))
    };
    let within = b[..k.min(b.len())]
        .iter()
        .rev()
        .find(|l| {
            let t = l.trim_end();
            t.contains(':') && (t.ends_with('(') || t.ends_with('['))
        })
        .map(|l| format!(" in `{}`", l.trim().split(':').next().unwrap_or("").trim()))
        .unwrap_or_default();
    format!(
        "at line {}{within}: the folder has {}, this run {}",
        k + 1,
        line(&a),
        line(&b)
    )
}

/// Progress display: a bar on a terminal, one line per test otherwise.
struct Progress {
    bar: ProgressBar,
    lines: bool,
}

impl Progress {
    fn new(quiet: bool) -> Progress {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(0)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} tests, {msg}, ETA {eta_precise}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        let lines = !quiet && bar.is_hidden();
        Progress { bar, lines }
    }
    fn start(&self, len: usize) {
        self.bar.set_length(len as u64);
        self.bar.set_position(0);
        self.bar.set_message(format!("{len} left"));
        self.bar.reset_eta();
    }
    fn done(&self, row: &TestRow) {
        self.bar.inc(1);
        let left = self.bar.length().unwrap_or(0) - self.bar.position();
        self.bar.set_message(format!("{left} left"));
        if self.lines {
            let pos = self.bar.position();
            let eta = self.bar.eta().as_secs();
            eprintln!(
                "[{pos}/{}] {} point {} sample {}: {} sigma_t/sigma_th {:.4} fragments {} ({:.1} s), {left} left, ETA {}h{:02}m{:02}s",
                self.bar.length().unwrap_or(0),
                row.kind,
                row.point,
                row.sample,
                row.status,
                row.sigma_t_over_sigma_th,
                row.fragment_count,
                row.wall_seconds,
                eta / 3600,
                eta / 60 % 60,
                eta % 60
            );
        }
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `todo` on `jobs` workers of `threads_per_test` threads each; `sink` gets every row on the
/// calling thread, in completion order. The first error of a sink or a damage-field write stops
/// the workers taking new tests and is returned once the tests in flight are done.
#[allow(clippy::too_many_arguments, reason = "one private call site per phase")]
fn run_parallel<S: StudyTest>(
    plan: &PlanOf<S>,
    dir: &Path,
    todo: &[TestKey],
    jobs: usize,
    threads_per_test: usize,
    sigma_th: &HashMap<usize, f64>,
    progress: &Progress,
    mut sink: impl FnMut(&TestRow) -> Result<(), StudyError>,
) -> Result<(), StudyError> {
    if todo.is_empty() {
        return Ok(());
    }
    let queue = Mutex::new(todo.iter().copied().collect::<VecDeque<_>>());
    let stop = AtomicBool::new(false);
    let threads_per_test = threads_per_test.max(1);
    let (tx, rx) = mpsc::channel::<Result<TestRow, StudyError>>();
    std::thread::scope(|s| {
        for _ in 0..jobs.min(todo.len()) {
            let tx = tx.clone();
            let (queue, stop) = (&queue, &stop);
            s.spawn(move || {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(threads_per_test)
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        let _ = tx.send(Err(StudyError::io(dir, std::io::Error::other(e))));
                        return;
                    }
                };
                loop {
                    if stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let Some(key) = queue.lock().expect("queue").pop_front() else {
                        return;
                    };
                    let th = match key {
                        TestKey::Sample { point, .. } => *sigma_th.get(&point).unwrap_or(&f64::NAN),
                        TestKey::Reference(_) => f64::NAN,
                    };
                    let (row, field) =
                        pool.install(|| S::run_test(plan, key, th, threads_per_test));
                    let written = match field {
                        Some(f) => S::write_field(&f, dir, key),
                        None => Ok(()),
                    };
                    if tx.send(written.map(|()| row)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut first_error = None;
        for msg in rx {
            match msg.and_then(|row| {
                sink(&row)?;
                Ok(row)
            }) {
                Ok(row) => progress.done(&row),
                Err(e) => {
                    stop.store(true, Ordering::SeqCst);
                    first_error.get_or_insert(e);
                }
            }
        }
        first_error.map_or(Ok(()), Err)
    })
}

/// Runs one test on the current rayon pool; returns its row and its damage field (none if the
/// world could not be built). A panic in the engine becomes a failed row.
pub fn run_test(
    plan: &Plan,
    key: TestKey,
    sigma_th: f64,
    threads: usize,
) -> (TestRow, Option<DamageField>) {
    let scene = plan.scene(key);
    let (kind, point, sample) = match key {
        TestKey::Reference(r) => ("reference", r, 0),
        TestKey::Sample { point, sample } => ("sample", point, sample),
    };
    let nodes_per_diameter = match scene.body {
        Body::Disk {
            nodes_per_diameter, ..
        } => nodes_per_diameter,
        _ => 0,
    };
    let plate_speed = scene.loading.speed().unwrap_or(f64::NAN);
    let d_over_d0 = match scene.defects {
        crate::scene::Defects::Random { d_over_d0, .. } => Some(d_over_d0),
        _ => None,
    };
    let grid_rotation = scene.turn_degrees();
    let mut row = TestRow {
        grid_rotation,
        kind: kind.into(),
        point,
        d_over_d0,
        nodes_per_diameter,
        plate_speed,
        sample,
        seed: plan.seed(key),
        sigma_th,
        status: "failed".into(),
        threads,
        ..TestRow::unmeasured()
    };
    let start = Instant::now();
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| {
        let mut sim = Sim::from_scene(&scene).map_err(|e| e.to_string())?;
        let reason = sim.run();
        Ok::<_, String>((reason, sim))
    }));
    row.wall_seconds = start.elapsed().as_secs_f64();
    let (reason, sim) = match outcome {
        Ok(Ok(v)) => v,
        Ok(Err(e)) => {
            row.failure = format!("cannot build the test: {e}");
            return (row, None);
        }
        Err(panic) => {
            row.failure = format!("the engine panicked: {}", panic_message(&*panic));
            return (row, None);
        }
    };
    let r = sim.results();
    row.defects_total = r.defects_total;
    row.defects_in_disk = r.defects_in_disk;
    row.defects_cracked = defects_cracked(&sim);
    row.peak_force = r.peak_force;
    row.peak_displacement = r.peak_displacement;
    row.sigma_t = tensile_strength(r.peak_force, sim.scene().body.size());
    if matches!(key, TestKey::Reference(_)) {
        row.sigma_th = row.sigma_t;
    }
    row.sigma_t_over_sigma_th = row.sigma_t / row.sigma_th;
    row.fragment_count = r.fragments.count();
    row.mean_fragment_area_ratio = r.mean_fragment_area_ratio();
    row.broken_bonds = r.broken_bonds;
    row.mass = r.mass;
    row.energy_to_peak = r.energy_to_peak.unwrap_or(f64::NAN);
    row.energy_total = r.energy_total.unwrap_or(f64::NAN);
    row.specific_energy_to_peak = r.specific_energy_to_peak().unwrap_or(f64::NAN);
    row.specific_energy_total = r.specific_energy_total().unwrap_or(f64::NAN);
    row.fines_fraction = r.fragments.fines_fraction();
    [row.t2, row.t4, row.t10, row.t25, row.t50, row.t75] = r.t_n();
    row.crack_length_over_d = r.crack_length / sim.scene().body.size();
    row.steps = r.steps;
    row.end_reason = reason.as_str().into();
    match (&r.failure, reason) {
        (Some(f), _) => row.failure = f.clone(),
        (None, EndReason::NumericalFailure) => row.failure = "numerical failure".into(),
        (None, _) => row.status = "ok".into(),
    }
    let field = DamageField::of(lattice(&sim), sim.body().1);
    (row, Some(field))
}

fn lattice(sim: &Sim) -> &Lattice {
    let mut q = sim
        .world
        .try_query::<&Lattice>()
        .expect("registered at spawn");
    q.iter(&sim.world).next().expect("one body")
}

/// Defects (with some part in the body) that at least one broken bond crosses: the defects the
/// cracks ran through or along. A bond crossing a defect has both ends within a horizon of the
/// segment, so only the grid cells of the segment's bounding box grown by the horizon are visited.
pub fn defects_cracked(sim: &Sim) -> usize {
    let (nodes, bonds) = sim.body();
    let lattice = lattice(sim);
    let h = sim.derived().horizon;
    let Some(mut q) = sim.world.try_query::<&Defect>() else {
        return 0;
    };
    q.iter(&sim.world)
        .filter(|d| d.inside)
        .filter(|d| {
            // The defect is in the plates' frame; the lattice turns its box into grid cells.
            let ([i0, j0], [i1, j1]) = lattice.cells_near(d.a, d.b, h);
            (j0..=j1).any(|j| {
                (i0..=i1).any(|i| {
                    let Some(node) = lattice.node_at(i, j) else {
                        return false;
                    };
                    let node = node as usize;
                    bonds.row(node).any(|b| {
                        !bonds.intact[b]
                            && segments_cross(
                                nodes.ref_pos[node],
                                nodes.ref_pos[bonds.neighbor[b] as usize],
                                d.a,
                                d.b,
                            )
                    })
                })
            })
        })
        .count()
}

/// The message a test's panic carried (a `String` or a `&str`), for its row's `failure`.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into())
}
