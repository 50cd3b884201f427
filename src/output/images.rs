//! Pictures of a body's fields, in the grid's frame: one square of pixels per node of a square
//! grid; on a triangular lattice each pixel takes the colour of the nearest node (hexagonal
//! cells). `damage.png` and `fragments.png` hold the field at their top left, at the scale and in
//! the colours they always had, with a legend beside and below it: the damage's colour bar, a
//! scale bar, the fragment count. [`Raster`], [`damage_colour`], [`fragment_colours`] and the
//! legends are shared with `perigrain preview` and the movie.

use std::path::Path;
use std::sync::Once;

use image::{Rgb, RgbImage};
use plotters::prelude::*;

use crate::analysis::Fragments;
use crate::components::{Lattice, LatticeKind};
use crate::math::Vector;

/// The font of every label.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped DejaVu Sans as plotters' `sans-serif` (plotters' `ab_glyph` backend:
/// no system font library is needed).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A valid TrueType font (the study's and the validation's figures load it too).
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Pixels across the body in `damage.png` and `fragments.png` (about; at least 2 per node).
pub const FILE_ACROSS: u32 = 768;

/// Which node each pixel of a picture of a lattice shows.
#[derive(Debug, Clone)]
pub struct Raster {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Pixels per grid spacing `dx`.
    pub px_per_spacing: f64,
    /// The node of each pixel, row by row from the top, `u32::MAX` outside the body.
    node: Vec<u32>,
}

impl Raster {
    /// About `across` pixels across the body's longer side, and at least `min_scale` per grid
    /// spacing. Image rows run downwards, grid rows upwards.
    /// A square grid finer than `across` (with `min_scale` 0) is sampled at the nodes nearest
    /// the pixels' centres, as a triangular lattice always is.
    pub fn new(lattice: &Lattice, across: u32, min_scale: u32) -> Raster {
        let s = (across / lattice.size[0].max(lattice.size[1]).max(1) as u32).max(min_scale);
        if lattice.kind != LatticeKind::Square || s == 0 {
            return Self::nearest(lattice, across, min_scale);
        }
        let (w, h) = (lattice.size[0] as u32 * s, lattice.size[1] as u32 * s);
        let mut node = vec![u32::MAX; w as usize * h as usize];
        for (n, c) in lattice.cell.iter().enumerate() {
            let px = (c[0] - lattice.min[0]) as u32 * s;
            let py = (lattice.size[1] as u32 - 1 - (c[1] - lattice.min[1]) as u32) * s;
            for dy in 0..s {
                let row = (py + dy) as usize * w as usize;
                node[row + px as usize..row + (px + s) as usize].fill(n as u32);
            }
        }
        Raster {
            width: w,
            height: h,
            px_per_spacing: f64::from(s),
            node,
        }
    }

