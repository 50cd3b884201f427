//! What comminution models take from a study of single-particle tests:
//!
//! - **Breakage probability against the mass-specific energy.** Each test's energy to its peak
//!   force per unit mass `W_m` (the `specific_energy_to_peak` column) is the energy at which that
//!   particle broke, so the fraction of a size's particles with `W_m ≤ W` is its cumulative
//!   breakage probability `P_B(W)`. Two laws are fitted: the Vogel–Peukert master curve
//!   `P_B = 1 − exp(−f_Mat·x·k·(W − W_min))` across sizes (`x` the size, `k = 1` event), and per
//!   size Tavares's upper-truncated log-normal of the specific fracture energy.
//! - **Breakage functions.** The cumulative size distribution by mass of the fragments (area in
//!   2D), in equivalent diameters `sqrt(4A/π)` over the particle's `D`, pooled over a size's
//!   tests and fitted by the Rosin–Rammler, Gaudin–Schuhmann and log-normal laws; the `t_n`
//!   family; and the breakage matrix on a `√2` size-class series (written by
//!   [`breakage_matrix_csv`]).
//!
//! Every function here is deterministic in its inputs (bootstrap resamples are seeded), so
//! merged shards give the same `fits.json` as the unsharded study.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use statrs::function::erf::{erf, erf_inv};

use super::stats::{self, Interval, linear_fit};

/// The `t_n` sizes reported: `t_n` is the mass fraction finer than `D/n`.
pub const T_N: [u32; 6] = crate::analysis::T_N;

/// The smallest-fragment cut-offs (nodes) at which the fines and the Rosin–Rammler fit are
/// given, to show how much the fine end depends on what counts as a fragment.
pub const CUT_OFFS: [usize; 4] = [1, 4, 16, 64];

/// One size of a study, as the comminution analyses see it.
#[derive(Debug, Clone)]
pub struct SizeInput {
    /// The point's label.
    pub label: String,
    /// The particle size `x` in units of `D0` (`D/D0`; 1 without a random defect population).
    pub size: f64,
    /// The tests' mass-specific energies to the peak (J/kg), the finite ones.
    pub energies: Vec<f64>,
    /// Each test's fragments (nodes each, at the scene's damage threshold and smallest fragment)
    /// and the particle's node count.
    pub tests: Vec<(Vec<usize>, usize)>,
}

/// The Vogel–Peukert master curve `P_B = 1 − exp(−f_Mat·x·(W − W_min))` (one event, `k = 1`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MasterCurve {
    /// `f_Mat` (kg/J per unit of the size `x`, here `D/D0`: divide by `D0` in metres for a size
    /// in metres).
    pub f_mat: f64,
    /// `W_min` (J/kg): below it no particle breaks.
    pub w_min: f64,
    /// 95% bootstrap interval of `f_Mat` (tests resampled within each size).
    pub f_mat_ci95: Interval,
    /// 95% bootstrap interval of `W_min`.
    pub w_min_ci95: Interval,
    /// Tests fitted.
    pub tests: usize,
}

impl MasterCurve {
    /// `P_B` of a particle of size `x` at the mass-specific energy `w`.
    pub fn cdf(&self, x: f64, w: f64) -> f64 {
        if w <= self.w_min {
            0.0
        } else {
            1.0 - (-self.f_mat * x * (w - self.w_min)).exp()
        }
    }
}

/// Maximum-likelihood fit of the master curve to `(x, energies)` per size. Under the law each
/// size's `W − W_min` is exponential with rate `f_Mat·x`; the likelihood grows with `W_min` up
/// to the smallest energy `W_(1)`, and the estimators with their usual bias corrections are
/// `f_Mat = (N − 1)/Σ x_i·(W_i − W_(1))` and `W_min = W_(1) − 1/(f_Mat·Σ x_i)` (the smallest of
/// the draws lies above `W_min` by an exponential of rate `f_Mat·Σ x_i`). `None` with fewer than
/// three energies or no spread.
pub fn master_fit(sizes: &[(f64, &[f64])]) -> Option<(f64, f64)> {
    let n: usize = sizes.iter().map(|(_, e)| e.len()).sum();
    let w1 = sizes
        .iter()
        .flat_map(|(_, e)| e.iter().copied())
        .fold(f64::INFINITY, f64::min);
    let excess: f64 = sizes
        .iter()
        .map(|(x, e)| x * e.iter().map(|w| w - w1).sum::<f64>())
        .sum();
    let sum_x: f64 = sizes.iter().map(|(x, e)| x * e.len() as f64).sum();
    if n < 3 || excess <= 0.0 || !excess.is_finite() {
        return None;
    }
    let f = (n - 1) as f64 / excess;
    Some((f, w1 - 1.0 / (f * sum_x)))
}

/// Tavares's upper-truncated log-normal of the specific fracture energy:
/// `P(E) = ½·[1 + erf((ln E* − ln E50)/(√2·σ))]` with `E* = E_max·E/(E_max − E)`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TruncatedLogNormal {
    /// Median `E50` of the untruncated law (J/kg).
    pub e50: f64,
    /// Standard deviation `σ` of `ln E*`.
    pub sigma: f64,
    /// The upper truncation `E_max` (J/kg); `None`: no truncation (a plain log-normal fits as
    /// well as any truncated one within the scanned range, up to 1000× the largest energy).
    pub e_max: Option<f64>,
}

