//! `movie.gif` (`output.movie: Some(N)`): the damage field and the force–displacement curve
//! through a test, a frame at every multiple of `N` steps and one at the last state.
//!
//! While the run steps, [`FrameLog`] appends each frame's state to `movie.frames`: a header, then
//! per frame its step, time, displacement and force and one byte of damage per node
//! (`round(255·d)`). Nothing is kept in memory, and the curve's axes can span the whole test:
//! once the run has ended, [`write_movie`] draws the frames from that file into the GIF, one at a
//! time, and the run deletes the file. The log is flushed to disk before each checkpoint, so a
//! run resumed from its checkpoint at step `S` keeps the frames up to `S`, drops any written
//! after it, and appends the rest: its movie is the straight run's, byte for byte.
//!
//! GIF, written with the `gif` crate: one global palette of 255 colours (128 levels of the
//! damage map's *inferno*, 64 greys, and the curve's and the marker's blends with white), each
//! frame only the rectangle that changed since the previous one, its unchanged pixels
//! transparent: on the default test the first frame takes 10 kB, the others about 1 kB while the
//! disk loads and 2–4 kB while it breaks. The frames' pixels are snapped to the palette, so
//! nothing is dithered, and the file's bytes depend only on the frames. A comment extension
//! before each frame says its step (`perigrain step 700`).

use std::borrow::Cow;
use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{self, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;

use image::{Rgb, RgbImage};
use plotters::prelude::*;

use super::images::{Raster, damage_colour, label_colour_bar, paint_colour_bar};
use crate::components::Lattice;
use crate::plot::{draw_text, register_font, style_mesh};
use crate::resources::ForceSample;

/// The movie, in the run's output folder.
pub const MOVIE_FILE: &str = "movie.gif";
/// The frames of a running test, in the run's output folder (deleted once the movie is written).
pub const FRAMES_FILE: &str = "movie.frames";

/// Frame size (pixels): the damage map and its colour bar on the left half, the curve on the right.
pub const FRAME_SIZE: (u32, u32) = (640, 320);
/// Width of the left half.
const LEFT: u32 = 320;
/// The damage map's box: pixels across, and its top left corner.
const MAP: u32 = 256;
const MAP_AT: (u32, u32) = (10, 44);
/// The colour bar's top left corner and size.
const BAR_AT: (u32, u32) = (276, 44);
const BAR_SIZE: (u32, u32) = (12, 256);
/// Delay of each frame (12.5 frames/s, as `src/scene/warnings.rs` counts them) and of the last
/// one, which holds the end state (centiseconds).
const DELAY: u16 = 8;
const LAST_DELAY: u16 = 250;

const MAGIC: &[u8; 8] = b"PGFRAMES";
const VERSION: u32 = 1;
/// Bytes of the header (magic, version, nodes, interval) and of a frame's numbers.
const HEADER: u64 = 8 + 4 + 8 + 8;
const FRAME_HEAD: u64 = 4 * 8;

/// Levels of the damage map's colours.
const LEVELS: usize = 128;
/// The palette's transparent entry: a pixel that did not change since the previous frame.
const TRANSPARENT: u8 = 255;
/// The curve's and the marker's colours (Tableau blue and red).
const CURVE: RGBColor = RGBColor(31, 119, 180);
const MARKER: RGBColor = RGBColor(214, 39, 40);

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message)
}

/// A frame's numbers: its step, time (s), displacement (m) and force (N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameHead {
    /// Step.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// The loading's displacement (m), as in `force.csv`.
    pub displacement: f64,
    /// The loading's force (N per m of thickness), as in `force.csv`.
    pub force: f64,
}

/// The frames of a running test, appended to [`FRAMES_FILE`].
#[derive(Debug)]
pub struct FrameLog {
    file: BufWriter<File>,
    nodes: usize,
    every: u64,
    frames: u64,
    last_step: Option<u64>,
}

impl FrameLog {
    /// A new log of a body of `nodes` nodes, a frame every `every` steps (any earlier file at
    /// `path` is replaced).
    ///
    /// # Errors
    /// I/O errors.
    pub fn create(path: &Path, nodes: usize, every: u64) -> io::Result<FrameLog> {
        let mut file = BufWriter::new(File::create(path)?);
        file.write_all(MAGIC)?;
        file.write_all(&VERSION.to_le_bytes())?;
        file.write_all(&(nodes as u64).to_le_bytes())?;
        file.write_all(&every.to_le_bytes())?;
        Ok(FrameLog {
            file,
            nodes,
            every,
            frames: 0,
            last_step: None,
        })
    }

