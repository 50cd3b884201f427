//! The report of one or more study folders (shards): merge the rows, compute the fits
//! (`fits.json`), draw the figures (`figures/`) and write `report.md`.
//!
//! Everything here is a function of the rows, the damage fields and the study alone (no wall
//! time enters `fits.json`, bootstrap resamples are seeded from the study seed), so a merged set
//! of shards gives the same `fits.json`, byte for byte, as the unsharded study.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::StudyError;
use super::breakage::{BreakageBracket, breakage_bracket};
use super::comminution::{self, Comminution, SizeInput};
use super::comminution_report;
use super::crack_report::{self, CrackPointFit, CrackTest};
use super::damage::DamageField;
use super::figures::{self, WeibullPanel};
pub use super::merge::{Merged, MergedOf, merge};
use super::runner::{DAMAGE_DIR, SHARD_FILE, STUDY_RON, damage_path, study_text};
use super::spec::{Analysis, Point, Reference, TestKey, sample_seed};
use super::stats::{self, Interval, LinearFit, Weibull};
use super::table::{self, REFERENCES_CSV, TESTS_CSV, TestRow, write_atomic};
use crate::analysis::flood_fill;
use crate::plot::{Chart, Series, Style};
use crate::scene::Derived;

/// The figures folder of a report.
pub const FIGURES_DIR: &str = "figures";

/// A Weibull fit with its intervals.
#[derive(Debug, Clone, Serialize)]
pub struct WeibullFit {
    /// Modulus `m`.
    pub m: f64,
    /// Scale `σ_w` (in units of `σ_th`).
    pub sigma_w: f64,
    /// 95% percentile-bootstrap interval of `m`.
    pub m_ci95: Interval,
    /// 95% percentile-bootstrap interval of `σ_w`.
    pub sigma_w_ci95: Interval,
    /// The regression's own 95% Student-t interval of the slope `m` (regression only).
    pub m_ci95_t: Option<[f64; 2]>,
    /// `R²` of the regression (regression only).
    pub r2: Option<f64>,
    /// Points fitted (`N − 1` for the regression: `P_S = 0` is left out).
    pub points: usize,
}

/// Pooled fragment sizes of a point at the scene's damage threshold.
#[derive(Debug, Clone, Serialize)]
pub struct FragmentSizes {
    /// Fragments pooled over the point's tests.
    pub fragments: usize,
    /// Mean area ratio (fragment area / particle area).
    pub mean: f64,
    /// Median area ratio.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Largest.
    pub max: f64,
    /// Fraction of fragments that are a single node.
    pub single_node_fraction: f64,
    /// Mean over the tests of the fines: the part of the particle's area in no fragment (crack
    /// nodes and sets under the scene's `min_fragment_nodes`).
    pub fines_fraction: f64,
}

/// The fits of one point.
#[derive(Debug, Clone, Serialize)]
pub struct PointFit {
    /// Point index.
    pub point: usize,
    /// Label (`D/D0=0.2`).
    pub label: String,
    /// Value on each axis (the mean for laws).
    pub values: Vec<f64>,
    /// `D/D0`.
    pub d_over_d0: Option<f64>,
    /// Its first reference test (`point` of `references.csv`).
    pub reference: Option<usize>,
    /// All its reference tests, whose mean strength is `sigma_th` (several with
    /// `reference: Turned(n)`).
    pub references: Vec<usize>,
    /// `σ_th` used (Pa).
    pub sigma_th: f64,
    /// `E·s0` of the point's scene (Pa).
    pub e_s0: f64,
    /// Successful tests.
    pub tests_ok: usize,
    /// Failed tests.
    pub tests_failed: usize,
    /// Tests that ended at the step cap.
    pub tests_at_step_cap: usize,
    /// Successful tests without any defect in the disk (their strength is `σ_th`'s test's: at
    /// small `D/D0` most are, and the Weibull fits then describe a few outliers).
    pub tests_without_defects: usize,
    /// Mean of `σ_t/σ_th`.
    pub mean_sigma_ratio: f64,
    /// Its standard deviation.
    pub std_sigma_ratio: f64,
    /// Its standard error.
    pub sem_sigma_ratio: f64,
    /// Mean fragment count at the scene's threshold.
    pub mean_fragment_count: f64,
    /// Its standard error.
    pub sem_fragment_count: f64,
    /// Mean of the per-test mean fragment area / particle area.
    pub mean_fragment_area_ratio: f64,
    /// Its standard error.
    pub sem_fragment_area_ratio: f64,
    /// Mean defects in the disk.
    pub mean_defects_in_disk: f64,
    /// Mean defects crossed by broken bonds.
    pub mean_defects_cracked: f64,
    /// Weibull fit by the reference study's regression.
    pub weibull_regression: Option<WeibullFit>,
    /// Weibull fit by maximum likelihood.
    pub weibull_mle: Option<WeibullFit>,
    /// Tests whose damage field was read.
    pub damage_fields: usize,
    /// Mean fragment count at each threshold of `thresholds`.
    pub fragments_vs_threshold: Vec<f64>,
    /// Pooled fragment sizes.
    pub fragment_sizes: Option<FragmentSizes>,
}

/// A power-law fit `mean σ_t/σ_th = A·x^b` over the first axis.
#[derive(Debug, Clone, Serialize)]
pub struct PowerLaw {
    /// The points of the other axes this series holds.
    pub series: String,
    /// The axis fitted against.
    pub x_axis: String,
    /// Points fitted.
    pub points: usize,
    /// Exponent `b`.
    pub exponent: f64,
    /// 95% Student-t interval of `b` (least squares on the log–log means, `n − 2` dof).
    pub exponent_ci95_t: [f64; 2],
    /// 95% bootstrap interval of `b` (tests resampled within each point, the means refitted).
    pub exponent_ci95_bootstrap: Interval,
    /// Prefactor `A`.
    pub prefactor: f64,
    /// `R²` of the log–log fit.
    pub r2: f64,
}

/// One reference test.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceFit {
    /// Reference index.
    pub reference: usize,
    /// Resolution.
    pub nodes_per_diameter: u32,
    /// Status.
    pub status: String,
    /// Peak force (N/m).
    pub peak_force: f64,
    /// `σ_th` (Pa).
    pub sigma_th: f64,
    /// `E·s0` (Pa).
    pub e_s0: f64,
    /// `σ_th/(E·s0)`.
    pub sigma_th_over_e_s0: f64,
    /// The lattice's turn (degrees).
    pub grid_rotation: f64,
}

