//! The comminution part of a study's report: its CSV files, figures and `report.md` section
//! (the analyses are in [`super::comminution`]).

use std::fmt::Write as _;
use std::path::Path;

use super::StudyError;
use super::comminution::{
    Comminution, ImpactBreakage, ImpactLevel, SizeFit, SizeInput, SizeLaw, T_N,
    breakage_functions_csv, breakage_matrix_csv,
};
use super::figures;
use super::stats::Interval;
use super::table::write_atomic;
use crate::plot::{Chart, Series, Style};

/// The breakage matrix file of a report.
pub const BREAKAGE_MATRIX_CSV: &str = "breakage_matrix.csv";
/// The breakage functions file of a report.
pub const BREAKAGE_FUNCTIONS_CSV: &str = "breakage_functions.csv";

/// Writes the two CSV files (when the study has damage fields) and the figures; returns the
/// figures made, as `(name, caption)`.
///
/// # Errors
/// I/O and plotting errors.
pub fn write(
    c: &Comminution,
    inputs: &[SizeInput],
    out: &Path,
    fig_dir: &Path,
) -> Result<Vec<(String, String)>, StudyError> {
    let mut made = Vec::new();
    let with_fields: Vec<SizeInput> = inputs
        .iter()
        .filter(|s| !s.tests.is_empty())
        .cloned()
        .collect();
    // The breakage functions' file is also the data of their figure.
    let functions = breakage_functions_csv(&with_fields);
    if !with_fields.is_empty() {
        write_atomic(
            &out.join(BREAKAGE_MATRIX_CSV),
            breakage_matrix_csv(&with_fields).as_bytes(),
        )?;
        write_atomic(&out.join(BREAKAGE_FUNCTIONS_CSV), functions.as_bytes())?;
    }
    if let Some(master) = &c.master_curve {
        let mut series = Vec::new();
        for (k, s) in inputs
            .iter()
            .enumerate()
            .filter(|(_, s)| s.energies.len() >= 2)
        {
            let mut e = s.energies.clone();
            e.sort_by(f64::total_cmp);
            let n = e.len() as f64;
            series.push(Series {
                label: s.label.clone(),
                points: e
                    .iter()
                    .enumerate()
                    .map(|(i, &w)| (w, (i as f64 + 0.5) / n))
                    .collect(),
                err: None,
                style: Style::Markers,
                colour: k,
            });
            let (lo, hi) = (e[0].min(master.w_min.max(e[0] * 0.5)), e[e.len() - 1]);
            series.push(Series {
                label: format!("{}: master curve", s.label),
                points: (0..=60)
                    .map(|j| {
                        let w = lo * (hi / lo).powf(f64::from(j) / 60.0);
                        (w, master.cdf(s.size, w))
                    })
                    .collect(),
                err: None,
                style: Style::Line,
                colour: k,
            });
        }
        figures::draw_chart(
            &Chart {
                title: "Breakage probability against the mass-specific energy at failure".into(),
                x_label: "W_m: energy to the peak per unit mass (J/kg)".into(),
                y_label: "P_B: cumulative breakage probability".into(),
                log_x: true,
                log_y: false,
                y_range: None,
                series,
            },
            fig_dir,
            "breakage_probability",
        )?;
        made.push((
            "breakage_probability".to_string(),
            format!(
                "Cumulative breakage probability of each size against the mass-specific energy at failure (markers: the tests, at (i − ½)/N), \
                 with the Vogel–Peukert master curve P_B = 1 − exp(−f_Mat·x·(W_m − W_m,min)), f_Mat = {:.4e} kg/J, W_m,min = {:.4} J/kg (lines)",
                master.f_mat, master.w_min
            ),
        ));
    }
    if !with_fields.is_empty() {
        let mut series = Vec::new();
        let rows: Vec<Vec<f64>> = functions
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        for (k, s) in with_fields.iter().enumerate() {
            series.push(Series {
                label: s.label.clone(),
                points: rows
                    .iter()
                    .filter(|r| r[k + 1] > 0.0)
                    .map(|r| (r[0], r[k + 1]))
                    .collect(),
                err: None,
                style: Style::MarkersAndLine,
                colour: k,
            });
        }
        figures::draw_chart(
            &Chart {
                title: "Breakage functions: mass finer than d, fines included".into(),
                x_label: "d/D: equivalent diameter over the particle's".into(),
                y_label: "cumulative mass fraction finer".into(),
                log_x: true,
                log_y: true,
                y_range: None,
                series,
            },
            fig_dir,
            "breakage_functions",
        )?;
        made.push((
            "breakage_functions".to_string(),
            format!(
                "Breakage function of each size: the mean mass fraction finer than d/D, the fines included, on a √2 series \
                 (at d/D = 1/n it is t_n; the data of {BREAKAGE_FUNCTIONS_CSV})"
            ),
        ));
    }
    if let Some(imp) = &c.impact {
        made.extend(impact_figures(imp, fig_dir)?);
    }
    Ok(made)
}

