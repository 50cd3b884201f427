//! The shape of the crack in a broken disk: its main crack's path (length, tortuosity, how far
//! it strays from the loading axis), its branches and the cracks apart from it (docs/MODEL.md
//! §4). A pure function of the damage field, so a study's saved fields give it back for every
//! test without rerunning one.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::Serialize;

use crate::components::{Lattice, LatticeKind};

/// The crack pattern of one test. Lengths are in units of the disk's diameter `D` (or radius
/// `R`), positions in the plates' frame about the disk's centre, whose `y` axis is the loading
/// axis (the loaded diameter of a Brazilian test).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackPattern {
    /// Nodes with damage at or above the threshold.
    pub crack_nodes: usize,
    /// Nodes of the main crack: the largest connected set of crack nodes.
    pub main_crack_nodes: usize,
    /// Whether the main crack runs from plate to plate: from the cap `y ≥ 0.8·R` to the cap
    /// `y ≤ −0.8·R`. Its path is then the shortest route between the caps; otherwise the
    /// longest route through it.
    pub joins_plates: bool,
    /// Length of the main crack's path (its centreline) over `D`.
    pub main_crack_length_over_d: f64,
    /// Straight distance between the path's ends over `D`.
    pub main_crack_span_over_d: f64,
    /// Path length over the straight distance between its ends, over the path's part within
    /// `|y| ≤ 0.8·R` (1: a straight crack).
    pub tortuosity: f64,
    /// Mean distance of the path from the loading axis over `R` (weighted by path length),
    /// over its part within `|y| ≤ 0.8·R` (away from the plates' crushed zones).
    pub deviation_over_r: f64,
    /// Largest distance of that part of the path from the loading axis over `R`.
    pub max_deviation_over_r: f64,
    /// Angle between the main direction of that part of the path (its principal axis,
    /// weighted by length) and the loading axis (degrees, 0 to 90).
    pub angle_deg: f64,
    /// Parts of the main crack, away from the caps, that reach at least one horizon beyond its
    /// centreline's band.
    pub branches: usize,
    /// Other connected sets of crack nodes spanning at least two horizons.
    pub secondary_cracks: usize,
    /// The main crack's centreline, in units of `R` about the disk's centre in the plates'
    /// frame (not written to `summary.json`).
    #[serde(skip)]
    pub centreline: Vec<[f64; 2]>,
}

/// What [`crack_pattern`] reads: a disk's damage field and how its grid sits.
#[derive(Debug, Clone, Copy)]
pub struct CrackInput<'a> {
    /// The disk's grid (any spacing: lengths come out relative to the disk).
    pub lattice: &'a Lattice,
    /// Damage per node.
    pub damage: &'a [f64],
    /// Nodes at or above this damage are crack nodes (the fragments' threshold).
    pub threshold: f64,
    /// `(cos θ, sin θ)` of the grid's rotation relative to the plates.
    pub rotation: (f64, f64),
    /// Horizon over spacing: the band and branch lengths.
    pub horizon_over_dx: f64,
}

