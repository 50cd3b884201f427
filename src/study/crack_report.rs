//! The crack patterns of a study (docs/MODEL.md §4): each test's from its saved damage field
//! ([`crate::analysis::crack_pattern`]), their distributions per point, `crack_patterns.csv`,
//! the figures and the report's section.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::StudyError;
use super::figures;
use super::spec::Point;
use super::stats;
use super::table::{TestRow, write_atomic};
use crate::analysis::CrackPattern;
use crate::discretize::{Defects, sample_defects, segment_meets_disk, segments_cross};
use crate::math::Vector;
use crate::plot::{Chart, Series, Style};
use crate::scene::Scene;

/// The per-test file of a report.
pub const CRACK_PATTERNS_CSV: &str = "crack_patterns.csv";

/// One test's crack pattern with what it is read against.
#[derive(Debug, Clone)]
pub struct CrackTest {
    /// Point of the study.
    pub point: usize,
    /// Sample of the point.
    pub sample: u32,
    /// Seed of the test.
    pub seed: u64,
    /// The test's `D/D0` (NaN without random defects).
    pub d_over_d0: f64,
    /// Grid rotation (degrees).
    pub grid_rotation: f64,
    /// Crack length from the broken bonds over `D` (NaN in rows written before it).
    pub crack_length_over_d: f64,
    /// Defects cracked (crossed by a broken bond).
    pub defects_cracked: usize,
    /// Defects in the disk that the main crack's centreline crosses, and what a straight line
    /// along the loaded diameter would cross (`None` without defects).
    pub crossings: Option<Crossings>,
    /// The pattern.
    pub pattern: CrackPattern,
}

impl CrackTest {
    /// The test's pattern and row; `scene` is the test's (its defects are drawn again from the
    /// row's seed, as the test drew them).
    pub fn new(row: &TestRow, pattern: CrackPattern, scene: &Scene) -> CrackTest {
        CrackTest {
            point: row.point,
            sample: row.sample,
            seed: row.seed,
            d_over_d0: row.d_over_d0.unwrap_or(f64::NAN),
            grid_rotation: row.grid_rotation,
            crack_length_over_d: row.crack_length_over_d,
            defects_cracked: row.defects_cracked,
            crossings: crossings(&pattern, scene, row.seed),
            pattern,
        }
    }
    /// Defects the main crack's centreline crosses per `D0` of its length; `None` without
    /// random defects or a centreline.
    pub fn crossings_per_d0(&self) -> Option<f64> {
        let length = self.pattern.main_crack_length_over_d * self.d_over_d0;
        let crossed = self.crossings?.crossed;
        (length.is_finite() && length > 0.0).then(|| crossed as f64 / length)
    }
    /// What a straight line along the loaded diameter crosses of this particle's defects per
    /// `D0` of its length, on average over its position.
    pub fn line_crossings_per_d0(&self) -> Option<f64> {
        let v = self.crossings?.line_per_d / self.d_over_d0;
        v.is_finite().then_some(v)
    }
    /// The centreline's crossings per length over the straight line's: above 1, a crack drawn to
    /// the defects.
    pub fn crossing_ratio(&self) -> Option<f64> {
        let c = self.crossings?;
        let per_d = c.crossed as f64 / self.pattern.main_crack_length_over_d;
        (c.line_per_d > 0.0 && per_d.is_finite()).then(|| per_d / c.line_per_d)
    }
}

/// The defects a crack crosses, and what a straight line would.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossings {
    /// Defects in the disk that the centreline crosses.
    pub crossed: usize,
    /// Defects a straight line along the loading axis crosses per `D` of its length, on average
    /// over its position: `Σ|Δx|/(π·R²)·D` over the particle's defects (`|Δx|` a segment's
    /// extent across the line; `2ℓ̄/π` of each on average for uniform orientations).
    pub line_per_d: f64,
}