/// Everything `fits.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct Fits {
    /// Study name.
    pub study: String,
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
    /// `E·s0` of the study's points (Pa), from their own scenes: with `Fracture::Energy`, `s0`
    /// depends on the horizon, hence on the resolution a sweep sets. `None` when the points'
    /// values differ (a resolution sweep): each point's `e_s0` then holds its own.
    pub e_s0: Option<f64>,
    /// The reference tests.
    pub references: Vec<ReferenceFit>,
    /// A given `σ_th` (Pa), with `reference: Value`.
    pub sigma_th_value: Option<f64>,
    /// The scene's damage threshold `T` (fragment counts and sizes).
    pub damage_threshold: f64,
    /// The thresholds of `fragments_vs_threshold`.
    pub thresholds: Vec<f64>,
    /// Bootstrap resamples.
    pub bootstrap: u32,
    /// Per point.
    pub points: Vec<PointFit>,
    /// Power laws of the strength against the first axis.
    pub size_effect: Vec<PowerLaw>,
    /// The breakage threshold along the first axis (with `Analysis::BreakageThreshold`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub breakage: Option<BreakageBracket>,
    /// The analyses the study asks for (what the command line's summary prints).
    #[serde(skip)]
    pub analyses: Vec<Analysis>,
    /// Breakage probability against energy and breakage functions (docs/study-guide § For
    /// comminution models); `None` without energies or damage fields.
    pub comminution: Option<Comminution>,
    /// What the comminution analyses were made from (the report's CSV files are made from it).
    #[serde(skip)]
    pub comminution_inputs: Vec<SizeInput>,
    /// The crack patterns per point (docs/MODEL.md §4), from the damage fields.
    pub crack_patterns: Vec<CrackPointFit>,
    /// Each test's crack pattern (`crack_patterns.csv`).
    #[serde(skip)]
    pub crack_tests: Vec<CrackTest>,
}

/// What [`make_report`] wrote.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    /// The fits.
    pub fits: Fits,
    /// The folder written.
    pub out: PathBuf,
}

struct Damage {
    counts: Vec<usize>,
    sizes: Vec<usize>,
    node_count: usize,
    crack: Option<crate::analysis::CrackPattern>,
}

impl Damage {
    fn ratios(&self) -> impl Iterator<Item = f64> + '_ {
        self.sizes
            .iter()
            .map(|&s| s as f64 / self.node_count as f64)
    }
}

