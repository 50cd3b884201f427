//! What a scene implies before anything is built: the discretization, the bond constants, the
//! stable time step, the damping and contact coefficients, and the time scales of the test.

use std::f64::consts::PI;

use super::{EdgeWeights, Fracture, Loading, Micromodulus, Scene, TimeStepSpec};

/// Poisson's ratio of 2D bond-based PD with central forces.
pub const POISSON_RATIO: f64 = 1.0 / 3.0;

/// Quantities derived from a scene (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// Grid spacing `dx` (m).
    pub spacing: f64,
    /// Horizon `h` (m).
    pub horizon: f64,
    /// Micromodulus `c` (N/m⁶ per unit thickness): `9E/(πh³)`, times `E/E_family` when the scene
    /// asks for [`Micromodulus::Calibrated`].
    pub micromodulus: f64,
    /// The analytic micromodulus `9E/(πh³)`, whichever the scene uses.
    pub analytic_micromodulus: f64,
    /// Elastic constants of the discrete family under the analytic `c`, relative to the continuum.
    pub family: FamilyElasticity,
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
    /// Estimated time to failure (s): the plate travel to the peak over the plate speed. For the
    /// Brazilian test the travel is the disk's own compression, about `2·s0·D`, plus both contacts'
    /// (cushion) compression `2·a²/D`, with the contact half-width `a = (1.5·F·(D/2)/K)^(1/3)` of a
    /// foundation of modulus `K` under the force `F = 0.72·E·s0·D` (the splitting load of the
    /// defect-free disk, `σ_t ≈ 0.46·E·s0`, measured). Within 10% of the measured peak travel of
    /// `scenes/brazilian_intact.ron`; defects make the real test shorter.
    pub loading_time: Option<f64>,
    /// Splitting load of the defect-free disk, `0.72·E·s0·D` (N/m per unit thickness, with `D`
    /// the body's size): `σ_t ≈ 0.46·E·s0`, measured on `scenes/brazilian_intact.ron` (0.45 at
    /// 128 nodes per diameter, 0.40 at 256). What [`crate::scene::Approach::Fast`] slows down at.
    pub splitting_load: f64,
}

impl Derived {
    /// Computes the derived quantities. Assumes the scene's values are individually in range
    /// (checked by [`Scene::validate`]).
    pub fn new(scene: &Scene) -> Derived {
        let diameter = scene.body.size();
        let dx = scene.body.spacing();
        let hf = scene.body.horizon_factor();
        let h = hf * dx;
        let e = scene.material.youngs_modulus;
        let rho = scene.material.density;
        let analytic_c = 9.0 * e / (PI * h.powi(3));
        let stencil = stencil(hf);
        let family = FamilyElasticity::new(&stencil, hf, scene.material.edge_weights);
        let c = match scene.material.micromodulus {
            Micromodulus::Analytic => analytic_c,
            Micromodulus::Calibrated => analytic_c / family.youngs_modulus_ratio,
        };
        let (s0, g) = match scene.material.fracture {
            Fracture::Energy(g) => ((4.0 * PI * g / (9.0 * e * h)).sqrt(), g),
            Fracture::CriticalStretch(s0) => (s0, 9.0 * e * h * s0 * s0 / (4.0 * PI)),
        };
        let k = c * dx.powi(4);
        let m = rho * dx * dx;
        // Silling & Askari (2005): dt < sqrt(2ρ / Σ_j c·V_j/|ξ_j|), i.e. sqrt(2m / Σ_j k/|ξ_j|);
        // the contact spring adds its stiffness to the same diagonal.
        let spring_sum: f64 = stencil
            .iter()
            .map(|&(i, j)| k / (f64::from(i * i + j * j).sqrt() * dx))
            .sum();
        // A foundation modulus `K = stiffness·E/D` (N/m² per unit thickness): a node's spring is
        // `K·dx`, so the contact arc under a given force does not depend on the resolution.
        let kc = scene.contact.stiffness * e * dx / scene.body.size();
        let dt_critical = (2.0 * m / (spring_sum + kc)).sqrt();
        let dt = match scene.time_step {
            TimeStepSpec::Auto { safety } => safety * dt_critical,
            TimeStepSpec::Fixed(dt) => dt,
        };
        let bar = (e / rho).sqrt();
        let wave = (e / (rho * (1.0 - POISSON_RATIO * POISSON_RATIO))).sqrt();
        let omega0 = PI * bar / diameter;
        let splitting_load = 0.72 * e * s0 * diameter;
        let loading_time = match scene.loading {
            Loading::Brazilian { plate_speed, .. } => {
                let force = splitting_load;
                let k = scene.contact.stiffness * e / diameter;
                let travel = if k > 0.0 {
                    let a = (1.5 * force * 0.5 * diameter / k)
                        .cbrt()
                        .min(0.5 * diameter);
                    2.0 * s0 * diameter + 2.0 * a * a / diameter
                } else {
                    2.0 * s0 * diameter
                };
                Some(travel / plate_speed)
            }
            // Each grip moves at `grip_speed`: the strain reaches s0 after s0·L/(2v).
            Loading::Tension { grip_speed, .. } => Some(diameter * s0 / (2.0 * grip_speed)),
            // An impact has no loading rate to compare with the transit time.
            Loading::Pulse { .. } | Loading::Impact { .. } => None,
            Loading::Shear { shear_speed, .. } => scene
                .stop
                .max_plate_travel
                .map(|travel| travel / shear_speed),
        };
        Derived {
            spacing: dx,
            horizon: h,
            micromodulus: c,
            analytic_micromodulus: analytic_c,
            family,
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
            splitting_load,
        }
    }
}