    /// The log a run killed after its checkpoint at `step` left at `path`, with the frames of
    /// the steps up to `step` (`every`, `2·every`, …), any later ones dropped.
    ///
    /// # Errors
    /// Why the frames cannot be kept (no file, another body or interval, frames missing): the
    /// caller starts a new log.
    pub fn resume(path: &Path, nodes: usize, every: u64, step: u64) -> Result<FrameLog, String> {
        let name = path.display();
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot open {name}: {e}"))?;
        let (n, e) = read_header(&mut file).map_err(|e| format!("{name}: {e}"))?;
        if (n, e) != (nodes as u64, every) {
            return Err(format!(
                "{name} holds frames of {n} nodes every {e} steps, not of {nodes} every {every}"
            ));
        }
        let record = FRAME_HEAD + nodes as u64;
        let len = file
            .metadata()
            .map_err(|e| format!("cannot read {name}: {e}"))?
            .len();
        let whole = len.saturating_sub(HEADER) / record;
        let keep = step / every;
        if whole < keep {
            return Err(format!(
                "{name} holds {whole} frame(s), not the {keep} up to step {step}"
            ));
        }
        for k in 0..keep {
            let at = HEADER + k * record;
            let mut b = [0u8; 8];
            file.seek(SeekFrom::Start(at))
                .and_then(|_| file.read_exact(&mut b))
                .map_err(|e| format!("cannot read {name}: {e}"))?;
            if u64::from_le_bytes(b) != (k + 1) * every {
                return Err(format!(
                    "{name}: frame {k} is not at step {}",
                    (k + 1) * every
                ));
            }
        }
        let end = HEADER + keep * record;
        file.set_len(end)
            .and_then(|()| file.seek(SeekFrom::Start(end)).map(|_| ()))
            .map_err(|e| format!("cannot truncate {name}: {e}"))?;
        Ok(FrameLog {
            file: BufWriter::new(file),
            nodes,
            every,
            frames: keep,
            last_step: (keep > 0).then(|| keep * every),
        })
    }

    /// The interval (steps).
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Frames so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Step of the last frame, if any.
    pub fn last_step(&self) -> Option<u64> {
        self.last_step
    }