fn damage_analysis(m: &Merged, thresholds: &[f64], t_scene: f64) -> BTreeMap<TestKey, Damage> {
    let keys: Vec<(TestKey, PathBuf, f64)> = m
        .rows
        .iter()
        .filter(|r| r.ok())
        .filter_map(|r| {
            m.damage
                .get(&r.key())
                .map(|d| (r.key(), d.join(damage_path(r.key())), r.grid_rotation))
        })
        .collect();
    keys.par_iter()
        .filter_map(|(key, path, rotation)| {
            let scene = match key {
                TestKey::Sample { point, .. } => &m.plan.points[*point].scene,
                TestKey::Reference(r) => &m.plan.references[*r],
            };
            let kind = scene.body.lattice();
            let min_nodes = scene.output.min_fragment_nodes;
            let field = DamageField::read_png(path, kind).ok()?;
            let d = field.damage();
            let counts = thresholds
                .iter()
                .map(|&t| flood_fill(&field.lattice, &d, t).count())
                .collect();
            let f = flood_fill(&field.lattice, &d, t_scene).at_least(min_nodes);
            let theta = rotation.to_radians();
            let crack = matches!(scene.body, crate::scene::Body::Disk { .. })
                .then(|| {
                    crate::analysis::crack_pattern(crate::analysis::CrackInput {
                        lattice: &field.lattice,
                        damage: &d,
                        threshold: t_scene,
                        rotation: (theta.cos(), theta.sin()),
                        horizon_over_dx: scene.body.horizon_factor(),
                    })
                })
                .flatten();
            Some((
                *key,
                Damage {
                    counts,
                    sizes: f.sizes,
                    node_count: f.node_count,
                    crack,
                },
            ))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

pub(crate) fn weibull_fits(
    x: &[f64],
    b: u32,
    seed: u64,
) -> (Option<WeibullFit>, Option<WeibullFit>) {
    let reg = stats::weibull_regression(x).map(|(w, fit): (Weibull, LinearFit)| {
        let ci = stats::bootstrap(x, b, seed, 2, |s| {
            stats::weibull_regression(s).map(|(w, _)| vec![w.m, w.sigma_w])
        });
        WeibullFit {
            m: w.m,
            sigma_w: w.sigma_w,
            m_ci95: ci[0],
            sigma_w_ci95: ci[1],
            m_ci95_t: Some(fit.slope_ci95),
            r2: Some(fit.r2),
            points: fit.n,
        }
    });
    let mle = stats::weibull_mle(x).map(|w| {
        let ci = stats::bootstrap(x, b, seed ^ 1, 2, |s| {
            stats::weibull_mle(s).map(|w| vec![w.m, w.sigma_w])
        });
        WeibullFit {
            m: w.m,
            sigma_w: w.sigma_w,
            m_ci95: ci[0],
            sigma_w_ci95: ci[1],
            m_ci95_t: None,
            r2: None,
            points: x.len(),
        }
    });
    (reg, mle)
}

/// Computes the fits of merged folders.
pub fn fits(m: &Merged) -> (Fits, BTreeMap<usize, Vec<f64>>) {
    let plan = &m.plan;
    let study = &plan.study;
    let thresholds = study.thresholds.values();
    let base = study.base_scene();
    let t_scene = base.output.damage_threshold;
    let dmg = damage_analysis(m, &thresholds, t_scene);
    let e_s0 = |s: &crate::scene::Scene| {
        let d = Derived::new(s);
        s.material.youngs_modulus * d.critical_stretch
    };
    let references: Vec<ReferenceFit> = m
        .references
        .iter()
        .map(|r| {
            let scene = &plan.references[r.point.min(plan.references.len().saturating_sub(1))];
            let es0 = e_s0(scene);
            ReferenceFit {
                reference: r.point,
                nodes_per_diameter: r.nodes_per_diameter,
                status: r.status.clone(),
                peak_force: r.peak_force,
                sigma_th: r.sigma_t,
                e_s0: es0,
                sigma_th_over_e_s0: r.sigma_t / es0,
                grid_rotation: r.grid_rotation,
            }
        })
        .collect();
    let sigma_th_of = |p: &Point| plan.sigma_th(p, |r| m.reference_sigma_t(r));
    let mut pooled: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    let mut comminution_inputs: Vec<SizeInput> = Vec::new();
    let mut crack_tests: Vec<CrackTest> = Vec::new();
    let mut crack_patterns: Vec<CrackPointFit> = Vec::new();
    let points: Vec<PointFit> = plan
        .points
        .iter()
        .map(|p| {
            let th = sigma_th_of(p);
            let all: Vec<&TestRow> = m.rows.iter().filter(|r| r.point == p.index).collect();
            let ok: Vec<&TestRow> = all.iter().copied().filter(|r| r.ok()).collect();
            let ratio: Vec<f64> = ok.iter().map(|r| r.sigma_t / th).collect();
            let col = |f: fn(&TestRow) -> f64| ok.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let area = col(|r| r.mean_fragment_area_ratio);
            let seed = sample_seed(study.seed ^ 0xB007_5742_u64, p.index as u64, 0);
            let (reg, mle) = weibull_fits(&ratio, study.bootstrap, seed);
            let with_damage: Vec<&Damage> = ok.iter().filter_map(|r| dmg.get(&r.key())).collect();
            let fragments_vs_threshold = (0..thresholds.len())
                .map(|k| {
                    stats::mean(
                        &with_damage
                            .iter()
                            .map(|d| d.counts[k] as f64)
                            .collect::<Vec<_>>(),
                    )
                })
                .collect();
            let sizes: Vec<f64> = with_damage.iter().flat_map(|d| d.ratios()).collect();
            let singles: usize = with_damage
                .iter()
                .map(|d| d.sizes.iter().filter(|&&n| n == 1).count())
                .sum();
            let fragment_sizes = (!sizes.is_empty()).then(|| FragmentSizes {
                fragments: sizes.len(),
                mean: stats::mean(&sizes),
                median: stats::quantile(&sizes, 0.5),
                p90: stats::quantile(&sizes, 0.9),
                max: sizes.iter().copied().fold(0.0, f64::max),
                single_node_fraction: singles as f64 / sizes.len() as f64,
                fines_fraction: stats::mean(
                    &with_damage
                        .iter()
                        .map(|d| 1.0 - d.sizes.iter().sum::<usize>() as f64 / d.node_count as f64)
                        .collect::<Vec<_>>(),
                ),
            });
            pooled.insert(p.index, sizes);
            let cracks: Vec<CrackTest> = ok
                .iter()
                .filter_map(|r| {
                    let crack = dmg.get(&r.key())?.crack.clone()?;
                    Some(CrackTest::new(r, crack, &p.scene))
                })
                .collect();
            crack_patterns.extend(crack_report::point_fit(p, &cracks));
            crack_tests.extend(cracks);
            comminution_inputs.push(SizeInput {
                label: p.label.clone(),
                size: p.d_over_d0().unwrap_or(1.0),
                energies: ok
                    .iter()
                    .map(|r| r.specific_energy_to_peak)
                    .filter(|e| e.is_finite())
                    .collect(),
                tests: with_damage
                    .iter()
                    .map(|d| (d.sizes.clone(), d.node_count))
                    .collect(),
            });
            PointFit {
                point: p.index,
                label: p.label.clone(),
                values: p.values.iter().map(|v| v.as_f64()).collect(),
                d_over_d0: p.d_over_d0(),
                reference: p.references.first().copied(),
                references: p.references.clone(),
                sigma_th: th,
                e_s0: e_s0(&p.scene),
                tests_ok: ok.len(),
                tests_failed: all.len() - ok.len(),
                tests_at_step_cap: ok.iter().filter(|r| r.end_reason == "max_steps").count(),
                tests_without_defects: ok.iter().filter(|r| r.defects_in_disk == 0).count(),
                mean_sigma_ratio: stats::mean(&ratio),
                std_sigma_ratio: stats::std_dev(&ratio),
                sem_sigma_ratio: stats::sem(&ratio),
                mean_fragment_count: stats::mean(&col(|r| r.fragment_count as f64)),
                sem_fragment_count: stats::sem(&col(|r| r.fragment_count as f64)),
                mean_fragment_area_ratio: stats::mean(&area),
                sem_fragment_area_ratio: stats::sem(&area),
                mean_defects_in_disk: stats::mean(&col(|r| r.defects_in_disk as f64)),
                mean_defects_cracked: stats::mean(&col(|r| r.defects_cracked as f64)),
                weibull_regression: reg,
                weibull_mle: mle,
                damage_fields: with_damage.len(),
                fragments_vs_threshold,
                fragment_sizes,
            }
        })
        .collect();
    let size_effect = power_laws(m, &points);
    let impacts = base.loading.kind() == "impact";
    if impacts {
        // An impact gives every test of a point the same energy: the energy-at-failure fits do
        // not apply, the impact analyses below do.
        comminution_inputs
            .iter_mut()
            .for_each(|s| s.energies.clear());
    }
    let comminution_seed = sample_seed(study.seed ^ 0xC0_4411_u64, 0, 0);
    let comminution = comminution_inputs
        .iter()
        .any(|s| !s.energies.is_empty() || !s.tests.is_empty())
        .then(|| {
            let mut c =
                comminution::analyse(&comminution_inputs, study.bootstrap, comminution_seed);
            if impacts {
                c.impact = Some(impact_breakage(m, &dmg, study.bootstrap, comminution_seed));
            }
            c
        });
    let fits = Fits {
        study: study.name.clone(),
        samples_per_point: study.samples,
        tests_expected: plan.points.len() * study.samples as usize,
        tests_done: m.rows.len(),
        tests_failed: m.rows.iter().filter(|r| !r.ok()).count(),
        axes: study.sweep.iter().map(|a| a.name().to_string()).collect(),
        e_s0: common_value(points.iter().map(|p| p.e_s0)).or_else(|| {
            // A study without points has only its base.
            plan.points.is_empty().then(|| e_s0(base))
        }),
        references,
        sigma_th_value: match study.reference {
            Reference::Value(v) => Some(v),
            Reference::DefectFree | Reference::Turned(_) => None,
        },
        damage_threshold: t_scene,
        thresholds,
        bootstrap: study.bootstrap,
        points,
        size_effect,
        breakage: study
            .analyses
            .contains(&Analysis::BreakageThreshold)
            .then(|| breakage_bracket(m))
            .flatten(),
        analyses: study.analyses.clone(),
        comminution,
        comminution_inputs,
        crack_patterns,
        crack_tests,
    };
    (fits, pooled)
}

/// The impact analyses of an impact study's tests: each test's size (`D/D0`, 1 without random
/// defects), mass-specific impact energy (its `specific_energy_to_peak`; `½v²` from its speed in
/// rows written before the energy columns), whether it broke (its largest fragment holds less
/// than [`comminution::BROKEN_BELOW`] of its mass; two fragments or more where no damage field
/// was saved) and its `t10` (from its damage field where saved, else its row).
fn impact_breakage(
    m: &Merged,
    dmg: &BTreeMap<TestKey, Damage>,
    bootstrap: u32,
    seed: u64,
) -> comminution::ImpactBreakage {
    let tests: Vec<(f64, f64, bool, f64)> = m
        .rows
        .iter()
        .filter(|r| r.ok())
        .map(|r| {
            let energy = if r.specific_energy_to_peak.is_finite() {
                r.specific_energy_to_peak
            } else {
                0.5 * r.plate_speed * r.plate_speed
            };
            let d = dmg.get(&r.key());
            let t10 = d.map_or(r.t10, |d| comminution::t_n_of(&d.sizes, d.node_count)[2]);
            let broken = d.map_or(r.fragment_count >= 2, |d| {
                let largest = d.sizes.iter().copied().max().unwrap_or(0);
                (largest as f64) < comminution::BROKEN_BELOW * d.node_count as f64
            });
            (r.d_over_d0.unwrap_or(1.0), energy, broken, t10)
        })
        .collect();
    comminution::impact_breakage(&tests, bootstrap, seed)
}

/// The value every item has (to rounding), `None` if they differ or there is none.
fn common_value(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    let first = *v.first()?;
    v.iter()
        .all(|x| (x - first).abs() <= 1e-12 * first.abs())
        .then_some(first)
}

/// Groups points by their values on every axis but the first and fits the power law over the
/// first axis in each group.
fn power_laws(m: &Merged, points: &[PointFit]) -> Vec<PowerLaw> {
    let sizes = points.iter().map(|fit| SizePoint {
        point: fit.point,
        x: fit.values.first().copied().unwrap_or(f64::NAN),
        mean_sigma_ratio: fit.mean_sigma_ratio,
        sigma_th: fit.sigma_th,
    });
    size_effect(&m.plan, sizes, &m.rows)
}

/// The power laws of a study's strength over its first axis when that is a size axis: the
/// points (`sizes`, in the plan's order) grouped by their values on the other axes, a law each.
pub(crate) fn size_effect<S>(
    plan: &super::spec::PlanOf<S>,
    sizes: impl Iterator<Item = SizePoint>,
    rows: &[TestRow],
) -> Vec<PowerLaw> {
    let study = &plan.study;
    let Some(first) = study.sweep.first().filter(|a| a.is_scale()) else {
        return Vec::new();
    };
    let mut groups: BTreeMap<String, Vec<SizePoint>> = BTreeMap::new();
    for (p, size) in plan.points.iter().zip(sizes) {
        groups.entry(p.series.clone()).or_default().push(size);
    }
    groups
        .into_iter()
        .filter_map(|(series, pts)| power_law(series, first.name(), &pts, rows, study))
        .collect()
}

/// A point of a power-law fit: its index, its value on the size axis, its mean `σ_t/σ_th` and
/// the `σ_th` its tests are divided by.
pub(crate) struct SizePoint {
    pub point: usize,
    pub x: f64,
    pub mean_sigma_ratio: f64,
    pub sigma_th: f64,
}

/// The power law `mean σ_t/σ_th = A·x^b` over the points of one series, with the Student-t
/// interval of `b` and its bootstrap (each point's successful tests in `rows` resampled).
fn power_law(
    series: String,
    x_axis: &str,
    points: &[SizePoint],
    rows: &[TestRow],
    study: &super::Study,
) -> Option<PowerLaw> {
    let pts: Vec<&SizePoint> = points
        .iter()
        .filter(|p| p.mean_sigma_ratio > 0.0 && p.x > 0.0)
        .collect();
    let x: Vec<f64> = pts.iter().map(|p| p.x.ln()).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.mean_sigma_ratio.ln()).collect();
    let fit = stats::linear_fit(&x, &y)?;
    // Bootstrap: resample each point's tests, refit the log–log means.
    let ratios: Vec<Vec<f64>> = pts
        .iter()
        .map(|p| point_ratios(rows, p.point, p.sigma_th))
        .collect();
    let seed = sample_seed(study.seed ^ 0x5171_E0FF_u64, 0, 0);
    let ci = bootstrap_power_law(&x, &ratios, study.bootstrap, seed);
    Some(PowerLaw {
        series: if series.is_empty() {
            "all".into()
        } else {
            series
        },
        x_axis: x_axis.into(),
        points: fit.n,
        exponent: fit.slope,
        exponent_ci95_t: fit.slope_ci95,
        exponent_ci95_bootstrap: ci,
        prefactor: fit.intercept.exp(),
        r2: fit.r2,
    })
}

/// `σ_t/σ_th` of the successful tests of `point`.
pub(crate) fn point_ratios(rows: &[TestRow], point: usize, sigma_th: f64) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.point == point && r.ok())
        .map(|r| r.sigma_t / sigma_th)
        .collect()
}

