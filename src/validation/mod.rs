//! The verification suite (`perigrain validate`): seventeen cases that compare what the engine
//! computes with what theory predicts, each with a tolerance justified in `docs/VERIFICATION.md`:
//! ten of the 2D engine, each from a scene under `scenes/verification/`, and seven of the 3D engine
//! ([`dim3`], on boxes and bars of its lattice and on `scenes/sphere.ron`).
//!
//! | case | checks |
//! |---|---|
//! | 1 [`elastic::youngs_modulus`] | Young's modulus of a tension test in the bulk (calibrated and analytic `c`) |
//! | 2 [`elastic::poisson_ratio`] | Poisson's ratio of the same test |
//! | 3 [`brazilian::elastic_disk`] | centre stress of an elastic Brazilian disk vs the point-load and arc-load solutions |
//! | 4 [`wave::wave_speed`] | pulse speed in a long strip (plane wave and free strip) |
//! | 5 [`energy::energy_conservation`] | energy drift without damping and contact; blow-up above the stability limit |
//! | 6 [`fracture::fracture_energy`] | energy to break the bonds across a cut vs `G` |
//! | 7 [`strength::quasi_static`] | peak force vs plate speed and damping |
//! | 8 [`strength::resolution`] | strength at 64, 128 and 256 nodes per diameter |
//! | 9 [`strength::grid_orientation`] | peak force and crack path with the grid turned by 15°, 30° and 45°, against the scatter of a 1° turn |
//! | 10 [`friction::friction`] | a block sticks under a push below `μN` and slides at `μN` above it |
//! | 11 [`dim3::youngs_modulus_3d`] | 3D: `E` and `ν = 1/4` of the interior, lattice on its axes and turned |
//! | 12 [`dim3::wave_speed_3d`] | 3D: P-wave speed of a pulse down a bar |
//! | 13 [`dim3::energy_3d`] | 3D: energy of the undamped step; blow-up above the stability limit |
//! | 14 [`dim3::fracture_energy_3d`] | 3D: energy to pull a slab apart across a plane vs `G` |
//! | 15 [`dim3::elastic_sphere_3d`] | 3D: centre stress of the elastic sphere between plates vs `2.8·F/(π·D²)` |
//! | 16 [`dim3::orientation_3d`] | 3D: the sphere between plates, lattice on its axes vs turned |
//! | 17 [`dim3::quasi_static_3d`] | 3D: peak force of the defect-free sphere, plate speed halved and damping added |
//!
//! Each case returns a [`CaseReport`]: its [`Check`]s (measured, expected, tolerance, verdict),
//! notes and a [`Chart`] (drawn in [`plot::LOOK`]). [`Mode::Quick`] runs smaller versions of the
//! same scenes (what `cargo test --release --test verification` runs); [`Mode::Full`] the sizes of
//! the report.

pub mod brazilian;
pub mod dim3;
pub mod elastic;
pub mod energy;
pub mod fracture;
pub mod friction;
mod measure;
pub mod plot;
pub mod strength;
pub mod wave;

use std::time::Instant;

use serde::Serialize;

pub use crate::plot::{Chart, Series, Style};
pub use measure::{kinetic_energy, strain_energy};

use crate::scene::Scene;

/// How big the cases are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The sizes of the report (`perigrain validate`): minutes on 2 cores.
    Full,
    /// Small versions of the same scenes (`perigrain validate --quick`, the test suite): seconds.
    Quick,
}

/// How a measured value is judged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "value")]
pub enum Tolerance {
    /// `|measured − expected| ≤ value·|expected|`.
    Relative(f64),
    /// `|measured − expected| ≤ value`.
    Absolute(f64),
    /// `measured < expected` (the expected value is the limit).
    Below,
    /// `measured > expected` (the expected value is the limit).
    Above,
    /// Reported only: no verdict.
    Info,
}

/// One measured quantity against its expected value.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is measured.
    pub name: String,
    /// The measured value.
    pub measured: f64,
    /// The expected value (or the limit).
    pub expected: f64,
    /// How they are compared.
    pub tolerance: Tolerance,
    /// The verdict (`None` for [`Tolerance::Info`]).
    pub pass: Option<bool>,
}

