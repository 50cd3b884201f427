//! x–y charts: a [`Chart`] of [`Series`], drawn on either backend in the [`Look`] of the report
//! it belongs to (the validation's and the study's figures differ in size, fonts, ticks, colours
//! and how far the axes reach past the data).

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::combinators::BindKeyPoints;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// The light grid lines of every chart.
pub const GRID: RGBColor = RGBColor(235, 235, 235);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Markers only (measurements), with error bars where given.
    Markers,
    /// A solid line.
    Line,
    /// A dashed line (theory, references).
    Dashed,
    /// Markers joined by a line.
    MarkersAndLine,
}

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Half-widths of vertical error bars, one per point.
    pub err: Option<Vec<f64>>,
    /// How it is drawn.
    pub style: Style,
    /// Index into the look's [`Colours`].
    pub colour: usize,
}

impl Series {
    /// A series without error bars, in the first colour.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Series {
            label: label.into(),
            points,
            err: None,
            style,
            colour: 0,
        }
    }
    /// A dashed horizontal line at `y` from `x0` to `x1`.
    pub fn hline(label: impl Into<String>, y: f64, x0: f64, x1: f64) -> Self {
        Series::new(label, vec![(x0, y), (x1, y)], Style::Dashed)
    }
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
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// A fixed y range: points beyond it are drawn at its edge. `None`: the look's range of the
    /// data, which holds every point.
    pub y_range: Option<(f64, f64)>,
}

impl Chart {
    /// A chart without series, on linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            log_x: false,
            log_y: false,
            y_range: None,
        }
    }
    /// Adds a series in the next colour (the `n`-th series added gets colour `n`).
    pub fn with(mut self, mut s: Series) -> Self {
        s.colour = self.series.len();
        self.series.push(s);
        self
    }
    /// The chart as PNG bytes, `look.size` pixels.
    ///
    /// # Errors
    /// A message if plotters or the PNG encoder fails.
    pub fn png(&self, look: &Look) -> Result<Vec<u8>, String> {
        super::png_bytes(&super::bitmap(look.size, |root| self.draw(root, look))?)
    }

    /// Draws the chart on `root`, filling it.
    ///
    /// # Errors
    /// Plotters' message.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        look: &Look,
    ) -> Result<(), String> {
        let ((x0, x1), y) = (look.ranges)(self);
        // Each kind of axis is its own coordinate type: one branch per kind.
        match (self.log_x, look.ticks) {
            (false, _) => self.with_y(root, look, x0..x1, y),
            (true, Ticks::Plotters) => self.with_y(root, look, (x0..x1).log_scale(), y),
            (true, Ticks::Rounded(_)) => self.with_y(
                root,
                look,
                (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
                y,
            ),
        }
    }

    fn with_y<DB, X>(
        &self,
        root: &DrawingArea<DB, Shift>,
        look: &Look,
        xr: X,
        (y0, y1): (f64, f64),
    ) -> Result<(), String>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        match (self.log_y, look.ticks) {
            (false, _) => self.xy(root, look, xr, y0..y1, (y0, y1)),
            (true, Ticks::Plotters) => self.xy(root, look, xr, (y0..y1).log_scale(), (y0, y1)),
            (true, Ticks::Rounded(_)) => self.xy(
                root,
                look,
                xr,
                (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
                (y0, y1),
            ),
        }
    }

    fn xy<DB, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        look: &Look,
        xr: X,
        yr: Y,
        (y0, y1): (f64, f64),
    ) -> Result<(), String>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let pe = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(pe)?;
        let mut ch = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", look.caption))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(look.y_label_area)
            .build_cartesian_2d(xr, yr)
            .map_err(pe)?;
        let rounded = |v: &f64| tick(*v);
        let mut mesh = ch.configure_mesh();
        mesh.x_desc(&self.x_label).y_desc(&self.y_label);
        if let Ticks::Rounded(n) = look.ticks {
            mesh.x_labels(n)
                .y_labels(n)
                .x_label_formatter(&rounded)
                .y_label_formatter(&rounded);
        }
        style_mesh(&mut mesh, 15, look.axis_desc)
            .draw()
            .map_err(pe)?;
        let fixed = self.y_range.is_some();
        for s in &self.series {
            let col = look.colours.colour(s.colour);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|(x, y)| (x, if fixed { y.clamp(y0, y1) } else { y }))
                .collect();
            let line_key = move |(x, y): (i32, i32)| {
                PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
            };
            let marker_key = move |(x, y): (i32, i32)| Circle::new((x + 10, y), 4, col.filled());
            match s.style {
                Style::Line | Style::MarkersAndLine => {
                    let a = ch
                        .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                        .map_err(pe)?;
                    if s.style == Style::Line {
                        a.label(&s.label).legend(line_key);
                    } else {
                        a.label(&s.label).legend(marker_key);
                    }
                }
                Style::Dashed => {
                    let a = ch
                        .draw_series(DashedLineSeries::new(
                            pts.clone(),
                            8,
                            5,
                            col.stroke_width(2),
                        ))
                        .map_err(pe)?
                        .label(&s.label);
                    if look.dashes_in_legend {
                        a.legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (8, 0)], col.stroke_width(2))
                                + PathElement::new(vec![(12, 0), (20, 0)], col.stroke_width(2))
                        });
                    } else {
                        a.legend(line_key);
                    }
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
                                // A bar reaching zero on a log axis stops at half the value.
                                let lo = if self.log_y && p.1 - e <= 0.0 {
                                    p.1 * 0.5
                                } else {
                                    p.1 - e
                                };
                                ErrorBar::new_vertical(
                                    p.0,
                                    lo,
                                    p.1,
                                    p.1 + e,
                                    col.stroke_width(1),
                                    8,
                                )
                            }),
                    )
                    .map_err(pe)?;
                }
                let a = ch
                    .draw_series(
                        pts.iter()
                            .map(|&p| Circle::new(p, look.marker, col.filled())),
                    )
                    .map_err(pe)?;
                if s.style == Style::Markers {
                    a.label(&s.label).legend(marker_key);
                }
            }
        }
        draw_legend(&mut ch, look.legend, SeriesLabelPosition::UpperRight).map_err(pe)
    }
}