/// A point's Weibull panel: its tests' ratios and the lines of its two fits.
pub(crate) fn weibull_panel(
    label: &str,
    ratios: &[f64],
    regression: &Option<WeibullFit>,
    mle: &Option<WeibullFit>,
) -> WeibullPanel {
    let mut lines = Vec::new();
    if let Some(w) = regression {
        lines.push((format!("regression m = {:.2}", w.m), w.m, w.sigma_w));
    }
    if let Some(w) = mle {
        lines.push((format!("MLE m = {:.2}", w.m), w.m, w.sigma_w));
    }
    WeibullPanel {
        title: format!("{label} (N = {})", ratios.len()),
        points: stats::weibull_points(ratios),
        lines,
    }
}

fn bootstrap_power_law(x: &[f64], ratios: &[Vec<f64>], b: u32, seed: u64) -> Interval {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut est = Vec::new();
    let mut degenerate = 0;
    for _ in 0..b {
        let y: Vec<f64> = ratios
            .iter()
            .map(|r| {
                let s: f64 = (0..r.len()).map(|_| r[rng.random_range(0..r.len())]).sum();
                (s / r.len() as f64).ln()
            })
            .collect();
        match stats::linear_fit(x, &y) {
            Some(f) if f.slope.is_finite() => est.push(f.slope),
            _ => degenerate += 1,
        }
    }
    Interval {
        lo: stats::quantile(&est, 0.025),
        hi: stats::quantile(&est, 0.975),
        resamples: est.len(),
        degenerate,
    }
}