/// The crack pattern of a damage field; `None` without a crack node.
///
/// Crack nodes connect to their crack neighbours (8 on the square grid, the duals of the
/// fragments' 4; the 6 nearest on the triangular lattice, which is its own dual) into
/// connected sets, and the largest is the main crack. Its path is the shortest route through
/// it between the plates' caps (`|y| ≥ 0.8·R`) where it reaches both, else the longest route
/// through it (a double sweep: the farthest node from the node farthest from its centroid, then
/// the farthest from that one). Routes are measured on a finer graph than the crack's own:
/// nodes of the main crack within [`PATH_REACH`] spacings of each other, weighted by their
/// distance, so that the lattice's step metric does not lengthen them (a 6- or 8-neighbour
/// walk along a straight line overestimates it by up to 15% or 8% depending on its direction;
/// with every offset within 5 spacings, by at most 0.45% on the triangular lattice and 0.75% on
/// the square one). A shortest route hugs the inner edges of the damage band, so it is then
/// centred across the band (the centreline): lengths, distances and angles are the
/// centreline's, resolved to about a spacing, and smooth below about two horizons, the band's
/// width.
///
/// Branches: the main crack's nodes outside the caps and farther than two horizons from the
/// centreline, in connected sets reaching at least three horizons from it. Secondary cracks: the other crack
/// sets whose bounding box has a diagonal of at least two horizons.
pub fn crack_pattern(input: CrackInput<'_>) -> Option<CrackPattern> {
    let l = input.lattice;
    let n = l.cell.len();
    let dx = l.spacing;
    let is_crack: Vec<bool> = input.damage.iter().map(|&d| d >= input.threshold).collect();
    let crack_nodes = is_crack.iter().filter(|&&c| c).count();
    if crack_nodes == 0 || n == 0 {
        return None;
    }
    let (c, s) = input.rotation;
    let grid_pos: Vec<[f64; 2]> = l.cell.iter().map(|&q| l.position(q).to_array()).collect();
    let centre = grid_pos
        .iter()
        .fold([0.0; 2], |a, p| [a[0] + p[0], a[1] + p[1]]);
    let centre = [centre[0] / n as f64, centre[1] / n as f64];
    // Into the plates' frame: turn the grid's frame by +θ about the centre.
    let pos: Vec<[f64; 2]> = grid_pos
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - centre[0], p[1] - centre[1]);
            [c * x - s * y, s * x + c * y]
        })
        .collect();
    // One node per dx²: the disk's area is n·dx².
    let radius = (n as f64 / std::f64::consts::PI).sqrt() * dx;
    let diameter = 2.0 * radius;
    let h = input.horizon_over_dx * dx;

    let (component, sizes) = crack_components(l, &is_crack);
    let main = (0..sizes.len()).max_by_key(|&k| (sizes[k], Reverse(k)))?;
    let in_main = |v: usize| component[v] == main as i32;
    let main_nodes: Vec<usize> = (0..n).filter(|&v| in_main(v)).collect();

    let reach = reach_offsets(l.kind, PATH_REACH);
    let neighbours = |u: usize| {
        let [i, j] = l.cell[u];
        reach.iter().filter_map(move |&(di, dj, len)| {
            let v = l.node_at(i + di, j + dj)? as usize;
            Some((v, len * dx))
        })
    };
    let graph = |u: usize| neighbours(u).filter(|&(v, _)| in_main(v));

    let dist2 = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
    let cap = DEVIATION_ZONE * radius;
    let top: Vec<usize> = main_nodes
        .iter()
        .copied()
        .filter(|&v| pos[v][1] >= cap)
        .collect();
    let bottom: Vec<usize> = main_nodes
        .iter()
        .copied()
        .filter(|&v| pos[v][1] <= -cap)
        .collect();
    // A crack from plate to plate: the shortest route between the two caps. Otherwise the
    // longest route through the crack, by a double sweep.
    let joined = (!top.is_empty() && !bottom.is_empty()).then(|| {
        let (d, previous) = shortest_paths(n, &top, graph);
        let end = bottom
            .iter()
            .copied()
            .filter(|&v| d[v].is_finite())
            .min_by(|&a, &b| d[a].total_cmp(&d[b]).then(a.cmp(&b)))?;
        Some((end, previous))
    });
    let joins_plates = matches!(joined, Some(Some(_)));
    let (end_b, previous) = match joined.flatten() {
        Some(found) => found,
        None => {
            let centroid = main_nodes
                .iter()
                .fold([0.0; 2], |a, &v| [a[0] + pos[v][0], a[1] + pos[v][1]]);
            let m = main_nodes.len() as f64;
            let centroid = [centroid[0] / m, centroid[1] / m];
            let start = *main_nodes
                .iter()
                .max_by(|&&a, &&b| {
                    dist2(pos[a], centroid)
                        .total_cmp(&dist2(pos[b], centroid))
                        .then(b.cmp(&a))
                })
                .expect("the main crack has a node");
            let (d0, _) = shortest_paths(n, &[start], graph);
            let end_a = farthest(&main_nodes, &d0);
            let (da, previous) = shortest_paths(n, &[end_a], graph);
            (farthest(&main_nodes, &da), previous)
        }
    };
    let mut path = vec![end_b];
    while let Some(&p) = path.last() {
        match previous[p] {
            u32::MAX => break,
            q => path.push(q as usize),
        }
    }

    // The centreline. A shortest path hugs the inner edges of the damage band (a band some
    // horizons wide would read as offset and tilted by half its width), so each of its points
    // is moved across the path, never along it, to the centroid of the main crack's nodes
    // within two horizons, a few times over: the mean shift of a symmetric band ends on its
    // middle line.
    let r_c = CENTROID_REACH * h;
    let scan = reach_offsets(l.kind, (r_c + BAND * h) / dx);
    let mut centreline: Vec<[f64; 2]> = path.iter().map(|&u| pos[u]).collect();
    for _ in 0..CENTRING_STEPS {
        let previous = centreline.clone();
        let last = previous.len() - 1;
        for (k, &u) in path.iter().enumerate() {
            let (a, b) = (previous[k.saturating_sub(1)], previous[(k + 1).min(last)]);
            let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
            let t_len = (tx * tx + ty * ty).sqrt();
            if t_len == 0.0 {
                continue;
            }
            let (nx, ny) = (-ty / t_len, tx / t_len);
            let p = previous[k];
            let [i, j] = l.cell[u];
            let (mut sum, mut count) = ([0.0, 0.0], 0.0);
            for &(di, dj, _) in &scan {
                if let Some(v) = l.node_at(i + di, j + dj) {
                    let v = v as usize;
                    if in_main(v) && dist2(pos[v], p) <= r_c * r_c {
                        sum = [sum[0] + pos[v][0], sum[1] + pos[v][1]];
                        count += 1.0;
                    }
                }
            }
            if count > 0.0 {
                let shift = (sum[0] / count - p[0]) * nx + (sum[1] / count - p[1]) * ny;
                centreline[k] = [p[0] + shift * nx, p[1] + shift * ny];
            }
        }
    }
    let polyline_length = |pts: &[[f64; 2]]| {
        pts.windows(2)
            .map(|w| dist2(w[0], w[1]).sqrt())
            .sum::<f64>()
    };
    let length = polyline_length(&centreline);
    let (first, last) = (centreline[0], centreline[centreline.len() - 1]);
    let span = dist2(first, last).sqrt();

    // The shape is read away from the plates, whose crushed zones widen the crack's ends.
    let inner: Vec<[f64; 2]> = centreline
        .iter()
        .copied()
        .filter(|p| p[1].abs() <= DEVIATION_ZONE * radius)
        .collect();
    let (mut weighted, mut along, mut max_dev) = (0.0, 0.0, 0.0f64);
    // Length-weighted moments of the segments' midpoints, for the principal direction.
    let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in inner.windows(2) {
        let (p, q) = (w[0], w[1]);
        let seg = dist2(p, q).sqrt();
        weighted += seg * 0.5 * (p[0].abs() + q[0].abs());
        along += seg;
        let (mx, my) = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
        // A segment's own spread along itself, so that a single long one has a direction.
        let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
        sx += seg * mx;
        sy += seg * my;
        sxx += seg * (mx * mx + ex * ex / 12.0);
        syy += seg * (my * my + ey * ey / 12.0);
        sxy += seg * (mx * my + ex * ey / 12.0);
    }
    for p in &inner {
        max_dev = max_dev.max(p[0].abs());
    }
    let deviation = if along > 0.0 {
        weighted / along
    } else {
        max_dev
    };
    let inner_chord = match (inner.first(), inner.last()) {
        (Some(&a), Some(&b)) => dist2(a, b).sqrt(),
        _ => 0.0,
    };
    let angle_deg = if along > 0.0 {
        let (mx, my) = (sx / along, sy / along);
        let cxx = sxx / along - mx * mx;
        let cyy = syy / along - my * my;
        let cxy = sxy / along - mx * my;
        // The principal axis's angle to x, then its angle to the loading axis y.
        let phi = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        phi.sin().abs().acos().to_degrees()
    } else {
        0.0
    };

    // Branches: what of the main crack lies beyond the centreline's band.
    let off_line = |p: [f64; 2]| {
        centreline
            .windows(2)
            .map(|w| segment_distance(p, w[0], w[1]))
            .fold(dist2(p, first).sqrt(), f64::min)
    };
    let from_line: Vec<f64> = (0..n)
        .map(|v| if in_main(v) { off_line(pos[v]) } else { 0.0 })
        .collect();
    let band = BAND * h;
    // Away from the caps, where the plates crush the disk and the path ends.
    let beyond: Vec<bool> = (0..n)
        .map(|v| in_main(v) && from_line[v] > band && pos[v][1].abs() < cap)
        .collect();
    let (side, side_sizes) = crack_components(l, &beyond);
    let mut reach_of = vec![0.0f64; side_sizes.len()];
    for v in 0..n {
        if side[v] >= 0 {
            let r = &mut reach_of[side[v] as usize];
            *r = r.max(from_line[v]);
        }
    }
    let branches = reach_of.iter().filter(|&&r| r >= BRANCH_REACH * h).count();

    let mut boxes = vec![
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY
        ];
        sizes.len()
    ];
    for v in 0..n {
        if component[v] >= 0 {
            let b = &mut boxes[component[v] as usize];
            let p = pos[v];
            *b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
    }
    let secondary_cracks = boxes
        .iter()
        .enumerate()
        .filter(|&(k, b)| {
            k != main
                && ((b[2] - b[0]).powi(2) + (b[3] - b[1]).powi(2)).sqrt() >= SECONDARY_SPAN * h
        })
        .count();

    Some(CrackPattern {
        crack_nodes,
        main_crack_nodes: main_nodes.len(),
        joins_plates,
        main_crack_length_over_d: length / diameter,
        main_crack_span_over_d: span / diameter,
        tortuosity: if inner_chord > 0.0 {
            along / inner_chord
        } else {
            1.0
        },
        deviation_over_r: deviation / radius,
        max_deviation_over_r: max_dev / radius,
        angle_deg,
        branches,
        secondary_cracks,
        centreline: centreline
            .iter()
            .map(|p| [p[0] / radius, p[1] / radius])
            .collect(),
    })
}