    /// Appends the frame of `head` with its damage per node.
    ///
    /// # Errors
    /// I/O errors; a field of another length is a bug.
    pub fn push(&mut self, head: FrameHead, damage: &[f64]) -> io::Result<()> {
        assert_eq!(damage.len(), self.nodes, "one damage value per node");
        for v in [
            head.step.to_le_bytes(),
            head.time.to_le_bytes(),
            head.displacement.to_le_bytes(),
            head.force.to_le_bytes(),
        ] {
            self.file.write_all(&v)?;
        }
        let bytes: Vec<u8> = damage
            .iter()
            .map(|&d| (d.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        self.file.write_all(&bytes)?;
        self.frames += 1;
        self.last_step = Some(head.step);
        Ok(())
    }

    /// Flushes the frames to disk: before a checkpoint, so that a checkpoint on disk implies
    /// its frames are.
    ///
    /// # Errors
    /// I/O errors.
    pub fn sync(&mut self) -> io::Result<()> {
        self.file.flush()?;
        self.file.get_ref().sync_data()
    }

    /// Flushes and closes the log.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(mut self) -> io::Result<()> {
        self.file.flush()
    }
}

fn read_header(file: &mut impl Read) -> io::Result<(u64, u64)> {
    let mut h = [0u8; HEADER as usize];
    file.read_exact(&mut h)?;
    if &h[..8] != MAGIC {
        return Err(invalid("not a perigrain frames file".into()));
    }
    let word = |at: usize| u64::from_le_bytes(h[at..at + 8].try_into().expect("8 bytes"));
    let version = u32::from_le_bytes(h[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(invalid(format!(
            "frames file version {version}, this perigrain writes {VERSION}"
        )));
    }
    Ok((word(12), word(20)))
}

/// The movie's palette: [`LEVELS`] levels of the damage colours, greys, the curve's and the
/// marker's blends with white and with each other, then the transparent entry.
struct Palette {
    colours: Vec<[u8; 3]>,
    nearest: HashMap<[u8; 3], u8>,
}

impl Palette {
    fn new() -> Palette {
        let blend = |a: [u8; 3], b: [u8; 3], t: f64| -> [u8; 3] {
            std::array::from_fn(|i| {
                (f64::from(a[i]) + t * (f64::from(b[i]) - f64::from(a[i]))).round() as u8
            })
        };
        let (white, curve, marker) = ([255; 3], rgb(CURVE), rgb(MARKER));
        let mut colours: Vec<[u8; 3]> = (0..LEVELS)
            .map(|k| damage_colour(k as f64 / (LEVELS - 1) as f64).0)
            .collect();
        colours.extend((0..64).map(|k| [(k * 255 / 63) as u8; 3]));
        colours.extend((1..=32).map(|k| blend(white, curve, f64::from(k) / 32.0)));
        colours.extend((1..=24).map(|k| blend(white, marker, f64::from(k) / 24.0)));
        colours.extend((1..=7).map(|k| blend(curve, marker, f64::from(k) / 8.0)));
        assert_eq!(colours.len(), usize::from(TRANSPARENT));
        Palette {
            colours,
            nearest: HashMap::new(),
        }
    }

    /// The GIF's global colour table: the colours, then black for the transparent entry.
    fn table(&self) -> Vec<u8> {
        let mut t: Vec<u8> = self.colours.iter().flatten().copied().collect();
        t.extend([0, 0, 0]);
        t
    }

    /// The colour of damage `d`, snapped to its level.
    fn damage(&self, d: f64) -> Rgb<u8> {
        let level = (d.clamp(0.0, 1.0) * (LEVELS - 1) as f64).round() as usize;
        Rgb(self.colours[level])
    }

    /// The entry nearest to `c` (the first of equals).
    fn index(&mut self, c: [u8; 3]) -> u8 {
        let colours = &self.colours;
        *self.nearest.entry(c).or_insert_with(|| {
            let d2 = |p: &[u8; 3]| -> i32 {
                (0..3)
                    .map(|i| (i32::from(p[i]) - i32::from(c[i])).pow(2))
                    .sum()
            };
            let mut best = (i32::MAX, 0u8);
            for (k, p) in colours.iter().enumerate() {
                let d = d2(p);
                if d < best.0 {
                    best = (d, k as u8);
                }
            }
            best.1
        })
    }
}

fn rgb(c: RGBColor) -> [u8; 3] {
    [c.0, c.1, c.2]
}

/// A unit for values up to `max` in magnitude: the largest of `units` that `max` reaches.
fn unit(max: f64, units: &[(f64, &'static str)]) -> (f64, &'static str) {
    units
        .iter()
        .rev()
        .find(|(u, _)| max >= *u)
        .copied()
        .unwrap_or(units[0])
}

/// A tick label on an axis spanning `range`: as many decimals as a fifth of the span needs.
fn tick(v: f64, range: (f64, f64)) -> String {
    let step = (range.1 - range.0) / 5.0;
    let decimals = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    } else {
        0
    };
    format!("{v:.decimals$}")
}

/// A time in µs, ms or s.
fn time_label(t: f64) -> String {
    if t < 1e-3 {
        format!("{:.2} µs", t * 1e6)
    } else if t < 1.0 {
        format!("{:.3} ms", t * 1e3)
    } else {
        format!("{t:.4} s")
    }
}

/// The curve's axes, fixed over the whole movie: from the history and every frame's point.
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    x_unit: (f64, &'static str),
    y_unit: (f64, &'static str),
}

impl Axes {
    fn new(samples: &[ForceSample], heads: &[FrameHead]) -> Axes {
        let points = samples
            .iter()
            .map(|s| (s.displacement, s.force))
            .chain(heads.iter().map(|h| (h.displacement, h.force)))
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x, mut y) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
        for (px, py) in points {
            x = (x.0.min(px), x.1.max(px));
            y = (y.0.min(py), y.1.max(py));
        }
        let x_unit = unit(
            x.0.abs().max(x.1.abs()),
            &[(1e-6, "µm"), (1e-3, "mm"), (1.0, "m")],
        );
        let y_unit = unit(
            y.0.abs().max(y.1.abs()),
            &[(1.0, "N/m"), (1e3, "kN/m"), (1e6, "MN/m"), (1e9, "GN/m")],
        );
        let span = |(lo, hi): (f64, f64), u: f64| {
            let (lo, hi) = (lo / u, hi / u);
            if hi - lo <= 0.0 {
                (0.0, 1.0)
            } else {
                let pad = 0.04 * (hi - lo);
                (if lo < 0.0 { lo - pad } else { lo }, hi + pad)
            }
        };
        Axes {
            x: span(x, x_unit.0),
            y: span(y, y_unit.0),
            x_unit,
            y_unit,
        }
    }

    /// The curve up to `head`'s step and a marker at its point, on the right half of `img`.
    fn draw(
        &self,
        img: &mut RgbImage,
        samples: &[ForceSample],
        head: &FrameHead,
    ) -> io::Result<()> {
        register_font();
        let err = |e: &dyn std::fmt::Display| io::Error::other(format!("drawing a frame: {e}"));
        let root = BitMapBackend::with_buffer(img, FRAME_SIZE).into_drawing_area();
        let (_, right) = root.split_horizontally(LEFT);
        let mut chart = ChartBuilder::on(&right)
            .margin_top(40)
            .margin_right(18)
            .margin_bottom(6)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(self.x.0..self.x.1, self.y.0..self.y.1)
            .map_err(|e| err(&e))?;
        let (x_tick, y_tick) = (|v: &f64| tick(*v, self.x), |v: &f64| tick(*v, self.y));
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(format!("displacement ({})", self.x_unit.1))
            .y_desc(format!("force ({})", self.y_unit.1))
            .x_labels(5)
            .y_labels(5)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .bold_line_style(RGBColor(210, 210, 210));
        style_mesh(&mut mesh, 11, 12).draw().map_err(|e| err(&e))?;
        let (xu, yu) = (self.x_unit.0, self.y_unit.0);
        let now = (head.displacement / xu, head.force / yu);
        let curve: Vec<(f64, f64)> = samples
            .iter()
            .take_while(|s| s.step < head.step)
            .map(|s| (s.displacement / xu, s.force / yu))
            .chain(std::iter::once(now))
            .collect();
        chart
            .draw_series(LineSeries::new(curve, CURVE.stroke_width(2)))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Circle::new(now, 4, MARKER.filled())))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))
    }
}