/// Merges `dirs` into `out` (when `out` is not the one folder given), computes the fits and
/// writes `fits.json`, `figures/` and `report.md` into `out`, each atomically.
///
/// # Errors
/// [`merge`]'s errors, I/O and drawing errors.
pub fn make_report(dirs: &[PathBuf], out: &Path) -> Result<ReportSummary, StudyError> {
    let m = merge(dirs)?;
    write_merged(dirs, out, &m, damage_path)?;
    let (fits, pooled) = fits(&m);
    let json = serde_json::to_string_pretty(&fits).expect("fits serialize");
    write_atomic(&out.join("fits.json"), format!("{json}\n").as_bytes())?;
    let fig_dir = out.join(FIGURES_DIR);
    std::fs::create_dir_all(&fig_dir).map_err(|e| StudyError::io(&fig_dir, e))?;
    let mut made = draw_figures(&m, &fits, &pooled, &fig_dir)?;
    if let Some(c) = &fits.comminution {
        made.extend(comminution_report::write(
            c,
            &fits.comminution_inputs,
            out,
            &fig_dir,
        )?);
    }
    if !fits.crack_tests.is_empty() {
        let x_label = m.plan.study.sweep.first().map_or("point", |a| a.name());
        let log_x = matches!(
            m.plan.study.sweep.first(),
            Some(super::spec::Axis::DOverD0(_))
        );
        let x = |point: usize| {
            let p = &m.plan.points[point];
            (
                p.values.first().map_or(0.0, |v| v.as_f64()),
                p.series.clone(),
            )
        };
        made.extend(crack_report::write(
            &fits.crack_patterns,
            &fits.crack_tests,
            x,
            (x_label, log_x),
            out,
            &fig_dir,
        )?);
    }
    let md = report_md(&m, &fits, &made);
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    Ok(ReportSummary {
        fits,
        out: out.into(),
    })
}

/// Writes the merged study of `dirs` into `out` (study, rows and the damage fields, named by
/// `field_path`), unless `out` is the one folder given.
///
/// # Errors
/// `out` being one of several folders merged; I/O errors.
pub(crate) fn write_merged<S>(
    dirs: &[PathBuf],
    out: &Path,
    m: &MergedOf<S>,
    field_path: impl Fn(TestKey) -> PathBuf,
) -> Result<(), StudyError> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if dirs.len() == 1 && same(&dirs[0], out) {
        return Ok(());
    }
    if dirs.iter().any(|d| same(d, out)) {
        return Err(StudyError::Merge(format!(
            "the output folder {} is one of the folders merged; give another --out",
            out.display()
        )));
    }
    std::fs::create_dir_all(out.join(DAMAGE_DIR)).map_err(|e| StudyError::io(out, e))?;
    write_atomic(&out.join(STUDY_RON), study_text(&m.plan.study).as_bytes())?;
    write_atomic(&out.join(SHARD_FILE), b"merged\n")?;
    table::write_rows(&out.join(REFERENCES_CSV), &m.references)?;
    table::write_rows(&out.join(TESTS_CSV), &m.rows)?;
    for (key, dir) in &m.damage {
        let (from, to) = (dir.join(field_path(*key)), out.join(field_path(*key)));
        let bytes = std::fs::read(&from).map_err(|e| StudyError::io(&from, e))?;
        write_atomic(&to, &bytes)?;
    }
    Ok(())
}

/// A series of a figure: its label, its points and their error bars.
type SeriesData = (String, Vec<(f64, f64)>, Vec<f64>);

/// Series of the points grouped by every axis but the first; x is the first axis's value.
fn series_of(m: &Merged, fits: &Fits, y: impl Fn(&PointFit) -> (f64, f64)) -> Vec<SeriesData> {
    type Group = (Vec<(f64, f64)>, Vec<f64>);
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    for (p, f) in m.plan.points.iter().zip(&fits.points) {
        let key = p.series.clone();
        let x = p.values.first().map_or(0.0, |v| v.as_f64());
        let (v, e) = y(f);
        let g = groups.entry(key).or_default();
        g.0.push((x, v));
        g.1.push(e);
    }
    groups
        .into_iter()
        .map(|(k, (p, e))| (if k.is_empty() { "tests".into() } else { k }, p, e))
        .collect()
}