/// The path's deviation is read within `|y| ≤ DEVIATION_ZONE·R`.
const DEVIATION_ZONE: f64 = 0.8;

/// The centreline's points move to the centroids of the crack nodes within this many horizons.
const CENTROID_REACH: f64 = 2.0;
/// How many times they do.
const CENTRING_STEPS: usize = 8;
/// Crack nodes within this many horizons of the centreline are its band.
const BAND: f64 = 2.0;
/// A branch reaches at least this many horizons from the centreline.
const BRANCH_REACH: f64 = 3.0;
/// A secondary crack's bounding box has a diagonal of at least this many horizons.
const SECONDARY_SPAN: f64 = 2.0;

/// Distance from `p` to the segment `a–b`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * ex).powi(2) + (p[1] - a[1] - t * ey).powi(2)).sqrt()
}

/// Reach of the path's graph (spacings): enough directions that the graph's metric is within
/// 1% of the Euclidean one in every direction, short against a crack's length.
const PATH_REACH: f64 = 5.0;

/// The crack neighbours of a node: the dual connectivity of the fragments' flood fill, so a
/// crack that separates two fragments is one connected set.
fn crack_neighbours(kind: LatticeKind) -> &'static [(i32, i32)] {
    match kind {
        LatticeKind::Square => &[
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (-1, -1),
            (1, -1),
            (-1, 1),
        ],
        LatticeKind::Triangular => kind.nearest(),
    }
}

