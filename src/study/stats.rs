//! Statistics of the study: means, least squares with Student-t intervals, the Weibull law fitted
//! by the reference study's regression and by maximum likelihood, and percentile bootstrap.
//! Pure functions on slices; every random resample comes from a seeded ChaCha8 stream.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Arithmetic mean (NaN for an empty slice).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation (`n − 1`; 0 for fewer than two values).
pub fn std_dev(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Standard error of the mean.
pub fn sem(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        std_dev(x) / (x.len() as f64).sqrt()
    }
}

/// The `q`-quantile (`0 ≤ q ≤ 1`) of `x` by linear interpolation between order statistics
/// (NaN for an empty slice).
pub fn quantile(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let at = q * (s.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    s[lo] + (s[hi] - s[lo]) * (at - lo as f64)
}

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, 9 terms; relative error below 1e-13).
pub fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (k, g) in G.iter().enumerate().skip(1) {
        a += g / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularized incomplete beta function `I_x(a, b)` (continued fraction, Numerical Recipes
/// §6.4).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// CDF of Student's t distribution with `nu` degrees of freedom.
pub fn t_cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(nu / 2.0, 0.5, nu / (nu + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The `p`-quantile of Student's t with `nu` degrees of freedom (bisection on [`t_cdf`]).
pub fn t_quantile(p: f64, nu: f64) -> f64 {
    let (mut lo, mut hi) = (-1e4, 1e4);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// An ordinary least-squares line `y = intercept + slope·x`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearFit {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// Standard error of the slope (NaN with fewer than three points).
    pub slope_se: f64,
    /// 95% interval of the slope from Student's t with `n − 2` degrees of freedom.
    pub slope_ci95: [f64; 2],
    /// Coefficient of determination.
    pub r2: f64,
    /// Points fitted.
    pub n: usize,
}

/// Least squares of `y` on `x` ([`crate::fit::line_fit`]) with the slope's Student-t interval;
/// `None` with fewer than two points or no spread in `x`.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<LinearFit> {
    if y.len() != x.len() {
        return None;
    }
    let line = crate::fit::line_fit(x.iter().copied().zip(y.iter().copied()))?;
    let (slope, n) = (line.slope, line.n);
    let (slope_se, half) = if n > 2 {
        let se = (line.sse / (n - 2) as f64 / line.sxx).sqrt();
        (se, t_quantile(0.975, (n - 2) as f64) * se)
    } else {
        (f64::NAN, f64::NAN)
    };
    Some(LinearFit {
        slope,
        intercept: line.intercept,
        slope_se,
        slope_ci95: [slope - half, slope + half],
        r2: if line.syy > 0.0 {
            1.0 - line.sse / line.syy
        } else {
            1.0
        },
        n,
    })
}

/// The Weibull law `P_S(σ) = exp(−(σ/σ_w)^m)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weibull {
    /// Modulus `m`.
    pub m: f64,
    /// Scale `σ_w` (in the units of the data).
    pub sigma_w: f64,
}

/// The points of the reference study's Weibull plot: the strengths sorted ascending, the `i`-th
/// smallest (`i = 1..N`) given `P_S(i) = 1 − i/N`, as `(ln σ_i, ln(ln(1/P_S(i))))`. The largest
/// strength has `P_S = 0`, where `ln(ln(1/P_S))` is infinite: it is left out, so `N − 1` points
/// remain. Equal strengths keep distinct ranks.
pub fn weibull_points(strengths: &[f64]) -> Vec<(f64, f64)> {
    let mut s = strengths.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len() as f64;
    s.iter()
        .enumerate()
        .take(s.len().saturating_sub(1))
        .map(|(k, &v)| {
            let ps = 1.0 - (k + 1) as f64 / n;
            (v.ln(), (1.0 / ps).ln().ln())
        })
        .collect()
}

/// The reference study's estimator: least squares of `ln(ln(1/P_S))` on `ln σ` over
/// [`weibull_points`]; the slope is `m` and the intercept `−m·ln σ_w`. `None` if fewer than two
/// points remain or the strengths do not spread.
pub fn weibull_regression(strengths: &[f64]) -> Option<(Weibull, LinearFit)> {
    let p = weibull_points(strengths);
    let (x, y): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
    let fit = linear_fit(&x, &y)?;
    if fit.slope.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some((
        Weibull {
            m: fit.slope,
            sigma_w: (-fit.intercept / fit.slope).exp(),
        },
        fit,
    ))
}

/// The maximum-likelihood Weibull fit: `m` solves
/// `Σ xᵢ^m ln xᵢ / Σ xᵢ^m − 1/m − mean(ln xᵢ) = 0` (increasing in `m`; bisection on `ln m` over
/// `[1e-3, 1e5]`), and `σ_w = (mean xᵢ^m)^{1/m}`. `None` for fewer than two strengths, a
/// non-positive one, or no spread (the likelihood grows without bound in `m`).
pub fn weibull_mle(strengths: &[f64]) -> Option<Weibull> {
    if strengths.len() < 2 || strengths.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return None;
    }
    let top = strengths.iter().copied().fold(f64::MIN, f64::max);
    // Scaled by the largest value, so u^m ≤ 1 never overflows.
    let ln_u: Vec<f64> = strengths.iter().map(|v| (v / top).ln()).collect();
    let mean_ln = mean(&ln_u);
    let g = |m: f64| {
        let (mut s, mut sl) = (0.0, 0.0);
        for &l in &ln_u {
            let w = (m * l).exp();
            s += w;
            sl += w * l;
        }
        sl / s - 1.0 / m - mean_ln
    };
    let (mut lo, mut hi) = (1e-3f64.ln(), 1e5f64.ln());
    if g(hi.exp()) <= 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid.exp()) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let m = (0.5 * (lo + hi)).exp();
    let mean_um = mean(&ln_u.iter().map(|l| (m * l).exp()).collect::<Vec<_>>());
    Some(Weibull {
        m,
        sigma_w: top * mean_um.powf(1.0 / m),
    })
}