/// Draws the frames of one movie.
struct Frames<'a> {
    raster: Raster,
    map_at: (u32, u32),
    axes: Axes,
    samples: &'a [ForceSample],
    palette: Palette,
}

impl Frames<'_> {
    /// The frame of `head` with the damage bytes `damage`, as palette indices.
    fn draw(&mut self, head: &FrameHead, damage: &[u8]) -> io::Result<Vec<u8>> {
        let (w, h) = FRAME_SIZE;
        let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
        let (ox, oy) = self.map_at;
        for y in 0..self.raster.height {
            for x in 0..self.raster.width {
                if let Some(n) = self.raster.node(x, y) {
                    let d = f64::from(damage[n]) / 255.0;
                    img.put_pixel(ox + x, oy + y, self.palette.damage(d));
                }
            }
        }
        let palette = &self.palette;
        paint_colour_bar(&mut img, BAR_AT, BAR_SIZE, |d| palette.damage(d));
        label_colour_bar(&mut img, BAR_AT, BAR_SIZE, 11.0);
        draw_text(&mut img, "damage", (BAR_AT.0 as i32 - 22, 26), 12.0);
        draw_text(
            &mut img,
            &format!("step {}   t = {}", head.step, time_label(head.time)),
            (10, 8),
            14.0,
        );
        draw_text(&mut img, "force–displacement", (LEFT as i32 + 70, 8), 14.0);
        self.axes.draw(&mut img, self.samples, head)?;
        Ok(img
            .pixels()
            .map(|p| self.palette.index(p.0))
            .collect::<Vec<u8>>())
    }
}

/// The GIF frame that turns `prev` (none: the first frame) into `cur`: the rectangle of the
/// pixels that changed, the unchanged ones in it transparent (one transparent pixel if none did).
fn delta<'a>(prev: Option<&[u8]>, cur: &'a [u8], delay: u16) -> gif::Frame<'a> {
    let (w, h) = (FRAME_SIZE.0 as usize, FRAME_SIZE.1 as usize);
    let frame = gif::Frame {
        delay,
        dispose: gif::DisposalMethod::Keep,
        ..gif::Frame::default()
    };
    let Some(prev) = prev else {
        return gif::Frame {
            width: w as u16,
            height: h as u16,
            buffer: Cow::Borrowed(cur),
            ..frame
        };
    };
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if cur[y * w + x] != prev[y * w + x] {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    if x0 > x1 {
        return gif::Frame {
            width: 1,
            height: 1,
            transparent: Some(TRANSPARENT),
            buffer: Cow::Owned(vec![TRANSPARENT]),
            ..frame
        };
    }
    let mut buffer = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
    for y in y0..=y1 {
        for x in x0..=x1 {
            let k = y * w + x;
            buffer.push(if cur[k] == prev[k] {
                TRANSPARENT
            } else {
                cur[k]
            });
        }
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: (x1 - x0 + 1) as u16,
        height: (y1 - y0 + 1) as u16,
        transparent: Some(TRANSPARENT),
        buffer: Cow::Owned(buffer),
        ..frame
    }
}

