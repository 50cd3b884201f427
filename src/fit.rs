//! The least-squares straight line, the one fit that both the verification cases (slopes of a
//! displacement field, an energy drift, a wave front, a crack) and the study's statistics (power
//! laws, Weibull plots, fragment size laws) are made of. A leaf: it uses nothing of the crate, so
//! `validation` and `study` can share it without reaching into each other.

/// The ordinary least-squares line `y = intercept + slope·x` through some points, with the sums
/// its statistics are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Intercept.
    pub intercept: f64,
    /// Slope.
    pub slope: f64,
    /// Points fitted.
    pub n: usize,
    /// `Σ(x − x̄)²`.
    pub sxx: f64,
    /// `Σ(y − ȳ)²`.
    pub syy: f64,
    /// `Σ(y − intercept − slope·x)²`, the residual sum of squares.
    pub sse: f64,
}

/// Least squares of `y` on `x` over `points`, every sum taken in the points' order (so a caller
/// that fitted its points in that order before gets the same bits); `None` with fewer than two
/// points or no spread in `x`.
pub fn line_fit<P>(points: P) -> Option<Line>
where
    P: Iterator<Item = (f64, f64)> + Clone,
{
    let n = points.clone().count();
    if n < 2 {
        return None;
    }
    let mx = points.clone().map(|p| p.0).sum::<f64>() / n as f64;
    let my = points.clone().map(|p| p.1).sum::<f64>() / n as f64;
    let sxx: f64 = points.clone().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.clone().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.clone().map(|p| (p.1 - my).powi(2)).sum();
    if sxx.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = points
        .map(|(x, y)| (y - intercept - slope * x).powi(2))
        .sum();
    Some(Line {
        intercept,
        slope,
        n,
        sxx,
        syy,
        sse,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_fitted_exactly_and_no_spread_gives_none() {
        let pts = [(0.0, 1.0), (1.0, 3.0), (2.0, 5.0), (3.0, 7.0)];
        let l = line_fit(pts.iter().copied()).unwrap();
        assert_eq!((l.intercept, l.slope, l.n, l.sse), (1.0, 2.0, 4, 0.0));
        assert!(line_fit([(1.0, 1.0), (1.0, 2.0)].into_iter()).is_none());
        assert!(line_fit([(1.0, 1.0)].into_iter()).is_none());
    }
}