impl Check {
    /// A check, judged now.
    pub fn new(
        name: impl Into<String>,
        measured: f64,
        expected: f64,
        tolerance: Tolerance,
    ) -> Self {
        let ok = |b: bool| Some(b && measured.is_finite());
        let pass = match tolerance {
            Tolerance::Relative(t) => ok((measured - expected).abs() <= t * expected.abs()),
            Tolerance::Absolute(t) => ok((measured - expected).abs() <= t),
            Tolerance::Below => ok(measured < expected),
            Tolerance::Above => ok(measured > expected),
            Tolerance::Info => None,
        };
        Check {
            name: name.into(),
            measured,
            expected,
            tolerance,
            pass,
        }
    }
    /// A value reported without a verdict.
    pub fn info(name: impl Into<String>, measured: f64, expected: f64) -> Self {
        Check::new(name, measured, expected, Tolerance::Info)
    }
    /// The expected value and tolerance as the table prints them.
    pub fn expected_text(&self) -> (String, String) {
        let e = fmt_value(self.expected);
        match self.tolerance {
            Tolerance::Relative(t) => (e, format!("±{}%", fmt_percent(t))),
            Tolerance::Absolute(t) => (e, format!("±{}", fmt_value(t))),
            Tolerance::Below => (format!("< {e}"), "limit".into()),
            Tolerance::Above => (format!("> {e}"), "limit".into()),
            Tolerance::Info => (e, "info".into()),
        }
    }
}

fn fmt_percent(t: f64) -> String {
    let p = 100.0 * t;
    if (p - p.round()).abs() < 1e-9 {
        format!("{p:.0}")
    } else {
        format!("{p:.2}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// A number as the table prints it: 4 significant digits.
pub fn fmt_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.3e}")
    }
}

/// What one case found.
#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    /// Case number (1–17).
    pub id: u32,
    /// Short name (file names, `--only`).
    pub key: &'static str,
    /// Title.
    pub title: String,
    /// The scene file(s) under `scenes/verification/`.
    pub scenes: Vec<&'static str>,
    /// The checks.
    pub checks: Vec<Check>,
    /// Remarks: what was run, what explains a difference.
    pub notes: Vec<String>,
    /// Wall time of the case (s).
    pub wall_seconds: f64,
    /// The case's figure.
    #[serde(skip)]
    pub plot: Option<Chart>,
    /// Extra images (file name, PNG bytes), e.g. damage maps.
    #[serde(skip)]
    pub images: Vec<(String, Vec<u8>)>,
}

impl CaseReport {
    /// An empty report of case `id`.
    pub fn new(id: u32, key: &'static str, title: &str, scenes: &[&'static str]) -> Self {
        CaseReport {
            id,
            key,
            title: title.into(),
            scenes: scenes.to_vec(),
            checks: Vec::new(),
            notes: Vec::new(),
            wall_seconds: 0.0,
            plot: None,
            images: Vec::new(),
        }
    }
    /// Whether every judged check passed.
    pub fn pass(&self) -> bool {
        self.checks.iter().all(|c| c.pass != Some(false))
    }
    /// Adds a check.
    pub fn check(&mut self, c: Check) {
        self.checks.push(c);
    }
    /// Adds a note.
    pub fn note(&mut self, n: impl Into<String>) {
        self.notes.push(n.into());
    }
}

/// The whole suite's result.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Full or quick.
    pub mode: Mode,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// Wall time of the suite (s).
    pub wall_seconds: f64,
    /// Whether every case passed.
    pub all_pass: bool,
    /// The cases, in order.
    pub cases: Vec<CaseReport>,
}

/// What runs one case.
pub type CaseFn = fn(Mode, &mut strength::Runs) -> CaseReport;

/// The cases, in order: number, key, and the function that runs it.
pub const CASES: [(u32, &str, CaseFn); 17] = [
    (1, "youngs_modulus", |m, _| elastic::youngs_modulus(m)),
    (2, "poisson_ratio", |m, _| elastic::poisson_ratio(m)),
    (3, "elastic_brazilian", |m, _| brazilian::elastic_disk(m)),
    (4, "wave_speed", |m, _| wave::wave_speed(m)),
    (5, "energy", |m, _| energy::energy_conservation(m)),
    (6, "fracture_energy", |m, _| fracture::fracture_energy(m)),
    (7, "quasi_static", strength::quasi_static),
    (8, "resolution", strength::resolution),
    (9, "grid_orientation", strength::grid_orientation),
    (10, "friction", |m, _| friction::friction(m)),
    (11, "youngs_modulus_3d", |m, _| dim3::youngs_modulus_3d(m)),
    (12, "wave_speed_3d", |m, _| dim3::wave_speed_3d(m)),
    (13, "energy_3d", |m, _| dim3::energy_3d(m)),
    (14, "fracture_energy_3d", |m, _| dim3::fracture_energy_3d(m)),
    (15, "elastic_sphere_3d", |m, _| dim3::elastic_sphere_3d(m)),
    (16, "orientation_3d", |m, _| dim3::orientation_3d(m)),
    (17, "quasi_static_3d", |m, _| dim3::quasi_static_3d(m)),
];

