//! `tests.csv` and `references.csv`: one row per finished test, appended with a single write,
//! flushed and fsync'd, so a kill loses at most the tests in flight and never leaves a half row
//! that goes unnoticed: on reopening, bytes after the last newline (a torn last line) are dropped.
//! The study folder's lock file refuses a second study writing to the same folder.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::StudyError;
use super::spec::TestKey;

/// The results file of the sample tests.
pub const TESTS_CSV: &str = "tests.csv";
/// The results file of the defect-free reference tests.
pub const REFERENCES_CSV: &str = "references.csv";
/// The lock file of a study folder.
pub const LOCK_FILE: &str = ".lock";

/// One finished test. Floats are written in Rust's shortest round-trip form, so a row read back
/// holds the same bits. Two rows are equal when they write the same line (so NaN equals NaN, as
/// a determinism check needs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TestRow {
    /// `sample` or `reference`.
    pub kind: String,
    /// Point index (the reference index for references).
    pub point: usize,
    /// `D/D0` (empty without random defects).
    pub d_over_d0: Option<f64>,
    /// Grid resolution.
    pub nodes_per_diameter: u32,
    /// The loading's speed (m/s): the plate speed of a Brazilian test, the impact speed of an
    /// impact (`Loading::speed`); the column keeps its first name so older folders still read.
    pub plate_speed: f64,
    /// Sample index (0 for references).
    pub sample: u32,
    /// Seed of the sample's draws.
    pub seed: u64,
    /// Defects drawn in the circumscribing square.
    pub defects_total: usize,
    /// Defects with some part in the disk.
    pub defects_in_disk: usize,
    /// Defects in the disk crossed by at least one broken bond.
    pub defects_cracked: usize,
    /// Peak plate force (N per m of thickness).
    pub peak_force: f64,
    /// Plate travel at the peak (m).
    pub peak_displacement: f64,
    /// `σ_t = 2F/(πD)` (Pa).
    pub sigma_t: f64,
    /// Reference strength `σ_th` (Pa).
    pub sigma_th: f64,
    /// `σ_t/σ_th`.
    pub sigma_t_over_sigma_th: f64,
    /// Fragments at the scene's damage threshold.
    pub fragment_count: usize,
    /// Mean fragment area / particle area.
    pub mean_fragment_area_ratio: f64,
    /// Bonds broken.
    pub broken_bonds: u64,
    /// Steps run.
    pub steps: u64,
    /// Why the test ended.
    pub end_reason: String,
    /// `ok` or `failed`.
    pub status: String,
    /// Why it failed (empty if it did not).
    pub failure: String,
    /// Wall time of the test (s).
    pub wall_seconds: f64,
    /// Threads the test ran on.
    pub threads: usize,
    /// Rotation of the grid relative to the loading (degrees). Last, and optional when read,
    /// so that files written before it existed still read (as 0).
    #[serde(default)]
    pub grid_rotation: f64,
    // The columns below came after `grid_rotation`; files written before them read as NaN.
    /// Mass of the particle (kg per m of thickness: `ρ` times its area).
    #[serde(default = "nan")]
    pub mass: f64,
    /// Energy given to the particle up to the peak force (J per m): the plates' work `∫F·du`,
    /// or an impact's kinetic energy. NaN where the loading does not measure it.
    #[serde(default = "nan")]
    pub energy_to_peak: f64,
    /// The same up to the end of the test (J per m).
    #[serde(default = "nan")]
    pub energy_total: f64,
    /// `energy_to_peak / mass` (J/kg).
    #[serde(default = "nan")]
    pub specific_energy_to_peak: f64,
    /// `energy_total / mass` (J/kg).
    #[serde(default = "nan")]
    pub specific_energy_total: f64,
    /// Area fraction in no fragment: crack nodes and sets under `output.min_fragment_nodes`.
    #[serde(default = "nan")]
    pub fines_fraction: f64,
    /// Mass fraction finer than `D/2` (fines included).
    #[serde(default = "nan")]
    pub t2: f64,
    /// Mass fraction finer than `D/4`.
    #[serde(default = "nan")]
    pub t4: f64,
    /// Mass fraction finer than `D/10`.
    #[serde(default = "nan")]
    pub t10: f64,
    /// Mass fraction finer than `D/25`.
    #[serde(default = "nan")]
    pub t25: f64,
    /// Mass fraction finer than `D/50`.
    #[serde(default = "nan")]
    pub t50: f64,
    /// Mass fraction finer than `D/75`.
    #[serde(default = "nan")]
    pub t75: f64,
    /// Crack length the broken bonds stand for, over `D`.
    #[serde(default = "nan")]
    pub crack_length_over_d: f64,
}