/// A percentile bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// 2.5% quantile of the resampled estimates.
    pub lo: f64,
    /// 97.5% quantile.
    pub hi: f64,
    /// Resamples with an estimate.
    pub resamples: usize,
    /// Resamples without one (e.g. all values equal).
    pub degenerate: usize,
}

/// Percentile bootstrap (95%) of the estimates `f` returns on `b` resamples (with replacement,
/// same size) of `x`, drawn from ChaCha8 seeded `seed`. Each estimate is a vector (e.g. `m` and
/// `σ_w`); the result has one interval per component. `None` components are degenerate
/// resamples.
pub fn bootstrap(
    x: &[f64],
    b: u32,
    seed: u64,
    width: usize,
    f: impl Fn(&[f64]) -> Option<Vec<f64>>,
) -> Vec<Interval> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut est: Vec<Vec<f64>> = vec![Vec::new(); width];
    let mut degenerate = 0;
    let mut buf = vec![0.0; x.len()];
    for _ in 0..b {
        for v in buf.iter_mut() {
            *v = x[rng.random_range(0..x.len())];
        }
        match f(&buf) {
            Some(e) if e.iter().all(|v| v.is_finite()) => {
                for (k, v) in e.into_iter().enumerate().take(width) {
                    est[k].push(v);
                }
            }
            _ => degenerate += 1,
        }
    }
    est.iter()
        .map(|e| Interval {
            lo: quantile(e, 0.025),
            hi: quantile(e, 0.975),
            resamples: e.len(),
            degenerate,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn student_t_quantiles_match_the_tables() {
        // t_{0.975} for 5, 10 and 98 degrees of freedom (standard tables: 2.5706, 2.2281, 1.9845).
        assert!((t_quantile(0.975, 5.0) - 2.570_58).abs() < 1e-4);
        assert!((t_quantile(0.975, 10.0) - 2.228_14).abs() < 1e-4);
        assert!((t_quantile(0.975, 98.0) - 1.984_47).abs() < 1e-4);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn a_noise_free_power_law_is_fitted_exactly() {
        let x = [0.05f64, 0.2, 1.0, 2.0, 2.85, 4.0, 10.0];
        let y: Vec<f64> = x.iter().map(|v| 0.7 * v.powf(-0.25)).collect();
        let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
        let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
        let f = linear_fit(&lx, &ly).unwrap();
        assert!((f.slope + 0.25).abs() < 1e-12);
        assert!((f.intercept.exp() - 0.7).abs() < 1e-12);
        assert!(f.slope_ci95[1] - f.slope_ci95[0] < 1e-9);
    }

    #[test]
    fn the_slope_interval_covers_the_truth_about_95_percent_of_the_time() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.3).unwrap();
        let x: Vec<f64> = (0..8).map(f64::from).collect();
        let trials = 2000;
        let covered = (0..trials)
            .filter(|_| {
                let y: Vec<f64> = x
                    .iter()
                    .map(|v| 1.0 + 2.0 * v + noise.sample(&mut rng))
                    .collect();
                let f = linear_fit(&x, &y).unwrap();
                f.slope_ci95[0] <= 2.0 && 2.0 <= f.slope_ci95[1]
            })
            .count();
        let rate = covered as f64 / f64::from(trials);
        // Binomial(2000, 0.95) has a standard deviation of 0.5%.
        assert!((0.93..=0.97).contains(&rate), "coverage {rate}");
    }

    /// Draws `n` values of the Weibull law (m, σ_w) by inversion: σ = σ_w·(−ln U)^{1/m}.
    fn weibull_sample(n: usize, m: f64, sw: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let u: f64 = rng.random_range(f64::EPSILON..1.0);
                sw * (-u.ln()).powf(1.0 / m)
            })
            .collect()
    }

    #[test]
    fn weibull_mle_recovers_the_modulus_within_its_interval() {
        for (m, sw, seed) in [(5.0, 0.8, 1), (12.0, 1.0, 2), (2.5, 0.3, 3)] {
            let x = weibull_sample(100, m, sw, seed);
            let fit = weibull_mle(&x).unwrap();
            let ci = bootstrap(&x, 1000, 7, 2, |s| {
                weibull_mle(s).map(|w| vec![w.m, w.sigma_w])
            });
            assert!(
                ci[0].lo <= m && m <= ci[0].hi,
                "m = {m}: {fit:?} {:?}",
                ci[0]
            );
            assert!(ci[1].lo <= sw && sw <= ci[1].hi, "σ_w = {sw}: {:?}", ci[1]);
            assert!(ci[0].lo <= fit.m && fit.m <= ci[0].hi);
            // With 100 samples, m is within ~25% (its standard error is about 0.078·m).
            assert!((fit.m / m - 1.0).abs() < 0.25, "{fit:?}");
        }
    }

    #[test]
    fn weibull_estimators_agree_on_a_large_sample() {
        let x = weibull_sample(20_000, 8.0, 0.9, 11);
        let mle = weibull_mle(&x).unwrap();
        let (reg, fit) = weibull_regression(&x).unwrap();
        assert!((mle.m / 8.0 - 1.0).abs() < 0.03, "{mle:?}");
        assert!((mle.sigma_w / 0.9 - 1.0).abs() < 0.01, "{mle:?}");
        assert!((reg.m / 8.0 - 1.0).abs() < 0.1, "{reg:?}");
        assert!((reg.sigma_w / 0.9 - 1.0).abs() < 0.02, "{reg:?}");
        assert!(fit.r2 > 0.99);
    }

    #[test]
    fn weibull_points_drop_the_survival_probability_zero() {
        let p = weibull_points(&[3.0, 1.0, 2.0, 4.0]);
        assert_eq!(p.len(), 3);
        // The smallest: P_S = 3/4.
        assert!((p[0].0 - 0.0).abs() < 1e-15);
        assert!((p[0].1 - (4.0f64 / 3.0).ln().ln()).abs() < 1e-15);
        // No spread: no fit.
        assert!(weibull_mle(&[1.0, 1.0, 1.0]).is_none());
        assert!(weibull_regression(&[1.0, 1.0, 1.0]).is_none());
    }
}