/// A chart's x and y ranges, `((x0, x1), (y0, y1))`.
pub type Ranges = ((f64, f64), (f64, f64));

/// What sets the figures of one report apart from another's.
#[derive(Debug, Clone, Copy)]
pub struct Look {
    /// Figure size (pixels).
    pub size: (u32, u32),
    /// Caption font size (pixels).
    pub caption: u32,
    /// Width of the y axis's label area (pixels).
    pub y_label_area: u32,
    /// Axis title font size (pixels).
    pub axis_desc: u32,
    /// Legend font size (pixels).
    pub legend: u32,
    /// Marker radius (pixels).
    pub marker: u32,
    /// Tick positions and labels.
    pub ticks: Ticks,
    /// The colours series are drawn in.
    pub colours: Colours,
    /// Whether a dashed series' legend entry is dashed too (else a solid line).
    pub dashes_in_legend: bool,
    /// The x and y ranges of a chart.
    pub ranges: fn(&Chart) -> Ranges,
}

/// Tick positions and labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ticks {
    /// Plotters' own.
    Plotters,
    /// About this many per linear axis, labelled with three significant digits at most; 1, 2
    /// and 5 per decade on a logarithmic one ([`log_ticks`]).
    Rounded(usize),
}

/// A palette of series colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colours {
    /// Tableau-10.
    Tableau10,
    /// Plotters' `Palette99`.
    Palette99,
}

/// Tableau-10 colours.
const TABLEAU10: [RGBColor; 10] = [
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

impl Colours {
    /// The `i`-th colour, round the palette.
    pub fn colour(self, i: usize) -> RGBColor {
        match self {
            Colours::Tableau10 => TABLEAU10[i % TABLEAU10.len()],
            Colours::Palette99 => {
                let (r, g, b) = Palette99::COLORS[i % Palette99::COLORS.len()];
                RGBColor(r, g, b)
            }
        }
    }
}

/// The grid and label styles of every chart's mesh: tick labels of `label` pixels, axis titles of
/// `desc`, light grid lines in [`GRID`].
pub fn style_mesh<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    label: u32,
    desc: u32,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
    DB: DrawingBackend,
{
    mesh.label_style(("sans-serif", label))
        .axis_desc_style(("sans-serif", desc))
        .light_line_style(GRID)
}

/// The legend box of every chart: on white, framed in black, its text of `font` pixels.
///
/// # Errors
/// Plotters' drawing error.
pub fn draw_legend<'a, DB, CT>(
    ch: &mut ChartContext<'a, DB, CT>,
    font: u32,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font))
        .position(position)
        .draw()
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