/// The defects in the disk that the centreline of `pattern` crosses, drawn from `seed` as the
/// test drew them, with the straight line's expectation; `None` for a scene without defects.
pub fn crossings(pattern: &CrackPattern, scene: &Scene, seed: u64) -> Option<Crossings> {
    if matches!(scene.defects, Defects::None) || pattern.centreline.len() < 2 {
        return None;
    }
    let diameter = scene.body.size();
    let r = 0.5 * diameter;
    let line: Vec<Vector> = pattern
        .centreline
        .iter()
        .map(|p| Vector::new(p[0] * r, p[1] * r))
        .collect();
    let (lo, hi) = line
        .iter()
        .fold((line[0], line[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let inside: Vec<_> = sample_defects(&scene.defects, diameter, seed)
        .into_iter()
        .filter(|d| segment_meets_disk(d.a, d.b, r))
        .collect();
    let crossed = inside
        .iter()
        .filter(|d| d.a.max(d.b).cmpge(lo).all() && d.a.min(d.b).cmple(hi).all())
        .filter(|d| {
            line.windows(2)
                .any(|w| segments_cross(w[0], w[1], d.a, d.b))
        })
        .count();
    let across: f64 = inside.iter().map(|d| (d.b.x - d.a.x).abs()).sum();
    Some(Crossings {
        crossed,
        line_per_d: across / (std::f64::consts::PI * r * r) * diameter,
    })
}

/// Mean, quartiles and spread of one figure over a point's tests.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// First quartile.
    pub q25: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q75: f64,
}

impl Spread {
    fn of(x: &[f64]) -> Option<Spread> {
        (!x.is_empty()).then(|| Spread {
            mean: stats::mean(x),
            std: stats::std_dev(x),
            q25: stats::quantile(x, 0.25),
            median: stats::quantile(x, 0.5),
            q75: stats::quantile(x, 0.75),
        })
    }
}

/// The crack patterns of one point.
#[derive(Debug, Clone, Serialize)]
pub struct CrackPointFit {
    /// Point index.
    pub point: usize,
    /// Its label.
    pub label: String,
    /// Tests with a crack.
    pub tests: usize,
    /// The share of them whose main crack runs from plate to plate.
    pub joins_plates_fraction: f64,
    /// Crack length from the broken bonds over `D`.
    pub crack_length_over_d: Option<Spread>,
    /// The main crack's path length over `D`.
    pub main_crack_length_over_d: Spread,
    /// Tortuosity of the main crack away from the plates.
    pub tortuosity: Spread,
    /// Mean distance of the main crack from the loaded diameter over `R`.
    pub deviation_over_r: Spread,
    /// Largest distance of the main crack from the loaded diameter over `R`.
    pub max_deviation_over_r: Spread,
    /// Angle of the main crack to the loaded diameter (degrees).
    pub angle_deg: Spread,
    /// Branches of the main crack.
    pub branches: Spread,
    /// Cracks apart from the main one.
    pub secondary_cracks: Spread,
    /// Defects the main crack's centreline crosses per `D0` of its length.
    pub crossings_per_d0: Option<Spread>,
    /// What a straight line along the loaded diameter crosses of the same particles' defects
    /// per `D0`.
    pub line_crossings_per_d0: Option<Spread>,
    /// The ratio of the two, test by test.
    pub crossing_ratio: Option<Spread>,
}

/// The crack patterns of a point's tests; `None` if none has a crack.
pub fn point_fit(p: &Point, tests: &[CrackTest]) -> Option<CrackPointFit> {
    if tests.is_empty() {
        return None;
    }
    let col = |f: fn(&CrackTest) -> f64| -> Vec<f64> {
        tests.iter().map(f).filter(|v| v.is_finite()).collect()
    };
    let spread = |f: fn(&CrackTest) -> f64| Spread::of(&col(f)).expect("tests with a crack");
    let of = |f: fn(&CrackTest) -> Option<f64>| {
        Spread::of(&tests.iter().filter_map(f).collect::<Vec<_>>())
    };
    Some(CrackPointFit {
        point: p.index,
        label: p.label.clone(),
        tests: tests.len(),
        joins_plates_fraction: tests.iter().filter(|t| t.pattern.joins_plates).count() as f64
            / tests.len() as f64,
        crack_length_over_d: Spread::of(&col(|t| t.crack_length_over_d)),
        main_crack_length_over_d: spread(|t| t.pattern.main_crack_length_over_d),
        tortuosity: spread(|t| t.pattern.tortuosity),
        deviation_over_r: spread(|t| t.pattern.deviation_over_r),
        max_deviation_over_r: spread(|t| t.pattern.max_deviation_over_r),
        angle_deg: spread(|t| t.pattern.angle_deg),
        branches: spread(|t| t.pattern.branches as f64),
        secondary_cracks: spread(|t| t.pattern.secondary_cracks as f64),
        crossings_per_d0: of(CrackTest::crossings_per_d0),
        line_crossings_per_d0: of(CrackTest::line_crossings_per_d0),
        crossing_ratio: of(CrackTest::crossing_ratio),
    })
}

/// `crack_patterns.csv`: one row per test with a crack.
pub fn csv(tests: &[CrackTest]) -> String {
    let mut s = String::from(
        "point,sample,seed,d_over_d0,grid_rotation,crack_length_over_d,crack_nodes,main_crack_nodes,\
         main_crack_length_over_d,main_crack_span_over_d,tortuosity,deviation_over_r,\
         max_deviation_over_r,angle_deg,joins_plates,branches,secondary_cracks,defects_cracked,\
         defects_crossed,crossings_per_d0,line_crossings_per_d0,crossing_ratio\n",
    );
    for t in tests {
        let p = &t.pattern;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.point,
            t.sample,
            t.seed,
            t.d_over_d0,
            t.grid_rotation,
            t.crack_length_over_d,
            p.crack_nodes,
            p.main_crack_nodes,
            p.main_crack_length_over_d,
            p.main_crack_span_over_d,
            p.tortuosity,
            p.deviation_over_r,
            p.max_deviation_over_r,
            p.angle_deg,
            p.joins_plates,
            p.branches,
            p.secondary_cracks,
            t.defects_cracked,
            t.crossings.map_or(String::new(), |c| c.crossed.to_string()),
            t.crossings_per_d0().unwrap_or(f64::NAN),
            t.line_crossings_per_d0().unwrap_or(f64::NAN),
            t.crossing_ratio().unwrap_or(f64::NAN)
        );
    }
    s
}

/// Writes `crack_patterns.csv` and the figures; returns the figures made, as `(name, caption)`.
/// `x` gives each point's position on the figures' axis and its series' name.
///
/// # Errors
/// I/O and plotting errors.
pub fn write(
    fits: &[CrackPointFit],
    tests: &[CrackTest],
    x: impl Fn(usize) -> (f64, String),
    (x_label, log_x): (&str, bool),
    out: &Path,
    fig_dir: &Path,
) -> Result<Vec<(String, String)>, StudyError> {
    write_atomic(&out.join(CRACK_PATTERNS_CSV), csv(tests).as_bytes())?;
    let mut made = Vec::new();
    if fits.is_empty() {
        return Ok(made);
    }
    let series =
        |label: &str, colour: usize, style: Style, f: &dyn Fn(&CrackPointFit) -> Option<Spread>| {
            let mut groups: Vec<(String, Series)> = Vec::new();
            for fit in fits {
                let Some(v) = f(fit) else { continue };
                let (xv, group) = x(fit.point);
                let name = if group.is_empty() {
                    label.to_string()
                } else {
                    format!("{label}, {group}")
                };
                let k = match groups.iter().position(|(g, _)| *g == group) {
                    Some(k) => k,
                    None => {
                        groups.push((
                            group.clone(),
                            Series {
                                label: name,
                                points: Vec::new(),
                                err: Some(Vec::new()),
                                style,
                                colour: colour + groups.len(),
                            },
                        ));
                        groups.len() - 1
                    }
                };
                let s = &mut groups[k].1;
                s.points.push((xv, v.mean));
                if let Some(e) = &mut s.err {
                    e.push(v.std);
                }
            }
            groups.into_iter().map(|(_, s)| s).collect::<Vec<_>>()
        };
    let mut chart =
        |name: &str, caption: &str, y_label: &str, s: Vec<Series>| -> Result<(), StudyError> {
            let c = Chart {
                title: caption.to_string(),
                x_label: x_label.to_string(),
                y_label: y_label.to_string(),
                log_x,
                log_y: false,
                y_range: None,
                series: s,
            };
            figures::draw_chart(&c, fig_dir, name)?;
            made.push((
                name.to_string(),
                format!("{caption} (mean ± one standard deviation over the tests)"),
            ));
            Ok(())
        };
    chart(
        "crack_tortuosity",
        "Tortuosity of the main crack away from the plates",
        "path length / chord",
        series("tortuosity", 0, Style::MarkersAndLine, &|f| {
            Some(f.tortuosity)
        }),
    )?;
    let mut dev = series("mean", 0, Style::MarkersAndLine, &|f| {
        Some(f.deviation_over_r)
    });
    dev.extend(series("largest", 3, Style::MarkersAndLine, &|f| {
        Some(f.max_deviation_over_r)
    }));
    chart(
        "crack_deviation",
        "Distance of the main crack from the loaded diameter",
        "distance / R",
        dev,
    )?;
    let mut br = series("branches", 0, Style::MarkersAndLine, &|f| Some(f.branches));
    br.extend(series("secondary cracks", 3, Style::MarkersAndLine, &|f| {
        Some(f.secondary_cracks)
    }));
    chart(
        "crack_branches",
        "Branches of the main crack and cracks apart from it",
        "count per test",
        br,
    )?;
    Ok(made)
}

/// The report's section.
pub fn markdown(fits: &[CrackPointFit]) -> String {
    let mut s = String::new();
    if fits.is_empty() {
        return s;
    }
    let _ = writeln!(s, "## Crack patterns\n");
    let _ = writeln!(
        s,
        "From each test's damage field (crack nodes: damage at or above the fragments' threshold), in the plates' frame \
         (the grid's rotation undone), per test in `{CRACK_PATTERNS_CSV}`. The main crack is the largest connected set of crack nodes; \
         its path is the shortest route through it between the plates' caps (|y| ≥ 0.8 R, y the loading axis; \"plate to plate\": the share of tests whose main crack reaches both, for an impact from the contact's side to the opposite one), else the longest route through it, on a graph of every offset within 5 spacings \
         (so the lattice's step metric does not lengthen it by more than 0.75%), then centred across the damage band. Tortuosity (path over chord), distance from the \
         loaded diameter (mean along the path and largest, over R) and angle (of the path's principal axis to the loaded diameter) \
         are read on the path's part within |y| ≤ 0.8 R, away from the plates' crushed zones. Branches: parts of the main crack more \
         than two horizons from its path that reach three horizons from it; secondary cracks: other crack sets spanning two horizons. \
         Crossings per D0: the defects (drawn again from each test's seed) that the main crack's centreline crosses, per D0 of its \
         length, beside what a straight line along the loaded diameter crosses of the same particle's defects per D0, on average over \
         its position (`Σ|Δx|/(π·R²)`, `|Δx|` each segment's extent across the line: `ρ·2ℓ̄/π` for uniform orientations), and their \
         ratio test by test: above 1, a crack drawn to the defects. Cells are median (first–third quartile).\n"
    );
    let q = |v: &Spread, digits: usize| {
        format!(
            "{:.digits$} ({:.digits$}–{:.digits$})",
            v.median, v.q25, v.q75
        )
    };
    let _ = writeln!(
        s,
        "| point | tests | plate to plate | crack length / D | main path / D | tortuosity | deviation / R | largest / R | angle (°) | branches | secondary | crossings per D0 | straight line's | ratio |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for f in fits {
        let _ = writeln!(
            s,
            "| {} | {} | {:.0}% | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            f.label,
            f.tests,
            100.0 * f.joins_plates_fraction,
            f.crack_length_over_d.map_or("–".into(), |v| q(&v, 2)),
            q(&f.main_crack_length_over_d, 2),
            q(&f.tortuosity, 3),
            q(&f.deviation_over_r, 3),
            q(&f.max_deviation_over_r, 3),
            q(&f.angle_deg, 1),
            q(&f.branches, 0),
            q(&f.secondary_cracks, 0),
            f.crossings_per_d0.map_or("–".into(), |v| q(&v, 2)),
            f.line_crossings_per_d0.map_or("–".into(), |v| q(&v, 2)),
            f.crossing_ratio.map_or("–".into(), |v| q(&v, 2)),
        );
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::DefectSpec;

    fn chevron() -> CrackPattern {
        CrackPattern {
            crack_nodes: 10,
            main_crack_nodes: 10,
            joins_plates: true,
            main_crack_length_over_d: 0.85,
            main_crack_span_over_d: 0.8,
            tortuosity: 1.07,
            deviation_over_r: 0.15,
            max_deviation_over_r: 0.3,
            angle_deg: 0.0,
            branches: 0,
            secondary_cracks: 0,
            centreline: vec![[0.0, -0.8], [0.3, 0.0], [0.0, 0.8]],
        }
    }

    #[test]
    fn the_centreline_counts_the_defects_it_crosses_once_each() {
        // A 10 mm disk; the centreline a chevron (0, −4) → (1.5, 0) → (0, 4) mm. Crossed: a
        // segment across its first leg, and one across both legs (counted once); not crossed:
        // one to its left, one beyond its end, one right of its vertex.
        let mut scene = crate::scene::from_str(crate::cli::DEFAULT_SCENE).unwrap();
        let mm = 1e-3;
        let seg = |a: (f64, f64), b: (f64, f64)| DefectSpec {
            a: (a.0 * mm, a.1 * mm),
            b: (b.0 * mm, b.1 * mm),
            modulus_ratio: 0.2,
        };
        scene.defects = Defects::List(vec![
            seg((0.25, -2.0), (1.25, -2.0)),
            seg((1.0, -2.5), (1.0, 2.5)),
            seg((-1.0, 0.0), (-0.5, 0.0)),
            seg((-0.5, 4.5), (0.5, 4.5)),
            seg((2.0, -1.0), (2.0, 1.0)),
        ]);
        assert_eq!(scene.body.size(), 0.01, "the default disk is 10 mm");
        let c = crossings(&chevron(), &scene, 1).unwrap();
        assert_eq!(c.crossed, 2);
        // Extents across the loading axis 1, 0, 0.5, 1 and 0 mm in a disk of 25π mm².
        let expected = 2.5 / (25.0 * std::f64::consts::PI) * 10.0;
        assert!((c.line_per_d - expected).abs() < 1e-12, "{c:?}");
        scene.defects = Defects::None;
        assert_eq!(crossings(&chevron(), &scene, 1), None);
    }
}
