//! `damage.png` and `fragments.png`: one square of pixels per node of a square grid; on a
//! triangular lattice each pixel takes the colour of the nearest node (hexagonal cells), in the
//! grid's frame.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::analysis::Fragments;
use crate::components::{Lattice, LatticeKind};
use crate::math::Vector;

/// Pixels per node: at least 2, and about 768 pixels across the image.
fn scale(lattice: &Lattice) -> u32 {
    (768 / lattice.size[0].max(lattice.size[1]).max(1)).max(2) as u32
}

fn paint(lattice: &Lattice, colour: impl Fn(usize) -> Rgb<u8>) -> RgbImage {
    if lattice.kind != LatticeKind::Square {
        return paint_nearest(lattice, colour);
    }
    let s = scale(lattice);
    let (w, h) = (lattice.size[0] as u32 * s, lattice.size[1] as u32 * s);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    for (n, c) in lattice.cell.iter().enumerate() {
        let px = (c[0] - lattice.min[0]) as u32 * s;
        // Image rows run downwards, grid rows upwards.
        let py = (lattice.size[1] as u32 - 1 - (c[1] - lattice.min[1]) as u32) * s;
        let rgb = colour(n);
        for dy in 0..s {
            for dx in 0..s {
                img.put_pixel(px + dx, py + dy, rgb);
            }
        }
    }
    img
}

/// Each pixel gets the colour of the node whose cell holds it (the nearest node within the
/// lattice's Voronoi cell), white outside the body.
fn paint_nearest(lattice: &Lattice, colour: impl Fn(usize) -> Rgb<u8>) -> RgbImage {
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
    let s = (768.0 / extent).max(2.0);
    let (w, h) = (
        ((hi.x - lo.x) * s).ceil() as u32,
        ((hi.y - lo.y) * s).ceil() as u32,
    );
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    // Half the nearest-neighbour distance: a pixel further from every node is outside the body.
    let reach2 = {
        let (x, y) = lattice.kind.offset(1, 0);
        0.36 * (x * x + y * y)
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
                img.put_pixel(px, py, colour(best.1 as usize));
            }
        }
    }
    img
}

fn save(img: &RgbImage, path: &Path) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        let mut buf = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut buf), image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        w.write_all(&buf)
    })
}

/// The damage field, 0 (dark) to 1 (bright), colour map *inferno*.
///
/// # Errors
/// I/O errors.
pub fn write_damage_png(path: &Path, lattice: &Lattice, damage: &[f64]) -> std::io::Result<()> {
    let img = paint(lattice, |n| {
        let c = colorous::INFERNO.eval_continuous(damage[n].clamp(0.0, 1.0));
        Rgb([c.r, c.g, c.b])
    });
    save(&img, path)
}

/// Fragments in categorical colours, crack nodes (damage ≥ T) black.
///
/// # Errors
/// I/O errors.
pub fn write_fragments_png(
    path: &Path,
    lattice: &Lattice,
    fragments: &Fragments,
) -> std::io::Result<()> {
    // Largest fragments get the first colours, so the main pieces are always distinct.
    let mut order: Vec<usize> = (0..fragments.count()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(fragments.sizes[k]));
    let mut rank = vec![0usize; fragments.count()];
    for (r, &k) in order.iter().enumerate() {
        rank[k] = r;
    }
    let img = paint(lattice, |n| match fragments.label[n] {
        -1 => Rgb([0, 0, 0]),
        k => {
            let c = colorous::TABLEAU10[rank[k as usize] % 10];
            Rgb([c.r, c.g, c.b])
        }
    });
    save(&img, path)
}
