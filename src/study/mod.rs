//! Parametric studies (docs/MODEL.md §5–§6): a study file sweeps parameters of a base test, runs
//! many samples per point in parallel (resumable, shardable), keeps every test's row and damage
//! field, and makes the fits, figures and report.
//!
//! A study folder holds:
//!
//! | file | holds |
//! |---|---|
//! | `study.ron` | the study, its base scene inlined (a rerun must match it) |
//! | `shard` | `K/N`, the shard this folder holds (`1/1` unsharded) |
//! | `references.csv`, `tests.csv` | one row per finished test ([`table::TestRow`]), appended and fsync'd |
//! | `damage/*.png` | every test's damage field ([`damage::DamageField`]); `damage/*.damage3` in a study of 3D scenes ([`dim3::Damage3`]) |
//! | `fits.json`, `report.md`, `figures/*.{png,svg}` | the analyses ([`report`]) |
//! | `.lock` | the lock a running study holds |

pub mod breakage;
pub mod comminution;
pub mod comminution_report;
pub mod crack_report;
pub mod damage;
pub mod dim3;
pub mod figures;
pub mod merge;
pub mod report;
pub mod report3d;
pub mod runner;
pub mod spec;
pub mod stats;
pub mod table;

use std::path::{Path, PathBuf};

pub use report::{ReportSummary, make_report};
pub use runner::{RunOptions, RunReport, run_study};
pub use spec::{Analysis, Axis, Base, Plan, Reference, Study, TestKey, Thresholds, sample_seed};

/// Why a study could not run or be reported.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study file could not be read.
    #[error("cannot read study {}: {source}", .path.display())]
    Read {
        /// The study file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// RON syntax or shape error.
    #[error("{}:{}:{}: {}", .path.display(), .source.span.start.line, .source.span.start.col, .source.code)]
    Parse {
        /// The study file.
        path: PathBuf,
        /// The RON error, with its position.
        source: Box<ron::error::SpannedError>,
    },
    /// A value out of range or inconsistent.
    #[error("{}: invalid value of `{field}`: {message}", .path.display())]
    Invalid {
        /// The study file.
        path: PathBuf,
        /// The field path.
        field: String,
        /// What was expected.
        message: String,
    },
    /// The base scene is bad.
    #[error("base scene: {0}")]
    Base(Box<crate::scene::SceneError>),
    /// A bad `--shard`.
    #[error("invalid shard {0}: expected K/N with 1 ≤ K ≤ N")]
    Shard(String),
    /// Another study holds the folder.
    #[error(
        "study folder {} is in use by another study ({holder}); wait for it or use another --out",
        .dir.display()
    )]
    Locked {
        /// The folder.
        dir: PathBuf,
        /// What the lock file says about its holder.
        holder: String,
    },
    /// The folder holds another study or shard.
    #[error("study folder {} holds another study: {message}", .dir.display())]
    Mismatch {
        /// The folder.
        dir: PathBuf,
        /// What differs.
        message: String,
    },
    /// A results file that cannot be read as one.
    #[error("{}: {message}", .path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Folders that cannot be merged.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// A figure could not be drawn.
    #[error("cannot draw {name}: {message}")]
    Plot {
        /// The figure.
        name: String,
        /// The drawing error.
        message: String,
    },
    /// An I/O error on a file of the study folder.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl StudyError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> StudyError {
        StudyError::Io {
            path: path.into(),
            source,
        }
    }
    /// Whether the error is the user's input (exit status 2) rather than a failure. A folder
    /// locked by another study counts as input: the command asked for a folder in use.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            StudyError::Read { .. }
                | StudyError::Parse { .. }
                | StudyError::Invalid { .. }
                | StudyError::Base(_)
                | StudyError::Shard(_)
                | StudyError::Locked { .. }
                | StudyError::Mismatch { .. }
                | StudyError::Merge(_)
        )
    }
}
