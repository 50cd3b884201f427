//! Figures of the study report, drawn with `plotters` into PNG (bitmap backend, encoded by the
//! `image` crate) and SVG. Labels use the DejaVu Sans font shipped in `assets/fonts/` through
//! plotters' `ab_glyph` backend, so no system font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::StudyError;
use super::table::write_atomic;

/// The font of every label.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font (tested), so this cannot fail at run time.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Tableau-10 colours.
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The `i`-th colour of the palette.
pub fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Markers (with error bars where given).
    Markers,
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Markers joined by a line.
    MarkersAndLine,
}

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Half-widths of vertical error bars, one per point.
    pub err: Option<Vec<f64>>,
    /// How to draw it.
    pub style: Style,
    /// Palette index.
    pub colour: usize,
}

/// An x–y chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
}

const SIZE: (u32, u32) = (900, 640);

trait Pe<T> {
    fn pe(self) -> Result<T, String>;
}
impl<T, E: std::fmt::Debug> Pe<T> for Result<T, E> {
    fn pe(self) -> Result<T, String> {
        self.map_err(|e| format!("{e:?}"))
    }
}

/// Writes `name.png` and `name.svg` into `dir`, drawn by `draw` on each backend.
fn both(
    dir: &Path,
    name: &str,
    size: (u32, u32),
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
    draw_png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<(), StudyError> {
    register_font();
    let err = |message| StudyError::Plot {
        name: name.into(),
        message,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_svg(&root).map_err(err)?;
        root.present().pe().map_err(err)?;
    }
    write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw_png(&root).map_err(err)?;
        root.present().pe().map_err(err)?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, buf).expect("buffer of the right size");
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| err(e.to_string()))?;
    write_atomic(&dir.join(format!("{name}.png")), &png)
}

/// A tick label with three significant digits at most.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Ticks of a logarithmic axis over `[lo, hi]`: 1, 2 and 5 per decade, or every digit when that
/// gives fewer than four.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let decades = (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32);
    let pick = |digits: &[f64]| -> Vec<f64> {
        decades
            .clone()
            .flat_map(|e| digits.iter().map(move |d| d * 10f64.powi(e)))
            .filter(|v| *v >= lo && *v <= hi)
            .collect()
    };
    let coarse = pick(&[1.0, 2.0, 5.0]);
    if coarse.len() >= 4 {
        coarse
    } else {
        pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    }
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

/// Draws `chart` to `dir/name.{png,svg}`.
///
/// # Errors
/// Drawing and I/O errors.
pub fn draw_chart(chart: &Chart, dir: &Path, name: &str) -> Result<(), StudyError> {
    let xs = || {
        chart
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
    };
    let ys = || {
        chart.series.iter().flat_map(|s| {
            s.points.iter().enumerate().flat_map(move |(k, p)| {
                let e = s.err.as_ref().map_or(0.0, |e| e[k]);
                [p.1 - e, p.1 + e, p.1]
            })
        })
    };
    let (x0, x1) = range(xs(), chart.log_x);
    let (y0, y1) = range(ys(), chart.log_y);
    macro_rules! go {
        ($xr:expr, $yr:expr) => {
            both(
                dir,
                name,
                SIZE,
                |root| draw_xy(root, chart, $xr, $yr),
                |root| draw_xy(root, chart, $xr, $yr),
            )
        };
    }
    match (chart.log_x, chart.log_y) {
        (false, false) => go!(x0..x1, y0..y1),
        (true, false) => go!(
            (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
            y0..y1
        ),
        (false, true) => go!(
            x0..x1,
            (y0..y1).log_scale().with_key_points(log_ticks(y0, y1))
        ),
        (true, true) => go!(
            (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
            (y0..y1).log_scale().with_key_points(log_ticks(y0, y1))
        ),
    }
}

fn draw_xy<DB, X, Y>(root: &DrawingArea<DB, Shift>, c: &Chart, xr: X, yr: Y) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    root.fill(&WHITE).pe()?;
    let mut ch = ChartBuilder::on(root)
        .caption(&c.title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)
        .pe()?;
    ch.configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .pe()?;
    for s in &c.series {
        let col = colour(s.colour);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let legend_line = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
        };
        let legend_marker = move |(x, y): (i32, i32)| {
            EmptyElement::at((x, y)) + Circle::new((10, 0), 4, col.filled())
        };
        match s.style {
            Style::Line | Style::MarkersAndLine => {
                let a = ch
                    .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                    .pe()?;
                if s.style == Style::Line {
                    a.label(&s.label).legend(legend_line);
                } else {
                    a.label(&s.label).legend(legend_marker);
                }
            }
            Style::Dashed => {
                ch.draw_series(DashedLineSeries::new(
                    pts.clone(),
                    8,
                    5,
                    col.stroke_width(2),
                ))
                .pe()?
                .label(&s.label)
                .legend(legend_line);
            }
            Style::Markers => {}
        }
        if matches!(s.style, Style::Markers | Style::MarkersAndLine) {
            if let Some(err) = &s.err {
                ch.draw_series(
                    s.points
                        .iter()
                        .zip(err)
                        .filter(|(p, _)| p.1.is_finite())
                        .map(|(p, e)| {
                            let lo = if c.log_y && p.1 - e <= 0.0 {
                                p.1 * 0.5
                            } else {
                                p.1 - e
                            };
                            ErrorBar::new_vertical(p.0, lo, p.1, p.1 + e, col.stroke_width(1), 8)
                        }),
                )
                .pe()?;
            }
            let a = ch
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))
                .pe()?;
            if s.style == Style::Markers {
                a.label(&s.label).legend(legend_marker);
            }
        }
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .pe()?;
    Ok(())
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
    root.fill(&WHITE).pe()?;
    let root = root
        .titled(
            "Weibull plots: ln(ln(1/P_S)) against ln(σ_t/σ_th), P_S(i) = 1 − i/N",
            ("sans-serif", 22),
        )
        .pe()?;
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
            .pe()?;
        ch.configure_mesh()
            .x_desc("ln(σ_t/σ_th)")
            .y_desc("ln(ln(1/P_S))")
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .x_labels(5)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .pe()?;
        let col = colour(0);
        ch.draw_series(p.points.iter().map(|&q| Circle::new(q, 3, col.filled())))
            .pe()?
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
                    .pe()?
            } else {
                ch.draw_series(DashedLineSeries::new(seg, 7, 4, lc.stroke_width(2)))
                    .pe()?
            };
            series.label(label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], lc.stroke_width(2))
            });
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .pe()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shipped_font_parses() {
        assert!(
            plotters::style::register_font(
                "test-sans",
                plotters::style::FontStyle::Normal,
                super::FONT
            )
            .is_ok()
        );
    }
}
