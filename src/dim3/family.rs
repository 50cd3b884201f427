//! What a lattice does to a bond-based material, read from a node's bond family alone: its
//! elastic tensor and crack energy against those of the continuum family of the same horizon.
//!
//! A PMB family of micromodulus `c` stores `w = ½·c·s²·|ξ|` per bond and unit volume squared, so
//! under a uniform strain `ε` (bond stretch `s = n·ε·n`) the energy density is
//! `½·C_ijkl·ε_ij·ε_kl` with `C_ijkl = ½·c·V·Σ ξ_i ξ_j ξ_k ξ_l / |ξ|³`, the sum over the family and
//! `V` the volume (area) per node. Breaking every bond across a plane of normal `n` costs, per unit
//! area, `G(n) = ½·c·s0²·V·Σ' |ξ|·|ξ·n|`, the sum over half the family (one of `±ξ`). The continuum
//! family is the same with the sums turned into integrals over the ball of radius `h`. Both are
//! computed here at one node per unit volume (lengths in `dx`), so the ratios below are those of
//! the discrete family to its continuum, and do not depend on `c`, `s0` or `dx`.

use glam::DVec3;

use crate::components::LatticeKind;

/// The measures of a bond family, each against the continuum family of the same horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyMeasures {
    /// Members of the family (bonds per node), and the sum of their weights.
    pub bonds: usize,
    pub weight: f64,
    /// `C11`, `C12` and `C44` (`C66` in 2D) along the lattice's axes, over the continuum's `C11`.
    pub c11: f64,
    pub c12: f64,
    pub c44: f64,
    /// `C11/(3·C12)`: 1 for an isotropic central-force family (Poisson's ratio 1/4 in 3D, 1/3 in
    /// 2D), the only isotropic one a bond-based model can be.
    pub isotropy_ratio: f64,
    /// The longitudinal modulus `C_ijkl n_i n_j n_k n_l` over all directions `n`: its mean over
    /// the continuum's, and its spread `(max − min)/mean`.
    pub longitudinal: f64,
    pub longitudinal_spread: f64,
    /// Young's modulus over all directions (the lattice's tensor has its axes' symmetry: cubic in
    /// 3D, square in 2D): along the first axis over the continuum's, and its spread.
    pub young_axis: f64,
    pub young_spread: f64,
    /// The energy to break every bond across a plane (a line in 2D) over all its normals: mean
    /// over the continuum's, and spread.
    pub crack_energy: f64,
    pub crack_energy_spread: f64,
}

/// `(max − min)/mean` of `values`.
fn spread(values: &[f64]) -> (f64, f64) {
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    (mean, (max - min) / mean)
}

/// Directions that sample the half circle (2D) or the half sphere (3D) evenly, with the
/// lattices' symmetry axes among them (where cubic and square measures reach their extremes).
fn directions<const D: usize>() -> Vec<[f64; D]> {
    let mut out = Vec::new();
    if D == 2 {
        for i in 0..3600 {
            let t = std::f64::consts::PI * f64::from(i) / 3600.0;
            let mut v = [0.0; D];
            v[0] = t.cos();
            v[1] = t.sin();
            out.push(v);
        }
    } else {
        // A Fibonacci spiral over the upper half sphere, then the axes of cubic symmetry.
        let n = 4000;
        let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
        for i in 0..n {
            let z = (f64::from(i) + 0.5) / f64::from(n);
            let r = (1.0 - z * z).sqrt();
            let p = golden * f64::from(i);
            let mut v = [0.0; D];
            v[0] = r * p.cos();
            v[1] = r * p.sin();
            v[2] = z;
            out.push(v);
        }
        for axis in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]] {
            let l: f64 = axis.iter().map(|a| a * a).sum();
            let mut v = [0.0; D];
            for k in 0..3 {
                v[k] = axis[k] / l.sqrt();
            }
            out.push(v);
        }
    }
    out
}

fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A 2D stencil's bond family (grid offsets with their weights, as `scene::family` gives them)
/// as the vectors in `dx` on lattice `kind` that [`measure_family`] reads.
pub fn planar_members(kind: LatticeKind, family: &[((i32, i32), f64)]) -> Vec<([f64; 2], f64)> {
    family
        .iter()
        .map(|&((i, j), w)| {
            let (x, y) = kind.offset(i, j);
            ([x, y], w)
        })
        .collect()
}

/// A cubic lattice's bond family ([`crate::dim3::cubic_family`]) as the arrays that
/// [`measure_family`] reads.
pub fn cubic_members(family: &[(DVec3, f64)]) -> Vec<([f64; 3], f64)> {
    family.iter().map(|&(v, w)| (v.to_array(), w)).collect()
}

