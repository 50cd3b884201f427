//! What a scene implies before anything is built: the discretization, the bond constants, the
//! stable time step, the damping and contact coefficients, and the time scales of the test.

use std::f64::consts::PI;

use super::partial_area::{cell_reach, partial_area};
use super::{EdgeWeights, Fracture, Micromodulus, Scene, TimeStepSpec};
use crate::components::{LatticeKind, TRIANGULAR_PITCH};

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
    /// The lattice of the body.
    pub lattice: LatticeKind,
    /// Grid offsets `(di, dj)` of a node's family ([`family`]): those within the horizon, and
    /// with partial areas also those whose cell reaches into it.
    pub stencil: Vec<(i32, i32)>,
    /// The quadrature weight of each member of `stencil` (1 for a full cell).
    pub stencil_weights: Vec<f64>,
    /// Node mass `ρ·dx²` (kg per unit thickness).
    pub node_mass: f64,
    /// Bar wave speed `sqrt(E/ρ)` (m/s).
    pub bar_wave_speed: f64,
    /// Plane-stress P-wave speed `sqrt(E/(ρ(1−ν²)))` (m/s).
    pub wave_speed: f64,
    /// Penalty contact stiffness per node (N/m per unit thickness).
    pub contact_stiffness: f64,
    /// Tangential contact spring per node `k_t` (N/m per unit thickness), at most `k_c`.
    pub tangential_stiffness: f64,
    /// Tangential dashpot per node (kg/s per unit thickness): `viscosity` of the critical
    /// damping `2·sqrt(k_t·m)` of a node on its tangential spring.
    pub friction_viscosity: f64,
    /// Stability limit of the explicit step (s): `2/ω_max`, with `ω_max` the highest frequency of
    /// the grid's bonds ([`lattice_stiffness`]) and contact springs.
    pub dt_critical: f64,
    /// The Silling–Askari bound `sqrt(2m / (Σ_j k/|ξ_j| + k_c))` (s), which holds for any
    /// arrangement of bonds and is `1/1.67` of `dt_critical` on the reference grid.
    pub dt_silling_askari: f64,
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
        let lattice = scene.body.lattice();
        let members = family(lattice, hf, scene.material.edge_weights());
        let family = FamilyElasticity::new(lattice, &members, hf);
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
        // Silling & Askari (2005): dt < sqrt(2ρ / Σ_j c·V_j/|ξ_j|), i.e. sqrt(2m / Σ_j k/|ξ_j|), a
        // bound that holds for any arrangement of bonds. Reported for comparison only: the step
        // uses the grid's own limit, [`lattice_stiffness`] (README § The model).
        let spring_sum: f64 = members
            .iter()
            .map(|&((i, j), _)| k / (lattice.offset_len(i, j) * dx))
            .sum();
        // A foundation modulus `K = stiffness·E/D` (N/m² per unit thickness): a node's spring is
        // `K·dx`, so the contact arc under a given force does not depend on the resolution.
        let kc = scene.contact.stiffness * e * dx / scene.body.size();
        let kt = scene.contact.tangential_stiffness * kc;
        let dt_silling_askari = (2.0 * m / (spring_sum + kc)).sqrt();
        // Leapfrog is stable while ω_max·dt < 2. A contact adds `k_c·nnᵀ + k_t·ttᵀ` to its node's
        // block of the stiffness, whose largest eigenvalue is `kc` since `k_t ≤ k_c` (validated).
        let omega_max2 = (lattice_stiffness(lattice, &members) * k / dx + kc) / m;
        let dt_critical = 2.0 / omega_max2.sqrt();
        let dt = match scene.time_step {
            TimeStepSpec::Auto { safety } => safety * dt_critical,
            TimeStepSpec::Fixed(dt) => dt,
        };
        let bar = (e / rho).sqrt();
        let wave = (e / (rho * (1.0 - POISSON_RATIO * POISSON_RATIO))).sqrt();
        let omega0 = PI * bar / diameter;
        let splitting_load = 0.72 * e * s0 * diameter;
        let figures = crate::loading::Figures {
            facts: scene.loading_facts(),
            spacing: dx,
            dt,
            transit_time: diameter / wave,
            critical_stretch: s0,
            splitting_load,
        };
        let loading_time = scene.loading.spec().loading_time(&figures);
        Derived {
            spacing: dx,
            horizon: h,
            micromodulus: c,
            analytic_micromodulus: analytic_c,
            family,
            bond_stiffness: k,
            critical_stretch: s0,
            fracture_energy: g,
            lattice,
            stencil: members.iter().map(|&(o, _)| o).collect(),
            stencil_weights: members.iter().map(|&(_, w)| w).collect(),
            node_mass: m,
            bar_wave_speed: bar,
            wave_speed: wave,
            contact_stiffness: kc,
            tangential_stiffness: kt,
            friction_viscosity: scene.contact.viscosity * 2.0 * (kt * m).sqrt(),
            dt_critical,
            dt_silling_askari,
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
    /// The constants of `family` (offsets with their weights, [`family`]) at `horizon_factor`.
    pub fn new(kind: LatticeKind, family: &[((i32, i32), f64)], horizon_factor: f64) -> Self {
        let (mut s4, mut s22) = (0.0, 0.0);
        for &((i, j), w) in family {
            let l = kind.offset_len(i, j);
            let (x, y) = kind.offset(i, j);
            let (c, s) = (x / l, y / l);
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
/// [`EdgeWeights`]). Partial areas depend on the bond's direction too: [`family`] gives them.
pub fn edge_weight(length: f64, horizon_factor: f64, weights: EdgeWeights) -> f64 {
    match weights {
        EdgeWeights::Full | EdgeWeights::PartialArea => 1.0,
        EdgeWeights::Linear => {
            if (length - horizon_factor).abs() <= 0.5 {
                (horizon_factor + 0.5 - length).clamp(0.0, 1.0)
            } else {
                1.0
            }
        }
    }
}

/// The largest eigenvalue of a square grid's bond stiffness, in units of `k/dx` (`k` the stiffness
/// of an undamaged bond): `max_q λ_max(D(q))` over the Brillouin zone, with the dynamical matrix
/// `D(q) = Σ_j w_j/|ξ_j| · n_j n_jᵀ · (1 − cos q·ξ_j)` of the linearized pair forces
/// (`|ξ_j|` in spacings, `n_j` the bond's direction, `w_j` its edge weight).
///
/// It bounds every body cut from that grid, not just the infinite one: for displacements `x` of
/// a body's nodes, `xᵀK_body x` leaves out the bonds to missing nodes and the broken ones, and
/// weakened bonds only lower it, so `λ_max(K_body) ≤ λ_max(K_grid)`. It is `0.716 Σ_j 1/|ξ_j|` for
/// the 28-member family at 3.015 spacings, against the `Σ_j 1/|ξ_j|` behind the Silling–Askari
/// bound (which assumes every bond stretched at once by the worst possible pattern): a limit
/// `sqrt(2/0.716) = 1.67` times longer. The nearest-neighbour grid (factor 1) gives 4, the
/// `4K/m` of a mass-spring chain.
pub fn lattice_stiffness(kind: LatticeKind, family: &[((i32, i32), f64)]) -> f64 {
    // Each bond as its grid offset (the phase of a wave is `θ·(di, dj)` in grid coordinates, with
    // θ over [−π, π]² whatever the lattice) and its direction's projector.
    let bonds: Vec<[f64; 5]> = family
        .iter()
        .map(|&((i, j), w)| {
            let (x, y) = kind.offset(i, j);
            let l = kind.offset_len(i, j);
            let kappa = w / l;
            [
                f64::from(i),
                f64::from(j),
                kappa * x * x / (l * l),
                kappa * x * y / (l * l),
                kappa * y * y / (l * l),
            ]
        })
        .collect();
    let eig = |qx: f64, qy: f64| {
        let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
        for &[x, y, xx, xy, yy] in &bonds {
            let w = 1.0 - (qx * x + qy * y).cos();
            a += w * xx;
            b += w * xy;
            d += w * yy;
        }
        0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt()
    };
    // The square stencil is symmetric under x → −x and y → −y, so the quarter [0, π]² of the zone
    // holds every eigenvalue; a triangular one only under inversion, so the half [0, π] × [−π, π].
    // A coarse scan finds the peak; zooming in on it pins it to 1e-12.
    let n = 64;
    let h = PI / f64::from(n);
    let (lo_y, rows_y) = match kind {
        LatticeKind::Square => (0.0, n),
        LatticeKind::Triangular => (-PI, 2 * n),
    };
    let mut best = (0.0, 0.0, 0.0);
    for i in 0..=n {
        for j in 0..=rows_y {
            let (qx, qy) = (f64::from(i) * h, lo_y + f64::from(j) * h);
            let v = eig(qx, qy);
            if v > best.0 {
                best = (v, qx, qy);
            }
        }
    }
    let mut half = h;
    for _ in 0..40 {
        let (_, cx, cy) = best;
        for i in -4..=4 {
            for j in -4..=4 {
                let qx = (cx + f64::from(i) * half / 4.0).clamp(0.0, PI);
                let qy = (cy + f64::from(j) * half / 4.0).clamp(lo_y, PI);
                let v = eig(qx, qy);
                if v > best.0 {
                    best = (v, qx, qy);
                }
            }
        }
        half *= 0.5;
    }
    best.0
}

/// Grid offsets within `horizon_factor` spacings `dx` on the lattice `kind`, excluding the node
/// itself, row by row (`dj`, then `di`, ascending): the order of a node's neighbours in the
/// row-major numbering. A tiny tolerance keeps offsets exactly on the horizon (e.g. `(3, 0)` for
/// factor 3 on the square lattice).
pub fn stencil(kind: LatticeKind, horizon_factor: f64) -> Vec<(i32, i32)> {
    let r2 = horizon_factor * horizon_factor * (1.0 + 1e-12);
    let mut out = Vec::new();
    match kind {
        LatticeKind::Square => {
            let r = horizon_factor.floor() as i32 + 1;
            for dj in -r..=r {
                for di in -r..=r {
                    if (di, dj) != (0, 0) && f64::from(di * di + dj * dj) <= r2 {
                        out.push((di, dj));
                    }
                }
            }
        }
        LatticeKind::Triangular => {
            // Rows are a·√3/2 ≈ 0.93·dx apart and a row's offsets reach |di + dj/2|·a ≤ h.
            let r = (horizon_factor / TRIANGULAR_PITCH).floor() as i32 + 2;
            for dj in -r..=r {
                for di in -2 * r..=2 * r {
                    let (x, y) = kind.offset(di, dj);
                    if (di, dj) != (0, 0) && x * x + y * y <= r2 {
                        out.push((di, dj));
                    }
                }
            }
        }
    }
    out
}

/// A node's bond family on lattice `kind` at `horizon_factor`: each grid offset with its
/// quadrature weight, row by row in the order of [`stencil`]. With [`EdgeWeights::PartialArea`]
/// it holds every offset whose cell reaches into the horizon, weighted by the part inside; else
/// the stencil's offsets with the [`edge_weight`] of their length.
pub fn family(
    kind: LatticeKind,
    horizon_factor: f64,
    weights: EdgeWeights,
) -> Vec<((i32, i32), f64)> {
    match weights {
        EdgeWeights::PartialArea => stencil(kind, horizon_factor + cell_reach(kind))
            .into_iter()
            .filter_map(|(i, j)| {
                // Both ends of a bond must see the same weight bit for bit: take the one of
                // the offset with `dj > 0` (or `dj = 0`, `di > 0`).
                let (pi, pj) = if j > 0 || (j == 0 && i > 0) {
                    (i, j)
                } else {
                    (-i, -j)
                };
                let w = partial_area(kind, pi, pj, horizon_factor);
                (w > 1e-12).then_some(((i, j), w))
            })
            .collect(),
        EdgeWeights::Full | EdgeWeights::Linear => stencil(kind, horizon_factor)
            .into_iter()
            .map(|(i, j)| {
                (
                    (i, j),
                    edge_weight(kind.offset_len(i, j), horizon_factor, weights),
                )
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stencil_of_the_reference_horizon_has_28_members() {
        // r² ∈ {1, 2, 4, 5, 8, 9} within 3.015²: 4 + 4 + 4 + 8 + 4 + 4.
        assert_eq!(stencil(LatticeKind::Square, 3.015).len(), 28);
        assert_eq!(stencil(LatticeKind::Square, 1.0).len(), 4);
    }

    #[test]
    fn family_of_the_reference_horizon_is_stiffer_than_the_continuum() {
        // Quadrature of the 28-member family (hand sums in docs/VERIFICATION.md): C11 3.7% and
        // E 4.9% above the continuum, ν = 0.318.
        let f = FamilyElasticity::new(
            LatticeKind::Square,
            &family(LatticeKind::Square, 3.015, EdgeWeights::Full),
            3.015,
        );
        assert!((f.c11_ratio - 1.0371).abs() < 1e-3, "{f:?}");
        assert!((f.youngs_modulus_ratio - 1.0486).abs() < 1e-3, "{f:?}");
        assert!((f.poisson_ratio - 0.3182).abs() < 1e-3, "{f:?}");
    }

    #[test]
    fn the_nearest_neighbour_grid_has_the_mass_spring_chain_limit() {
        // Axial springs k/dx along x and y only: D(q) = diag(2(1 − cos qx), 2(1 − cos qy)),
        // largest 4 at q = (π, ·), so ω_max = 2·sqrt(k/(dx·m)) as for a chain of masses.
        let l = lattice_stiffness(
            LatticeKind::Square,
            &family(LatticeKind::Square, 1.0, EdgeWeights::Full),
        );
        assert!((l - 4.0).abs() < 1e-12, "{l}");
    }

    #[test]
    fn the_reference_grid_limit_is_the_zone_maximum() {
        // 0.71592·Σ1/|ξ| (Σ = 15.149 over the 28 bonds), from an independent scan of the zone at
        // 401² points (numpy); the Silling–Askari bound takes the factor as 1.
        let st = stencil(LatticeKind::Square, 3.015);
        let sum: f64 = st
            .iter()
            .map(|&(i, j)| 1.0 / f64::from(i * i + j * j).sqrt())
            .sum();
        let l = lattice_stiffness(
            LatticeKind::Square,
            &family(LatticeKind::Square, 3.015, EdgeWeights::Full),
        );
        assert!((l / sum - 0.71592).abs() < 2e-5, "{}", l / sum);
        // Every sampled wave vector stays at or below it.
        for i in 0..=50 {
            for j in 0..=50 {
                let (qx, qy) = (PI * f64::from(i) / 50.0, PI * f64::from(j) / 50.0);
                let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
                for &(x, y) in &st {
                    let (x, y) = (f64::from(x), f64::from(y));
                    let l2 = x * x + y * y;
                    let w = (1.0 - (qx * x + qy * y).cos()) / l2.sqrt();
                    (a, b, d) = (a + w * x * x / l2, b + w * x * y / l2, d + w * y * y / l2);
                }
                let lam = 0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt();
                assert!(lam <= l * (1.0 + 1e-12), "q = ({qx}, {qy}): {lam} > {l}");
            }
        }
    }

    /// `(C11(φ), C12(φ))` of a family in uniaxial strain along direction `φ`, up to a common
    /// factor: `Σ|ξ|cos⁴(θ−φ)` and `Σ|ξ|cos²(θ−φ)sin²(θ−φ)`.
    fn moduli_along(kind: LatticeKind, st: &[(i32, i32)], phi: f64) -> (f64, f64) {
        st.iter().fold((0.0, 0.0), |(a, b), &(i, j)| {
            let (x, y) = kind.offset(i, j);
            let l = (x * x + y * y).sqrt();
            let t = y.atan2(x) - phi;
            (a + l * t.cos().powi(4), b + l * (t.cos() * t.sin()).powi(2))
        })
    }

    #[test]
    fn triangular_family_is_elastically_isotropic() {
        // Shells at 1, √3, 2, √7 pitches (6 + 6 + 6 + 12) within 3.015·dx = 2.806 pitches.
        let st = stencil(LatticeKind::Triangular, 3.015);
        assert_eq!(st.len(), 30);
        let (c11, c12) = moduli_along(LatticeKind::Triangular, &st, 0.0);
        // Six-fold symmetry makes the 4th-order tensor isotropic: C11 = 3·C12 (ν = 1/3) and C11
        // the same along every direction, to rounding.
        assert!((c11 / (3.0 * c12) - 1.0).abs() < 1e-12, "{c11} vs 3·{c12}");
        for deg in [7.5, 15.0, 22.5, 30.0, 45.0, 83.0] {
            let (a, b) = moduli_along(LatticeKind::Triangular, &st, f64::to_radians(deg));
            assert!(
                (a / c11 - 1.0).abs() < 1e-12 && (b / c12 - 1.0).abs() < 1e-12,
                "{deg}°"
            );
        }
        let f = FamilyElasticity::new(
            LatticeKind::Triangular,
            &family(LatticeKind::Triangular, 3.015, EdgeWeights::Full),
            3.015,
        );
        assert!((f.poisson_ratio - 1.0 / 3.0).abs() < 1e-12 && (f.anisotropy - 1.0).abs() < 1e-12);
        // The square family, for contrast: C11 varies by 2.3% between 0° and 45°.
        let sq = stencil(LatticeKind::Square, 3.015);
        let (a0, _) = moduli_along(LatticeKind::Square, &sq, 0.0);
        let (a45, _) = moduli_along(LatticeKind::Square, &sq, f64::to_radians(45.0));
        assert!((a0 / a45 - 1.0).abs() > 0.02, "{a0} {a45}");
    }

    #[test]
    fn triangular_grid_limit_is_the_zone_maximum() {
        // An independent scan of the whole zone θ ∈ [−π, π]² in grid coordinates (the phase of
        // bond (di, dj) is θ₁·di + θ₂·dj on any Bravais lattice) never exceeds the refined
        // maximum and comes within 0.5% of it.
        for hf in [TRIANGULAR_PITCH, 3.015, 4.015] {
            let kind = LatticeKind::Triangular;
            let st = stencil(kind, hf);
            let l = lattice_stiffness(kind, &family(kind, hf, EdgeWeights::Full));
            let mut top: f64 = 0.0;
            let n = 120;
            for a in -n..=n {
                for b in -n..=n {
                    let (t1, t2) = (
                        PI * f64::from(a) / f64::from(n),
                        PI * f64::from(b) / f64::from(n),
                    );
                    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
                    for &(i, j) in &st {
                        let (x, y) = kind.offset(i, j);
                        let l2 = x * x + y * y;
                        let w = (1.0 - (t1 * f64::from(i) + t2 * f64::from(j)).cos()) / l2.sqrt();
                        (xx, xy, yy) = (
                            xx + w * x * x / l2,
                            xy + w * x * y / l2,
                            yy + w * y * y / l2,
                        );
                    }
                    let lam = 0.5 * (xx + yy) + (0.25 * (xx - yy) * (xx - yy) + xy * xy).sqrt();
                    assert!(
                        lam <= l * (1.0 + 1e-12),
                        "h = {hf}: θ = ({t1}, {t2}): {lam} > {l}"
                    );
                    top = top.max(lam);
                }
            }
            assert!(top > 0.995 * l, "h = {hf}: scan {top}, refined {l}");
        }
        // Nearest neighbours only (six springs of stiffness k/a): at the zone's edge midpoint M
        // (phases π, 0, π on the three bond directions) D = (2·2/a)·(e₁e₁ᵀ + e₃e₃ᵀ), whose
        // largest eigenvalue is 1.5, so the limit is 6/a (the corner K gives 4.5/a), in units of
        // k/dx with a = 1.0746·dx.
        let nn = lattice_stiffness(
            LatticeKind::Triangular,
            &family(LatticeKind::Triangular, TRIANGULAR_PITCH, EdgeWeights::Full),
        );
        assert!((nn - 6.0 / TRIANGULAR_PITCH).abs() < 1e-9, "{nn}");
    }

    #[test]
    fn partial_areas_follow_the_continuum_as_the_horizon_grows() {
        // Full cells: the family's E jumps by 0.86–1.13 of the continuum's as the horizon crosses
        // shells of neighbours. Cut cells: within 3.5% at every horizon from 2.5 to 5 spacings
        // on both lattices, and the weights of the neighbours sum to the horizon's area less the
        // node's own cell, πh²/dx² − 1.
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for hf in [2.5, 3.015, 3.3, 3.6, 4.015, 5.0] {
                let full = FamilyElasticity::new(kind, &family(kind, hf, EdgeWeights::Full), hf);
                lo = lo.min(full.youngs_modulus_ratio);
                hi = hi.max(full.youngs_modulus_ratio);
                let f = family(kind, hf, EdgeWeights::PartialArea);
                let e = FamilyElasticity::new(kind, &f, hf).youngs_modulus_ratio;
                assert!((e - 1.0).abs() < 0.035, "{kind:?} h = {hf}: E ratio {e}");
                let sum: f64 = f.iter().map(|&(_, w)| w).sum();
                assert!(
                    (sum - (PI * hf * hf - 1.0)).abs() < 1e-9,
                    "{kind:?} h = {hf}: Σw {sum}"
                );
            }
            assert!(hi - lo > 0.19, "{kind:?}: full-cell E from {lo} to {hi}");
        }
        // The triangular family at the reference horizon: 36 members (the shell at 3 pitches
        // joins with its slivers), still isotropic.
        let f = family(LatticeKind::Triangular, 3.015, EdgeWeights::PartialArea);
        assert_eq!(f.len(), 36);
        let e = FamilyElasticity::new(LatticeKind::Triangular, &f, 3.015);
        assert!((e.poisson_ratio - 1.0 / 3.0).abs() < 1e-12, "{e:?}");
    }
}
