//! Case 6: fracture energy (`scenes/verification/fracture_energy.ron`).
//!
//! The energy needed to break every bond crossing a straight cut, per unit length of the cut, is
//! `Σ ½·k_b·|ξ_b|·s0²` over those bonds divided by the length: summed here over the engine's own
//! bonds (stiffness, rest length) for cuts at several angles through the middle of a large
//! rectangle, over a window of the cut a horizon or more from the sides. The continuum value is
//! `G = 9Ehs0²/(4π)` (the integral of the same bond energies over a continuous family). The
//! discrete family replaces that integral by a sum over the stencil, which per unit length of a
//! cut with normal `n` gives `G_family(n)/G = Σ_j w_j·L_j·|(i_j, j_j)·n| / (h/dx)⁴` (`L_j` the
//! offset's length in spacings; average over the cut's position): the stated discretization error,
//! computed from the stencil alone.

use std::f64::consts::PI;

use crate::discretize::segments_cross;
use crate::math::{Real, Vector};
use crate::scene::{Derived, EdgeWeights, LatticeKind, Micromodulus, Scene, family};
use crate::sim::Sim;

use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// The part of the stated discretization error that comes from sampling a finite straight cut on
/// the lattice (its position across the grid and its length of 60 spacings), beside the family's
/// quadrature error.
pub const CUT_SAMPLING_ERROR: Real = 0.01;

/// `G_family/G` of a cut whose normal makes `angle` (radians) with x, from the stencil.
pub fn family_ratio(
    kind: LatticeKind,
    horizon_factor: Real,
    weights: EdgeWeights,
    angle: Real,
) -> Real {
    let n = Vector::new(angle.cos(), angle.sin());
    let sum: Real = family(kind, horizon_factor, weights)
        .iter()
        .map(|&((i, j), w)| {
            let (x, y) = kind.offset(i, j);
            let v = Vector::new(x, y);
            w * v.length() * v.dot(n).abs()
        })
        .sum();
    sum / horizon_factor.powi(4)
}

/// Energy per unit length (J/m²) to break the bonds of `sim`'s body crossing the line through
/// `point` with unit normal `normal`, counted over the bonds whose midpoint projects within
/// `half_length` of `point` along the line.
pub fn cut_energy(sim: &Sim, point: Vector, normal: Vector, half_length: Real) -> Real {
    let (nodes, bonds) = sim.body();
    let s0 = sim.derived().critical_stretch;
    let t = normal.perp();
    let (a, b) = (point - 1e3 * t, point + 1e3 * t);
    let mut e = 0.0;
    for i in 0..nodes.len() {
        let p = nodes.ref_pos[i];
        for k in bonds.row(i) {
            let j = bonds.neighbor[k] as usize;
            if j <= i {
                continue;
            }
            let q = nodes.ref_pos[j];
            let mid = 0.5 * (p + q) - point;
            if mid.dot(t).abs() >= half_length || !segments_cross(p, q, a, b) {
                continue;
            }
            e += 0.5 * bonds.stiffness[k] * bonds.rest_len[k] * s0 * s0;
        }
    }
    e / (2.0 * half_length)
}

/// The scene of case 6 (the same in both modes: nothing is stepped).
pub fn fracture_scene(_mode: Mode) -> Scene {
    scene(scenes::FRACTURE_ENERGY)
}

/// Case 6.
pub fn fracture_energy(mode: Mode) -> CaseReport {
    fracture_energy_case(&fracture_scene(mode))
}

