//! The stable time step of a 3D body: its lattice's own limit, from a scan of the Brillouin zone
//! (the 3D counterpart of the 2D engine's `lattice_stiffness`), and the Silling–Askari bound
//! beside it.
//!
//! Leapfrog (velocity Verlet) is stable while `ω_max·dt < 2`, `ω_max²` the largest eigenvalue of
//! `M⁻¹K` for the linearized bond forces: bond `ij` adds the block `k_ij/|ξ_ij|·n nᵀ` (`n` its
//! direction). Both bounds leave out the geometric stiffness of a stretched bond, `k·s/|η|`
//! across it, a fraction `s` (under `s0`, a few 1e-3) of the elastic one, which the safety
//! factor covers.

use std::f64::consts::PI;

use glam::{DMat3, DVec3};
use rayon::prelude::*;

use super::body::{Body, Nodes};
use super::bonds::Bonds;
use super::forces::NODES_PER_TASK;

/// The largest eigenvalue of a symmetric 3×3 matrix (the trigonometric solution of its
/// characteristic cubic).
fn largest_eigenvalue(a: DMat3) -> f64 {
    let (a00, a11, a22) = (a.x_axis.x, a.y_axis.y, a.z_axis.z);
    let (a01, a02, a12) = (a.y_axis.x, a.z_axis.x, a.z_axis.y);
    let off = a01 * a01 + a02 * a02 + a12 * a12;
    let q = (a00 + a11 + a22) / 3.0;
    let p2 = (a00 - q).powi(2) + (a11 - q).powi(2) + (a22 - q).powi(2) + 2.0 * off;
    if p2 <= 0.0 {
        return q;
    }
    let p = (p2 / 6.0).sqrt();
    let b = (a - DMat3::from_diagonal(DVec3::splat(q))) * (1.0 / p);
    let r = (0.5 * b.determinant()).clamp(-1.0, 1.0);
    q + 2.0 * p * (r.acos() / 3.0).cos()
}

/// The stability limit `2/ω_max` (s) of any body cut from `body`'s lattice with its family:
/// `ω_max² = max_q λ_max(D(q))/m` over the Brillouin zone, with the dynamical matrix
/// `D(q) = Σ_j k_j/|ξ_j|·n_j n_jᵀ·(1 − cos q·ξ_j)` of the undamaged family and `m` the smallest
/// node mass. It bounds every body, not just the infinite lattice: for displacements `x` of a
/// body's nodes, `xᵀK_body x` leaves out the bonds to missing nodes and the broken ones, and
/// weakened bonds only lower it, so `λ_max(K_body) ≤ λ_max(K_lattice)`.
///
/// The family's vectors, in the lattice's frame and in units of its cube edge, have integer or
/// half-integer components on the cubic lattices, so `D` is periodic in `q·a/(2π)` with period 2
/// on each axis, and `D(−q) = D(q)`: the scan covers `[0, 1] × [0, 2)²` on a grid of 1/32, then
/// zooms in on its peak, as the 2D scan does.
pub fn lattice_time_step(body: &Body) -> f64 {
    let bonds = &body.bonds;
    let edge = body.lattice.cube_edge() * body.spacing;
    let full = body.micromodulus * body.nodes.volume[0] * body.nodes.volume[0];
    let unturn = body.rotation.inverse();
    // Each member as its vector in cube edges (the phase is `2π·t·v` for `q = 2π·t/a`) and its
    // projector scaled by `k/|ξ|`.
    let members: Vec<(DVec3, DMat3)> = (0..bonds.members.len())
        .map(|m| {
            let v = unturn * bonds.members[m] / edge;
            let n = bonds.members[m] * bonds.inverse_length[m];
            let kappa = full * bonds.weight[m] * bonds.inverse_length[m];
            (v, DMat3::from_cols(n * n.x, n * n.y, n * n.z) * kappa)
        })
        .collect();
    let lambda = |t: DVec3| -> f64 {
        let mut d = DMat3::ZERO;
        for (v, p) in &members {
            d += *p * (1.0 - (2.0 * PI * t.dot(*v)).cos());
        }
        largest_eigenvalue(d)
    };
    let n = 32;
    let step = 1.0 / f64::from(n);
    let coarse: Vec<(f64, DVec3)> = (0..=n)
        .into_par_iter()
        .flat_map_iter(|i| {
            (0..2 * n).flat_map(move |j| {
                (0..2 * n).map(move |k| {
                    let t = DVec3::new(f64::from(i), f64::from(j), f64::from(k)) * step;
                    (lambda(t), t)
                })
            })
        })
        .collect();
    let mut best = coarse
        .into_iter()
        .fold((0.0, DVec3::ZERO), |a, b| if b.0 > a.0 { b } else { a });
    let mut half = step;
    for _ in 0..30 {
        let centre = best.1;
        for i in -2..=2 {
            for j in -2..=2 {
                for k in -2..=2 {
                    let t = centre + DVec3::new(f64::from(i), f64::from(j), f64::from(k)) * half;
                    let v = lambda(t);
                    if v > best.0 {
                        best = (v, t);
                    }
                }
            }
        }
        half *= 0.5;
    }
    let mass = body
        .nodes
        .mass
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    2.0 / (best.0 / mass).sqrt()
}

/// The Silling–Askari bound on the step (s): `min_i sqrt(2·m_i / Σ_j k_ij/|ξ_ij|)` over the
/// nodes, with their intact bonds (Silling & Askari 2005, in this engine's bond stiffnesses).
/// The block of bond `ij` has norm `k_ij/|ξ_ij|`, so by Gershgorin's theorem (mass-scaled) no
/// eigenvalue of `M⁻¹K` exceeds `max_i 2·Σ_j k_ij/(|ξ_ij|·m_i)`: the bound holds for any
/// arrangement of bonds, on a lattice or not, damaged or not, and is below
/// [`lattice_time_step`] (it assumes every bond of a node stretched at once by the worst
/// pattern).
pub fn silling_askari_time_step(nodes: &Nodes, bonds: &Bonds) -> f64 {
    (0..nodes.len())
        .into_par_iter()
        .with_min_len(NODES_PER_TASK)
        .map(|i| {
            let sum: f64 = bonds
                .row(i)
                .filter(|&b| !bonds.broken[b])
                .map(|b| bonds.stiffness[b] * bonds.inverse_length[bonds.member[b] as usize])
                .sum();
            if sum > 0.0 {
                (2.0 * nodes.mass[i] / sum).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_eigenvalue_of_a_symmetric_matrix() {
        let r = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.9);
        let m = DMat3::from_quat(r);
        let a = m * DMat3::from_diagonal(DVec3::new(2.0, -1.0, 5.0)) * m.transpose();
        assert!((largest_eigenvalue(a) - 5.0).abs() < 1e-12);
        assert_eq!(
            largest_eigenvalue(DMat3::from_diagonal(DVec3::splat(3.0))),
            3.0
        );
    }
}