    /// Each pixel shows the node whose cell holds it (the nearest node within the lattice's
    /// Voronoi cell), none outside the body.
    fn nearest(lattice: &Lattice, across: u32, min_scale: u32) -> Raster {
        let dx = lattice.spacing;
        let unit: Vec<Vector> = lattice
            .cell
            .iter()
            .map(|&c| lattice.position(c) / dx)
            .collect();
        let (lo, hi) = unit.iter().fold(
            (
                Vector::splat(f64::INFINITY),
                Vector::splat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let (lo, hi) = (lo - Vector::splat(0.6), hi + Vector::splat(0.6));
        let extent = (hi - lo).max_element().max(1.0);
        let s = (f64::from(across) / extent).max(f64::from(min_scale));
        let (w, h) = (
            ((hi.x - lo.x) * s).ceil() as u32,
            ((hi.y - lo.y) * s).ceil() as u32,
        );
        let mut node = vec![u32::MAX; w as usize * h as usize];
        // A pixel further from every node than the farthest point of a node's cell (0.577 of
        // the neighbour distance on the triangular lattice, 0.707 on the square one) is
        // outside the body.
        let reach2 = {
            let (x, y) = lattice.kind.offset(1, 0);
            let corner = match lattice.kind {
                LatticeKind::Square => 0.51,
                LatticeKind::Triangular => 0.36,
            };
            corner * (x * x + y * y)
        };
        for py in 0..h {
            for px in 0..w {
                let p = Vector::new(
                    lo.x + (f64::from(px) + 0.5) / s,
                    hi.y - (f64::from(py) + 0.5) / s,
                );
                let (u, v) = lattice.kind.coords(p.x, p.y);
                let (u0, v0) = (u.floor() as i32, v.floor() as i32);
                let mut best = (f64::INFINITY, u32::MAX);
                for (i, j) in [(u0, v0), (u0 + 1, v0), (u0, v0 + 1), (u0 + 1, v0 + 1)] {
                    if let Some(n) = lattice.node_at(i, j) {
                        let d2 = (unit[n as usize] - p).length_squared();
                        if d2 < best.0 {
                            best = (d2, n);
                        }
                    }
                }
                if best.0 <= reach2 {
                    node[py as usize * w as usize + px as usize] = best.1;
                }
            }
        }
        Raster {
            width: w,
            height: h,
            px_per_spacing: s,
            node,
        }
    }

    /// The node pixel `(x, y)` shows, if any.
    pub fn node(&self, x: u32, y: u32) -> Option<usize> {
        let n = self.node[y as usize * self.width as usize + x as usize];
        (n != u32::MAX).then_some(n as usize)
    }

    /// The picture: each node's colour, white outside the body.
    pub fn paint(&self, colour: impl Fn(usize) -> Rgb<u8>) -> RgbImage {
        let mut img = RgbImage::from_pixel(self.width, self.height, WHITE_PIXEL);
        for (p, &n) in img.pixels_mut().zip(&self.node) {
            if n != u32::MAX {
                *p = colour(n as usize);
            }
        }
        img
    }
}

const WHITE_PIXEL: Rgb<u8> = Rgb([255, 255, 255]);
const BLACK_PIXEL: Rgb<u8> = Rgb([0, 0, 0]);

/// The damage colour map, *inferno*: 0 (black, intact) to 1 (bright yellow, every bond broken).
pub fn damage_colour(d: f64) -> Rgb<u8> {
    let c = colorous::INFERNO.eval_continuous(d.clamp(0.0, 1.0));
    Rgb([c.r, c.g, c.b])
}

/// The colour of each node in a picture of the fragments: the Tableau-10 colours by size (the
/// largest fragments get the first ones, so the main pieces are always distinct), nodes in no
/// fragment (crack nodes, fines) black.
pub fn fragment_colours(fragments: &Fragments) -> Vec<Rgb<u8>> {
    let mut order: Vec<usize> = (0..fragments.count()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(fragments.sizes[k]));
    let mut rank = vec![0usize; fragments.count()];
    for (r, &k) in order.iter().enumerate() {
        rank[k] = r;
    }
    fragments
        .label
        .iter()
        .map(|&l| match l {
            -1 => BLACK_PIXEL,
            k => {
                let c = colorous::TABLEAU10[rank[k as usize] % 10];
                Rgb([c.r, c.g, c.b])
            }
        })
        .collect()
}

/// The physical size of a picture, for its scale bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// The grid spacing `dx` (m).
    pub spacing: f64,
    /// The particle's diameter (m), written beside the bar (`None`: not written).
    pub diameter: Option<f64>,
}

/// What goes beside and below a field's picture.
#[derive(Debug, Clone, Default)]
pub struct Legend {
    /// The damage colour bar, 0 to 1, to the right.
    pub colour_bar: bool,
    /// A scale bar below.
    pub scale: Option<Scale>,
    /// A line of text below.
    pub note: Option<String>,
}

/// Width of the colour bar's margin (pixels).
const BAR_MARGIN: u32 = 80;
/// Height of the legend's band below the field (pixels).
const BAND: u32 = 60;

/// `text` drawn into `img` with its top left at `(x, y)`, in DejaVu Sans of `size` pixels.
pub(crate) fn draw_text(img: &mut RgbImage, text: &str, (x, y): (i32, i32), size: f64) {
    register_font();
    let dims = img.dimensions();
    let root = BitMapBackend::with_buffer(img, dims).into_drawing_area();
    // The font is registered, so drawing cannot fail; a label is not worth an error either way.
    let _ = root.draw(&Text::new(
        text.to_string(),
        (x, y),
        ("sans-serif", size).into_font().color(&BLACK),
    ));
    let _ = root.present();
}

/// `x` metres in millimetres, without trailing zeros (`10`, `2.5`, `0.05`).
pub(crate) fn millimetres(x: f64) -> String {
    let s = format!("{:.4}", x * 1e3);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.into()
    }
}