fn nan() -> f64 {
    f64::NAN
}

impl PartialEq for TestRow {
    fn eq(&self, other: &Self) -> bool {
        line(self) == line(other)
    }
}

impl TestRow {
    /// Which test this row is.
    pub fn key(&self) -> TestKey {
        if self.kind == "reference" {
            TestKey::Reference(self.point)
        } else {
            TestKey::Sample {
                point: self.point,
                sample: self.sample,
            }
        }
    }
    /// Whether the test succeeded.
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }
    /// The row without what depends on the machine (wall time, threads): what two runs of the
    /// same study must agree on.
    pub fn without_timing(&self) -> TestRow {
        TestRow {
            wall_seconds: 0.0,
            threads: 0,
            ..self.clone()
        }
    }
}

/// The header line of the results files.
pub fn header() -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.serialize(example()).expect("serializable");
    let text = String::from_utf8(w.into_inner().expect("in memory")).expect("utf-8");
    text.lines().next().expect("header").to_string()
}

fn example() -> TestRow {
    TestRow::unmeasured()
}

impl TestRow {
    /// A row with nothing measured: NaN figures, zero counts, empty text.
    pub fn unmeasured() -> TestRow {
        TestRow {
            kind: String::new(),
            point: 0,
            d_over_d0: None,
            nodes_per_diameter: 0,
            plate_speed: f64::NAN,
            sample: 0,
            seed: 0,
            defects_total: 0,
            defects_in_disk: 0,
            defects_cracked: 0,
            peak_force: f64::NAN,
            peak_displacement: f64::NAN,
            sigma_t: f64::NAN,
            sigma_th: f64::NAN,
            sigma_t_over_sigma_th: f64::NAN,
            fragment_count: 0,
            mean_fragment_area_ratio: f64::NAN,
            broken_bonds: 0,
            steps: 0,
            end_reason: String::new(),
            status: String::new(),
            failure: String::new(),
            wall_seconds: 0.0,
            threads: 0,
            grid_rotation: 0.0,
            mass: f64::NAN,
            energy_to_peak: f64::NAN,
            energy_total: f64::NAN,
            specific_energy_to_peak: f64::NAN,
            specific_energy_total: f64::NAN,
            fines_fraction: f64::NAN,
            t2: f64::NAN,
            t4: f64::NAN,
            t10: f64::NAN,
            t25: f64::NAN,
            t50: f64::NAN,
            t75: f64::NAN,
            crack_length_over_d: f64::NAN,
        }
    }
}

/// The last column of each older header that files still read with: before `grid_rotation`
/// (ending at `threads`) and before the energy, fines and `t_n` columns.
const OLDER_HEADER_ENDS: [&str; 2] = ["threads", "grid_rotation"];

/// Whether `line` is the header of a results file this version reads: the current one, or an
/// older one that stops at one of [`OLDER_HEADER_ENDS`] (its rows read the missing columns as
/// NaN, or 0 for `grid_rotation`).
fn known_header(line: &str) -> bool {
    let current = header();
    line == current
        || OLDER_HEADER_ENDS.iter().any(|end| {
            line.ends_with(&format!(",{end}"))
                && current.starts_with(line)
                && current[line.len()..].starts_with(',')
        })
}

/// One CSV line (with its newline) for `row`; newlines in text fields become spaces, so every
/// record is exactly one line.
pub fn line(row: &TestRow) -> String {
    let mut row = row.clone();
    row.failure = row.failure.replace(['\n', '\r'], " ");
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.serialize(&row).expect("serializable");
    String::from_utf8(w.into_inner().expect("in memory")).expect("utf-8")
}

/// What reading a results file found.
#[derive(Debug, Default)]
pub struct ReadRows {
    /// The complete rows, in file order.
    pub rows: Vec<TestRow>,
    /// Bytes of a torn last line (no newline), if any.
    pub torn_bytes: usize,
    /// Length of the file up to the last complete line.
    pub good_len: u64,
    /// Whether the file has an older version's header (fewer columns).
    pub older_header: bool,
}