/// Writes the movie of the frames in `frames` (a [`FrameLog`]'s file) to `movie` (atomically):
/// each frame the body's damage (`lattice`, in the grid's frame) and the curve of `samples`
/// (the run's force history) up to the frame's step. Returns the frames written.
///
/// # Errors
/// I/O errors; a frames file of another body.
pub fn write_movie(
    frames: &Path,
    movie: &Path,
    lattice: &Lattice,
    samples: &[ForceSample],
) -> io::Result<u64> {
    let mut file = BufReader::new(File::open(frames)?);
    let (nodes, _) = read_header(&mut file)?;
    if nodes != lattice.cell.len() as u64 {
        return Err(invalid(format!(
            "{}: frames of {nodes} nodes, the body has {}",
            frames.display(),
            lattice.cell.len()
        )));
    }
    let record = FRAME_HEAD + nodes;
    let count = file.get_ref().metadata()?.len().saturating_sub(HEADER) / record;
    let mut heads = Vec::with_capacity(count as usize);
    for k in 0..count {
        file.seek(SeekFrom::Start(HEADER + k * record))?;
        let mut b = [0u8; FRAME_HEAD as usize];
        file.read_exact(&mut b)?;
        let word = |i: usize| <[u8; 8]>::try_from(&b[8 * i..8 * i + 8]).expect("8 bytes");
        heads.push(FrameHead {
            step: u64::from_le_bytes(word(0)),
            time: f64::from_le_bytes(word(1)),
            displacement: f64::from_le_bytes(word(2)),
            force: f64::from_le_bytes(word(3)),
        });
    }
    let raster = Raster::new(lattice, MAP, 0);
    let map_at = (
        MAP_AT.0 + (MAP - raster.width.min(MAP)) / 2,
        MAP_AT.1 + (MAP - raster.height.min(MAP)) / 2,
    );
    let mut draw = Frames {
        raster,
        map_at,
        axes: Axes::new(samples, &heads),
        samples,
        palette: Palette::new(),
    };
    let table = draw.palette.table();
    let gif_err = |e: gif::EncodingError| io::Error::other(format!("encoding the GIF: {e}"));
    super::write_atomic(movie, |w| {
        let (fw, fh) = (FRAME_SIZE.0 as u16, FRAME_SIZE.1 as u16);
        let mut enc = gif::Encoder::new(w, fw, fh, &table).map_err(gif_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
        let mut prev: Option<Vec<u8>> = None;
        let mut damage = vec![0u8; nodes as usize];
        for (k, head) in heads.iter().enumerate() {
            file.seek(SeekFrom::Start(HEADER + k as u64 * record + FRAME_HEAD))?;
            file.read_exact(&mut damage)?;
            let cur = draw.draw(head, &damage)?;
            let delay = if k + 1 == heads.len() {
                LAST_DELAY
            } else {
                DELAY
            };
            let comment = format!("perigrain step {}", head.step);
            enc.write_raw_extension(gif::Extension::Comment.into(), &[comment.as_bytes()])
                .map_err(gif_err)?;
            enc.write_frame(&delta(prev.as_deref(), &cur, delay))
                .map_err(gif_err)?;
            prev = Some(cur);
        }
        enc.into_inner().map_err(gif_err)?;
        Ok(())
    })?;
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_holds_the_damage_levels_exactly() {
        let mut p = Palette::new();
        for k in 0..LEVELS {
            let c = p.damage(k as f64 / (LEVELS - 1) as f64);
            assert_eq!(usize::from(p.index(c.0)), k);
        }
        assert_eq!(p.index([255, 255, 255]), p.index([254, 255, 255]));
        assert_eq!(p.table().len(), 768);
    }

    #[test]
    fn a_frame_holds_only_what_changed() {
        let (w, h) = (FRAME_SIZE.0 as usize, FRAME_SIZE.1 as usize);
        let a = vec![3u8; w * h];
        let mut b = a.clone();
        b[10 * w + 20] = 4;
        b[12 * w + 25] = 5;
        let f = delta(Some(&a), &b, DELAY);
        assert_eq!((f.left, f.top, f.width, f.height), (20, 10, 6, 3));
        assert_eq!(f.buffer[0], 4);
        assert_eq!(f.buffer[2 * 6 + 5], 5);
        assert_eq!(f.buffer[1], TRANSPARENT);
        let same = delta(Some(&a), &a, DELAY);
        assert_eq!((same.width, same.height), (1, 1));
        let first = delta(None, &a, DELAY);
        assert_eq!(
            (
                first.width as usize,
                first.height as usize,
                first.transparent
            ),
            (w, h, None)
        );
    }
}
