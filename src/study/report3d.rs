//! The report of a 3D study (`perigrain report` on a folder of `Scene3D` tests): the rows of
//! every folder merged, the fits (`fits.json`), the figures (`figures/`) and `report.md`.
//!
//! The fits are those of the 2D report that a sphere's rows carry: strength `σ_t/σ_th` per
//! point with its Weibull fits (regression and maximum likelihood, bootstrap intervals), the size
//! effect as a power law over the first axis, and the fragments of each test (count, mean volume
//! ratio, fines). As in 2D everything is a function of the rows and the study alone, so merged
//! shards give the same `fits.json` as the unsharded study.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::StudyError;
use super::dim3::damage3_path;
use super::figures::{self, WeibullPanel};
use super::merge::{MergedOf, merge_with};
use super::report::{
    FIGURES_DIR, PowerLaw, SizePoint, WeibullFit, fmt_ci, point_ratios, size_effect, weibull_fits,
    weibull_panel, write_merged,
};
use super::spec::{Reference, Study, sample_seed};
use super::stats;
use super::table::{TestRow, write_atomic};
use crate::dim3::scene::{Body3, Defects3, Loading3, Scene3D};
use crate::plot::{Chart, Series, Style};

/// The merged folders of a 3D study.
pub type Merged3 = MergedOf<Scene3D>;

/// The fits of one point of a 3D study.
#[derive(Debug, Clone, Serialize)]
pub struct Point3Fit {
    /// Point index.
    pub point: usize,
    /// Label (`D/D0=2`).
    pub label: String,
    /// Value on each axis.
    pub values: Vec<f64>,
    /// `D/D0`.
    pub d_over_d0: Option<f64>,
    /// Its reference tests (`point` of `references.csv`), whose mean strength is `sigma_th`.
    pub references: Vec<usize>,
    /// `σ_th` used (Pa).
    pub sigma_th: f64,
    /// Successful tests.
    pub tests_ok: usize,
    /// Failed tests.
    pub tests_failed: usize,
    /// Tests that ended at the step cap.
    pub tests_at_step_cap: usize,
    /// Successful tests without a penny in the sphere.
    pub tests_without_pennies: usize,
    /// Mean of `σ_t/σ_th`.
    pub mean_sigma_ratio: f64,
    /// Its standard deviation.
    pub std_sigma_ratio: f64,
    /// Its standard error.
    pub sem_sigma_ratio: f64,
    /// Mean fragment count at the scene's damage threshold.
    pub mean_fragment_count: f64,
    /// Its standard error.
    pub sem_fragment_count: f64,
    /// Mean of the per-test mean fragment volume / sphere volume.
    pub mean_fragment_volume_ratio: f64,
    /// Its standard error.
    pub sem_fragment_volume_ratio: f64,
    /// Mean fines: the part of the sphere in no fragment.
    pub mean_fines_fraction: f64,
    /// Mean pennies in the sphere.
    pub mean_pennies_in_sphere: f64,
    /// Mean pennies crossed by broken bonds.
    pub mean_pennies_cracked: f64,
    /// Weibull fit by the reference study's regression.
    pub weibull_regression: Option<WeibullFit>,
    /// Weibull fit by maximum likelihood.
    pub weibull_mle: Option<WeibullFit>,
    /// Tests whose damage field (`damage/*.damage3`) is in the folders.
    pub damage_fields: usize,
}

/// One reference test of a 3D study.
#[derive(Debug, Clone, Serialize)]
pub struct Reference3Fit {
    /// Reference index.
    pub reference: usize,
    /// Status.
    pub status: String,
    /// Peak force (N).
    pub peak_force: f64,
    /// `σ_th = 2.8·F/(π·D²)` of the defect-free sphere (Pa).
    pub sigma_th: f64,
    /// The rotation of its lattice (degrees about its axis).
    pub lattice_rotation_deg: f64,
}

/// Everything the `fits.json` of a 3D study holds.
#[derive(Debug, Clone, Serialize)]
pub struct Fits3 {
    /// Study name.
    pub study: String,
    /// Always 3.
    pub dimension: u32,
    /// Samples per point.
    pub samples_per_point: u32,
    /// Sample tests the study has.
    pub tests_expected: usize,
    /// Sample tests with a row.
    pub tests_done: usize,
    /// Of which failed.
    pub tests_failed: usize,
    /// The swept axes.
    pub axes: Vec<String>,
    /// The reference tests.
    pub references: Vec<Reference3Fit>,
    /// A given `σ_th` (Pa), with `reference: Value`.
    pub sigma_th_value: Option<f64>,
    /// The scene's damage threshold (fragments).
    pub damage_threshold: f64,
    /// Bootstrap resamples.
    pub bootstrap: u32,
    /// Per point.
    pub points: Vec<Point3Fit>,
    /// Power laws of the mean strength against the first axis.
    pub size_effect: Vec<PowerLaw>,
}

