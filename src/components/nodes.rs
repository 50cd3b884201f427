//! Nodal state of a body.

use bevy_ecs::prelude::Component;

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

/// Where each node sits on the square grid that meshes its body: what the flood fill, the images
/// and the defect search need.
#[derive(Component, Debug, Clone)]
pub struct Lattice {
    /// Grid spacing `dx` (m); node `i` is at `cell[i] · dx` in the reference configuration.
    pub spacing: Real,
    /// Integer grid coordinates of each node.
    pub cell: Vec<[i32; 2]>,
    /// Smallest grid coordinate in each direction.
    pub min: [i32; 2],
    /// Grid extent in each direction (cells).
    pub size: [usize; 2],
    /// Dense map from grid cell (row-major from `min`) to node index, `u32::MAX` where none.
    pub index: Vec<u32>,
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
}