/// Case 6 on `s` (a rectangle at rest).
pub fn fracture_energy_case(s: &Scene) -> CaseReport {
    let mut r = CaseReport::new(
        6,
        "fracture_energy",
        "Fracture energy: bonds across a straight cut vs G",
        &["scenes/verification/fracture_energy.ron"],
    );
    let sim = Sim::from_scene(s).expect("a valid scene");
    let d: Derived = sim.derived().clone();
    let hf = s.body.horizon_factor();
    let w = s.material.edge_weights();
    let kind = s.body.lattice();
    let g = d.fracture_energy;
    let dx = d.spacing;
    let (nodes, _) = sim.body();
    let (mx, my) = nodes
        .ref_pos
        .iter()
        .fold((0.0, 0.0), |(a, b): (Real, Real), p| {
            (a.max(p.x.abs()), b.max(p.y.abs()))
        });
    let half_side = mx.min(my);
    // A window a horizon and more from the sides, for any angle.
    let half_length = 0.5 * half_side;
    // Calibrated c scales every bond, hence the sum.
    let c_factor = match s.material.micromodulus {
        Micromodulus::Analytic => 1.0,
        Micromodulus::Calibrated => 1.0 / d.family.youngs_modulus_ratio,
    };
    let curve: Vec<(Real, Real)> = (0..=90)
        .map(|deg| {
            let a = f64::from(deg).to_radians();
            (f64::from(deg), c_factor * family_ratio(kind, hf, w, a))
        })
        .collect();
    let worst = curve.iter().map(|p| (p.1 - 1.0).abs()).fold(0.0, Real::max);
    let mut measured = Vec::new();
    let mut engine_vs_family: Real = 0.0;
    for deg in [0.0, 15.0, 30.0, 45.0] {
        let a = f64::to_radians(deg);
        let n = Vector::new(a.cos(), a.sin());
        // Off every node: half a spacing along the normal, a little along the line.
        let point = 0.5 * dx * n + 0.123 * dx * n.perp();
        let ratio = cut_energy(&sim, point, n, half_length) / g;
        let family = c_factor * family_ratio(kind, hf, w, a);
        engine_vs_family = engine_vs_family.max((ratio / family - 1.0).abs());
        measured.push((deg, ratio));
        // The stated discretization error: this direction's quadrature error, plus 1% for the
        // sampling of a finite straight cut on the lattice (its position and length).
        let tol = (family - 1.0).abs() + CUT_SAMPLING_ERROR;
        r.check(Check::new(
            format!("cut at {deg}°: Σ bond energies / G"),
            ratio,
            1.0,
            Tolerance::Relative(tol),
        ));
    }
    r.check(Check::new(
        "engine sum vs family quadrature (max over cuts)",
        engine_vs_family,
        0.01,
        Tolerance::Below,
    ));
    r.check(Check::info(
        "largest quadrature error over directions",
        worst,
        0.0,
    ));
    let mut cal = s.clone();
    cal.material.micromodulus = Micromodulus::Calibrated;
    let cal_ratio = family_ratio(kind, hf, w, 0.0) / Derived::new(&cal).family.youngs_modulus_ratio;
    r.check(Check::info(
        "cut at 0°, calibrated c: G_family / G",
        cal_ratio,
        1.0,
    ));
    r.note(format!(
        "G = 9Ehs0²/(4π) = {g:.4e} J/m² (s0 = {:.4e}, h = {hf} dx); sums over the engine's bonds along a window of {:.0} dx of each cut. \
         The family integrates the continuum G with a direction-dependent error of up to {:.2}% (grid axis {:.2}%, 45° {:.2}%).",
        d.critical_stretch,
        2.0 * half_length / dx,
        100.0 * worst,
        100.0 * (family_ratio(kind, hf, w, 0.0) - 1.0),
        100.0 * (family_ratio(kind, hf, w, PI / 4.0) - 1.0)
    ));
    r.plot = Some(
        Chart::new(
            "Case 6: energy to break the bonds across a cut, over G",
            "angle of the cut's normal to the grid axis (degrees)",
            "G_discrete / G",
        )
        .with(Series::new(
            "family quadrature (stencil)",
            curve,
            Style::Line,
        ))
        .with(Series::new(
            "engine bonds, straight cuts",
            measured,
            Style::Markers,
        ))
        .with(Series::hline("continuum G", 1.0, 0.0, 90.0)),
    );
    r
}
