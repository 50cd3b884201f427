//! Nodal state of a body.

use bevy_ecs::prelude::Component;
use serde::{Deserialize, Serialize};

use crate::math::{Real, Vector};

/// Nodal state of one PD body, structure of arrays; index `i` is node `i` in every field.
#[derive(Component, Debug, Clone, Default)]
pub struct Nodes {
    /// Reference position (m).
    pub ref_pos: Vec<Vector>,
    /// Current position (m).
    pub pos: Vec<Vector>,
    /// Velocity (m/s).
    pub vel: Vec<Vector>,
    /// Force (N per unit thickness), rebuilt every step by the force, contact and damping systems.
    pub force: Vec<Vector>,
    /// Mass (kg per unit thickness).
    pub mass: Vec<Real>,
    /// The largest `|v|²` the last second half-kick left (NaN if a velocity is not finite): what
    /// the blow-up check reads instead of a pass of its own.
    pub max_speed2: Real,
}

impl Nodes {
    /// Nodes at rest at `ref_pos`, each of mass `mass`.
    pub fn at_rest(ref_pos: Vec<Vector>, mass: Real) -> Self {
        let n = ref_pos.len();
        Self {
            pos: ref_pos.clone(),
            ref_pos,
            vel: vec![Vector::ZERO; n],
            force: vec![Vector::ZERO; n],
            mass: vec![mass; n],
            max_speed2: 0.0,
        }
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// Whether the body has no node.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// The lattice a body is meshed on. Both are Bravais lattices with one node per area `dx²`
/// (`dx` the body's spacing), so a body has the same node count and horizon in spacings on
/// either; node `(i, j)` sits at `i·a₁ + j·a₂`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum LatticeKind {
    /// `a₁ = (dx, 0)`, `a₂ = (0, dx)`. Its bond family is elastically anisotropic (cubic: C11
    /// varies 2.3% with direction at `h = 3.015·dx`) and its fracture energy per unit crack length
    /// varies 5.5% on a 90° period, so strengths depend on how the grid is turned.
    Square,
    /// The triangular (hexagonal close-packed) lattice: `a₁ = (a, 0)`, `a₂ = (a/2, a·√3/2)` with
    /// `a = dx·sqrt(2/√3) ≈ 1.0746·dx`. Its 6-fold symmetry makes every bond family elastically
    /// isotropic in 2D, and the fracture energy per unit crack length varies on a 60° period
    /// (2.3% at `h = 3.015·dx`, 30 bonds per node).
    #[default]
    Triangular,
}

/// `sqrt(2/√3)`: the triangular lattice's nearest-neighbour distance in units of `dx`.
pub const TRIANGULAR_PITCH: Real = 1.074_569_931_823_542;

impl LatticeKind {
    /// The vector of grid offset `(di, dj)` in units of `dx`. Exact integers on the square
    /// lattice, so its lengths and directions are bit for bit those of the integer offsets.
    pub fn offset(self, di: i32, dj: i32) -> (Real, Real) {
        match self {
            LatticeKind::Square => (Real::from(di), Real::from(dj)),
            LatticeKind::Triangular => {
                let a = TRIANGULAR_PITCH;
                (
                    (Real::from(di) + 0.5 * Real::from(dj)) * a,
                    Real::from(dj) * (0.5 * 3.0f64.sqrt() * a),
                )
            }
        }
    }
    /// `|offset(di, dj)|` in units of `dx` (on the square lattice `sqrt(di² + dj²)` as the
    /// integer sum, so it is the same bits as before the lattice had a kind).
    pub fn offset_len(self, di: i32, dj: i32) -> Real {
        match self {
            LatticeKind::Square => Real::from(di * di + dj * dj).sqrt(),
            LatticeKind::Triangular => {
                let (x, y) = self.offset(di, dj);
                (x * x + y * y).sqrt()
            }
        }
    }
    /// The grid coordinates `(u, v)` (real-valued) of the point `(x, y)` given in units of `dx`:
    /// the inverse of [`LatticeKind::offset`].
    pub fn coords(self, x: Real, y: Real) -> (Real, Real) {
        match self {
            LatticeKind::Square => (x, y),
            LatticeKind::Triangular => {
                let a = TRIANGULAR_PITCH;
                let v = y / (0.5 * 3.0f64.sqrt() * a);
                (x / a - 0.5 * v, v)
            }
        }
    }
    /// The nearest neighbours of a node: the flood fill's connectivity. Four on the square
    /// lattice (a crack one node wide and diagonal still separates two fragments), six on the
    /// triangular one.
    pub fn nearest(self) -> &'static [(i32, i32)] {
        match self {
            LatticeKind::Square => &[(1, 0), (-1, 0), (0, 1), (0, -1)],
            LatticeKind::Triangular => &[(1, 0), (-1, 0), (0, 1), (0, -1), (-1, 1), (1, -1)],
        }
    }
    /// The name in outputs (`square`, `triangular`).
    pub fn name(self) -> &'static str {
        match self {
            LatticeKind::Square => "square",
            LatticeKind::Triangular => "triangular",
        }
    }
}