/// Reads a results file. A missing file has no rows. Bytes after the last newline are a torn
/// line (a kill or power cut in the middle of a write) and are left out; so is a last line that
/// does not parse. A bad line before the last is an error.
///
/// # Errors
/// [`StudyError::Table`] for a file that is not a results file.
pub fn read_rows(path: &Path) -> Result<ReadRows, StudyError> {
    let mut bytes = Vec::new();
    match File::open(path) {
        Ok(mut f) => {
            f.read_to_end(&mut bytes)
                .map_err(|e| StudyError::io(path, e))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(ReadRows::default()),
        Err(e) => return Err(StudyError::io(path, e)),
    }
    let good = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    let mut out = ReadRows {
        torn_bytes: bytes.len() - good,
        good_len: good as u64,
        rows: Vec::new(),
        older_header: false,
    };
    let text = std::str::from_utf8(&bytes[..good]).map_err(|_| StudyError::Table {
        path: path.into(),
        message: "not UTF-8 text".into(),
    })?;
    let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
    let Some(first) = lines.first() else {
        return Ok(out);
    };
    out.older_header = first.trim_end() != header();
    if !known_header(first.trim_end()) {
        return Err(StudyError::Table {
            path: path.into(),
            message: format!(
                "unexpected header (written by another version?): {}",
                first.trim_end()
            ),
        });
    }
    let count = lines.len();
    let mut offset = first.len() as u64;
    for (n, l) in lines.drain(..).enumerate().skip(1) {
        let parsed = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(l.as_bytes())
            .deserialize::<TestRow>()
            .next();
        match parsed {
            Some(Ok(row)) => out.rows.push(row),
            _ if n + 1 == count => {
                // A last line that does not parse: torn or garbage (e.g. NULs after a power cut).
                out.torn_bytes += l.len();
                out.good_len = offset;
                break;
            }
            Some(Err(e)) => {
                return Err(StudyError::Table {
                    path: path.into(),
                    message: format!("line {}: {e}", n + 1),
                });
            }
            None => {
                return Err(StudyError::Table {
                    path: path.into(),
                    message: format!("line {}: empty record", n + 1),
                });
            }
        }
        offset += l.len() as u64;
    }
    Ok(out)
}

/// A results file open for appending.
pub struct Appender {
    file: File,
    path: PathBuf,
}

impl Appender {
    /// Opens (creating it with its header if needed) the results file at `path`, after
    /// truncating a torn last line; returns the rows already there and the bytes dropped.
    ///
    /// # Errors
    /// I/O errors and [`read_rows`]'s.
    pub fn open(path: &Path) -> Result<(Appender, ReadRows), StudyError> {
        let read = read_rows(path)?;
        let mut file = OpenOptions::new()
            .create(true)
            .read(true)
            .write(true)
            .truncate(false)
            .open(path)
            .map_err(|e| StudyError::io(path, e))?;
        let io = |e| StudyError::io(path, e);
        if read.torn_bytes > 0 {
            file.set_len(read.good_len).map_err(io)?;
            file.sync_all().map_err(io)?;
        }
        if read.older_header {
            // Rows of the current width must not go under an older, shorter header: rewrite the
            // file with the current columns first (the older rows' new columns read as NaN).
            drop(file);
            write_rows(path, &read.rows)?;
        } else {
            if read.good_len == 0 {
                file.set_len(0).map_err(io)?;
                file.write_all(format!("{}\n", header()).as_bytes())
                    .map_err(io)?;
                file.sync_all().map_err(io)?;
            }
            drop(file);
        }
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| StudyError::io(path, e))?;
        Ok((
            Appender {
                file,
                path: path.into(),
            },
            read,
        ))
    }

    /// Appends one row with one write, then flushes it to the disk (`fsync`).
    ///
    /// # Errors
    /// I/O errors.
    pub fn append(&mut self, row: &TestRow) -> Result<(), StudyError> {
        let io = |e| StudyError::io(&self.path, e);
        self.file.write_all(line(row).as_bytes()).map_err(io)?;
        self.file.sync_data().map_err(io)
    }
}

/// Writes a whole results file atomically (temporary file, fsync, rename).
///
/// # Errors
/// I/O errors.
pub fn write_rows(path: &Path, rows: &[TestRow]) -> Result<(), StudyError> {
    let mut text = format!("{}\n", header());
    for r in rows {
        text.push_str(&line(r));
    }
    write_atomic(path, text.as_bytes())
}