fn impact_figures(
    imp: &ImpactBreakage,
    fig_dir: &Path,
) -> Result<Vec<(String, String)>, StudyError> {
    let mut sizes: Vec<f64> = imp.levels.iter().map(|l| l.size).collect();
    sizes.dedup();
    let (e_lo, e_hi) = imp
        .levels
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), l| {
            (a.min(l.energy), b.max(l.energy))
        });
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=80)
            .map(|j| {
                let e = e_lo * (e_hi / e_lo).powf(f64::from(j) / 80.0);
                (e, f(e))
            })
            .collect()
    };
    let mut p_series = Vec::new();
    let mut t_series = Vec::new();
    for (k, &x) in sizes.iter().enumerate() {
        let at: Vec<&ImpactLevel> = imp.levels.iter().filter(|l| l.size == x).collect();
        let label = format!("D/D0={x}");
        p_series.push(Series {
            label: label.clone(),
            points: at
                .iter()
                .map(|l| (l.energy, l.broken as f64 / l.tests.max(1) as f64))
                .collect(),
            err: None,
            style: Style::Markers,
            colour: k,
        });
        if let Some(m) = &imp.master_curve {
            p_series.push(Series {
                label: format!("{label}: master curve"),
                points: curve(&|e| m.cdf(x, e)),
                err: None,
                style: Style::Line,
                colour: k,
            });
        }
        t_series.push(Series {
            label: label.clone(),
            points: at.iter().map(|l| (l.energy, l.t10)).collect(),
            err: None,
            style: Style::Markers,
            colour: k,
        });
        if let Some(t) = imp.t10.iter().find(|t| t.size == x) {
            t_series.push(Series {
                label: format!("{label}: A(1 − exp(−bE))"),
                points: curve(&|e| t.a * (1.0 - (-t.b * e).exp())),
                err: None,
                style: Style::Line,
                colour: k,
            });
        }
    }
    figures::draw_chart(
        &Chart {
            title: "Impact: breakage probability against the specific impact energy".into(),
            x_label: "E: impact energy per unit mass (J/kg)".into(),
            y_label: "fraction broken (largest fragment < 90% of the mass)".into(),
            log_x: true,
            log_y: false,
            y_range: None,
            series: p_series,
        },
        fig_dir,
        "impact_breakage_probability",
    )?;
    figures::draw_chart(
        &Chart {
            title: "Impact: t10 against the specific impact energy".into(),
            x_label: "E: impact energy per unit mass (J/kg)".into(),
            y_label: "t10: mass fraction finer than D/10".into(),
            log_x: true,
            log_y: false,
            y_range: None,
            series: t_series,
        },
        fig_dir,
        "impact_t10",
    )?;
    Ok(vec![
        (
            "impact_breakage_probability".into(),
            "Fraction of the impacts that broke the particle, per size and specific impact energy (markers), with the master curve fitted to every outcome (lines)".into(),
        ),
        (
            "impact_t10".into(),
            "Mean t10 per size and specific impact energy (markers), with t10 = A·(1 − exp(−b·E)) fitted to each size's tests (lines)".into(),
        ),
    ])
}