fn draw_figures(
    m: &Merged,
    fits: &Fits,
    pooled: &BTreeMap<usize, Vec<f64>>,
    dir: &Path,
) -> Result<Vec<(String, String)>, StudyError> {
    let study = &m.plan.study;
    let has = |a: Analysis| study.analyses.contains(&a);
    let x_name = study
        .sweep
        .first()
        .map_or("point", |a| a.name())
        .to_string();
    let log_x = matches!(study.sweep.first(), Some(super::spec::Axis::DOverD0(_)));
    let mut made = Vec::new();
    let mut chart = |name: &str, caption: &str, c: Chart| -> Result<(), StudyError> {
        figures::draw_chart(&c, dir, name)?;
        made.push((name.to_string(), caption.to_string()));
        Ok(())
    };
    if has(Analysis::FragmentSize) && !study.sweep.is_empty() {
        let series = series_of(m, fits, |f| {
            (f.mean_fragment_area_ratio, f.sem_fragment_area_ratio)
        });
        chart(
            "fragment_size",
            "Mean fragment size over particle area against the first axis (error bars: standard error of the mean)",
            Chart {
                title: format!("Mean fragment size (T = {})", fits.damage_threshold),
                x_label: x_name.clone(),
                y_label: "mean fragment area / particle area".into(),
                log_x,
                log_y: false,
                y_range: None,
                series: series
                    .into_iter()
                    .enumerate()
                    .map(|(k, (label, points, err))| Series {
                        label,
                        points,
                        err: Some(err),
                        style: Style::MarkersAndLine,
                        colour: k,
                    })
                    .collect(),
            },
        )?;
    }
    if has(Analysis::FragmentCount) && !study.sweep.is_empty() {
        let series = series_of(m, fits, |f| (f.mean_fragment_count, f.sem_fragment_count));
        chart(
            "fragment_count",
            "Mean number of fragments against the first axis (error bars: standard error of the mean)",
            Chart {
                title: format!("Mean fragment count (T = {})", fits.damage_threshold),
                x_label: x_name.clone(),
                y_label: "mean number of fragments".into(),
                log_x,
                log_y: false,
                y_range: None,
                series: series
                    .into_iter()
                    .enumerate()
                    .map(|(k, (label, points, err))| Series {
                        label,
                        points,
                        err: Some(err),
                        style: Style::MarkersAndLine,
                        colour: k,
                    })
                    .collect(),
            },
        )?;
    }
    if has(Analysis::FragmentsVsThreshold) {
        chart(
            "fragments_vs_threshold",
            "Mean number of fragments against the damage threshold T, per point (from the saved damage fields)",
            Chart {
                title: "Mean fragment count against the damage threshold".into(),
                x_label: "damage threshold T".into(),
                y_label: "mean number of fragments".into(),
                log_x: false,
                log_y: true,
                y_range: None,
                series: fits
                    .points
                    .iter()
                    .enumerate()
                    .map(|(k, p)| Series {
                        label: p.label.clone(),
                        points: fits
                            .thresholds
                            .iter()
                            .copied()
                            .zip(p.fragments_vs_threshold.iter().copied())
                            .collect(),
                        err: None,
                        style: Style::Line,
                        colour: k,
                    })
                    .collect(),
            },
        )?;
    }
    if has(Analysis::SizeEffect) && !study.sweep.is_empty() {
        let series = series_of(m, fits, |f| (f.mean_sigma_ratio, f.sem_sigma_ratio));
        let mut all = Vec::new();
        for (k, (label, points, err)) in series.into_iter().enumerate() {
            let law = fits
                .size_effect
                .iter()
                .find(|l| l.series == label || (label == "tests" && l.series == "all"));
            all.push(Series {
                label: format!("mean σ_t/σ_th ({label})"),
                points: points.clone(),
                err: Some(err),
                style: Style::Markers,
                colour: k,
            });
            if let Some(l) = law {
                let xs: Vec<f64> = points.iter().map(|p| p.0).filter(|x| *x > 0.0).collect();
                let (lo, hi) = (
                    xs.iter().copied().fold(f64::INFINITY, f64::min),
                    xs.iter().copied().fold(0.0, f64::max),
                );
                let line: Vec<(f64, f64)> = (0..=50)
                    .map(|i| {
                        let x = lo * (hi / lo).powf(f64::from(i) / 50.0);
                        (x, l.prefactor * x.powf(l.exponent))
                    })
                    .collect();
                all.push(Series {
                    label: format!(
                        "fit {:.3}·x^{:.3} [{:.3}, {:.3}]",
                        l.prefactor, l.exponent, l.exponent_ci95_t[0], l.exponent_ci95_t[1]
                    ),
                    points: line,
                    err: None,
                    style: Style::Dashed,
                    colour: k,
                });
            }
        }
        chart(
            "strength_size_effect",
            "Mean tensile strength σ_t/σ_th against the first axis, log–log, with the power-law fit (95% interval of the exponent)",
            Chart {
                title: "Strength size effect".into(),
                x_label: x_name.clone(),
                y_label: "mean σ_t / σ_th".into(),
                log_x: true,
                log_y: true,
                y_range: None,
                series: all,
            },
        )?;
    }
    if has(Analysis::FragmentDistribution) {
        let series = fits
            .points
            .iter()
            .enumerate()
            .filter_map(|(k, p)| {
                let mut s = pooled.get(&p.point)?.clone();
                if s.is_empty() {
                    return None;
                }
                s.sort_by(|a, b| b.total_cmp(a));
                let n = s.len() as f64;
                // Complementary cumulative: P(A ≥ a) at each pooled fragment.
                let points = s
                    .iter()
                    .enumerate()
                    .map(|(i, &a)| (a, (i + 1) as f64 / n))
                    .collect();
                Some(Series {
                    label: p.label.clone(),
                    points,
                    err: None,
                    style: Style::Line,
                    colour: k,
                })
            })
            .collect();
        chart(
            "fragment_size_distribution",
            "Fragment size distributions per point: fraction of the pooled fragments at least as large as a/A (complementary cumulative, log–log)",
            Chart {
                title: format!("Fragment size distribution (T = {})", fits.damage_threshold),
                x_label: "fragment area / particle area, a/A".into(),
                y_label: "P(fragment area ≥ a)".into(),
                log_x: true,
                log_y: true,
                y_range: None,
                series,
            },
        )?;
    }
    if has(Analysis::DefectsCracked) && !study.sweep.is_empty() {
        let a = series_of(m, fits, |f| (f.mean_defects_in_disk, 0.0));
        let b = series_of(m, fits, |f| (f.mean_defects_cracked, 0.0));
        let mut series = Vec::new();
        for (k, ((la, pa, _), (_, pb, _))) in a.into_iter().zip(b).enumerate() {
            series.push(Series {
                label: format!("defects in the disk ({la})"),
                points: pa.into_iter().map(|(x, y)| (x, y.max(1e-3))).collect(),
                err: None,
                style: Style::MarkersAndLine,
                colour: 2 * k,
            });
            series.push(Series {
                label: format!("defects crossed by cracks ({la})"),
                points: pb.into_iter().map(|(x, y)| (x, y.max(1e-3))).collect(),
                err: None,
                style: Style::MarkersAndLine,
                colour: 2 * k + 1,
            });
        }
        chart(
            "defects_cracked",
            "Mean number of defects in the disk and of defects crossed by at least one broken bond",
            Chart {
                title: "Defects and the cracks".into(),
                x_label: x_name.clone(),
                y_label: "mean number of defects per test".into(),
                log_x,
                log_y: true,
                y_range: None,
                series,
            },
        )?;
    }
    if has(Analysis::Weibull) {
        let panels: Vec<WeibullPanel> = fits
            .points
            .iter()
            .map(|p| {
                let ratios = point_ratios(&m.rows, p.point, p.sigma_th);
                weibull_panel(&p.label, &ratios, &p.weibull_regression, &p.weibull_mle)
            })
            .collect();
        figures::draw_weibull(&panels, dir, "weibull")?;
        made.push((
            "weibull".into(),
            "Weibull plots per point with the regression (solid) and maximum-likelihood (dashed) lines".into(),
        ));
    }
    Ok(made)
}