impl TruncatedLogNormal {
    /// The cumulative probability at `e`.
    pub fn cdf(&self, e: f64) -> f64 {
        if e <= 0.0 {
            return 0.0;
        }
        let star = match self.e_max {
            Some(m) if e >= m => return 1.0,
            Some(m) => m * e / (m - e),
            None => e,
        };
        normal_cdf((star.ln() - self.e50.ln()) / self.sigma)
    }
}

fn normal_cdf(z: f64) -> f64 {
    0.5 * (1.0 + erf(z / std::f64::consts::SQRT_2))
}

fn probit(p: f64) -> f64 {
    std::f64::consts::SQRT_2 * erf_inv(2.0 * p - 1.0)
}

/// The log-likelihood of the energies under the truncated law with the given `E_max` (`None`:
/// untruncated), with `E50` and `σ` at their maximum for it (the mean and deviation of `ln E*`).
fn profile(e: &[f64], e_max: Option<f64>) -> Option<(f64, TruncatedLogNormal)> {
    let star: Vec<f64> = e
        .iter()
        .map(|&v| e_max.map_or(v, |m| m * v / (m - v)).ln())
        .collect();
    let mu = stats::mean(&star);
    let var = star.iter().map(|s| (s - mu).powi(2)).sum::<f64>() / star.len() as f64;
    if var <= 0.0 || !var.is_finite() {
        return None;
    }
    let sigma = var.sqrt();
    // Density of E: the normal density of ln E* times d ln E*/dE = E_max/(E·(E_max − E)).
    let ll: f64 = e
        .iter()
        .zip(&star)
        .map(|(&v, &s)| {
            let jac = e_max.map_or(1.0 / v, |m| m / (v * (m - v)));
            -0.5 * ((s - mu) / sigma).powi(2) - sigma.ln() + jac.ln()
        })
        .sum();
    Some((
        ll,
        TruncatedLogNormal {
            e50: mu.exp(),
            sigma,
            e_max,
        },
    ))
}

/// Maximum-likelihood fit of the truncated log-normal: `E50` and `σ` in closed form for each
/// `E_max`, and `E_max` by a scan of 200 values from just above the largest energy to 1000 times
/// it (log-spaced), against the untruncated law. `None` with fewer than three energies or no
/// spread.
pub fn tavares_fit(e: &[f64]) -> Option<TruncatedLogNormal> {
    if e.len() < 3 || e.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return None;
    }
    let top = e.iter().copied().fold(0.0, f64::max);
    let mut best = profile(e, None)?;
    for k in 0..200 {
        let m = top * (1.0 + 1e-3) * (1e3f64 / (1.0 + 1e-3)).powf(k as f64 / 199.0);
        if let Some(c) = profile(e, Some(m))
            && c.0 > best.0
        {
            best = c;
        }
    }
    Some(best.1)
}

/// Kolmogorov–Smirnov distance between the empirical distribution of `x` and `cdf`.
pub fn ks_distance(x: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len() as f64;
    s.iter()
        .enumerate()
        .map(|(i, &v)| {
            let f = cdf(v);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        })
        .fold(0.0, f64::max)
}

/// The pooled cumulative size distribution by mass of a set of tests' fragments: for each
/// distinct equivalent diameter `d/D = sqrt(nodes/N)`, the mass fraction of the fragments
/// (fines left out) no larger than it.
pub fn passing(tests: &[&(Vec<usize>, usize)]) -> Vec<(f64, f64)> {
    let mut frags: Vec<(f64, f64)> = tests
        .iter()
        .flat_map(|(sizes, n)| {
            sizes
                .iter()
                .map(move |&s| ((s as f64 / *n as f64).sqrt(), s as f64 / *n as f64))
        })
        .collect();
    frags.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = frags.iter().map(|f| f.1).sum();
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut acc = 0.0;
    for (d, m) in frags {
        acc += m;
        match out.last_mut() {
            Some(last) if last.0 == d => last.1 = acc / total,
            _ => out.push((d, acc / total)),
        }
    }
    out
}

