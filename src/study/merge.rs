//! Merging study folders (shards) into one set of rows: what the report and the breakage
//! analysis both read.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::StudyError;
use super::runner::{damage_path, read_folder_study};
use super::spec::{PlanOf, Study, TestKey};
use super::table::{self, REFERENCES_CSV, TESTS_CSV, TestRow};

/// The merged content of study folders of 2D scenes.
pub type Merged = MergedOf<crate::scene::Scene>;

/// The merged content of study folders, whatever the kind of their scenes (`S`).
#[derive(Debug, Clone)]
pub struct MergedOf<S> {
    /// The study.
    pub plan: PlanOf<S>,
    /// Reference rows, by reference index.
    pub references: Vec<TestRow>,
    /// Sample rows, in canonical order (point, sample).
    pub rows: Vec<TestRow>,
    /// The folder holding each test's damage field.
    pub damage: BTreeMap<TestKey, PathBuf>,
    /// Torn or unparsable last lines left out.
    pub torn: usize,
}

impl<S> MergedOf<S> {
    /// The strength of reference test `r`, if it ran and succeeded.
    pub fn reference_sigma_t(&self, r: usize) -> Option<f64> {
        self.references
            .iter()
            .find(|row| row.point == r && row.ok())
            .map(|row| row.sigma_t)
    }
}

/// Reads and merges study folders: they must hold the same study; a test present in several
/// must have the same row there (timing aside).
///
/// # Errors
/// [`StudyError::Merge`] for folders of different studies or conflicting rows; I/O errors.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, StudyError> {
    merge_with(dirs, Study::plan, damage_path)
}

/// [`merge`] for any kind of scene: `plan` expands the study, `field_path` names a test's
/// damage field inside a folder.
///
/// # Errors
/// As [`merge`].
pub fn merge_with<S>(
    dirs: &[PathBuf],
    plan: impl Fn(&Study) -> Result<PlanOf<S>, StudyError>,
    field_path: impl Fn(TestKey) -> PathBuf,
) -> Result<MergedOf<S>, StudyError> {
    let Some(first) = dirs.first() else {
        return Err(StudyError::Merge("no study folder given".into()));
    };
    let study = read_folder_study(first)?;
    let mut refs: BTreeMap<TestKey, TestRow> = BTreeMap::new();
    let mut rows: BTreeMap<TestKey, TestRow> = BTreeMap::new();
    let mut damage = BTreeMap::new();
    let mut torn = 0;
    for dir in dirs {
        let s = read_folder_study(dir)?;
        if s != study {
            return Err(StudyError::Merge(format!(
                "{} holds another study than {} (their study.ron differ)",
                dir.display(),
                first.display()
            )));
        }
        for (file, map) in [(REFERENCES_CSV, &mut refs), (TESTS_CSV, &mut rows)] {
            let read = table::read_rows(&dir.join(file))?;
            torn += usize::from(read.torn_bytes > 0);
            for row in read.rows {
                let key = row.key();
                if let Some(old) = map.get(&key) {
                    if old.without_timing() != row.without_timing() {
                        return Err(StudyError::Merge(format!(
                            "{} and another folder disagree on {key:?}",
                            dir.join(file).display()
                        )));
                    }
                    continue;
                }
                if dir.join(field_path(key)).is_file() {
                    damage.insert(key, dir.clone());
                }
                map.insert(key, row);
            }
        }
    }
    let plan = plan(&study)?;
    Ok(MergedOf {
        plan,
        references: refs.into_values().collect(),
        rows: rows.into_values().collect(),
        damage,
        torn,
    })
}
