//! A study survives what a cluster does to it: a row torn by a kill or a power cut in the middle
//! of its write is dropped and its test run again; kills at random moments lose no finished test
//! and run none twice; two studies started on one folder are kept apart by the lock, and a lock
//! left by a dead study does not block the next one. On the tiny study
//! (`tests/scenes/ok/study_tiny.ron`: a reference and 3 sizes × 3 samples at 24 nodes/D).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use perigrain::study::table::{self, TestRow};
use perigrain::study::{self, RunOptions, Study};

const TINY: &str = "tests/scenes/ok/study_tiny.ron";
const SAMPLES: usize = 9;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("durability-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet() -> RunOptions {
    RunOptions {
        quiet: true,
        ..RunOptions::default()
    }
}

fn plan() -> study::Plan {
    Study::load(Path::new(TINY)).unwrap().plan().unwrap()
}

/// The rows of `file` in `dir`, sorted, without timing; asserts no torn line and no test twice.
fn rows(dir: &Path, file: &str) -> Vec<TestRow> {
    let read = table::read_rows(&dir.join(file)).unwrap();
    assert_eq!(read.torn_bytes, 0, "{}", dir.display());
    let mut rows: Vec<TestRow> = read.rows.iter().map(TestRow::without_timing).collect();
    rows.sort_by_key(TestRow::key);
    let mut keys: Vec<_> = rows.iter().map(TestRow::key).collect();
    keys.dedup();
    assert_eq!(keys.len(), rows.len(), "a test appears twice in {file}");
    rows
}

fn uninterrupted(name: &str) -> PathBuf {
    let dir = tmp(name);
    study::run_study(&plan(), &dir, &quiet()).unwrap();
    study::make_report(std::slice::from_ref(&dir), &dir).unwrap();
    dir
}

#[test]
fn a_row_torn_in_the_middle_is_dropped_and_its_test_run_again() {
    let whole = uninterrupted("torn-whole");
    let dir = tmp("torn");
    std::fs::create_dir_all(&dir).unwrap();
    for f in [
        "study.ron",
        "shard",
        table::REFERENCES_CSV,
        table::TESTS_CSV,
    ] {
        std::fs::copy(whole.join(f), dir.join(f)).unwrap();
    }
    std::fs::create_dir_all(dir.join(study::runner::DAMAGE_DIR)).unwrap();
    // What a power cut leaves: the file ends in the middle of its last row.
    let csv = dir.join(table::TESTS_CSV);
    let text = std::fs::read(&csv).unwrap();
    let last_start = text[..text.len() - 1]
        .iter()
        .rposition(|&b| b == b'\n')
        .unwrap()
        + 1;
    let cut = last_start + (text.len() - last_start) / 2;
    std::fs::write(&csv, &text[..cut]).unwrap();
    let torn = table::read_rows(&csv).unwrap();
    assert_eq!(
        (torn.rows.len(), torn.torn_bytes),
        (SAMPLES - 1, cut - last_start)
    );
    let r = study::run_study(&plan(), &dir, &quiet()).unwrap();
    assert_eq!(r.torn_lines_dropped, 1);
    assert_eq!((r.ran, r.skipped, r.failed), (1, SAMPLES, 0));
    assert_eq!(rows(&dir, table::TESTS_CSV), rows(&whole, table::TESTS_CSV));
}

fn perigrain(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_perigrain"));
    c.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn spawn_study(dir: &Path) -> Child {
    perigrain(&["study", TINY, "--out", dir.to_str().unwrap(), "--quiet"])
        .spawn()
        .unwrap()
}

/// xorshift64: the kill moments, reproducible from a fixed seed.
fn next(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

#[test]
fn kills_at_random_moments_lose_no_test_and_run_none_twice() {
    let whole = uninterrupted("kills-whole");
    let dir = tmp("kills");
    // The kill moments span the time a whole run takes here and now (measured on the binary,
    // start-up included), so that kills land mid-study on a loaded machine too.
    let start = Instant::now();
    let probe = tmp("kills-timing");
    assert!(spawn_study(&probe).wait().unwrap().success());
    let span_ms = (start.elapsed().as_millis() as u64).max(100);
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let (mut kills, mut attempts, mut most_rows) = (0, 0, 0);
    // SIGKILL at a random moment of a (two tests at a time) run, until six kills landed in a
    // running study; each run resumes what the previous left.
    while kills < 6 && attempts < 30 {
        attempts += 1;
        let mut child = spawn_study(&dir);
        let delay = Duration::from_millis(span_ms / 20 + next(&mut rng) % (span_ms * 9 / 10));
        std::thread::sleep(delay);
        let running = child.try_wait().unwrap().is_none();
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        if running {
            kills += 1;
        } else {
            // It finished before the kill: start over so that the next kills land mid-study.
            std::fs::remove_dir_all(&dir).unwrap();
        }
        // Whatever the moment, what is on disk is whole rows, each test at most once.
        if dir.exists() {
            let read = table::read_rows(&dir.join(table::TESTS_CSV)).unwrap();
            let mut keys: Vec<_> = read.rows.iter().map(TestRow::key).collect();
            keys.sort();
            let n = keys.len();
            keys.dedup();
            assert_eq!(keys.len(), n, "a test twice after kill {kills}");
            most_rows = most_rows.max(n);
        }
    }
    eprintln!(
        "study kills survived: {kills} (of {attempts} runs), {most_rows} rows before the last"
    );
    assert!(
        most_rows > 0,
        "every kill came before the first row: nothing was resumed"
    );
    assert_eq!(
        kills, 6,
        "only {kills} of {attempts} kills landed in a running study"
    );
    let out = spawn_study(&dir).wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(rows(&dir, table::TESTS_CSV), rows(&whole, table::TESTS_CSV));
    assert_eq!(
        rows(&dir, table::REFERENCES_CSV),
        rows(&whole, table::REFERENCES_CSV)
    );
    assert_eq!(rows(&dir, table::TESTS_CSV).len(), SAMPLES);
    assert_eq!(
        std::fs::read(dir.join("fits.json")).unwrap(),
        std::fs::read(whole.join("fits.json")).unwrap()
    );
}

#[test]
fn a_second_study_started_on_a_busy_folder_exits_2_and_a_dead_holders_lock_is_no_obstacle() {
    let dir = tmp("two");
    let mut first = spawn_study(&dir);
    // The first study holds the lock from before it writes references.csv.
    let start = Instant::now();
    while !dir.join(table::REFERENCES_CSV).exists() {
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(1));
    }
    let second = spawn_study(&dir).wait_with_output().unwrap();
    let first_running = first.try_wait().unwrap().is_none();
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(
        first_running,
        "the first study ended before the second started"
    );
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("in use by another study") && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    assert!(first.wait().unwrap().success());
    assert_eq!(rows(&dir, table::TESTS_CSV).len(), SAMPLES);

    // A lock file whose holder died (here: a PID that no process has) is stale: the lock is the
    // kernel's, gone with its holder, and the next study takes the folder.
    let stale = tmp("stale");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join(table::LOCK_FILE), "pid 4194304\n").unwrap();
    let out = spawn_study(&stale).wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(rows(&stale, table::TESTS_CSV).len(), SAMPLES);
}