/// A two-parameter law of the fragment size distribution, fitted to the pooled cumulative
/// distribution by least squares in the law's linearizing coordinates.
#[derive(Debug, Clone, Serialize)]
pub struct SizeLawFit {
    /// `rosin_rammler` (`P = 1 − exp(−(x/x63)^n)`), `gaudin_schuhmann` (`P = (x/x_max)^m`) or
    /// `log_normal` (`P = Φ(ln(x/x50)/σ)`); `x = d/D`.
    pub law: &'static str,
    /// The parameters by name (`x63`, `n`; `x_max`, `m`; `x50`, `sigma`).
    pub parameters: BTreeMap<&'static str, f64>,
    /// Their 95% bootstrap intervals (tests resampled).
    pub ci95: BTreeMap<&'static str, Interval>,
    /// `R²` in the linearizing coordinates.
    pub r2: f64,
    /// Largest `|P_fit − P|` over the distribution's points.
    pub max_deviation: f64,
    /// The parameters' names in the law's order.
    #[serde(skip)]
    pub order: [&'static str; 2],
}

impl SizeLawFit {
    /// The parameters in the law's order (`x63`, `n`; …).
    pub fn parameters_in_order(&self) -> [(&'static str, f64); 2] {
        self.order.map(|n| (n, self.parameters[n]))
    }
}

/// The size laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SizeLaw {
    /// Rosin–Rammler.
    RosinRammler,
    /// Gaudin–Schuhmann.
    GaudinSchuhmann,
    /// Log-normal.
    LogNormal,
}

impl SizeLaw {
    /// Every law.
    pub const ALL: [SizeLaw; 3] = [
        SizeLaw::RosinRammler,
        SizeLaw::GaudinSchuhmann,
        SizeLaw::LogNormal,
    ];
    /// The law's name in `fits.json`.
    pub fn name(self) -> &'static str {
        match self {
            SizeLaw::RosinRammler => "rosin_rammler",
            SizeLaw::GaudinSchuhmann => "gaudin_schuhmann",
            SizeLaw::LogNormal => "log_normal",
        }
    }
    fn names(self) -> [&'static str; 2] {
        match self {
            SizeLaw::RosinRammler => ["x63", "n"],
            SizeLaw::GaudinSchuhmann => ["x_max", "m"],
            SizeLaw::LogNormal => ["x50", "sigma"],
        }
    }
    /// `P(x)` with the parameters `p`.
    pub fn cdf(self, p: [f64; 2], x: f64) -> f64 {
        match self {
            SizeLaw::RosinRammler => 1.0 - (-(x / p[0]).powf(p[1])).exp(),
            SizeLaw::GaudinSchuhmann => (x / p[0]).powf(p[1]).min(1.0),
            SizeLaw::LogNormal => normal_cdf((x / p[0]).ln() / p[1]),
        }
    }
    /// The linearizing coordinates of a point `(x, P)`, if it has them (`0 < P < 1`, or
    /// `P > 0` for Gaudin–Schuhmann).
    fn linear(self, x: f64, p: f64) -> Option<(f64, f64)> {
        let ok = p > 0.0 && (p < 1.0 || self == SizeLaw::GaudinSchuhmann);
        ok.then(|| {
            let y = match self {
                SizeLaw::RosinRammler => (-(1.0 - p).ln()).ln(),
                SizeLaw::GaudinSchuhmann => p.ln(),
                SizeLaw::LogNormal => probit(p),
            };
            (x.ln(), y)
        })
    }
    /// Fits the law to a cumulative distribution: the parameters and `R²`.
    pub fn fit(self, dist: &[(f64, f64)]) -> Option<([f64; 2], f64)> {
        // Up to the first point at which everything passes: beyond it the law is flat.
        let whole = dist.iter().position(|&(_, p)| p >= 1.0);
        let dist = &dist[..whole.map_or(dist.len(), |k| k + 1)];
        let (x, y): (Vec<f64>, Vec<f64>) =
            dist.iter().filter_map(|&(x, p)| self.linear(x, p)).unzip();
        let f = linear_fit(&x, &y)?;
        // y = slope·ln x + intercept: each law's parameters from the line.
        let p = match self {
            SizeLaw::RosinRammler | SizeLaw::GaudinSchuhmann => {
                [(-f.intercept / f.slope).exp(), f.slope]
            }
            SizeLaw::LogNormal => [(-f.intercept / f.slope).exp(), 1.0 / f.slope],
        };
        (p[0].is_finite() && p[1].is_finite() && p[1] > 0.0).then_some((p, f.r2))
    }
}

/// Fits every law to a size's tests, with bootstrap intervals over the tests.
pub fn size_law_fits(tests: &[(Vec<usize>, usize)], bootstrap: u32, seed: u64) -> Vec<SizeLawFit> {
    let all: Vec<&(Vec<usize>, usize)> = tests.iter().collect();
    let dist = passing(&all);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut resampled: Vec<Vec<(f64, f64)>> = Vec::new();
    if !tests.is_empty() {
        for _ in 0..bootstrap {
            let pick: Vec<&(Vec<usize>, usize)> = (0..tests.len())
                .map(|_| &tests[rng.random_range(0..tests.len())])
                .collect();
            resampled.push(passing(&pick));
        }
    }
    SizeLaw::ALL
        .iter()
        .filter_map(|&law| {
            let (p, r2) = law.fit(&dist)?;
            let est: Vec<Option<[f64; 2]>> =
                resampled.iter().map(|d| law.fit(d).map(|f| f.0)).collect();
            let names = law.names();
            let ci95 = (0..2)
                .map(|k| (names[k], interval(est.iter().map(|e| e.map(|v| v[k])))))
                .collect();
            Some(SizeLawFit {
                law: law.name(),
                parameters: names.iter().copied().zip(p).collect(),
                ci95,
                r2,
                max_deviation: dist
                    .iter()
                    .map(|&(x, q)| (law.cdf(p, x) - q).abs())
                    .fold(0.0, f64::max),
                order: names,
            })
        })
        .collect()
}

fn interval(est: impl Iterator<Item = Option<f64>>) -> Interval {
    let mut good = Vec::new();
    let mut degenerate = 0;
    for e in est {
        match e {
            Some(v) if v.is_finite() => good.push(v),
            _ => degenerate += 1,
        }
    }
    Interval {
        lo: stats::quantile(&good, 0.025),
        hi: stats::quantile(&good, 0.975),
        resamples: good.len(),
        degenerate,
    }
}

/// `t_n` of one test from its fragments: the fines and the fragments finer than `D/n`
/// ([`crate::analysis::Fragments::finer_than`]).
pub fn t_n_of(sizes: &[usize], node_count: usize) -> [f64; 6] {
    let f = crate::analysis::Fragments {
        label: Vec::new(),
        sizes: sizes.to_vec(),
        node_count,
    };
    T_N.map(|n| f.finer_than(1.0 / f64::from(n)))
}