/// Elastic constants of a square-grid family under the analytic micromodulus `c = 9E/(πh³)`, in
/// units of their continuum values, from the quadrature of the virial stress over the stencil
/// for a uniform strain: `C11 = (c/2)·Σ_j w_j|ξ_j|cos⁴θ_j·dx²` (continuum `9E/8`),
/// `C12 = (c/2)·Σ_j w_j|ξ_j|cos²θ_j sin²θ_j·dx²` (continuum `3E/8`), and in uniaxial stress along a
/// grid axis `E_family = C11 − C12²/C11`, `ν_family = C12/C11`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyElasticity {
    /// `C11` over its continuum value `9E/8` (uniaxial strain along a grid axis).
    pub c11_ratio: f64,
    /// `C12` over its continuum value `3E/8`.
    pub c12_ratio: f64,
    /// `E_family / E` (uniaxial stress along a grid axis).
    pub youngs_modulus_ratio: f64,
    /// `ν_family = C12/C11` (1/3 in the continuum).
    pub poisson_ratio: f64,
    /// Anisotropy `(C11 − C12)/(2·C66)` with `C66 = C12` (central forces): 1 if isotropic.
    pub anisotropy: f64,
}

impl FamilyElasticity {
    /// The constants of the family of `stencil` at `horizon_factor` with `weights`.
    pub fn new(stencil: &[(i32, i32)], horizon_factor: f64, weights: EdgeWeights) -> Self {
        let (mut s4, mut s22) = (0.0, 0.0);
        for &(i, j) in stencil {
            let l = f64::from(i * i + j * j).sqrt();
            let w = edge_weight(l, horizon_factor, weights);
            let (c, s) = (f64::from(i) / l, f64::from(j) / l);
            s4 += w * l * c.powi(4);
            s22 += w * l * c * c * s * s;
        }
        // In units of E with c = 9E/(πh³), dx = 1: C = (c/2)·S = 9/(2πh³)·S.
        let k = 9.0 / (2.0 * PI * horizon_factor.powi(3));
        let (c11, c12) = (k * s4, k * s22);
        FamilyElasticity {
            c11_ratio: c11 / (9.0 / 8.0),
            c12_ratio: c12 / (3.0 / 8.0),
            youngs_modulus_ratio: c11 - c12 * c12 / c11,
            poisson_ratio: c12 / c11,
            anisotropy: (c11 - c12) / (2.0 * c12),
        }
    }
}

/// The weight of a bond of length `length` (in spacings) at `horizon_factor` (see
/// [`EdgeWeights`]).
pub fn edge_weight(length: f64, horizon_factor: f64, weights: EdgeWeights) -> f64 {
    match weights {
        EdgeWeights::None => 1.0,
        EdgeWeights::Linear => {
            if (length - horizon_factor).abs() <= 0.5 {
                (horizon_factor + 0.5 - length).clamp(0.0, 1.0)
            } else {
                1.0
            }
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

    #[test]
    fn family_of_the_reference_horizon_is_stiffer_than_the_continuum() {
        // Quadrature of the 28-member family (hand sums in docs/VERIFICATION.md): C11 3.7% and
        // E 4.9% above the continuum, ν = 0.318.
        let f = FamilyElasticity::new(&stencil(3.015), 3.015, EdgeWeights::None);
        assert!((f.c11_ratio - 1.0371).abs() < 1e-3, "{f:?}");
        assert!((f.youngs_modulus_ratio - 1.0486).abs() < 1e-3, "{f:?}");
        assert!((f.poisson_ratio - 0.3182).abs() < 1e-3, "{f:?}");
    }
}