/// Computes the fits of merged 3D folders.
pub fn fits3(m: &Merged3) -> Fits3 {
    let plan = &m.plan;
    let study = &plan.study;
    let references = m
        .references
        .iter()
        .map(|r| Reference3Fit {
            reference: r.point,
            status: r.status.clone(),
            peak_force: r.peak_force,
            sigma_th: r.sigma_t,
            lattice_rotation_deg: r.grid_rotation,
        })
        .collect();

    let points: Vec<Point3Fit> = plan
        .points
        .iter()
        .map(|p| {
            let th = plan.sigma_th(p, |r| m.reference_sigma_t(r));
            let all: Vec<&TestRow> = m.rows.iter().filter(|r| r.point == p.index).collect();
            let ok: Vec<&TestRow> = all.iter().copied().filter(|r| r.ok()).collect();
            let ratio: Vec<f64> = ok.iter().map(|r| r.sigma_t / th).collect();
            let col = |f: fn(&TestRow) -> f64| ok.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let count = col(|r| r.fragment_count as f64);
            let volume = col(|r| r.mean_fragment_area_ratio);
            // The same stream as the 2D report's Weibull intervals: a study's fits do not depend
            // on its kind of scene.
            let seed = sample_seed(study.seed ^ 0xB007_5742_u64, p.index as u64, 0);
            let (reg, mle) = weibull_fits(&ratio, study.bootstrap, seed);
            Point3Fit {
                point: p.index,
                label: p.label.clone(),
                values: p.values.iter().map(|v| v.as_f64()).collect(),
                d_over_d0: p.d_over_d0(),
                references: p.references.clone(),
                sigma_th: th,
                tests_ok: ok.len(),
                tests_failed: all.len() - ok.len(),
                tests_at_step_cap: ok.iter().filter(|r| r.end_reason == "max_steps").count(),
                tests_without_pennies: ok.iter().filter(|r| r.defects_in_disk == 0).count(),
                mean_sigma_ratio: stats::mean(&ratio),
                std_sigma_ratio: stats::std_dev(&ratio),
                sem_sigma_ratio: stats::sem(&ratio),
                mean_fragment_count: stats::mean(&count),
                sem_fragment_count: stats::sem(&count),
                mean_fragment_volume_ratio: stats::mean(&volume),
                sem_fragment_volume_ratio: stats::sem(&volume),
                mean_fines_fraction: stats::mean(&col(|r| r.fines_fraction)),
                mean_pennies_in_sphere: stats::mean(&col(|r| r.defects_in_disk as f64)),
                mean_pennies_cracked: stats::mean(&col(|r| r.defects_cracked as f64)),
                weibull_regression: reg,
                weibull_mle: mle,
                damage_fields: ok
                    .iter()
                    .filter(|r| m.damage.contains_key(&r.key()))
                    .count(),
            }
        })
        .collect();
    let sizes = points.iter().map(|fit| SizePoint {
        point: fit.point,
        x: fit.values.first().copied().unwrap_or(f64::NAN),
        mean_sigma_ratio: fit.mean_sigma_ratio,
        sigma_th: fit.sigma_th,
    });
    let size_effect = size_effect(&m.plan, sizes, &m.rows);
    Fits3 {
        study: study.name.clone(),
        dimension: 3,
        samples_per_point: study.samples,
        tests_expected: plan.points.len() * study.samples as usize,
        tests_done: m.rows.len(),
        tests_failed: m.rows.iter().filter(|r| !r.ok()).count(),
        axes: study.sweep.iter().map(|a| a.name().to_string()).collect(),
        references,
        sigma_th_value: match study.reference {
            Reference::Value(v) => Some(v),
            Reference::DefectFree | Reference::Turned(_) => None,
        },
        damage_threshold: m
            .plan
            .points
            .first()
            .map_or(f64::NAN, |p| p.scene.output.damage_threshold),
        bootstrap: study.bootstrap,
        points,
        size_effect,
    }
}

/// Merges 3D study folders into `out` (when it is not the one folder given), computes the fits
/// and writes `fits.json`, `figures/` and `report.md`, each atomically.
///
/// # Errors
/// Folders of different studies or conflicting rows, a folder that is not a 3D study, I/O and
/// drawing errors.
pub fn make_report3(dirs: &[PathBuf], out: &Path) -> Result<Fits3, StudyError> {
    let m = merge_with(dirs, Study::plan3, damage3_path)?;
    write_merged(dirs, out, &m, damage3_path)?;
    let fits = fits3(&m);
    let json = serde_json::to_string_pretty(&fits).expect("fits serialize");
    write_atomic(&out.join("fits.json"), format!("{json}\n").as_bytes())?;
    let fig_dir = out.join(FIGURES_DIR);
    std::fs::create_dir_all(&fig_dir).map_err(|e| StudyError::io(&fig_dir, e))?;
    let made = draw_figures3(&m, &fits, &fig_dir)?;
    write_atomic(
        &out.join("report.md"),
        report_md3(&m, &fits, &made).as_bytes(),
    )?;
    Ok(fits)
}