/// The measures of the bond family `family` (every member `ξ`, in units of `dx`, with its
/// quadrature weight; both `ξ` and `−ξ` present) of horizon `horizon_factor` (in `dx`), at one
/// node per `dx^D`. `D` is 2 or 3.
pub fn measure_family<const D: usize>(
    family: &[([f64; D], f64)],
    horizon_factor: f64,
) -> FamilyMeasures {
    assert!(D == 2 || D == 3, "a bond family is 2D or 3D");
    let h = horizon_factor;
    let t = |i: usize, j: usize, k: usize, l: usize| -> f64 {
        family
            .iter()
            .map(|(x, w)| {
                let r = dot(x, x).sqrt();
                w * x[i] * x[j] * x[k] * x[l] / (r * r * r)
            })
            .sum()
    };
    // The continuum: ∫ ξ1⁴/|ξ|³ over the ball = h^(D+1)/(D+1)·∫ n1⁴ dΩ, with ∫ n1⁴ dΩ = 3π/4 in
    // 2D and 4π/5 in 3D; ∫ over half the ball of |ξ|·|ξ·n| = h^(D+2)/(D+2)·∫ |n1| dΩ over the half
    // sphere, 2 in 2D and π in 3D. Its C12 is C11/3.
    let pi = std::f64::consts::PI;
    let (c11_continuum, g_continuum) = if D == 2 {
        (h.powi(3) / 3.0 * 0.75 * pi, h.powi(4) / 4.0 * 2.0)
    } else {
        (h.powi(4) / 4.0 * 0.8 * pi, h.powi(5) / 5.0 * pi)
    };
    let (c11, c12, c44) = (t(0, 0, 0, 0), t(0, 0, 1, 1), t(0, 1, 0, 1));
    let young = |n: &[f64; D]| -> f64 {
        if D == 2 {
            let det = c11 * c11 - c12 * c12;
            let (s11, s12, s66) = (c11 / det, -c12 / det, 1.0 / c44);
            let q = n[0] * n[0] * n[1] * n[1];
            1.0 / (s11 - (2.0 * s11 - 2.0 * s12 - s66) * q)
        } else {
            let det = (c11 - c12) * (c11 + 2.0 * c12);
            let (s11, s12, s44) = ((c11 + c12) / det, -c12 / det, 1.0 / c44);
            let q =
                n[0] * n[0] * n[1] * n[1] + n[1] * n[1] * n[2] * n[2] + n[2] * n[2] * n[0] * n[0];
            1.0 / (s11 - 2.0 * (s11 - s12 - 0.5 * s44) * q)
        }
    };
    // The continuum's Young's modulus: (C11² − C12²)/C11 = 8/9·C11 in 2D, 5/2·C12 = 5/6·C11 in 3D.
    let young_continuum = if D == 2 {
        8.0 / 9.0 * c11_continuum
    } else {
        5.0 / 6.0 * c11_continuum
    };
    let dirs = directions::<D>();
    let longitudinal: Vec<f64> = dirs
        .iter()
        .map(|n| {
            family
                .iter()
                .map(|(x, w)| {
                    let r = dot(x, x).sqrt();
                    w * dot(x, n).powi(4) / (r * r * r)
                })
                .sum()
        })
        .collect();
    let youngs: Vec<f64> = dirs.iter().map(young).collect();
    let crack: Vec<f64> = dirs
        .iter()
        .map(|n| {
            0.5 * family
                .iter()
                .map(|(x, w)| w * dot(x, x).sqrt() * dot(x, n).abs())
                .sum::<f64>()
        })
        .collect();
    let (m_mean, m_spread) = spread(&longitudinal);
    let (_, e_spread) = spread(&youngs);
    let (g_mean, g_spread) = spread(&crack);
    let mut axis = [0.0; D];
    axis[0] = 1.0;
    FamilyMeasures {
        bonds: family.len(),
        weight: family.iter().map(|(_, w)| w).sum(),
        c11: c11 / c11_continuum,
        c12: c12 / c11_continuum,
        c44: c44 / c11_continuum,
        isotropy_ratio: c11 / (3.0 * c12),
        longitudinal: m_mean / c11_continuum,
        longitudinal_spread: m_spread,
        young_axis: young(&axis) / young_continuum,
        young_spread: e_spread,
        crack_energy: g_mean / g_continuum,
        crack_energy_spread: g_spread,
    }
}
