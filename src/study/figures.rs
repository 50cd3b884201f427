//! Figures of the study report, PNG and SVG of each, in the study's [`Look`]: 900 × 640 pixels,
//! rounded ticks, Tableau-10 colours (drawing in [`crate::plot`]).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::StudyError;
use super::table::write_atomic;
use crate::plot::{self, Chart, Colours, Look, Ranges, Ticks};

/// The look of the study's charts.
pub const LOOK: Look = Look {
    size: (900, 640),
    caption: 24,
    y_label_area: 70,
    axis_desc: 18,
    legend: 15,
    marker: 4,
    ticks: Ticks::Rounded(12),
    colours: Colours::Tableau10,
    dashes_in_legend: false,
    ranges,
};

/// The `i`-th colour of the study's palette.
fn colour(i: usize) -> RGBColor {
    LOOK.colours.colour(i)
}

/// Writes `name.png` and `name.svg` into `dir`, drawn by `draw` on each backend.
fn both(
    dir: &Path,
    name: &str,
    size: (u32, u32),
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<(), StudyError> {
    let err = |message| StudyError::Plot {
        name: name.into(),
        message,
    };
    let svg = plot::svg(size, draw_svg).map_err(err)?;
    write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
    let png = plot::bitmap(size, draw_png)
        .and_then(|img| plot::png_bytes(&img))
        .map_err(err)?;
    write_atomic(&dir.join(format!("{name}.png")), &png)
}

/// The data range of `values` with a margin, for a linear or logarithmic axis.
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.ln(), hi.ln());
        let pad = ((b - a) * 0.08).max(0.1);
        ((a - pad).exp(), (b + pad).exp())
    } else {
        let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1e-12));
        (lo - pad, hi + pad)
    }
}

/// The axes of a study chart: the data's ranges with a margin, error bars included.
fn ranges(chart: &Chart) -> Ranges {
    let xs = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = chart.series.iter().flat_map(|s| {
        s.points.iter().enumerate().flat_map(move |(k, p)| {
            let e = s.err.as_ref().map_or(0.0, |e| e[k]);
            [p.1 - e, p.1 + e, p.1]
        })
    });
    (range(xs, chart.log_x), range(ys, chart.log_y))
}

/// Draws `chart` to `dir/name.{png,svg}`.
///
/// # Errors
/// Drawing and I/O errors.
pub fn draw_chart(chart: &Chart, dir: &Path, name: &str) -> Result<(), StudyError> {
    both(
        dir,
        name,
        LOOK.size,
        |root| chart.draw(root, &LOOK),
        |root| chart.draw(root, &LOOK),
    )
}

/// One panel of the Weibull figure.
#[derive(Debug, Clone)]
pub struct WeibullPanel {
    /// Caption.
    pub title: String,
    /// `(ln(σ_t/σ_th), ln(ln(1/P_S)))`.
    pub points: Vec<(f64, f64)>,
    /// Fitted lines `(label, m, σ_w)`: `y = m·(x − ln σ_w)`.
    pub lines: Vec<(String, f64, f64)>,
}

/// Draws the Weibull panels in a grid to `dir/name.{png,svg}`.
///
/// # Errors
/// Drawing and I/O errors.
pub fn draw_weibull(panels: &[WeibullPanel], dir: &Path, name: &str) -> Result<(), StudyError> {
    let cols = panels.len().clamp(1, 4);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (cols as u32 * 420, rows as u32 * 380 + 40);
    both(
        dir,
        name,
        size,
        |root| weibull_on(root, panels, rows, cols),
        |root| weibull_on(root, panels, rows, cols),
    )
}

fn weibull_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[WeibullPanel],
    rows: usize,
    cols: usize,
) -> Result<(), String> {
    let pe = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(pe)?;
    let root = root
        .titled(
            "Weibull plots: ln(ln(1/P_S)) against ln(σ_t/σ_th), P_S(i) = 1 − i/N",
            ("sans-serif", 22),
        )
        .map_err(pe)?;
    let areas = root.split_evenly((rows, cols));
    for (p, area) in panels.iter().zip(areas) {
        let (x0, x1) = range(p.points.iter().map(|q| q.0), false);
        let (y0, y1) = range(p.points.iter().map(|q| q.1), false);
        let mut ch = ChartBuilder::on(&area)
            .caption(&p.title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(pe)?;
        let mut mesh = ch.configure_mesh();
        mesh.x_desc("ln(σ_t/σ_th)")
            .y_desc("ln(ln(1/P_S))")
            .x_labels(5);
        plot::style_mesh(&mut mesh, 12, 14).draw().map_err(pe)?;
        let col = colour(0);
        ch.draw_series(p.points.iter().map(|&q| Circle::new(q, 3, col.filled())))
            .map_err(pe)?
            .label("tests")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, col.filled()));
        for (k, (label, m, sw)) in p.lines.iter().enumerate() {
            if !(m.is_finite() && sw.is_finite() && *sw > 0.0) {
                continue;
            }
            let lc = colour(k + 1);
            let f = |x: f64| m * (x - sw.ln());
            let seg = vec![(x0, f(x0)), (x1, f(x1))];
            let series = if k == 0 {
                ch.draw_series(LineSeries::new(seg, lc.stroke_width(2)))
                    .map_err(pe)?
            } else {
                ch.draw_series(DashedLineSeries::new(seg, 7, 4, lc.stroke_width(2)))
                    .map_err(pe)?
            };
            series.label(label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], lc.stroke_width(2))
            });
        }
        plot::draw_legend(&mut ch, 12, SeriesLabelPosition::UpperLeft).map_err(pe)?;
    }
    Ok(())
}