/// The longest of 1, 2, 5 times a power of ten that is at most `x` (> 0).
fn round_down_125(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&v| v <= x * (1.0 + 1e-9))
        .unwrap_or(p)
}

/// The damage colour bar: a `width` × `height` box at `(x, y)`, 1 at the top, 0 at the bottom,
/// each row in [`damage_colour`] (through `colour`, so a palette can snap it), framed in black.
pub(crate) fn paint_colour_bar(
    img: &mut RgbImage,
    (x, y): (u32, u32),
    (width, height): (u32, u32),
    colour: impl Fn(f64) -> Rgb<u8>,
) {
    // Inside the frame, rows 1 to height − 2: damage 1 at the top one, 0 at the bottom one.
    let inner = f64::from(height.saturating_sub(3).max(1));
    for dy in 1..height.saturating_sub(1) {
        let d = (1.0 - f64::from(dy - 1) / inner).clamp(0.0, 1.0);
        let c = colour(d);
        for dx in 0..width {
            img.put_pixel(x + dx, y + dy, c);
        }
    }
    for dx in 0..width {
        img.put_pixel(x + dx, y, BLACK_PIXEL);
        img.put_pixel(x + dx, y + height - 1, BLACK_PIXEL);
    }
    for dy in 0..height {
        img.put_pixel(x, y + dy, BLACK_PIXEL);
        img.put_pixel(x + width - 1, y + dy, BLACK_PIXEL);
    }
}

/// The tick marks and labels (0, 0.5, 1) of a colour bar painted by [`paint_colour_bar`].
pub(crate) fn label_colour_bar(
    img: &mut RgbImage,
    (x, y): (u32, u32),
    (width, height): (u32, u32),
    size: f64,
) {
    for (d, label) in [(1.0, "1"), (0.75, ""), (0.5, "0.5"), (0.25, ""), (0.0, "0")] {
        let ty = y + 1 + ((1.0 - d) * f64::from(height.saturating_sub(3))).round() as u32;
        let long = if label.is_empty() { 3 } else { 5 };
        for dx in 0..long {
            img.put_pixel(x + width + dx, ty, BLACK_PIXEL);
        }
        if !label.is_empty() {
            draw_text(
                img,
                label,
                ((x + width + 8) as i32, ty as i32 - (size * 0.55) as i32),
                size,
            );
        }
    }
}

/// `field` (a picture painted from `raster`) with its legend: the field at the top left,
/// pixel for pixel, the colour bar to its right, the scale bar and the note below.
pub fn with_legend(raster: &Raster, field: &RgbImage, legend: &Legend) -> RgbImage {
    let (fw, fh) = field.dimensions();
    let right = if legend.colour_bar { BAR_MARGIN } else { 0 };
    let below = if legend.scale.is_some() || legend.note.is_some() {
        BAND
    } else {
        0
    };
    let mut img = RgbImage::from_pixel(fw + right, fh + below, WHITE_PIXEL);
    image::imageops::replace(&mut img, field, 0, 0);
    if legend.colour_bar && fh >= 40 {
        let (x, y) = (fw + 12, 26);
        let size = (16, fh - y - 12);
        paint_colour_bar(&mut img, (x, y), size, damage_colour);
        label_colour_bar(&mut img, (x, y), size, 15.0);
        draw_text(&mut img, "damage", ((fw + 4) as i32, 4), 15.0);
    }
    if let Some(scale) = legend.scale {
        let px_per_m = raster.px_per_spacing / scale.spacing;
        let field_m = f64::from(fw) / px_per_m;
        let bar = round_down_125(0.3 * field_m);
        let len = (bar * px_per_m).round().max(1.0) as u32;
        let (x, y) = (12u32, fh + 10);
        let len = len.min(img.width().saturating_sub(x + 1));
        for dy in 0..5 {
            for dx in 0..len {
                img.put_pixel(x + dx, y + dy, BLACK_PIXEL);
            }
        }
        let mut label = format!("{} mm", millimetres(bar));
        if let Some(d) = scale.diameter {
            label.push_str(&format!("   (particle diameter D = {} mm)", millimetres(d)));
        }
        draw_text(&mut img, &label, ((x + len + 8) as i32, y as i32 - 6), 15.0);
    }
    if let Some(note) = &legend.note {
        draw_text(&mut img, note, (12, (fh + 32) as i32), 15.0);
    }
    img
}

