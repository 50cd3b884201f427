//! Pictures of a body's fields, in the grid's frame: one square of pixels per node of a square
//! grid; on a triangular lattice each pixel takes the colour of the nearest node (hexagonal
//! cells). `damage.png` and `fragments.png` hold the field at the scale and in the colours they
//! always had, the loading plates drawn where they stand at the end as grey bands beside it
//! (which moves the field down by the top plate's band), and a legend beside and below: the
//! damage's colour bar, a scale bar, the fragment count. [`Raster`], [`damage_colour`],
//! [`fragment_colours`] and the legends are shared with `perigrain preview` and the movie.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::analysis::Fragments;
use crate::components::{Lattice, LatticeKind, Plate};
use crate::math::Vector;
use crate::plot::draw_text;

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
    /// The top left corner of the picture in the grid's frame (units of `dx`).
    corner: Vector,
    /// The grid spacing `dx` (m).
    spacing: f64,
    /// The grid's rotation `(cos θ, sin θ)` relative to the plates' frame.
    rotation: (f64, f64),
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
        // Each node's square of pixels is centred on it: the picture starts half a spacing
        // before the first column and above the top row.
        let corner = Vector::new(
            f64::from(lattice.min[0]) - 0.5,
            f64::from(lattice.min[1]) + lattice.size[1] as f64 - 0.5,
        );
        Raster {
            width: w,
            height: h,
            px_per_spacing: f64::from(s),
            node,
            corner,
            spacing: lattice.spacing,
            rotation: lattice.rotation,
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
            corner: Vector::new(lo.x, hi.y),
            spacing: dx,
            rotation: lattice.rotation,
        }
    }

    /// The node pixel `(x, y)` shows, if any.
    pub fn node(&self, x: u32, y: u32) -> Option<usize> {
        let n = self.node[y as usize * self.width as usize + x as usize];
        (n != u32::MAX).then_some(n as usize)
    }

    /// Where the point `p` (m, in the plates' frame, as the nodes' reference positions are) falls
    /// in the picture: pixels from its top left corner, the centre of pixel `(x, y)` at
    /// `(x + 0.5, y + 0.5)`.
    pub fn pixel_of(&self, p: Vector) -> (f64, f64) {
        let (c, s) = self.rotation;
        let g = Vector::new(c * p.x + s * p.y, -s * p.x + c * p.y) / self.spacing;
        (
            (g.x - self.corner.x) * self.px_per_spacing,
            (self.corner.y - g.y) * self.px_per_spacing,
        )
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

/// What goes around a field's picture.
#[derive(Debug, Clone, Default)]
pub struct Legend {
    /// The loading plates, drawn where they stand.
    pub plates: Vec<Plate>,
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

/// The grey of the loading plates: neither map has a neutral grey (inferno runs from black
/// through red to yellow, the fragments' Tableau-10 has none), so a plate never reads as a node.
pub const PLATE_GREY: Rgb<u8> = Rgb([160, 160, 160]);
/// Thickness of a plate's band (pixels).
pub const PLATE_BAND: f64 = 12.0;

/// A plate in a picture: the pixels within [`PLATE_BAND`] of its surface on its solid side,
/// across the body's extent along it (the plate is a half-plane: its width is the body's).
#[derive(Debug, Clone, Copy)]
pub struct PlateBand {
    /// A point of the surface (pixels of the field, as [`Raster::pixel_of`]).
    surface: (f64, f64),
    /// Unit normal into the body's side (pixels: y downwards).
    normal: (f64, f64),
    /// The body's extent along the tangent `(−n_y, n_x)`, from `surface` (pixels).
    across: (f64, f64),
}

impl PlateBand {
    /// The band of `plate` in the picture of `raster`.
    pub fn new(raster: &Raster, plate: &Plate) -> PlateBand {
        let surface = raster.pixel_of(plate.point);
        let tip = raster.pixel_of(plate.point + plate.normal * raster.spacing);
        let (nx, ny) = (tip.0 - surface.0, tip.1 - surface.1);
        let len = nx.hypot(ny);
        let normal = (nx / len, ny / len);
        let t = (-normal.1, normal.0);
        // A pixel reaches half its width past its centre along the tangent.
        let half = 0.5 * (t.0.abs() + t.1.abs());
        let mut across = (f64::INFINITY, f64::NEG_INFINITY);
        for y in 0..raster.height {
            for x in 0..raster.width {
                if raster.node(x, y).is_some() {
                    let a = (f64::from(x) + 0.5 - surface.0) * t.0
                        + (f64::from(y) + 0.5 - surface.1) * t.1;
                    across = (across.0.min(a - half), across.1.max(a + half));
                }
            }
        }
        if across.0 > across.1 {
            across = (0.0, 0.0);
        }
        PlateBand {
            surface,
            normal,
            across,
        }
    }

    /// Whether the band covers the point `q` (pixels of the field).
    pub fn covers(&self, q: (f64, f64)) -> bool {
        let (dx, dy) = (q.0 - self.surface.0, q.1 - self.surface.1);
        let depth = dx * self.normal.0 + dy * self.normal.1;
        let along = -dx * self.normal.1 + dy * self.normal.0;
        (-PLATE_BAND..0.0).contains(&depth) && (self.across.0..=self.across.1).contains(&along)
    }

    /// The band's corners (pixels of the field).
    fn corners(&self) -> [(f64, f64); 4] {
        let (n, s) = (self.normal, self.surface);
        let t = (-n.1, n.0);
        let at = |a: f64, d: f64| (s.0 + a * t.0 + d * n.0, s.1 + a * t.1 + d * n.1);
        [
            at(self.across.0, 0.0),
            at(self.across.1, 0.0),
            at(self.across.0, -PLATE_BAND),
            at(self.across.1, -PLATE_BAND),
        ]
    }
}

/// The margins (pixels: left, top, right, bottom) the bands need beyond the field's box.
fn margins(raster: &Raster, bands: &[PlateBand]) -> [u32; 4] {
    let (w, h) = (f64::from(raster.width), f64::from(raster.height));
    let (mut lo, mut hi) = ((0.0f64, 0.0f64), (w, h));
    for c in bands.iter().flat_map(PlateBand::corners) {
        lo = (lo.0.min(c.0), lo.1.min(c.1));
        hi = (hi.0.max(c.0), hi.1.max(c.1));
    }
    // Whole pixels, not one more for a rounding error's worth of band.
    let px = |v: f64| (v - 1e-6).ceil().max(0.0) as u32;
    [px(-lo.0), px(-lo.1), px(hi.0 - w), px(hi.1 - h)]
}

/// Where the field's top left corner is in a picture of [`with_legend`] with `plates`.
pub fn field_at(raster: &Raster, plates: &[Plate]) -> (u32, u32) {
    let bands: Vec<PlateBand> = plates.iter().map(|p| PlateBand::new(raster, p)).collect();
    let [left, top, ..] = margins(raster, &bands);
    (left, top)
}

/// `field` (a picture painted from `raster`) with its plates and legend: the field pixel for
/// pixel at [`field_at`] (the top left when no plate reaches past its top or left side), the
/// plates' bands around it, the colour bar to the right, the scale bar and the note below.
pub fn with_legend(raster: &Raster, field: &RgbImage, legend: &Legend) -> RgbImage {
    let (fw, fh) = field.dimensions();
    let bands: Vec<PlateBand> = legend
        .plates
        .iter()
        .map(|p| PlateBand::new(raster, p))
        .collect();
    let [left, top, right_band, bottom_band] = margins(raster, &bands);
    let (cw, ch) = (left + fw + right_band, top + fh + bottom_band);
    let right = if legend.colour_bar { BAR_MARGIN } else { 0 };
    let below = if legend.scale.is_some() || legend.note.is_some() {
        BAND
    } else {
        0
    };
    let mut img = RgbImage::from_pixel(cw + right, ch + below, WHITE_PIXEL);
    image::imageops::replace(&mut img, field, i64::from(left), i64::from(top));
    // The field shows the reference positions: where a plate has pressed into them, the nodes
    // stay in view and the band shows only around them.
    for y in 0..ch {
        for x in 0..cw {
            let (fx, fy) = (
                i64::from(x) - i64::from(left),
                i64::from(y) - i64::from(top),
            );
            let on_node = fx >= 0
                && fy >= 0
                && fx < i64::from(fw)
                && fy < i64::from(fh)
                && raster.node(fx as u32, fy as u32).is_some();
            let q = (fx as f64 + 0.5, fy as f64 + 0.5);
            if !on_node && bands.iter().any(|b| b.covers(q)) {
                img.put_pixel(x, y, PLATE_GREY);
            }
        }
    }
    if legend.colour_bar && fh >= 40 {
        let (x, y) = (cw + 12, top + 26);
        let size = (16, fh - 38);
        paint_colour_bar(&mut img, (x, y), size, damage_colour);
        label_colour_bar(&mut img, (x, y), size, 15.0);
        draw_text(&mut img, "damage", ((cw + 4) as i32, top as i32 + 4), 15.0);
    }
    if let Some(scale) = legend.scale {
        let px_per_m = raster.px_per_spacing / scale.spacing;
        let field_m = f64::from(fw) / px_per_m;
        let bar = round_down_125(0.3 * field_m);
        let len = (bar * px_per_m).round().max(1.0) as u32;
        let (x, y) = (12u32, ch + 10);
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
        draw_text(&mut img, note, (12, (ch + 32) as i32), 15.0);
    }
    img
}

/// The picture of a damage field with its colour bar and `plates` (and its scale bar where
/// `scale` is given).
pub fn damage_figure(
    lattice: &Lattice,
    damage: &[f64],
    scale: Option<Scale>,
    plates: &[Plate],
) -> RgbImage {
    let raster = Raster::new(lattice, FILE_ACROSS, 2);
    let field = raster.paint(|n| damage_colour(damage[n]));
    let legend = Legend {
        plates: plates.to_vec(),
        colour_bar: true,
        scale,
        note: None,
    };
    with_legend(&raster, &field, &legend)
}

/// The picture of the fragments at the damage threshold `threshold` with their count and
/// `plates` (and a scale bar where `scale` is given).
pub fn fragments_figure(
    lattice: &Lattice,
    fragments: &Fragments,
    threshold: f64,
    scale: Option<Scale>,
    plates: &[Plate],
) -> RgbImage {
    let raster = Raster::new(lattice, FILE_ACROSS, 2);
    let colours = fragment_colours(fragments);
    let field = raster.paint(|n| colours[n]);
    let n = fragments.count();
    let legend = Legend {
        plates: plates.to_vec(),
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
    let png = crate::plot::png_bytes(img).map_err(std::io::Error::other)?;
    super::write_atomic(path, |w| w.write_all(&png))
}

/// The damage field, 0 (dark) to 1 (bright), colour map *inferno*, with its colour bar, a
/// scale bar (the lattice's spacing is the body's) and the `plates`.
///
/// # Errors
/// I/O errors.
pub fn write_damage_png(
    path: &Path,
    lattice: &Lattice,
    damage: &[f64],
    plates: &[Plate],
) -> std::io::Result<()> {
    let scale = Scale {
        spacing: lattice.spacing,
        diameter: None,
    };
    save_png(&damage_figure(lattice, damage, Some(scale), plates), path)
}

/// Fragments (at the damage threshold `threshold`) in categorical colours, crack nodes
/// (damage ≥ T) and fines black, with their count, a scale bar and the `plates`.
///
/// # Errors
/// I/O errors.
pub fn write_fragments_png(
    path: &Path,
    lattice: &Lattice,
    fragments: &Fragments,
    threshold: f64,
    plates: &[Plate],
) -> std::io::Result<()> {
    let scale = Scale {
        spacing: lattice.spacing,
        diameter: None,
    };
    save_png(
        &fragments_figure(lattice, fragments, threshold, Some(scale), plates),
        path,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::disk_lattice;

    /// Turns `v` (grid's frame) into the plates' frame, as the spawn turns the nodes.
    fn turn(v: Vector, (c, s): (f64, f64)) -> Vector {
        Vector::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }

    #[test]
    fn a_reference_position_falls_on_its_own_node_in_the_picture() {
        // Turned by 30°, each node's reference position (plates' frame) maps to a pixel showing
        // that node: on the square grid to the centre of its square of pixels exactly (up to
        // rounding), on the triangular lattice to a pixel of its cell.
        let rotation = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            let mut lattice = disk_lattice(kind, 32, 2e-4);
            lattice.rotation = rotation;
            let raster = Raster::new(&lattice, 256, 2);
            for (n, &c) in lattice.cell.iter().enumerate() {
                let (x, y) = raster.pixel_of(turn(lattice.position(c), rotation));
                assert_eq!(
                    raster.node(x as u32, y as u32),
                    Some(n),
                    "{kind:?} node {n}"
                );
                if kind == LatticeKind::Square {
                    let s = raster.px_per_spacing;
                    let cx = (f64::from(c[0] - lattice.min[0]) + 0.5) * s;
                    let cy = (lattice.size[1] as f64 - f64::from(c[1] - lattice.min[1]) - 0.5) * s;
                    assert!((x - cx).abs() < 1e-9 && (y - cy).abs() < 1e-9, "node {n}");
                }
            }
        }
    }

    #[test]
    fn a_turned_plate_is_a_turned_band_beside_the_disk() {
        // The top plate of a disk on a grid turned by 30°: in the grid's frame it touches the
        // disk 30° from the picture's top, on the side away from the centre. A point just
        // outside the disk along that direction is in the band; one just inside is not; so is
        // a point further out than the band's thickness.
        let rotation = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let mut lattice = disk_lattice(LatticeKind::Square, 32, 2e-4);
        lattice.rotation = rotation;
        let raster = Raster::new(&lattice, 256, 2);
        let radius = 16.0 * 2e-4;
        let plate = Plate::new(Vector::new(0.0, radius), Vector::new(0.0, -1.0));
        let band = PlateBand::new(&raster, &plate);
        let px_per_m = raster.px_per_spacing / 2e-4;
        let along = |d: f64| raster.pixel_of(Vector::new(0.0, radius + d / px_per_m));
        assert!(band.covers(along(1.0)) && band.covers(along(PLATE_BAND - 1.0)));
        assert!(!band.covers(along(-1.0)) && !band.covers(along(PLATE_BAND + 1.0)));
        // The plate's contact point is turned 30° clockwise from the picture's top (the grid is
        // turned 30° anticlockwise from the plates).
        let (cx, cy) = raster.pixel_of(Vector::ZERO);
        let (x, y) = along(0.0);
        let angle = (x - cx).atan2(cy - y).to_degrees();
        assert!((angle - 30.0).abs() < 1e-9, "{angle}°");
        // The band reaches past the field's top: the margin holds it.
        let [left, top, right, bottom] = margins(&raster, &[band]);
        assert!(top > 0 && bottom == 0, "{left} {top} {right} {bottom}");
    }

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