/// Where each node sits on the lattice that meshes its body: what the flood fill, the images
/// and the defect search need.
#[derive(Component, Debug, Clone)]
pub struct Lattice {
    /// Which lattice.
    pub kind: LatticeKind,
    /// Spacing `dx` (m): every node stands for an area `dx²`; node `i` is at
    /// `kind.offset(cell[i]) · dx` in the grid's frame.
    pub spacing: Real,
    /// Integer grid coordinates of each node.
    pub cell: Vec<[i32; 2]>,
    /// Smallest grid coordinate in each direction.
    pub min: [i32; 2],
    /// Grid extent in each direction (cells).
    pub size: [usize; 2],
    /// Dense map from grid cell (row-major from `min`) to node index, `u32::MAX` where none.
    pub index: Vec<u32>,
    /// `(cos θ, sin θ)` of the grid's rotation relative to the plates and defects (the frame
    /// the nodes' reference positions are in).
    pub rotation: (Real, Real),
}

impl Lattice {
    /// The node at grid cell `(i, j)`, if any.
    pub fn node_at(&self, i: i32, j: i32) -> Option<u32> {
        let (x, y) = (i - self.min[0], j - self.min[1]);
        if x < 0 || y < 0 || x as usize >= self.size[0] || y as usize >= self.size[1] {
            return None;
        }
        let n = self.index[y as usize * self.size[0] + x as usize];
        (n != u32::MAX).then_some(n)
    }
    /// The reference position of cell `(i, j)` in the grid's frame (m).
    pub fn position(&self, c: [i32; 2]) -> Vector {
        let (x, y) = self.kind.offset(c[0], c[1]);
        Vector::new(x, y) * self.spacing
    }
    /// The grid cells `(i0..=i1, j0..=j1)` whose nodes may lie within `reach` of the segment
    /// `a–b` (given in the plates' frame, m), clipped to the lattice: the box of the segment
    /// grown by `reach`, turned into the grid's frame and covered in grid coordinates.
    pub fn cells_near(&self, a: Vector, b: Vector, reach: Real) -> ([i32; 2], [i32; 2]) {
        let (c, s) = self.rotation;
        let to_grid = |p: Vector| Vector::new(c * p.x + s * p.y, -s * p.x + c * p.y);
        // The identity rotation gives back the same bits (c·x + 0·y = x), so no case of its own.
        let (a, b) = (to_grid(a), to_grid(b));
        let lo = a.min(b) - Vector::splat(reach);
        let hi = a.max(b) + Vector::splat(reach);
        let dx = self.spacing;
        let (mut u0, mut u1, mut v0, mut v1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in [(lo.x, lo.y), (hi.x, lo.y), (lo.x, hi.y), (hi.x, hi.y)] {
            let (u, v) = self.kind.coords(x / dx, y / dx);
            (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
        }
        let clip = |lo: f64, hi: f64, d: usize| {
            let (first, last) = (self.min[d], self.min[d] + self.size[d] as i32 - 1);
            (
                (lo.floor().max(f64::from(first))) as i32,
                (hi.ceil().min(f64::from(last))) as i32,
            )
        };
        let (i0, i1) = clip(u0, u1, 0);
        let (j0, j1) = clip(v0, v1, 1);
        ([i0, j0], [i1, j1])
    }
}
