//! The force loop's layout of a grid body's bonds.

use crate::math::Real;

/// Columns per segment of a row in the force loop, which holds a segment's per-bond forces of one
/// slot in row-local buffers (L1-resident) between computing and scattering them; also the unit
/// of the stiffnesses' layout ([`StencilBonds::k_at`]).
pub const SEGMENT: usize = 256;

/// The bonds of a body meshed by a square grid, laid out for the force loop: nodes are copied
/// into a rectangular grid padded by the horizon (cells outside the body are ghosts that never
/// move), so the neighbour in stencil slot `s` of cell `c` is always cell `c + offset[s]` and a
/// bond needs no neighbour index, only its stiffness. Each bond is held once: only the "positive"
/// half of the stencil (offsets `(di, dj)` with `dj > 0`, or `dj == 0` and `di > 0`; 14 of the 28
/// slots of the reference horizon) is kept, at the bond's lower cell, and the force loop adds the
/// bond's force to that cell and subtracts it from the neighbour. Stiffnesses (`f32`, zero for a
/// ghost or broken bond) are stored in the order the force loop reads them (see
/// [`StencilBonds::k_at`]): row by row, each row's span of body cells in segments of
/// [`SEGMENT`] columns, each segment slot by slot. One step then reads them as a single forward
/// stream, which the hardware prefetchers follow, instead of one short stream per slot and
/// segment from eighteen places 0.4 MB apart; and the ghost cells outside the rows' spans take no
/// room: 4 bytes per grid cell of the body and positive slot, instead of the 21 of each of its two
/// CSR half-bonds.
///
/// The CSR [`Bonds`](super::Bonds) stays the bond state of record; this is its mirror, updated by
/// [`Bonds::set_stiffness`](super::Bonds::set_stiffness) and [`Bonds::break_half`](super::Bonds::break_half).
#[derive(Debug, Clone, Default)]
pub struct StencilBonds {
    /// Arithmetic of the force loop.
    pub precision: Precision,
    /// Cells per padded row.
    pub width: usize,
    /// Padded rows.
    pub rows: usize,
    /// Padding (cells) on every side: at least the stencil's reach.
    pub pad: usize,
    /// Cell offset of each positive stencil slot (always `> 0`: the neighbour's cell comes later).
    pub slot_offset: Vec<isize>,
    /// `1/|ξ|` of each positive slot (1/m).
    pub slot_inv_len: Vec<Real>,
    /// Stiffness per positive slot and body cell (N per unit stretch), in the force loop's order
    /// ([`StencilBonds::k_at`]): one entry per bond.
    pub k: Vec<f32>,
    /// Where each padded row's stiffnesses start in `k` (`rows + 1` entries): row `r` holds
    /// `slots × span` of them, its span being `row_span[r]`.
    pub row_k: Vec<usize>,
    /// Cell of each node.
    pub cell_of_node: Vec<u32>,
    /// Columns `[first, last + 1)` of each padded row that hold nodes (empty for ghost rows):
    /// the loop skips the ghosts outside them.
    pub row_span: Vec<(u32, u32)>,
    /// Nodes of padded row `r`: `row_nodes[r]..row_nodes[r + 1]` (nodes are numbered in cell
    /// order), so copying positions into the grid is parallel by rows.
    pub row_nodes: Vec<u32>,
    /// Index into `k` of each CSR half-bond: both halves of a bond map to the same entry.
    pub k_index: Vec<u32>,
    /// Reference bond vector `ξ` of each positive slot (m), for the `f32` loop.
    pub slot_xi: Vec<[f32; 2]>,
    /// `|ξ|` of each positive slot (m), for the `f32` loop.
    pub slot_len: Vec<f32>,
    /// Reference position of each cell (m).
    pub x0: Vec<Real>,
    /// Reference position of each cell (m).
    pub y0: Vec<Real>,
    /// Scratch of the `f32` loop: cell displacements, forces and max stretches.
    pub scratch32: [Vec<f32>; 5],
    /// Scratch: cell positions (ghosts keep their reference position).
    pub x: Vec<Real>,
    /// Scratch: cell positions.
    pub y: Vec<Real>,
    /// Scratch: cell forces.
    pub fx: Vec<Real>,
    /// Scratch: cell forces.
    pub fy: Vec<Real>,
    /// Scratch: largest stretch of each cell's intact bonds.
    pub smax: Vec<Real>,
}

impl StencilBonds {
    /// Cells of the padded grid.
    pub fn cells(&self) -> usize {
        self.width * self.rows
    }

    /// The index in `k` of the bond in positive slot `slot` whose lower end is `cell`, which must
    /// lie in its row's span. Within a row, the span `[a, b)` is cut into segments of
    /// [`SEGMENT`] columns (the last one shorter); a segment of `m` columns starting at column
    /// `a + g·SEGMENT` holds its slots one after the other, `m` entries each.
    pub fn k_at(&self, slot: usize, cell: usize) -> usize {
        let (r, col) = (cell / self.width, cell % self.width);
        let (a, b) = (self.row_span[r].0 as usize, self.row_span[r].1 as usize);
        assert!(
            (a..b).contains(&col),
            "cell {cell} lies outside its row's span {a}..{b}"
        );
        let (g, q) = ((col - a) / SEGMENT, (col - a) % SEGMENT);
        let m = (b - a - g * SEGMENT).min(SEGMENT);
        self.row_k[r] + g * SEGMENT * self.slot_offset.len() + slot * m + q
    }

    /// `row_k` for these `row_span`s and `slots` positive slots.
    pub fn row_starts(row_span: &[(u32, u32)], slots: usize) -> Vec<usize> {
        let mut starts = Vec::with_capacity(row_span.len() + 1);
        starts.push(0);
        for &(a, b) in row_span {
            starts.push(starts.last().copied().unwrap_or(0) + slots * (b - a) as usize);
        }
        starts
    }

    /// Rotates the grid's reference frame by the angle of `(cos θ, sin θ)` about the origin, as
    /// the body's reference positions were: the `f32` loop measures displacements from these
    /// reference positions and needs them, and its bond vectors, in the body's frame, or the
    /// rotation itself would count as displacement (and cost `f32` precision).
    pub fn rotate(&mut self, (c, s): (Real, Real)) {
        let rot = |x: Real, y: Real| (c * x - s * y, s * x + c * y);
        for i in 0..self.x0.len() {
            (self.x0[i], self.y0[i]) = rot(self.x0[i], self.y0[i]);
            (self.x[i], self.y[i]) = rot(self.x[i], self.y[i]);
        }
        for xi in &mut self.slot_xi {
            let (a, b) = rot(Real::from(xi[0]), Real::from(xi[1]));
            *xi = [a as f32, b as f32];
        }
    }
}

/// Arithmetic of the force loop.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Precision {
    /// `f64` positions and sums.
    F64,
    /// `f32` displacements and sums, with the stretch computed from the displacement difference
    /// (`s = (2ξ·Δu + Δu²) / (|ξ|(|η| + |ξ|))`, no cancellation), so its relative error is that of
    /// `f32` (≈1e-7) whatever the strain; twice the SIMD lanes of `f64`.
    #[default]
    F32,
}