/// The fines and the Rosin–Rammler fit when the fragments under `min_nodes` nodes join them.
#[derive(Debug, Clone, Serialize)]
pub struct CutOff {
    /// The smallest fragment counted (nodes).
    pub min_nodes: usize,
    /// Mean fines over the tests.
    pub fines_fraction: f64,
    /// Rosin–Rammler `x63` and `n` of the fragments at this cut-off.
    pub rosin_rammler: Option<[f64; 2]>,
}

/// The comminution figures of one size.
#[derive(Debug, Clone, Serialize)]
pub struct SizeFit {
    /// The point's label.
    pub label: String,
    /// Size `x` (units of `D0`).
    pub size: f64,
    /// Tests with a measured energy.
    pub tests_with_energy: usize,
    /// Median mass-specific energy at failure (J/kg).
    pub median_specific_energy: Option<f64>,
    /// Tavares's truncated log-normal of the specific energy at failure.
    pub tavares: Option<TruncatedLogNormal>,
    /// Its Kolmogorov–Smirnov distance to the energies.
    pub tavares_ks: Option<f64>,
    /// The master curve's Kolmogorov–Smirnov distance to this size's energies.
    pub master_ks: Option<f64>,
    /// Mean `t_n` over the tests (`t2` … `t75`).
    pub t_n: BTreeMap<String, f64>,
    /// Standard error of each mean `t_n`.
    pub t_n_sem: BTreeMap<String, f64>,
    /// The fragment size laws, at the scene's smallest fragment.
    pub size_laws: Vec<SizeLawFit>,
    /// The fines and the Rosin–Rammler fit at other cut-offs.
    pub cut_offs: Vec<CutOff>,
}

/// Everything comminution models take from a study.
#[derive(Debug, Clone, Serialize)]
pub struct Comminution {
    /// The master curve across sizes (`None` without energies).
    pub master_curve: Option<MasterCurve>,
    /// Per size.
    pub sizes: Vec<SizeFit>,
    /// The impact analyses, for a study of impacts (there each test is given its energy and
    /// breaks or not, so the energy-at-failure fits above are left out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact: Option<ImpactBreakage>,
}

/// The comminution analyses of a study's sizes.
pub fn analyse(sizes: &[SizeInput], bootstrap: u32, seed: u64) -> Comminution {
    let with_energy: Vec<(f64, &[f64])> = sizes
        .iter()
        .filter(|s| !s.energies.is_empty())
        .map(|s| (s.size, &s.energies[..]))
        .collect();
    let master_curve = master_fit(&with_energy).map(|(f_mat, w_min)| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut est = Vec::new();
        for _ in 0..bootstrap {
            let resampled: Vec<(f64, Vec<f64>)> = with_energy
                .iter()
                .map(|(x, e)| {
                    (
                        *x,
                        (0..e.len())
                            .map(|_| e[rng.random_range(0..e.len())])
                            .collect(),
                    )
                })
                .collect();
            let view: Vec<(f64, &[f64])> = resampled.iter().map(|(x, e)| (*x, &e[..])).collect();
            est.push(master_fit(&view));
        }
        MasterCurve {
            f_mat,
            w_min,
            f_mat_ci95: interval(est.iter().map(|e| e.map(|v| v.0))),
            w_min_ci95: interval(est.iter().map(|e| e.map(|v| v.1))),
            tests: with_energy.iter().map(|(_, e)| e.len()).sum(),
        }
    });
    let sizes = sizes
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let tavares = tavares_fit(&s.energies);
            let t: Vec<[f64; 6]> = s.tests.iter().map(|(f, n)| t_n_of(f, *n)).collect();
            let column = |i: usize| t.iter().map(|v| v[i]).collect::<Vec<f64>>();
            let cut_offs = CUT_OFFS
                .iter()
                .map(|&c| {
                    let kept: Vec<(Vec<usize>, usize)> = s
                        .tests
                        .iter()
                        .map(|(f, n)| (f.iter().copied().filter(|&v| v >= c).collect(), *n))
                        .collect();
                    let refs: Vec<&(Vec<usize>, usize)> = kept.iter().collect();
                    CutOff {
                        min_nodes: c,
                        fines_fraction: stats::mean(
                            &kept
                                .iter()
                                .map(|(f, n)| 1.0 - f.iter().sum::<usize>() as f64 / *n as f64)
                                .collect::<Vec<_>>(),
                        ),
                        rosin_rammler: SizeLaw::RosinRammler.fit(&passing(&refs)).map(|f| f.0),
                    }
                })
                .collect();
            SizeFit {
                label: s.label.clone(),
                size: s.size,
                tests_with_energy: s.energies.len(),
                median_specific_energy: (!s.energies.is_empty())
                    .then(|| stats::quantile(&s.energies, 0.5)),
                tavares,
                tavares_ks: tavares.map(|l| ks_distance(&s.energies, |e| l.cdf(e))),
                master_ks: master_curve
                    .filter(|_| !s.energies.is_empty())
                    .map(|m| ks_distance(&s.energies, |w| m.cdf(s.size, w))),
                t_n: T_N
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (format!("t{n}"), stats::mean(&column(i))))
                    .collect(),
                t_n_sem: T_N
                    .iter()
                    .enumerate()
                    .map(|(i, n)| (format!("t{n}"), stats::sem(&column(i))))
                    .collect(),
                size_laws: size_law_fits(&s.tests, bootstrap, seed ^ (k as u64 + 1)),
                cut_offs,
            }
        })
        .collect();
    Comminution {
        master_curve,
        sizes,
        impact: None,
    }
}

