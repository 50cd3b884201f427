//! What a scene implies before anything is built: the discretization, the bond constants, the
//! stable time step, the damping and contact coefficients, and the time scales of the test.

use std::f64::consts::PI;

use super::{Body, Fracture, Loading, Scene, TimeStepSpec};

/// Poisson's ratio of 2D bond-based PD with central forces.
pub const POISSON_RATIO: f64 = 1.0 / 3.0;

/// Quantities derived from a scene (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// Grid spacing `dx` (m).
    pub spacing: f64,
    /// Horizon `h` (m).
    pub horizon: f64,
    /// Micromodulus `c = 9E/(πh³)` (N/m⁶ per unit thickness).
    pub micromodulus: f64,
    /// Bond stiffness `k = c·dx⁴` of an undamaged bond (N per unit stretch).
    pub bond_stiffness: f64,
    /// Critical stretch `s0`.
    pub critical_stretch: f64,
    /// Fracture energy `G = 9Ehs0²/(4π)` (J/m²).
    pub fracture_energy: f64,
    /// Grid offsets `(di, dj)` of a node's family (all within the horizon).
    pub stencil: Vec<(i32, i32)>,
    /// Node mass `ρ·dx²` (kg per unit thickness).
    pub node_mass: f64,
    /// Bar wave speed `sqrt(E/ρ)` (m/s).
    pub bar_wave_speed: f64,
    /// Plane-stress P-wave speed `sqrt(E/(ρ(1−ν²)))` (m/s).
    pub wave_speed: f64,
    /// Penalty contact stiffness per node (N/m per unit thickness).
    pub contact_stiffness: f64,
    /// Tangential friction viscosity (kg/s per unit thickness).
    pub friction_viscosity: f64,
    /// Stability limit of the explicit step (s).
    pub dt_critical: f64,
    /// The time step used (s).
    pub dt: f64,
    /// Damping coefficient `γ` (1/s), force `−γ·m·v`.
    pub damping: f64,
    /// Time for a wave to cross the particle, `D / wave_speed` (s).
    pub transit_time: f64,
    /// Rough time to failure, `D·s0 / plate_speed` (s): the plate travel to the peak is of the
    /// order of `D·s0` for the Brazilian test.
    pub loading_time: Option<f64>,
}

impl Derived {
    /// Computes the derived quantities. Assumes the scene's values are individually in range
    /// (checked by [`Scene::validate`]).
    pub fn new(scene: &Scene) -> Derived {
        let Body::Disk { diameter, .. } = scene.body;
        let dx = scene.body.spacing();
        let hf = scene.body.horizon_factor();
        let h = hf * dx;
        let e = scene.material.youngs_modulus;
        let rho = scene.material.density;
        let c = 9.0 * e / (PI * h.powi(3));
        let (s0, g) = match scene.material.fracture {
            Fracture::Energy(g) => ((4.0 * PI * g / (9.0 * e * h)).sqrt(), g),
            Fracture::CriticalStretch(s0) => (s0, 9.0 * e * h * s0 * s0 / (4.0 * PI)),
        };
        let stencil = stencil(hf);
        let k = c * dx.powi(4);
        let m = rho * dx * dx;
        // Silling & Askari (2005): dt < sqrt(2ρ / Σ_j c·V_j/|ξ_j|), i.e. sqrt(2m / Σ_j k/|ξ_j|);
        // the contact spring adds its stiffness to the same diagonal.
        let spring_sum: f64 = stencil
            .iter()
            .map(|&(i, j)| k / (f64::from(i * i + j * j).sqrt() * dx))
            .sum();
        let kc = scene.contact.stiffness * e;
        let dt_critical = (2.0 * m / (spring_sum + kc)).sqrt();
        let dt = match scene.time_step {
            TimeStepSpec::Auto { safety } => safety * dt_critical,
            TimeStepSpec::Fixed(dt) => dt,
        };
        let bar = (e / rho).sqrt();
        let wave = (e / (rho * (1.0 - POISSON_RATIO * POISSON_RATIO))).sqrt();
        let omega0 = PI * bar / diameter;
        let loading_time = match scene.loading {
            Loading::Brazilian { plate_speed } => Some(diameter * s0 / plate_speed),
        };
        Derived {
            spacing: dx,
            horizon: h,
            micromodulus: c,
            bond_stiffness: k,
            critical_stretch: s0,
            fracture_energy: g,
            stencil,
            node_mass: m,
            bar_wave_speed: bar,
            wave_speed: wave,
            contact_stiffness: kc,
            friction_viscosity: scene.contact.viscosity * 2.0 * (kc * m).sqrt(),
            dt_critical,
            dt,
            damping: 2.0 * scene.damping.ratio * omega0,
            transit_time: diameter / wave,
            loading_time,
        }
    }
}

/// Grid offsets within `horizon_factor` spacings, excluding the node itself, in a fixed order.
/// A tiny tolerance keeps offsets exactly on the horizon (e.g. `(3, 0)` for factor 3).
pub fn stencil(horizon_factor: f64) -> Vec<(i32, i32)> {
    let r = horizon_factor.floor() as i32 + 1;
    let r2 = horizon_factor * horizon_factor * (1.0 + 1e-12);
    let mut out = Vec::new();
    for dj in -r..=r {
        for di in -r..=r {
            if (di, dj) != (0, 0) && f64::from(di * di + dj * dj) <= r2 {
                out.push((di, dj));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stencil_of_the_reference_horizon_has_28_members() {
        // r² ∈ {1, 2, 4, 5, 8, 9} within 3.015²: 4 + 4 + 4 + 8 + 4 + 4.
        assert_eq!(stencil(3.015).len(), 28);
        assert_eq!(stencil(1.0).len(), 4);
    }
}