/// Kolmogorov–Smirnov critical distance at the 5% level for `n` draws: the asymptotic
/// `1.36/√n` that the report's table quotes (a little above the exact value at small `n`).
fn ks_critical_5pct(n: usize) -> f64 {
    1.36 / (n as f64).sqrt()
}

/// What the breakage-probability table can mislead on: sizes where a law is rejected at the
/// 5% level, and Tavares medians above their own truncation.
fn fit_warnings(sizes: &[SizeFit]) -> String {
    let rejected = |ks: fn(&SizeFit) -> Option<f64>| -> Vec<&str> {
        sizes
            .iter()
            .filter(|z| {
                ks(z).is_some_and(|d| {
                    z.tests_with_energy > 0 && d > ks_critical_5pct(z.tests_with_energy)
                })
            })
            .map(|z| z.label.as_str())
            .collect()
    };
    let mut s = String::new();
    let master = rejected(|z| z.master_ks);
    if !master.is_empty() {
        let _ = writeln!(
            s,
            "*Warning:* the master curve is rejected at the 5% level (D > 1.36/√N) {}: \
             one f_Mat and W_m,min do not describe the breakage probability of those sizes; use their own \
             distributions (Tavares's, or the empirical one in `tests.csv`).\n",
            if master.len() == sizes.len() {
                format!("at every one of the {} sizes", sizes.len())
            } else {
                format!(
                    "at {} of {} sizes ({})",
                    master.len(),
                    sizes.len(),
                    master.join(", ")
                )
            }
        );
    }
    let tavares = rejected(|z| z.tavares_ks);
    if !tavares.is_empty() {
        let _ = writeln!(
            s,
            "*Warning:* Tavares's law is rejected at the 5% level at {} ({}).\n",
            if tavares.len() == 1 {
                "one size"
            } else {
                "these sizes"
            },
            tavares.join(", ")
        );
    }
    if sizes.iter().any(|z| {
        z.tavares
            .is_some_and(|t| t.e_max.is_some_and(|m| t.e50 > m))
    }) {
        let _ = writeln!(
            s,
            "E50 is the median of E* = E_max·E/(E_max − E), not of W_m (the median W_m is E50·E_max/(E_max + E50)), \
             so it exceeds E_max wherever the median energy is above E_max/2.\n"
        );
    }
    s
}

fn ci(i: &Interval) -> String {
    if i.resamples == 0 {
        "–".into()
    } else {
        format!("[{:.4}, {:.4}]", i.lo, i.hi)
    }
}