/// The breakage matrix as CSV: classes on a `√2` series of sizes in units of `D0` (upper
/// bounds `2^(k/2)`), one column per size of the study holding the mass fraction of a particle
/// of that size (pooled over its tests) that reports to each class; the last row, `fines`, the
/// mass in no fragment. Each column sums to 1. The class of the parent itself is the one holding
/// its size `x`.
pub fn breakage_matrix_csv(sizes: &[SizeInput]) -> String {
    let smallest = sizes
        .iter()
        .flat_map(|s| {
            s.tests
                .iter()
                .map(move |(_, n)| s.size * (1.0 / *n as f64).sqrt())
        })
        .fold(f64::INFINITY, f64::min);
    let largest = sizes.iter().map(|s| s.size).fold(0.0, f64::max);
    if !smallest.is_finite() || largest <= 0.0 {
        return String::new();
    }
    let k_top = (2.0 * largest.log2()).ceil() as i32;
    let k_bottom = (2.0 * smallest.log2()).floor() as i32;
    let upper = |k: i32| 2f64.powf(f64::from(k) / 2.0);
    let class_of = |d: f64| (2.0 * d.log2()).ceil() as i32;
    let mut out = String::from("class,lower,upper");
    for s in sizes {
        let _ = write!(out, ",{}", s.label.replace(',', ";"));
    }
    out.push('\n');
    let columns: Vec<(BTreeMap<i32, f64>, f64)> = sizes
        .iter()
        .map(|s| {
            let mut mass: BTreeMap<i32, f64> = BTreeMap::new();
            let mut fines = 0.0;
            for (frags, n) in &s.tests {
                let n = *n as f64;
                for &f in frags {
                    let d = s.size * (f as f64 / n).sqrt();
                    *mass.entry(class_of(d)).or_default() += f as f64 / n;
                }
                fines += 1.0 - frags.iter().sum::<usize>() as f64 / n;
            }
            let tests = s.tests.len().max(1) as f64;
            mass.values_mut().for_each(|m| *m /= tests);
            (mass, fines / tests)
        })
        .collect();
    for k in (k_bottom..=k_top).rev() {
        let _ = write!(out, "{k},{},{}", upper(k - 1), upper(k));
        for (mass, _) in &columns {
            let _ = write!(out, ",{}", mass.get(&k).copied().unwrap_or(0.0));
        }
        out.push('\n');
    }
    out.push_str("fines,0,");
    let _ = write!(out, "{}", upper(k_bottom - 1));
    for (_, fines) in &columns {
        let _ = write!(out, ",{fines}");
    }
    out.push('\n');
    out
}

/// The breakage functions as CSV: for each size of the study, the cumulative mass fraction finer
/// than `d/D` (the fines included, so that at `d/D = 1/n` it is the size's mean `t_n`) on a
/// `√2` series from 1 down to the size of one node.
pub fn breakage_functions_csv(sizes: &[SizeInput]) -> String {
    let node = sizes
        .iter()
        .flat_map(|s| s.tests.iter().map(|(_, n)| (1.0 / *n as f64).sqrt()))
        .fold(1.0, f64::min);
    let k_bottom = (2.0 * node.log2()).floor() as i32;
    let mut out = String::from("d_over_D");
    for s in sizes {
        let _ = write!(out, ",{}", s.label.replace(',', ";"));
    }
    out.push('\n');
    for k in (k_bottom..=0).rev() {
        let d = 2f64.powf(f64::from(k) / 2.0);
        let _ = write!(out, "{d}");
        for s in sizes {
            let finer: Vec<f64> = s
                .tests
                .iter()
                .map(|(frags, n)| {
                    let n = *n as f64;
                    1.0 - frags
                        .iter()
                        .filter(|&&f| (f as f64 / n).sqrt() >= d)
                        .map(|&f| f as f64 / n)
                        .sum::<f64>()
                })
                .collect();
            let _ = write!(out, ",{}", stats::mean(&finer));
        }
        out.push('\n');
    }
    out
}

/// A particle counts as broken by an impact when its largest fragment holds less than this
/// share of its mass (the usual definition in impact-breakage experiments): two fragments or
/// more would count the chipping of a few nodes at the contact as breakage.
pub const BROKEN_BELOW: f64 = 0.9;

/// One energy level of an impact study at one size: the tests there, how many broke (largest
/// fragment under [`BROKEN_BELOW`] of the mass), and their `t10`.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactLevel {
    /// Size `x` (units of `D0`).
    pub size: f64,
    /// Mass-specific impact energy (J/kg).
    pub energy: f64,
    /// Successful tests.
    pub tests: usize,
    /// Of which broken.
    pub broken: usize,
    /// Mean `t10` of the tests.
    pub t10: f64,
}

/// `t10 = A·(1 − exp(−b·E))` fitted to one size's impact tests.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct T10Fit {
    /// Size `x`.
    pub size: f64,
    /// `A`: the `t10` of the most intense impacts.
    pub a: f64,
    /// `b` (kg/J).
    pub b: f64,
    /// `R²` of the fit to the tests' `t10`.
    pub r2: f64,
    /// Tests fitted.
    pub tests: usize,
}