/// Writes `bytes` to `path` atomically and synced ([`crate::atomic_file`], `Durability::Synced`):
/// a resumed study reads its tables back.
///
/// # Errors
/// I/O errors.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    use crate::atomic_file::{Durability, write_atomic};
    write_atomic(path, Durability::Synced, |w| w.write_all(bytes))
        .map_err(|e| StudyError::io(path, e))
}

/// An exclusive lock on a study folder, held while the value lives. It is an advisory `flock`
/// on `DIR/.lock`, which the kernel releases when the process ends, even by SIGKILL, so a killed
/// study never leaves a stale lock behind.
pub struct StudyLock {
    _file: File,
}

impl StudyLock {
    /// Takes the lock of `dir`.
    ///
    /// # Errors
    /// [`StudyError::Locked`] if another process holds it.
    pub fn acquire(dir: &Path) -> Result<StudyLock, StudyError> {
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| StudyError::io(&path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                return Err(StudyError::Locked {
                    dir: dir.into(),
                    holder: holder.trim().to_string(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(StudyError::io(&path, e)),
        }
        let _ = file.set_len(0);
        let _ = writeln!(file, "pid {}", std::process::id());
        Ok(StudyLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(sample: u32) -> TestRow {
        TestRow {
            kind: "sample".into(),
            d_over_d0: Some(0.2),
            sample,
            seed: 12345678901234567890,
            peak_force: 1.0 / 3.0,
            failure: "a, \"quoted\"\nmessage".into(),
            status: "failed".into(),
            ..example()
        }
    }

    #[test]
    fn rows_round_trip_and_torn_lines_are_dropped() {
        let dir = std::env::temp_dir().join(format!("perigrain-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        let _ = std::fs::remove_file(&path);
        {
            let (mut a, read) = Appender::open(&path).unwrap();
            assert!(read.rows.is_empty());
            a.append(&row(0)).unwrap();
            a.append(&row(1)).unwrap();
        }
        // A torn third row.
        let full = line(&row(2));
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(&full.as_bytes()[..full.len() / 2]).unwrap();
        drop(f);
        let (mut a, read) = Appender::open(&path).unwrap();
        assert_eq!(read.rows.len(), 2);
        assert_eq!(read.torn_bytes, full.len() / 2);
        assert_eq!(read.rows[0].peak_force.to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(read.rows[1].failure, "a, \"quoted\" message");
        a.append(&row(2)).unwrap();
        let again = read_rows(&path).unwrap();
        assert_eq!(again.rows.len(), 3);
        assert_eq!(again.torn_bytes, 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn older_files_read_and_are_upgraded_before_an_append() {
        let dir = std::env::temp_dir().join(format!("perigrain-table-old-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        // A file of the version before the energy columns, and one before `grid_rotation`.
        for end in OLDER_HEADER_ENDS {
            let head = header();
            let cut = head.find(&format!(",{end},")).unwrap() + end.len() + 1;
            let columns = head[..cut].split(',').count();
            let old_line = |r: &TestRow| -> String {
                let l = line(r);
                let fields: Vec<&str> = l.trim_end().split(',').collect();
                // The test rows' text fields hold no commas after `failure`'s quotes are gone.
                format!("{}\n", fields[..columns].join(","))
            };
            let plain = |s: u32| TestRow {
                failure: String::new(),
                grid_rotation: if end == "threads" { 0.0 } else { 15.0 },
                t10: 0.25,
                ..row(s)
            };
            std::fs::write(&path, format!("{}\n{}", &head[..cut], old_line(&plain(0)))).unwrap();
            let read = read_rows(&path).unwrap();
            assert!(read.older_header);
            assert_eq!(read.rows.len(), 1);
            assert!(read.rows[0].t10.is_nan(), "a missing column reads as NaN");
            assert_eq!(read.rows[0].grid_rotation, plain(0).grid_rotation);
            let (mut a, _) = Appender::open(&path).unwrap();
            a.append(&plain(1)).unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(
                text.lines().next().unwrap(),
                header(),
                "rewritten with the new header"
            );
            let again = read_rows(&path).unwrap();
            assert!(!again.older_header);
            assert_eq!(again.rows.len(), 2);
            assert!(again.rows[0].t10.is_nan());
            assert_eq!(again.rows[1], plain(1));
        }
        // Neither a header that stops mid-way nor another file's is taken.
        std::fs::write(&path, "kind,point\n").unwrap();
        assert!(read_rows(&path).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