/// The `report.md` section.
pub fn markdown(c: &Comminution, has_matrix: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## For comminution models\n");
    if let Some(m) = &c.master_curve {
        let _ = writeln!(
            s,
            "**Breakage probability against energy.** Each test's energy to its peak force per unit mass, W_m (the plates' work ∫F·du over the \
             particle's mass per unit thickness), is the specific energy at which it broke. Vogel–Peukert master curve over the {} tests, \
             P_B = 1 − exp(−f_Mat·x·(W_m − W_m,min)) with x = D/D0 and one event (maximum likelihood, bias-corrected): \
             **f_Mat = {:.4e} kg/J** {} and **W_m,min = {:.4} J/kg** {} (95% bootstrap, tests resampled within each size). \
             Per size, Tavares's upper-truncated log-normal P = Φ((ln E* − ln E50)/σ), E* = E_max·E/(E_max − E) (maximum likelihood), \
             and the Kolmogorov–Smirnov distance D of each law to the size's energies (the 5% critical value is about 1.36/√N):\n",
            m.tests,
            m.f_mat,
            ci(&m.f_mat_ci95),
            m.w_min,
            ci(&m.w_min_ci95)
        );
        let _ = writeln!(
            s,
            "| size | N | median W_m (J/kg) | E50 (J/kg) | σ | E_max (J/kg) | D (Tavares) | D (master curve) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for z in &c.sizes {
            let f = |v: Option<f64>, p: usize| v.map_or("–".to_string(), |v| format!("{v:.p$}"));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                z.label,
                z.tests_with_energy,
                f(z.median_specific_energy, 3),
                f(z.tavares.map(|t| t.e50), 3),
                f(z.tavares.map(|t| t.sigma), 4),
                z.tavares.map_or("–".into(), |t| t
                    .e_max
                    .map_or("∞".into(), |m| format!("{m:.3}"))),
                f(z.tavares_ks, 3),
                f(z.master_ks, 3)
            );
        }
        s.push('\n');
        s.push_str(&fit_warnings(&c.sizes));
    }
    if c.sizes.iter().any(|z| !z.size_laws.is_empty()) {
        let _ = writeln!(
            s,
            "**Breakage functions.** Fragment sizes are equivalent diameters sqrt(4A/π) over D; masses are areas. The laws are fitted to each \
             size's pooled cumulative distribution by mass of the fragments (fines left out) by least squares in each law's linearizing \
             coordinates, with 95% bootstrap intervals over the tests: Rosin–Rammler P = 1 − exp(−(x/x63)^n), Gaudin–Schuhmann \
             P = (x/x_max)^m, log-normal P = Φ(ln(x/x50)/σ). max|ΔP| is the largest gap between the law and the data.\n"
        );
        let _ = writeln!(
            s,
            "| size | RR x63 | RR n | R², max\\|ΔP\\| | GS x_max | GS m | R², max\\|ΔP\\| | LN x50 | LN σ | R², max\\|ΔP\\| |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for z in &c.sizes {
            let _ = write!(s, "| {} |", z.label);
            for law in SizeLaw::ALL {
                match z.size_laws.iter().find(|f| f.law == law.name()) {
                    Some(f) => {
                        for (name, v) in &f.parameters_in_order() {
                            let _ = write!(s, " {v:.4} {} |", ci(&f.ci95[name]));
                        }
                        let _ = write!(s, " {:.3}, {:.3} |", f.r2, f.max_deviation);
                    }
                    None => s.push_str(" – | – | – |"),
                }
            }
            s.push('\n');
        }
        s.push('\n');
        let _ = writeln!(
            s,
            "**t_n and the fines.** Mean over the tests of t_n, the mass fraction finer than D/n (the fines included), and the fines and \
             Rosin–Rammler fit when fragments under a cut-off join the fines (how much the fine end depends on what counts as a fragment):\n"
        );
        let _ = write!(s, "| size |");
        for n in T_N {
            let _ = write!(s, " t{n} |");
        }
        let cut_offs: Vec<usize> = c.sizes.first().map_or(Vec::new(), |z| {
            z.cut_offs.iter().map(|k| k.min_nodes).collect()
        });
        for k in &cut_offs {
            let _ = write!(
                s,
                " fines, RR (x63, n) at ≥ {k} node{} |",
                if *k == 1 { "" } else { "s" }
            );
        }
        s.push('\n');
        let _ = writeln!(s, "|---|{}", "---|".repeat(T_N.len() + cut_offs.len()));
        for z in &c.sizes {
            let _ = write!(s, "| {} |", z.label);
            for n in T_N {
                let key = format!("t{n}");
                let _ = write!(s, " {:.4} ± {:.4} |", z.t_n[&key], z.t_n_sem[&key]);
            }
            for k in &z.cut_offs {
                let rr = k
                    .rosin_rammler
                    .map_or("–".into(), |p| format!("({:.3}, {:.3})", p[0], p[1]));
                let _ = write!(s, " {:.4}, {rr} |", k.fines_fraction);
            }
            s.push('\n');
        }
        s.push('\n');
    }
    if let Some(imp) = &c.impact {
        let _ = writeln!(
            s,
            "**Impacts.** Each test is given its energy (the impact's kinetic energy per unit mass) and breaks or not: broken when its \
             largest fragment (at the scene's T) holds less than {:.0}% of its mass.",
            100.0 * super::comminution::BROKEN_BELOW
        );
        if let Some(m) = &imp.master_curve {
            let _ = writeln!(
                s,
                "Master curve P_B = 1 − exp(−f_Mat·x·(E − E_min)), x = D/D0, by maximum likelihood of the {} outcomes (binomial): \
                 **f_Mat = {:.4e} kg/J** {}, **E_min = {:.4} J/kg** {} (95% bootstrap, each level's tests resampled).",
                m.tests,
                m.f_mat,
                ci(&m.f_mat_ci95),
                m.w_min,
                ci(&m.w_min_ci95)
            );
        }
        s.push('\n');
        let _ = writeln!(s, "| size | A | b (kg/J) | R² | tests |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for t in &imp.t10 {
            let _ = writeln!(
                s,
                "| D/D0={} | {:.4} | {:.4e} | {:.3} | {} |",
                t.size, t.a, t.b, t.r2, t.tests
            );
        }
        s.push('\n');
        let _ = writeln!(s, "| size | E (J/kg) | tests | broken | mean t10 |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for l in &imp.levels {
            let _ = writeln!(
                s,
                "| D/D0={} | {:.4} | {} | {} | {:.4} |",
                l.size, l.energy, l.tests, l.broken, l.t10
            );
        }
        s.push('\n');
    }
    if has_matrix {
        let _ = writeln!(
            s,
            "**Breakage matrix.** [`{BREAKAGE_MATRIX_CSV}`]({BREAKAGE_MATRIX_CSV}): one row per size class on a √2 series of sizes in units of \
             D0 (`class` k holds the sizes in (2^((k−1)/2), 2^(k/2)], given as `lower`, `upper`), one column per particle size of the study, \
             each entry the mean mass fraction of a particle of that size that reports to the class; the last row, `fines`, is the mass in \
             no fragment. Each column sums to 1; a population balance code takes b_ij from it (and the cumulative B_ij by summing a \
             column from the finest class up). [`{BREAKAGE_FUNCTIONS_CSV}`]({BREAKAGE_FUNCTIONS_CSV}) holds the same per size as the \
             normalized cumulative breakage function B(d/D), fines included.\n"
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::comminution::TruncatedLogNormal;
    use std::collections::BTreeMap;

    fn size(label: &str, n: usize, master_ks: f64, e50: f64, e_max: f64) -> SizeFit {
        SizeFit {
            label: label.into(),
            size: 1.0,
            tests_with_energy: n,
            median_specific_energy: Some(60.0),
            tavares: Some(TruncatedLogNormal {
                e50,
                sigma: 0.2,
                e_max: Some(e_max),
            }),
            tavares_ks: Some(0.05),
            master_ks: Some(master_ks),
            t_n: BTreeMap::new(),
            t_n_sem: BTreeMap::new(),
            size_laws: Vec::new(),
            cut_offs: Vec::new(),
        }
    }

    #[test]
    fn a_rejected_master_curve_and_a_median_above_the_truncation_are_said() {
        // 100 tests: the 5% critical distance is 0.136.
        let sizes = [
            size("D/D0=1", 100, 0.50, 140.0, 150.0),
            size("D/D0=4", 100, 0.10, 192.7, 101.7),
        ];
        let w = fit_warnings(&sizes);
        assert!(
            w.contains("rejected at the 5% level") && w.contains("at 1 of 2 sizes (D/D0=1)"),
            "{w}"
        );
        assert!(!w.contains("Tavares's law is rejected"), "{w}");
        assert!(w.contains("exceeds E_max"), "{w}");
        let all = [size("D/D0=1", 100, 0.50, 140.0, 150.0)];
        assert!(fit_warnings(&all).contains("at every one of the 1 sizes"));
        // Both laws within their critical distance and every E50 below its E_max: nothing to say.
        let fine = [size("D/D0=1", 100, 0.10, 140.0, 150.0)];
        assert_eq!(fit_warnings(&fine), "");
    }
}
