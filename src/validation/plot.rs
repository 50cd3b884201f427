//! The figure of each case: x–y series drawn with `plotters` into a PNG (bitmap backend, encoded by
//! the `image` crate), labels in the DejaVu Sans font of `assets/fonts/` through plotters'
//! `ab_glyph` backend, so no system font library is needed.

use std::sync::Once;

use plotters::prelude::*;

/// The font of every label.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A valid TrueType font (the study's tests load it too), so this cannot fail.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A solid line.
    Line,
    /// A dashed line (theory, references).
    Dashed,
    /// Markers only (measurements).
    Markers,
}

/// One series of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: SeriesStyle,
}

impl Series {
    /// A series.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: SeriesStyle) -> Self {
        Series {
            label: label.into(),
            points,
            style,
        }
    }
    /// A horizontal line at `y` from `x0` to `x1`.
    pub fn hline(label: impl Into<String>, y: f64, x0: f64, x1: f64) -> Self {
        Series::new(label, vec![(x0, y), (x1, y)], SeriesStyle::Dashed)
    }
}

/// An x–y plot.
#[derive(Debug, Clone)]
pub struct Plot {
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
    /// Fixed y range, if any.
    pub y_range: Option<(f64, f64)>,
}

impl Plot {
    /// An empty plot.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            log_x: false,
            y_range: None,
        }
    }
    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
    /// Draws the plot into PNG bytes (900 × 560 pixels).
    ///
    /// # Errors
    /// A message if plotters or the PNG encoder fails.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        register_font();
        let size = (900u32, 560u32);
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            self.draw(&root).map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        let img = image::RgbImage::from_raw(size.0, size.1, buf).expect("buffer of the right size");
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| e.to_string())?;
        Ok(png)
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| p.0.is_finite() && p.1.is_finite() && (!self.log_x || p.0 > 0.0))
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
        let (x0, x1) = if self.log_x {
            (x0 / 1.2, x1 * 1.2)
        } else {
            let pad = 0.03 * (x1 - x0);
            (x0 - pad, x1 + pad)
        };
        let (y0, y1) = self.y_range.unwrap_or_else(|| {
            let (a, b) = span(&mut pts().map(|p| p.1));
            let pad = 0.08 * (b - a);
            (a - pad, b + pad)
        });
        ((x0, x1), (y0, y1))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        root.fill(&WHITE)?;
        let mut b = ChartBuilder::on(root);
        b.caption(&self.title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80);
        if self.log_x {
            let mut ch = b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            ch.configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            self.draw_series(&mut ch, (y0, y1))
        } else {
            let mut ch = b.build_cartesian_2d(x0..x1, y0..y1)?;
            ch.configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 17))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            self.draw_series(&mut ch, (y0, y1))
        }
    }

    fn draw_series<'a, DB, CT>(
        &self,
        ch: &mut ChartContext<'a, DB, CT>,
        (y0, y1): (f64, f64),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB: DrawingBackend + 'a,
        CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
    {
        for (k, s) in self.series.iter().enumerate() {
            let col = Palette99::pick(k).to_rgba();
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|(x, y)| (x, y.clamp(y0, y1)))
                .collect();
            match s.style {
                SeriesStyle::Line => {
                    ch.draw_series(LineSeries::new(pts, col.stroke_width(2)))?
                        .label(&s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                }
                SeriesStyle::Dashed => {
                    ch.draw_series(DashedLineSeries::new(pts, 8, 5, col.stroke_width(2)))?
                        .label(&s.label)
                        .legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (8, 0)], col.stroke_width(2))
                                + PathElement::new(vec![(12, 0), (20, 0)], col.stroke_width(2))
                        });
                }
                SeriesStyle::Markers => {
                    ch.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, col.filled())))?
                        .label(&s.label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, col.filled()));
                }
            }
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        Ok(())
    }
}