/// What an impact study gives comminution models.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactBreakage {
    /// Per size and energy.
    pub levels: Vec<ImpactLevel>,
    /// The master curve across sizes and energies, by maximum likelihood of the broken/unbroken
    /// outcomes (binomial); intervals from resampling each level's tests.
    pub master_curve: Option<MasterCurve>,
    /// Per size.
    pub t10: Vec<T10Fit>,
}

/// The golden-section minimum of `f` on `[lo, hi]`.
fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    // 60 steps narrow the bracket by 0.618^60 ≈ 3e-13.
    for _ in 0..60 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(a) < f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    0.5 * (lo + hi)
}

/// Minus the binomial log-likelihood of the levels under the master curve.
fn impact_nll(levels: &[(f64, f64, usize, usize)], f: f64, w_min: f64) -> f64 {
    levels
        .iter()
        .map(|&(x, e, n, k)| {
            let p = (1.0 - (-f * x * (e - w_min).max(0.0)).exp()).clamp(1e-12, 1.0 - 1e-12);
            -(k as f64 * p.ln() + (n - k) as f64 * (1.0 - p).ln())
        })
        .sum()
}

/// Maximum likelihood of the master curve from `(x, E, tests, broken)` levels: `ln f` by golden
/// section for each `W_min` of a 50-value grid from 0 to the lowest energy at which a test
/// broke, then `W_min` refined by golden section around the best. `None` without a broken and an
/// unbroken test.
pub fn impact_master_fit(levels: &[(f64, f64, usize, usize)]) -> Option<(f64, f64)> {
    let broke: usize = levels.iter().map(|l| l.3).sum();
    let total: usize = levels.iter().map(|l| l.2).sum();
    if broke == 0 || broke == total {
        return None;
    }
    let e_low = levels
        .iter()
        .filter(|l| l.3 > 0)
        .map(|l| l.1)
        .fold(f64::INFINITY, f64::min);
    // `f·x·E` from 1e-6 at the largest `x·E` to 1e4 at the smallest: P_B from nearly 0 to 1
    // anywhere in the data.
    let top = levels.iter().map(|l| l.0 * l.1).fold(0.0, f64::max);
    let bottom = levels
        .iter()
        .map(|l| l.0 * l.1)
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let best_f = |w: f64| {
        let lf = golden(
            |lf| impact_nll(levels, lf.exp(), w),
            (1e-6 / top).ln(),
            (1e4 / bottom).ln(),
        );
        (lf.exp(), impact_nll(levels, lf.exp(), w))
    };
    let grid: Vec<f64> = (0..50).map(|k| e_low * k as f64 / 50.0).collect();
    let (mut w, mut nll) = (0.0, f64::INFINITY);
    for &g in &grid {
        let (_, v) = best_f(g);
        if v < nll {
            (w, nll) = (g, v);
        }
    }
    let step = e_low / 50.0;
    let w = golden(|g| best_f(g).1, (w - step).max(0.0), (w + step).min(e_low));
    Some((best_f(w).0, w))
}

/// Least squares of `t10 = A·(1 − exp(−b·E))`: `A` in closed form for each `b`, `ln b` by golden
/// section.
pub fn t10_fit(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let e_max = points.iter().map(|p| p.0).fold(0.0, f64::max);
    if points.len() < 3 || e_max <= 0.0 {
        return None;
    }
    let a_of = |b: f64| {
        let (num, den) = points.iter().fold((0.0, 0.0), |(n, d), &(e, t)| {
            let g = 1.0 - (-b * e).exp();
            (n + t * g, d + g * g)
        });
        num / den
    };
    let sse = |b: f64| {
        let a = a_of(b);
        points
            .iter()
            .map(|&(e, t)| (t - a * (1.0 - (-b * e).exp())).powi(2))
            .sum::<f64>()
    };
    let lb = golden(|lb| sse(lb.exp()), (1e-4 / e_max).ln(), (1e3 / e_max).ln());
    let b = lb.exp();
    let mean_t = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let sst: f64 = points.iter().map(|p| (p.1 - mean_t).powi(2)).sum();
    let r2 = if sst > 0.0 { 1.0 - sse(b) / sst } else { 1.0 };
    Some((a_of(b), b, r2))
}