/// The x of a point on the figures: its first axis's value (its index without a sweep).
fn x_of(p: &Point3Fit) -> f64 {
    p.values.first().copied().unwrap_or(p.point as f64)
}

fn draw_figures3(
    m: &Merged3,
    fits: &Fits3,
    dir: &Path,
) -> Result<Vec<(String, String)>, StudyError> {
    let mut made = Vec::new();
    let x_label = m.plan.study.sweep.first().map_or("point", |a| a.name());
    let log_x = m.plan.study.sweep.first().is_some_and(|a| a.is_scale());
    let pts: Vec<&Point3Fit> = fits.points.iter().filter(|p| p.tests_ok > 0).collect();
    if pts.is_empty() {
        return Ok(made);
    }
    let measured = |y: fn(&Point3Fit) -> (f64, f64), label: &str| {
        let mut s = Series::new(
            label,
            pts.iter().map(|p| (x_of(p), y(p).0)).collect(),
            Style::Markers,
        );
        s.err = Some(pts.iter().map(|p| y(p).1).collect());
        s
    };
    let mut strength = Chart::new(
        "3D strength: mean σ_t/σ_th (± standard error)",
        x_label,
        "σ_t / σ_th",
    )
    .with(measured(
        |p| (p.mean_sigma_ratio, p.sem_sigma_ratio),
        "measured",
    ));
    for law in &fits.size_effect {
        let (x0, x1) = pts
            .iter()
            .map(|p| x_of(p))
            .fold((f64::INFINITY, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
        let line: Vec<(f64, f64)> = (0..=24)
            .map(|k| {
                let x = x0 * (x1 / x0).powf(f64::from(k) / 24.0);
                (x, law.prefactor * x.powf(law.exponent))
            })
            .collect();
        strength = strength.with(Series::new(
            format!("{}: {:.3}·x^{:.3}", law.series, law.prefactor, law.exponent),
            line,
            Style::Line,
        ));
    }
    strength.log_x = log_x;
    strength.log_y = log_x;
    figures::draw_chart(&strength, dir, "size_effect")?;
    made.push((
        "size_effect".into(),
        "mean σ_t/σ_th per point with its standard error, and the fitted power law".into(),
    ));
    let mut fragments = Chart::new(
        "3D fragments per test (± standard error)",
        x_label,
        "fragments",
    )
    .with(measured(
        |p| (p.mean_fragment_count, p.sem_fragment_count),
        "fragment count",
    ));
    fragments.log_x = log_x;
    figures::draw_chart(&fragments, dir, "fragments")?;
    made.push((
        "fragments".into(),
        "mean fragment count per test at the scene's damage threshold".into(),
    ));
    let mut volume = Chart::new(
        "3D fragment size: mean fragment volume / sphere volume",
        x_label,
        "volume ratio",
    )
    .with(measured(
        |p| (p.mean_fragment_volume_ratio, p.sem_fragment_volume_ratio),
        "mean fragment volume ratio",
    ))
    .with(measured(|p| (p.mean_fines_fraction, 0.0), "fines fraction"));
    volume.log_x = log_x;
    figures::draw_chart(&volume, dir, "fragment_volume")?;
    made.push((
        "fragment_volume".into(),
        "mean fragment volume ratio and the fines (the part in no fragment)".into(),
    ));
    let panels: Vec<WeibullPanel> = pts
        .iter()
        .map(|p| {
            let ratios = point_ratios(&m.rows, p.point, p.sigma_th);
            weibull_panel(&p.label, &ratios, &p.weibull_regression, &p.weibull_mle)
        })
        .collect();
    figures::draw_weibull(&panels, dir, "weibull")?;
    made.push((
        "weibull".into(),
        "Weibull plots per point with the regression and maximum-likelihood lines".into(),
    ));
    Ok(made)
}

fn report_md3(m: &Merged3, fits: &Fits3, made: &[(String, String)]) -> String {
    let study = &m.plan.study;
    let mut s = String::new();
    let _ = writeln!(s, "# Study `{}` (3D)\n", study.name);
    if let Some(p) = m.plan.points.first() {
        let scene = &p.scene;
        let Body3::Sphere {
            diameter,
            nodes_per_diameter,
            horizon_factor,
            lattice,
            ..
        } = scene.body;
        let load = match scene.loading {
            Loading3::Plates { plate_speed } => {
                format!("crushed between two plates closing at {plate_speed} m/s each")
            }
            Loading3::Impact { speed } => format!("thrown at a rigid wall at {speed} m/s"),
        };
        let _ = writeln!(
            s,
            "Base test `{}`: a sphere D = {diameter} m, {nodes_per_diameter} nodes per diameter \
             on the {} lattice, horizon {horizon_factor}·dx, {load}; {} samples per point, study \
             seed {}; {}.\n",
            scene.name,
            lattice.name(),
            study.samples,
            study.seed,
            super::dim3::orientation_note(study),
        );
        if let Defects3::Random {
            count_at_d0,
            length_over_d0,
            ..
        } = &scene.defects
        {
            let _ = writeln!(
                s,
                "Pennies: a Poisson count of mean {count_at_d0}·(D/D0)³ in the circumscribing \
                 cube, diameters {} D0 (mean {}) divided by D/D0.\n",
                length_over_d0.label(),
                length_over_d0.mean()
            );
        }
    }
    let _ = writeln!(
        s,
        "Tests: {} of {} sample tests done, {} failed. Strength σ_t = 2.8·F/(π·D²) at the peak \
         force F; σ_th is that of the defect-free sphere{}.\n",
        fits.tests_done,
        fits.tests_expected,
        fits.tests_failed,
        match m.plan.study.reference {
            Reference::Turned(n) => format!(
                ", the mean of {n} rotations of its lattice drawn from the seeds 0 to {} (`reference: Turned({n})`)",
                n - 1
            ),
            _ => String::new(),
        }
    );
    let _ = writeln!(
        s,
        "| reference | lattice turned (°) | status | peak force (N) | σ_th (Pa) |\n|---|---|---|---|---|"
    );
    for r in &fits.references {
        let _ = writeln!(
            s,
            "| {} | {:.1} | {} | {:.4e} | {:.4e} |",
            r.reference, r.lattice_rotation_deg, r.status, r.peak_force, r.sigma_th
        );
    }
    s.push('\n');
    s.push_str(&super::report::turn_spread(
        fits.points.iter().map(|p| p.references.as_slice()),
        fits.references.iter().map(|f| (f.reference, f.sigma_th)),
    ));
    let _ = writeln!(
        s,
        "| point | ok | σ_t/σ_th mean ± sem | std | Weibull m (regression) [95% bootstrap] | \
         Weibull m (MLE) [95% bootstrap] | fragments ± sem | mean fragment volume ratio | fines | \
         pennies in sphere | pennies cracked |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    let w = |f: &Option<WeibullFit>| {
        f.as_ref().map_or("–".to_string(), |w| {
            format!("{:.2} {}", w.m, fmt_ci(&w.m_ci95))
        })
    };
    for p in &fits.points {
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} ± {:.4} | {:.4} | {} | {} | {:.2} ± {:.2} | {:.4} | {:.4} | {:.2} | {:.2} |",
            p.label,
            p.tests_ok,
            p.mean_sigma_ratio,
            p.sem_sigma_ratio,
            p.std_sigma_ratio,
            w(&p.weibull_regression),
            w(&p.weibull_mle),
            p.mean_fragment_count,
            p.sem_fragment_count,
            p.mean_fragment_volume_ratio,
            p.mean_fines_fraction,
            p.mean_pennies_in_sphere,
            p.mean_pennies_cracked,
        );
    }
    let _ = writeln!(s);
    for l in &fits.size_effect {
        let _ = writeln!(
            s,
            "Size effect ({}): mean σ_t/σ_th = {:.4}·({})^{:.4}, exponent 95% interval \
             [{:.4}, {:.4}] (Student t, {} points), {} (bootstrap), R² = {:.4}.\n",
            l.series,
            l.prefactor,
            l.x_axis,
            l.exponent,
            l.exponent_ci95_t[0],
            l.exponent_ci95_t[1],
            l.points,
            fmt_ci(&l.exponent_ci95_bootstrap),
            l.r2
        );
    }
    if !made.is_empty() {
        let _ = writeln!(s, "## Figures\n");
        for (name, what) in made {
            let _ = writeln!(s, "- `figures/{name}.png` (and `.svg`): {what}.");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "Every test's damage field is in `damage/` (`perigrain damage3 v1`: a header line, then a \
         byte per node, damage × 255); `tests.csv` holds one row per test (the 2D columns: \
         `mean_fragment_area_ratio` is the mean fragment volume ratio, `defects_*` count pennies, \
         `grid_rotation` is the lattice's rotation angle in degrees)."
    );
    s
}
