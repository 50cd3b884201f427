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
///
/// Every node touching a plate carries a normal spring `stiffness` and a tangential spring
/// `tangential_stiffness` with a dashpot `viscosity` in parallel, the tangential force capped at
/// `friction·f_n` (Cundall & Strack's elastic–plastic Coulomb law: [`ContactLaw::tangential`]).
#[derive(Component, Debug, Clone, Copy)]
#[require(ContactSlip)]
pub struct ContactLaw {
    /// Penalty stiffness per node (N/m per unit thickness).
    pub stiffness: Real,
    /// Stiffness of the tangential spring per node (N/m per unit thickness); at most
    /// `stiffness`, so that the contact's highest frequency stays within the stable step's bound.
    pub tangential_stiffness: Real,
    /// Coulomb coefficient.
    pub friction: Real,
    /// Tangential dashpot in parallel with the tangential spring (kg/s per unit thickness).
    pub viscosity: Real,
    /// Contact distance of a node to a plate (m): half the grid spacing (where the body has no
    /// [`ContactRadii`]).
    pub radius: Real,
}

impl ContactLaw {
    /// The tangential force on a node in contact, its spring's new elongation, and whether it
    /// slides (the force at the Coulomb cap).
    ///
    /// `xi` is the spring's elongation along the plate's tangent before the step, `v_t` the
    /// node's velocity along the tangent relative to the plate over the step, `f_n > 0` the normal
    /// force. The spring stretches by `v_t·dt`; the trial force is `−k_t·ξ − η·v_t`. Beyond
    /// `μ·f_n` the node slides: the force is `μ·f_n` against the trial's sense, and the spring is
    /// set back to `k_t·|ξ| = μ·f_n` if it was longer. It is never lengthened: when the dashpot
    /// alone pushes the trial past the cap (a fast reversal), a spring that is set to the cap
    /// would store energy that no work put in.
    #[inline]
    pub fn tangential(&self, f_n: Real, v_t: Real, xi: Real, dt: Real) -> (Real, Real, bool) {
        let xi = xi + v_t * dt;
        let trial = -self.tangential_stiffness * xi - self.viscosity * v_t;
        let cap = self.friction * f_n;
        if trial.abs() <= cap {
            (trial, xi, false)
        } else {
            let limit = cap / self.tangential_stiffness;
            // `max`/`min` rather than `clamp`: a zero stiffness makes the limit NaN or infinite.
            (cap.copysign(trial), xi.max(-limit).min(limit), true)
        }
    }
}

/// Elongations `ξ` of the tangential contact springs of a body's nodes (m), one per node and
/// plate, node-major (`xi[i·plates + p]`, plates in entity order, the order of the contact
/// pass); zero where a node does not touch the plate. Sized by the first contact pass, once the
/// plates exist.
#[derive(Component, Debug, Clone, Default)]
pub struct ContactSlip {
    /// Plates per node.
    pub plates: usize,
    /// The elongations.
    pub xi: Vec<Real>,
}

/// Per-node contact distances (m), where they differ from [`ContactLaw::radius`]: the nodes of a
/// disk's edge layer reach out to its circle ([`crate::scene::ContactSurface::Circle`]), those of
/// a sphere's to its sphere ([`crate::dim3::Surface3::Sphere`]).
#[derive(Component, Debug, Clone, Default)]
pub struct ContactRadii(pub Vec<Real>);

impl ContactRadii {
    /// The contact distance of a node at distance `rho` from the centre of a round body of
    /// radius `r` on a lattice of spacing `dx`: a node within one spacing of the edge reaches
    /// out to radius `r + dx/2`, the others `dx/2`, so a plate meets the same round outline
    /// however the lattice is turned.
    pub fn to_outline(rho: Real, r: Real, dx: Real) -> Real {
        if rho > r - dx {
            r + 0.5 * dx - rho
        } else {
            0.5 * dx
        }
    }
}

/// The particle's geometry, for outputs that need its size.
#[derive(Component, Debug, Clone, Copy)]
pub struct Particle {
    /// Diameter `D` (m).
    pub diameter: Real,
    /// Grid spacing `dx` (m); every node stands for an area `dx²`.
    pub spacing: Real,
}