/// The impact analyses from each test's `(size, specific impact energy, broken, t10)`.
pub fn impact_breakage(
    tests: &[(f64, f64, bool, f64)],
    bootstrap: u32,
    seed: u64,
) -> ImpactBreakage {
    let mut grouped: BTreeMap<(u64, u64), Vec<(bool, f64)>> = BTreeMap::new();
    for &(x, e, b, t) in tests {
        grouped
            .entry((x.to_bits(), e.to_bits()))
            .or_default()
            .push((b, t));
    }
    let mut levels: Vec<ImpactLevel> = grouped
        .iter()
        .map(|(&(x, e), v)| ImpactLevel {
            size: f64::from_bits(x),
            energy: f64::from_bits(e),
            tests: v.len(),
            broken: v.iter().filter(|t| t.0).count(),
            t10: stats::mean(&v.iter().map(|t| t.1).collect::<Vec<_>>()),
        })
        .collect();
    levels.sort_by(|a, b| {
        a.size
            .total_cmp(&b.size)
            .then(a.energy.total_cmp(&b.energy))
    });
    let raw: Vec<(f64, f64, usize, usize)> = levels
        .iter()
        .map(|l| (l.size, l.energy, l.tests, l.broken))
        .collect();
    let master_curve = impact_master_fit(&raw).map(|(f_mat, w_min)| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let est: Vec<Option<(f64, f64)>> = (0..bootstrap)
            .map(|_| {
                let resampled: Vec<(f64, f64, usize, usize)> = raw
                    .iter()
                    .map(|&(x, e, n, k)| {
                        let broke = (0..n).filter(|_| rng.random_range(0..n) < k).count();
                        (x, e, n, broke)
                    })
                    .collect();
                impact_master_fit(&resampled)
            })
            .collect();
        MasterCurve {
            f_mat,
            w_min,
            f_mat_ci95: interval(est.iter().map(|e| e.map(|v| v.0))),
            w_min_ci95: interval(est.iter().map(|e| e.map(|v| v.1))),
            tests: tests.len(),
        }
    });
    let mut sizes: Vec<f64> = levels.iter().map(|l| l.size).collect();
    sizes.dedup();
    let t10 = sizes
        .iter()
        .filter_map(|&x| {
            let pts: Vec<(f64, f64)> = tests
                .iter()
                .filter(|t| t.0 == x && t.3.is_finite())
                .map(|t| (t.1, t.3))
                .collect();
            t10_fit(&pts).map(|(a, b, r2)| T10Fit {
                size: x,
                a,
                b,
                r2,
                tests: pts.len(),
            })
        })
        .collect();
    ImpactBreakage {
        levels,
        master_curve,
        t10,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Exp, LogNormal};

    #[test]
    fn the_master_curve_is_recovered_from_its_own_draws() {
        // Three sizes, 200 particles each, W − W_min exponential of rate f·x.
        let (f, w_min) = (0.02, 40.0);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let sizes: Vec<SizeInput> = [1.0, 2.0, 5.0]
            .iter()
            .map(|&x| SizeInput {
                label: format!("x={x}"),
                size: x,
                energies: Exp::new(f * x)
                    .unwrap()
                    .sample_iter(&mut rng)
                    .take(200)
                    .map(|e: f64| w_min + e)
                    .collect(),
                tests: Vec::new(),
            })
            .collect();
        let c = analyse(&sizes, 400, 3);
        let m = c.master_curve.unwrap();
        assert!(m.f_mat_ci95.lo < f && f < m.f_mat_ci95.hi, "{m:?}");
        assert!(m.w_min_ci95.lo < w_min && w_min < m.w_min_ci95.hi, "{m:?}");
        // f to within 10% (its relative s.e. is 1/sqrt(600) = 4%); W_min to within 1 J/kg (the
        // smallest draw lies above it by about 1/(f·Σx) = 0.3 J/kg).
        assert!((m.f_mat / f - 1.0).abs() < 0.1 && (m.w_min - w_min).abs() < 1.0);
        // The fitted law describes every size: KS distances under the 5% critical value
        // 1.36/sqrt(200) = 0.096.
        for s in &c.sizes {
            assert!(
                s.master_ks.unwrap() < 0.096,
                "{}: {:?}",
                s.label,
                s.master_ks
            );
        }
    }

    #[test]
    fn tavares_recovers_a_truncated_log_normal_and_a_plain_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (e50, sigma) = (100.0f64, 0.5);
        let ln = LogNormal::new(e50.ln(), sigma).unwrap();
        // Plain: E = E*.
        let plain: Vec<f64> = ln.sample_iter(&mut rng).take(400).collect();
        let fit = tavares_fit(&plain).unwrap();
        assert!((fit.e50 / e50 - 1.0).abs() < 0.08, "{fit:?}");
        assert!((fit.sigma / sigma - 1.0).abs() < 0.12, "{fit:?}");
        assert!(fit.e_max.is_none_or(|m| m > 5.0 * e50), "{fit:?}");
        // Truncated at E_max = 300: E = E*·E_max/(E* + E_max).
        let e_max = 300.0;
        let trunc: Vec<f64> = ln
            .sample_iter(&mut rng)
            .take(400)
            .map(|s: f64| s * e_max / (s + e_max))
            .collect();
        let fit = tavares_fit(&trunc).unwrap();
        let m = fit.e_max.expect("a truncation");
        assert!((m / e_max - 1.0).abs() < 0.35, "{fit:?}");
        assert!((fit.e50 / e50 - 1.0).abs() < 0.15, "{fit:?}");
        assert!(ks_distance(&trunc, |e| fit.cdf(e)) < 1.36 / 20.0);
    }

    #[test]
    fn each_size_law_recovers_its_own_parameters() {
        // The law's own cumulative at 60 log-spaced sizes (up to x_max for Gaudin–Schuhmann,
        // beyond which it is flat): the linearized fit is exact.
        for (law, p) in [
            (SizeLaw::RosinRammler, [0.2, 1.5]),
            (SizeLaw::GaudinSchuhmann, [0.6, 0.8]),
            (SizeLaw::LogNormal, [0.1, 0.9]),
        ] {
            let top: f64 = if law == SizeLaw::GaudinSchuhmann {
                p[0]
            } else {
                1.0
            };
            let dist: Vec<(f64, f64)> = (0..60)
                .map(|k| {
                    let x = 1e-3 * (top / 1e-3).powf(k as f64 / 59.0);
                    (x, law.cdf(p, x))
                })
                .collect();
            let (got, r2) = law.fit(&dist).unwrap();
            for k in 0..2 {
                assert!(
                    (got[k] / p[k] - 1.0).abs() < 1e-9,
                    "{law:?}: {got:?} vs {p:?}"
                );
            }
            assert!(r2 > 1.0 - 1e-12);
        }
    }

    #[test]
    fn the_pooled_distribution_is_by_mass_and_intervals_cover_the_fit() {
        // Two tests of 100 nodes: fragments (nodes) 64, 16, 16, 4 and 81, 9, 9, 1 (d/D = 0.8,
        // 0.4, 0.4, 0.2 and 0.9, 0.3, 0.3, 0.1). Fragment mass in all: 100 + 100.
        let tests = vec![(vec![64, 16, 16, 4], 100), (vec![81, 9, 9, 1], 100)];
        let refs: Vec<&(Vec<usize>, usize)> = tests.iter().collect();
        let p = passing(&refs);
        let expect = [
            (0.1, 1.0),
            (0.2, 5.0),
            (0.3, 23.0),
            (0.4, 55.0),
            (0.8, 119.0),
            (0.9, 200.0),
        ];
        assert_eq!(p.len(), expect.len(), "{p:?}");
        for ((d, q), (ed, em)) in p.iter().zip(expect) {
            assert!(
                (d - ed).abs() < 1e-12 && (q - em / 200.0).abs() < 1e-12,
                "{p:?}"
            );
        }
        let fits = size_law_fits(&tests, 100, 5);
        assert_eq!(fits.len(), 3);
        for f in &fits {
            for (name, v) in &f.parameters {
                let ci = f.ci95[name];
                assert!(
                    ci.lo <= *v && *v <= ci.hi,
                    "{}: {name} {v} outside {ci:?}",
                    f.law
                );
            }
        }
    }

    #[test]
    fn t_n_and_the_breakage_matrix_keep_the_mass() {
        // One test: 1000 nodes, fragments of 600, 250, 100 and 4 nodes, 46 nodes of fines.
        let sizes = vec![SizeInput {
            label: "D/D0=2".into(),
            size: 2.0,
            energies: Vec::new(),
            tests: vec![(vec![600, 250, 100, 4], 1000)],
        }];
        let t = t_n_of(&sizes[0].tests[0].0, 1000);
        // d/D: 0.775, 0.5, 0.316, 0.063. t2 (d < 0.5): 0.1 + 0.004 + 0.046; t4 (< 0.25): 0.05.
        assert!(
            (t[0] - 0.15).abs() < 1e-12 && (t[1] - 0.05).abs() < 1e-12,
            "{t:?}"
        );
        let csv = breakage_matrix_csv(&sizes);
        let mut total = 0.0;
        for line in csv.lines().skip(1) {
            let v: Vec<&str> = line.split(',').collect();
            total += v[3].parse::<f64>().unwrap();
        }
        assert!((total - 1.0).abs() < 1e-12, "{csv}");
        // The 600-node fragment (d = 2·0.775 = 1.55 D0) is in the class (1.41, 2].
        let row = csv.lines().find(|l| l.starts_with("2,")).unwrap();
        assert!(row.ends_with(",0.6"), "{row}");
        let f = breakage_functions_csv(&sizes);
        let at_half = f.lines().find(|l| l.starts_with("0.5,")).unwrap();
        // Finer than 0.5·D: everything but the 600- and 250-node fragments (d ≥ 0.5).
        let v: f64 = at_half.split(',').nth(1).unwrap().parse().unwrap();
        assert!((v - 0.15).abs() < 1e-12, "{at_half}");
    }

    #[test]
    fn impact_fits_recover_the_master_curve_and_the_t10_law() {
        // Sizes 1, 2, 4; eleven energies from 20 to 400 J/kg, closer near W_min; 150 tests a
        // level, broken with the master curve's probability; t10 = 0.3·(1 − exp(−0.01·E)) plus
        // noise.
        let (f, w_min, a, b): (f64, f64, f64, f64) = (0.004, 30.0, 0.3, 0.01);
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut tests = Vec::new();
        for x in [1.0, 2.0, 4.0] {
            for e in [
                20.0, 30.0, 35.0, 40.0, 50.0, 60.0, 80.0, 100.0, 150.0, 250.0, 400.0,
            ] {
                let p: f64 = if e > w_min {
                    1.0 - (-f * x * (e - w_min)).exp()
                } else {
                    0.0
                };
                for _ in 0..150 {
                    let broken = rng.random::<f64>() < p;
                    let t10 = a * (1.0 - (-b * e).exp()) + 0.01 * (rng.random::<f64>() - 0.5);
                    tests.push((x, e, broken, t10));
                }
            }
        }
        let r = impact_breakage(&tests, 200, 4);
        let m = r.master_curve.unwrap();
        // W_min sits between the levels at 30 (none broken) and 35 J/kg; f to within 10%.
        assert!(m.f_mat_ci95.lo < f && f < m.f_mat_ci95.hi, "{m:?}");
        assert!((m.f_mat / f - 1.0).abs() < 0.1, "{m:?}");
        assert!((m.w_min - w_min).abs() < 5.0, "{m:?}");
        assert_eq!(r.t10.len(), 3);
        for t in &r.t10 {
            // 1650 tests with ±0.005 noise: A and b within 3%.
            assert!(
                (t.a / a - 1.0).abs() < 0.03 && (t.b / b - 1.0).abs() < 0.03,
                "{t:?}"
            );
            assert!(t.r2 > 0.99);
        }
    }
}