/// The distinct resolutions of the points, e.g. `64` or `64, 128`.
fn resolutions(m: &Merged) -> String {
    let mut r: Vec<u32> = m
        .plan
        .points
        .iter()
        .filter_map(|p| match p.scene.body {
            crate::scene::Body::Disk {
                nodes_per_diameter, ..
            } => Some(nodes_per_diameter),
            _ => None,
        })
        .collect();
    r.sort_unstable();
    r.dedup();
    r.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

pub(crate) fn fmt_ci(i: &Interval) -> String {
    if i.lo.is_finite() && i.hi.is_finite() {
        format!("[{:.3}, {:.3}]", i.lo, i.hi)
    } else {
        "–".into()
    }
}

/// For each group of several reference tests (the points' `references`, each group once), the
/// σ_th it gives and how far one turn lies from it: what a single orientation's reference would
/// have put on every σ_t/σ_th of its points. `references` holds each reference test's index and
/// strength.
pub(super) fn turn_spread<'a>(
    groups: impl Iterator<Item = &'a [usize]>,
    references: impl Iterator<Item = (usize, f64)>,
) -> String {
    let references: Vec<(usize, f64)> = references.collect();
    let sigma_th = |r: usize| references.iter().find(|f| f.0 == r).map(|f| f.1);
    let mut s = String::new();
    let mut seen: Vec<&[usize]> = Vec::new();
    for g in groups {
        if g.len() < 2 || seen.contains(&g) {
            continue;
        }
        seen.push(g);
        let v: Vec<f64> = g.iter().filter_map(|&r| sigma_th(r)).collect();
        let mean = stats::mean(&v);
        let sd = stats::std_dev(&v);
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let _ = writeln!(
            s,
            "References {}–{}: σ_th = {mean:.5e} Pa, their mean; one turn's σ_th lies {:.2}% from it (sd), from {:+.2}% to {:+.2}%, so the mean carries {:.2}% (standard error).\n",
            g[0],
            g[g.len() - 1],
            100.0 * sd / mean,
            100.0 * (lo / mean - 1.0),
            100.0 * (hi / mean - 1.0),
            100.0 * sd / mean / (v.len() as f64).sqrt()
        );
    }
    s
}