/// Runs the cases whose number is in `only` (all when empty), calling `progress` before each.
pub fn run(mode: Mode, only: &[u32], mut progress: impl FnMut(u32, &str)) -> Report {
    let start = Instant::now();
    let mut runs = strength::Runs::default();
    let mut cases = Vec::new();
    for (id, key, f) in CASES {
        if !only.is_empty() && !only.contains(&id) {
            continue;
        }
        progress(id, key);
        let t = Instant::now();
        let mut r = f(mode, &mut runs);
        r.wall_seconds = t.elapsed().as_secs_f64();
        cases.push(r);
    }
    Report {
        mode,
        threads: rayon::current_num_threads(),
        wall_seconds: start.elapsed().as_secs_f64(),
        all_pass: cases.iter().all(CaseReport::pass),
        cases,
    }
}

impl Report {
    /// The table: one row per check.
    pub fn table(&self) -> String {
        let mut rows = vec![[
            "case".to_string(),
            "check".into(),
            "measured".into(),
            "expected".into(),
            "tolerance".into(),
            "result".into(),
        ]];
        for c in &self.cases {
            for (k, ch) in c.checks.iter().enumerate() {
                let (e, t) = ch.expected_text();
                let verdict = match ch.pass {
                    Some(true) => "pass",
                    Some(false) => "FAIL",
                    None => "-",
                };
                let case = if k == 0 {
                    format!("{} {}", c.id, c.key)
                } else {
                    String::new()
                };
                rows.push([
                    case,
                    ch.name.clone(),
                    fmt_value(ch.measured),
                    e,
                    t,
                    verdict.into(),
                ]);
            }
        }
        let mut w = [0usize; 6];
        for r in &rows {
            for (k, cell) in r.iter().enumerate() {
                w[k] = w[k].max(cell.chars().count());
            }
        }
        let mut out = String::new();
        for (n, r) in rows.iter().enumerate() {
            let line: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(k, cell)| {
                    let pad = w[k] - cell.chars().count();
                    if (2..4).contains(&k) {
                        format!("{}{cell}", " ".repeat(pad))
                    } else {
                        format!("{cell}{}", " ".repeat(pad))
                    }
                })
                .collect();
            out.push_str(line.join("  ").trim_end());
            out.push('\n');
            if n == 0 {
                out.push_str(&"-".repeat(w.iter().sum::<usize>() + 10));
                out.push('\n');
            }
        }
        out
    }

    /// The same table in Markdown.
    pub fn markdown_table(&self) -> String {
        let mut out = String::from(
            "| case | check | measured | expected | tolerance | result |\n|---|---|---|---|---|---|\n",
        );
        for c in &self.cases {
            for (k, ch) in c.checks.iter().enumerate() {
                let (e, t) = ch.expected_text();
                let verdict = match ch.pass {
                    Some(true) => "pass",
                    Some(false) => "**FAIL**",
                    None => "–",
                };
                let case = if k == 0 {
                    format!("{} {}", c.id, c.key)
                } else {
                    String::new()
                };
                out.push_str(&format!(
                    "| {case} | {} | {} | {e} | {t} | {verdict} |\n",
                    ch.name,
                    fmt_value(ch.measured)
                ));
            }
        }
        out
    }
}

/// The verification scenes, compiled in so that `perigrain validate` runs from any folder.
pub mod scenes {
    /// Case 1–2: tension of a rectangle.
    pub const TENSION: &str = include_str!("../../scenes/verification/tension.ron");
    /// Case 3: elastic Brazilian disk.
    pub const BRAZILIAN_ELASTIC: &str =
        include_str!("../../scenes/verification/brazilian_elastic.ron");
    /// Case 4: plane wave in a strip.
    pub const WAVE: &str = include_str!("../../scenes/verification/wave.ron");
    /// Case 4: pulse in a strip with free sides.
    pub const WAVE_STRIP: &str = include_str!("../../scenes/verification/wave_strip.ron");
    /// Case 5: free vibration without damping or contact.
    pub const ENERGY: &str = include_str!("../../scenes/verification/energy.ron");
    /// Case 6: the body whose bonds across cuts are summed.
    pub const FRACTURE_ENERGY: &str = include_str!("../../scenes/verification/fracture_energy.ron");
    /// Cases 7–9: the defect-free Brazilian disk.
    pub const BRAZILIAN_INTACT: &str =
        include_str!("../../scenes/verification/brazilian_intact.ron");
    /// Case 10: a block pressed on a plate and pushed along it.
    pub const FRICTION: &str = include_str!("../../scenes/verification/friction.ron");
    /// Case 9: the defective Brazilian disk.
    pub const BRAZILIAN_DEFECTS: &str =
        include_str!("../../scenes/verification/brazilian_defects.ron");
}

/// Parses one of the compiled-in [`scenes`].
///
/// # Panics
/// If the scene does not parse (a test guards every one).
pub fn scene(text: &str) -> Scene {
    crate::scene::from_str(text).unwrap_or_else(|e| panic!("verification scene: {e}"))
}