/// The picture of a damage field with its colour bar (and its scale bar where `scale` is given).
pub fn damage_figure(lattice: &Lattice, damage: &[f64], scale: Option<Scale>) -> RgbImage {
    let raster = Raster::new(lattice, FILE_ACROSS, 2);
    let field = raster.paint(|n| damage_colour(damage[n]));
    let legend = Legend {
        colour_bar: true,
        scale,
        note: None,
    };
    with_legend(&raster, &field, &legend)
}

/// The picture of the fragments at the damage threshold `threshold` with their count (and a
/// scale bar where `scale` is given).
pub fn fragments_figure(
    lattice: &Lattice,
    fragments: &Fragments,
    threshold: f64,
    scale: Option<Scale>,
) -> RgbImage {
    let raster = Raster::new(lattice, FILE_ACROSS, 2);
    let colours = fragment_colours(fragments);
    let field = raster.paint(|n| colours[n]);
    let n = fragments.count();
    let legend = Legend {
        colour_bar: false,
        scale,
        note: Some(format!(
            "{n} fragment{} at the damage threshold T = {threshold}; black: in none (crack nodes, fines)",
            if n == 1 { "" } else { "s" }
        )),
    };
    with_legend(&raster, &field, &legend)
}

/// Height of the title's band above the pictures of [`side_by_side`] (pixels).
pub const TITLE_BAND: u32 = 34;
/// Gap between the pictures of [`side_by_side`] (pixels).
pub const SIDE_GAP: u32 = 24;

/// `left` and `right` side by side (tops aligned, `left` at `x = 0`, `right` at
/// `left.width() + SIDE_GAP`) under a [`TITLE_BAND`] holding `title`, on white.
pub fn side_by_side(left: &RgbImage, right: &RgbImage, title: &str) -> RgbImage {
    let w = left.width() + SIDE_GAP + right.width();
    let h = TITLE_BAND + left.height().max(right.height());
    let mut img = RgbImage::from_pixel(w, h, WHITE_PIXEL);
    image::imageops::replace(&mut img, left, 0, i64::from(TITLE_BAND));
    image::imageops::replace(
        &mut img,
        right,
        i64::from(left.width() + SIDE_GAP),
        i64::from(TITLE_BAND),
    );
    draw_text(&mut img, title, (12, 8), 17.0);
    img
}

/// Writes `img` as an 8-bit RGB PNG (atomically).
///
/// # Errors
/// I/O errors.
pub fn save_png(img: &RgbImage, path: &Path) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        let mut buf = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut buf), image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        w.write_all(&buf)
    })
}

/// The damage field, 0 (dark) to 1 (bright), colour map *inferno*, with its colour bar and a
/// scale bar (the lattice's spacing is the body's).
///
/// # Errors
/// I/O errors.
pub fn write_damage_png(path: &Path, lattice: &Lattice, damage: &[f64]) -> std::io::Result<()> {
    let scale = Scale {
        spacing: lattice.spacing,
        diameter: None,
    };
    save_png(&damage_figure(lattice, damage, Some(scale)), path)
}

/// Fragments (at the damage threshold `threshold`) in categorical colours, crack nodes
/// (damage ≥ T) and fines black, with their count and a scale bar.
///
/// # Errors
/// I/O errors.
pub fn write_fragments_png(
    path: &Path,
    lattice: &Lattice,
    fragments: &Fragments,
    threshold: f64,
) -> std::io::Result<()> {
    let scale = Scale {
        spacing: lattice.spacing,
        diameter: None,
    };
    save_png(
        &fragments_figure(lattice, fragments, threshold, Some(scale)),
        path,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bars_are_round_lengths() {
        assert_eq!(round_down_125(0.0031), 0.002);
        assert_eq!(round_down_125(0.0055), 0.005);
        assert_eq!(round_down_125(0.001), 0.001);
        assert_eq!(round_down_125(0.0199), 0.01);
        assert_eq!(millimetres(0.01), "10");
        assert_eq!(millimetres(0.0025), "2.5");
        assert_eq!(millimetres(5e-5), "0.05");
    }
}
