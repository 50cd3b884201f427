//! Material and contact constants of a body.

use bevy_ecs::prelude::Component;

use crate::math::Real;

/// PMB material constants of a body.
#[derive(Component, Debug, Clone, Copy)]
pub struct Material {
    /// Young's modulus (Pa).
    pub youngs_modulus: Real,
    /// Density (kg/m³).
    pub density: Real,
    /// Micromodulus `c` (N/m⁶ per unit thickness).
    pub micromodulus: Real,
    /// Critical stretch `s0`.
    pub critical_stretch: Real,
    /// Horizon (m).
    pub horizon: Real,
}

/// How a body's nodes touch rigid plates.
#[derive(Component, Debug, Clone, Copy)]
pub struct ContactLaw {
    /// Penalty stiffness per node (N/m per unit thickness).
    pub stiffness: Real,
    /// Coulomb coefficient.
    pub friction: Real,
    /// Tangential regularization viscosity (kg/s per unit thickness).
    pub viscosity: Real,
    /// Contact distance of a node to a plate (m): half the grid spacing (where the body has no
    /// [`ContactRadii`]).
    pub radius: Real,
}

/// Per-node contact distances (m), where they differ from [`ContactLaw::radius`]: the nodes of a
/// disk's edge layer reach out to its circle ([`crate::scene::ContactSurface::Circle`]).
#[derive(Component, Debug, Clone, Default)]
pub struct ContactRadii(pub Vec<Real>);

/// The particle's geometry, for outputs that need its size.
#[derive(Component, Debug, Clone, Copy)]
pub struct Particle {
    /// Diameter `D` (m).
    pub diameter: Real,
    /// Grid spacing `dx` (m); every node stands for an area `dx²`.
    pub spacing: Real,
}
