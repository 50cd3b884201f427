//! The look of the validation's figures: 900 × 560 pixels, plotters' own ticks, the series in
//! `Palette99`'s colours in the order they were added, the x axis a little past the data and the
//! y axis further (drawing in [`crate::plot`]).

use crate::plot::{Chart, Colours, Look, Ranges, Ticks};

/// The look of a case's figure.
pub const LOOK: Look = Look {
    size: (900, 560),
    caption: 22,
    y_label_area: 80,
    axis_desc: 17,
    legend: 14,
    marker: 3,
    ticks: Ticks::Plotters,
    colours: Colours::Palette99,
    dashes_in_legend: true,
    ranges,
};

/// A case's figure as PNG bytes.
///
/// # Errors
/// A message if plotters or the PNG encoder fails.
pub fn png(chart: &Chart) -> Result<Vec<u8>, String> {
    chart.png(&LOOK)
}

/// The axes of a case's figure: the data's x range with 3% on each side (a factor 1.2 on a log
/// axis), the y range given or the data's with 8%.
fn ranges(chart: &Chart) -> Ranges {
    let pts = || {
        chart
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!chart.log_x || p.0 > 0.0))
    };
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo <= 1e-12 * hi.abs().max(1e-300) {
            (
                lo - 0.5 * lo.abs().max(1e-12),
                hi + 0.5 * hi.abs().max(1e-12),
            )
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = span(&mut pts().map(|p| p.0));
    let (x0, x1) = if chart.log_x {
        (x0 / 1.2, x1 * 1.2)
    } else {
        let pad = 0.03 * (x1 - x0);
        (x0 - pad, x1 + pad)
    };
    let (y0, y1) = chart.y_range.unwrap_or_else(|| {
        let (a, b) = span(&mut pts().map(|p| p.1));
        let pad = 0.08 * (b - a);
        (a - pad, b + pad)
    });
    ((x0, x1), (y0, y1))
}