/// Connected sets of the marked nodes through their crack neighbours.
fn crack_components(l: &Lattice, marked: &[bool]) -> (Vec<i32>, Vec<usize>) {
    super::fragments::connected_sets(l, marked, crack_neighbours(l.kind))
}

/// The grid offsets within `radius` spacings, with their lengths in spacings.
fn reach_offsets(kind: LatticeKind, radius: f64) -> Vec<(i32, i32, f64)> {
    let r = radius.ceil() as i32 + 1;
    let mut out = Vec::new();
    for dj in -r..=r {
        for di in -r..=r {
            let len = kind.offset_len(di, dj);
            if (di, dj) != (0, 0) && len <= radius {
                out.push((di, dj, len));
            }
        }
    }
    out
}

/// Dijkstra from `sources` over `edges`: each node's distance (infinite where unreached) and
/// its predecessor (`u32::MAX` for a source or an unreached node). Ties break by node index,
/// so the paths are the same on every run.
fn shortest_paths<I>(
    n: usize,
    sources: &[usize],
    edges: impl Fn(usize) -> I,
) -> (Vec<f64>, Vec<u32>)
where
    I: Iterator<Item = (usize, f64)>,
{
    let mut dist = vec![f64::INFINITY; n];
    let mut previous = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        dist[s] = 0.0;
        heap.push(Reverse((0u64, s)));
    }
    // Non-negative floats order as their bit patterns do.
    while let Some(Reverse((d_bits, u))) = heap.pop() {
        let d = f64::from_bits(d_bits);
        if d > dist[u] {
            continue;
        }
        for (v, w) in edges(u) {
            let nd = d + w;
            if nd < dist[v] {
                dist[v] = nd;
                previous[v] = u as u32;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    (dist, previous)
}

/// The node of `nodes` farthest along `dist` (the lowest index among ties).
fn farthest(nodes: &[usize], dist: &[f64]) -> usize {
    let mut best = nodes[0];
    for &v in nodes {
        if dist[v].is_finite() && dist[v] > dist[best] {
            best = v;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::disk_lattice;

    fn pattern(
        kind: LatticeKind,
        theta_deg: f64,
        crack: impl Fn([f64; 2]) -> bool,
    ) -> CrackPattern {
        let l = disk_lattice(kind, 128, 1.0);
        let (c, s) = (theta_deg.to_radians().cos(), theta_deg.to_radians().sin());
        let n = l.cell.len() as f64;
        let centre = l.cell.iter().fold([0.0; 2], |a, &q| {
            let p = l.position(q);
            [a[0] + p.x / n, a[1] + p.y / n]
        });
        let damage: Vec<f64> = l
            .cell
            .iter()
            .map(|&q| {
                let p = l.position(q);
                let (x, y) = (p.x - centre[0], p.y - centre[1]);
                let plates = [c * x - s * y, s * x + c * y];
                if crack(plates) { 1.0 } else { 0.0 }
            })
            .collect();
        crack_pattern(CrackInput {
            lattice: &l,
            damage: &damage,
            threshold: 0.5,
            rotation: (c, s),
            horizon_over_dx: 3.015,
        })
        .expect("a crack")
    }

    #[test]
    fn a_straight_diametral_band_is_straight_on_the_axis_at_any_grid_angle() {
        // A band four spacings wide along the loading axis, on grids turned by 0–45°: a
        // straight path from cap to cap on the axis, with no branch.
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            for theta in [0.0, 15.0, 30.0, 45.0] {
                let p = pattern(kind, theta, |q| q[0].abs() < 2.0);
                assert!(
                    (p.tortuosity - 1.0).abs() < 0.01,
                    "{kind:?} {theta}°: tortuosity {}",
                    p.tortuosity
                );
                // From cap to cap: 1.6·R of the 2·R diameter, less a node at each end.
                assert!(p.joins_plates, "{kind:?} {theta}°");
                assert!(
                    (p.main_crack_span_over_d - 0.8).abs() < 0.02,
                    "{kind:?} {theta}°: span {}",
                    p.main_crack_span_over_d
                );
                // Centred to within a spacing (1/64 R).
                assert!(p.deviation_over_r < 0.016, "{kind:?} {theta}°: {p:?}");
                assert!(p.angle_deg < 1.0, "{kind:?} {theta}°: {p:?}");
                assert_eq!(
                    (p.branches, p.secondary_cracks),
                    (0, 0),
                    "{kind:?} {theta}°"
                );
            }
        }
    }

    #[test]
    fn a_bent_crack_has_its_tortuosity_and_its_offset() {
        // Two straight legs from (0, ±R) to (a, 0), a = R/2: path 2·sqrt(R² + a²) = 2.236 R
        // over a chord of 2R, tortuosity 1.118; over |y| ≤ 0.8 R, |x| runs from 0.2·a to a,
        // mean 0.6·a = 0.3 R.
        let r = 64.0;
        let a = 0.5 * r;
        let leg = |q: [f64; 2]| {
            // Distance from the line through (0, ±r) and (a, 0).
            let (x, y) = (q[0], q[1].abs());
            ((r * x + a * y - a * r) / (r * r + a * a).sqrt()).abs() < 1.5
        };
        let p = pattern(LatticeKind::Triangular, 20.0, leg);
        assert!(
            (p.tortuosity - 1.118).abs() < 0.03,
            "tortuosity {}",
            p.tortuosity
        );
        assert!(
            (p.deviation_over_r - 0.3).abs() < 0.03,
            "deviation {}",
            p.deviation_over_r
        );
        assert!((p.max_deviation_over_r - 0.5).abs() < 0.04, "{p:?}");
    }

    #[test]
    fn branches_and_secondary_cracks_are_counted_apart() {
        // The diametral band, a side branch from its middle reaching R/2 to the right, and a
        // separate crack on the left: one branch, one secondary crack.
        let p = pattern(LatticeKind::Square, 0.0, |q| {
            let main = q[0].abs() < 1.5;
            let branch = q[1].abs() < 1.5 && q[0] > 0.0 && q[0] < 32.0;
            let apart = (q[1] - 20.0).abs() < 1.5 && q[0] < -20.0 && q[0] > -40.0;
            main || branch || apart
        });
        assert_eq!((p.branches, p.secondary_cracks), (1, 1), "{p:?}");
        assert!(p.tortuosity < 1.01, "{p:?}");
    }

    #[test]
    fn a_tilted_crack_reads_its_angle() {
        // A diameter at 30° to the loading axis.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let p = pattern(LatticeKind::Triangular, 0.0, |q| {
            (c * q[0] - s * q[1]).abs() < 2.0
        });
        assert!((p.angle_deg - 30.0).abs() < 1.5, "{p:?}");
        assert!(p.tortuosity < 1.01, "{p:?}");
    }
}
