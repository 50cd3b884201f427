//! Exact partial-area quadrature weights: the fraction of each neighbour's cell that lies inside
//! the horizon (Seleson 2014, "PA-AC"). A one-point quadrature that gives every node within the
//! horizon its full area and every other node none (the engine's `EdgeWeights::Full`) makes the
//! family's moduli, fracture energy and orientation response jump as the horizon crosses a shell
//! of neighbours; with the cut areas they follow the horizon smoothly.

use crate::components::{LatticeKind, TRIANGULAR_PITCH};

/// The node's own cell (its Voronoi cell, of area `dx²`) as a polygon around the origin, in units
/// of `dx`, counter-clockwise.
fn cell(kind: LatticeKind) -> Vec<(f64, f64)> {
    match kind {
        LatticeKind::Square => vec![(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)],
        LatticeKind::Triangular => {
            // Nearest neighbours lie at 0°, 60°, …; the hexagon's corners between them, at the
            // circumradius a/√3 of the lattice's equilateral triangles.
            let r = TRIANGULAR_PITCH / 3.0f64.sqrt();
            (0..6)
                .map(|k| {
                    let t = (30.0 + 60.0 * f64::from(k)).to_radians();
                    (r * t.cos(), r * t.sin())
                })
                .collect()
        }
    }
}

/// The signed area of triangle `(0, p, q)` that lies in the disk of radius `r` about the origin.
fn triangle_in_disk(p: (f64, f64), q: (f64, f64), r: f64) -> f64 {
    let d = (q.0 - p.0, q.1 - p.1);
    // |p + t·d|² = r²  ⇒  a t² + 2 b t + c = 0.
    let a = d.0 * d.0 + d.1 * d.1;
    let b = p.0 * d.0 + p.1 * d.1;
    let c = p.0 * p.0 + p.1 * p.1 - r * r;
    // The open interval of t inside the disk; empty when the line only touches it or misses.
    let disc = b * b - a * c;
    let (t1, t2) = if a > 0.0 && disc > 0.0 {
        let s = disc.sqrt();
        ((-b - s) / a, (-b + s) / a)
    } else {
        (f64::INFINITY, f64::INFINITY)
    };
    let mut cuts = vec![0.0];
    cuts.extend([t1, t2].into_iter().filter(|&t| t > 0.0 && t < 1.0));
    cuts.push(1.0);
    let at = |t: f64| (p.0 + t * d.0, p.1 + t * d.1);
    cuts.windows(2)
        .map(|w| {
            let (u, v) = (at(w[0]), at(w[1]));
            let mid = 0.5 * (w[0] + w[1]);
            let cross = u.0 * v.1 - u.1 * v.0;
            if mid > t1 && mid < t2 {
                0.5 * cross
            } else {
                0.5 * r * r * cross.atan2(u.0 * v.0 + u.1 * v.1)
            }
        })
        .sum()
}

/// The area of polygon `poly` (counter-clockwise) inside the disk of radius `r` about the origin.
fn polygon_in_disk(poly: &[(f64, f64)], r: f64) -> f64 {
    (0..poly.len())
        .map(|k| triangle_in_disk(poly[k], poly[(k + 1) % poly.len()], r))
        .sum()
}

/// The fraction of the cell of the node at offset `(di, dj)` inside the horizon of
/// `horizon_factor` spacings: 1 well inside, 0 well outside. Cells have area `dx²` on both
/// lattices.
pub fn partial_area(kind: LatticeKind, di: i32, dj: i32, horizon_factor: f64) -> f64 {
    let (x, y) = kind.offset(di, dj);
    let moved: Vec<(f64, f64)> = cell(kind).iter().map(|&(u, v)| (u + x, v + y)).collect();
    polygon_in_disk(&moved, horizon_factor).clamp(0.0, 1.0)
}

/// The largest distance from a node to a corner of its cell, in units of `dx`: offsets farther
/// than `h` plus this have no area inside the horizon.
pub fn cell_reach(kind: LatticeKind) -> f64 {
    match kind {
        LatticeKind::Square => 0.5 * 2.0f64.sqrt(),
        LatticeKind::Triangular => TRIANGULAR_PITCH / 3.0f64.sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn cells_have_unit_area() {
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            // A disk wider than the cell holds all of it.
            assert!((partial_area(kind, 0, 0, 10.0) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn weights_sum_to_the_horizon_area() {
        // Σ over all cells (the node's own included) of their area in the disk is the disk's area.
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            for hf in [1.3, 2.5, 3.015, 4.015] {
                let r = (hf / 0.9) as i32 + 3;
                let mut sum = 0.0;
                for dj in -r..=r {
                    for di in -2 * r..=2 * r {
                        sum += partial_area(kind, di, dj, hf);
                    }
                }
                assert!(
                    (sum - PI * hf * hf).abs() < 1e-9,
                    "{kind:?} {hf}: {sum} vs {}",
                    PI * hf * hf
                );
            }
        }
    }

    #[test]
    fn a_cell_cut_through_its_centre_is_about_half_in() {
        // The cell at (3, 0) with the horizon through its centre: the arc bulges outwards by
        // ~1/(8h) of the cell, so a little under half is inside.
        let w = partial_area(LatticeKind::Square, 3, 0, 3.0);
        assert!((w - 0.5).abs() < 0.02, "{w}");
    }
}