fn report_md(m: &Merged, fits: &Fits, made: &[(String, String)]) -> String {
    let study = &m.plan.study;
    let base = study.base_scene();
    let mut s = String::new();
    let _ = writeln!(s, "# Study `{}`\n", study.name);
    let horizon_factor = base.body.horizon_factor();
    let (diameter, nodes_per_diameter) = match base.body {
        crate::scene::Body::Disk {
            diameter,
            nodes_per_diameter,
            ..
        } => (diameter, nodes_per_diameter),
        _ => (base.body.size(), 0),
    };
    let _ = writeln!(
        s,
        "Base test `{}`: disk D = {} m, {} nodes per diameter in the points' scenes (the base has {}), horizon {}·dx; \
         {} samples per point, study seed {}. Sweep: {}.\n",
        base.name,
        diameter,
        resolutions(m),
        nodes_per_diameter,
        horizon_factor,
        study.samples,
        study.seed,
        if study.sweep.is_empty() {
            "none".to_string()
        } else {
            study
                .sweep
                .iter()
                .map(|a| {
                    format!(
                        "{} ∈ {{{}}}",
                        a.name(),
                        a.values()
                            .iter()
                            .map(|v| format!("{}", v.as_f64()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        }
    );
    let wall: f64 = m
        .rows
        .iter()
        .chain(&m.references)
        .map(|r| r.wall_seconds)
        .sum();
    let _ = writeln!(
        s,
        "Tests: {} of {} done, {} failed{}. Sum of the tests' wall times: {:.1} s ({:.2} h).\n",
        fits.tests_done,
        fits.tests_expected,
        fits.tests_failed,
        if m.torn > 0 {
            format!(", {} torn last line(s) left out", m.torn)
        } else {
            String::new()
        },
        wall,
        wall / 3600.0
    );
    let _ = writeln!(s, "## Reference strength\n");
    match fits.sigma_th_value {
        Some(v) => {
            let e_s0 = match fits.e_s0 {
                Some(e) => format!("{e:.6e} Pa"),
                None => "by point, with the resolution (fits.json `points[].e_s0`)".into(),
            };
            let _ = writeln!(s, "σ_th = {v:.6e} Pa (given); E·s0 = {e_s0}.\n");
        }
        None => {
            let turned = match m.plan.study.reference {
                Reference::Turned(n) => format!(
                    ", the mean of {n} such tests with the lattice turned to the midpoints of {n} equal parts of half its period (`reference: Turned({n})`)"
                ),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "σ_th is the tensile strength 2F/(πD) of the same test on a defect-free disk at the same resolution{turned}.\n"
            );
            let _ = writeln!(
                s,
                "| reference | nodes/D | lattice turned (°) | status | peak force (N/m) | σ_th (Pa) | E·s0 (Pa) | σ_th/(E·s0) |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
            for r in &fits.references {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.2} | {} | {:.5e} | {:.5e} | {:.5e} | {:.4} |",
                    r.reference,
                    r.nodes_per_diameter,
                    r.grid_rotation,
                    r.status,
                    r.peak_force,
                    r.sigma_th,
                    r.e_s0,
                    r.sigma_th_over_e_s0
                );
            }
            s.push('\n');
            s.push_str(&turn_spread(
                fits.points.iter().map(|p| p.references.as_slice()),
                fits.references.iter().map(|f| (f.reference, f.sigma_th)),
            ));
        }
    }
    let _ = writeln!(s, "## Summary per point\n");
    let _ = writeln!(
        s,
        "| point | N ok | failed | without defects | mean σ_t/σ_th ± s.e. | m (regression) [95% bootstrap] | σ_w (regression) | m (MLE) [95% bootstrap] | σ_w (MLE) [95%] | mean fragments | mean fragment area / A | fines | defects in disk | defects cracked |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for p in &fits.points {
        let reg = p.weibull_regression.as_ref();
        let mle = p.weibull_mle.as_ref();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4} ± {:.4} | {} | {} | {} | {} | {:.2} | {:.4} ± {:.4} | {} | {:.1} | {:.1} |",
            p.label,
            p.tests_ok,
            p.tests_failed,
            p.tests_without_defects,
            p.mean_sigma_ratio,
            p.sem_sigma_ratio,
            reg.map_or("–".into(), |w| format!(
                "{:.2} {}",
                w.m,
                fmt_ci(&w.m_ci95)
            )),
            reg.map_or("–".into(), |w| format!("{:.4}", w.sigma_w)),
            mle.map_or("–".into(), |w| format!(
                "{:.2} {}",
                w.m,
                fmt_ci(&w.m_ci95)
            )),
            mle.map_or("–".into(), |w| format!(
                "{:.4} {}",
                w.sigma_w,
                fmt_ci(&w.sigma_w_ci95)
            )),
            p.mean_fragment_count,
            p.mean_fragment_area_ratio,
            p.sem_fragment_area_ratio,
            p.fragment_sizes
                .as_ref()
                .map_or("–".into(), |f| format!("{:.4}", f.fines_fraction)),
            p.mean_defects_in_disk,
            p.mean_defects_cracked,
        );
    }
    s.push('\n');
    let _ = writeln!(
        s,
        "A test without defects in the disk has the strength of the reference test (σ_t/σ_th = 1): where most of a point's \
         tests have none (small D/D0), its strengths are mostly equal and its Weibull moduli are not meaningful.\n"
    );
    if !fits.size_effect.is_empty() {
        let _ = writeln!(s, "## Size effect\n");
        for l in &fits.size_effect {
            let _ = writeln!(
                s,
                "- {}: mean σ_t/σ_th = {:.4}·({})^b with **b = {:.4}**, 95% interval {} (Student t on the {} log–log means) and {} (bootstrap of the tests within each point); R² = {:.3}.",
                l.series,
                l.prefactor,
                l.x_axis,
                l.exponent,
                format_args!("[{:.4}, {:.4}]", l.exponent_ci95_t[0], l.exponent_ci95_t[1]),
                l.points,
                fmt_ci(&l.exponent_ci95_bootstrap),
                l.r2
            );
        }
        s.push('\n');
    }
    if let Some(b) = &fits.breakage {
        let _ = writeln!(s, "## Breakage threshold\n");
        let v = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x}"));
        let _ = writeln!(
            s,
            "A test counts as broken with two fragments or more (T = {}). No sample broke up to {} = {}; every sample broke from {}; \
             the threshold of the defective particles lies between these. Defect-free reference disk: none broken up to {}, broken from {}.\n",
            fits.damage_threshold,
            b.axis,
            v(b.none_broken_up_to),
            v(b.all_broken_from),
            v(b.reference_bracket[0]),
            v(b.reference_bracket[1])
        );
        let _ = writeln!(s, "| {} | tests | broken | reference broken |", b.axis);
        let _ = writeln!(s, "|---|---|---|---|");
        for r in &b.by_value {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                r.value,
                r.tests,
                r.broken,
                r.reference_broken
                    .map_or("–", |x| if x { "yes" } else { "no" })
            );
        }
        s.push('\n');
    }
    if let Some(c) = &fits.comminution {
        let has_matrix = fits.comminution_inputs.iter().any(|i| !i.tests.is_empty());
        s.push_str(&comminution_report::markdown(c, has_matrix));
    }
    s.push_str(&crack_report::markdown(&fits.crack_patterns));
    let _ = writeln!(s, "## Figures\n");
    for (name, caption) in made {
        let _ = writeln!(
            s,
            "{caption} ([SVG]({FIGURES_DIR}/{name}.svg)):\n\n![{name}]({FIGURES_DIR}/{name}.png)\n"
        );
    }
    let _ = writeln!(s, "## Methods\n");
    let _ = writeln!(
        s,
        "- Every sample's seed is `sample_seed(study seed, size index, sample index)` (SplitMix64 mixing, `perigrain::study::sample_seed`), \
         so a test is reproducible on its own, whatever the shard or thread count.\n\
         - Weibull: the N strengths of a point sorted ascending, the i-th given P_S(i) = 1 − i/N; the largest (P_S = 0, where ln(ln(1/P_S)) \
         is infinite) is left out of the plot and of the regression (N − 1 points). The reference study's estimator is the least-squares line \
         of ln(ln(1/P_S)) on ln(σ_t/σ_th): slope m, intercept −m·ln σ_w. The second estimator is maximum likelihood over all N strengths. \
         Both intervals are 95% percentile bootstraps of {} resamples (seeded; resamples with no spread are dropped and counted in fits.json).\n\
         - Fragments: flood fill of the nodes with damage below T (4-connectivity, single nodes included) on each test's saved damage field; \
         the count against T uses the thresholds of the study, the sizes and the means use the scene's T = {}.\n\
         - Defects cracked: defects with some part in the disk that at least one broken bond crosses.\n\
         - Failed tests are rows of tests.csv with their reason, left out of every statistic.",
        fits.bootstrap, fits.damage_threshold
    );
    s
}
