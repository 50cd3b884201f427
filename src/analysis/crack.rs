//! Crack length from broken bonds.

use crate::components::LatticeKind;

/// Bonds that a straight cut of unit length (m) crosses in the bulk, averaged over the cut's
/// direction: a bond of offset `ξ` crosses a line of normal `n` from `|ξ·n|/A` nodes per unit
/// length (`A = dx²` the area of a node), and the mean of `|ξ·n|` over directions is
/// `2|ξ|/π`. Over the half of the family that counts each bond once this is
/// `Σ_family |ξ| / (π·A)`. Dividing the broken bonds of a test by it gives the crack length
/// they stand for: right for a straight cut up to the count's variation with the cut's direction
/// (on the triangular lattice with partial areas at `h = 3.015·dx`, 0.975 to 1.007 of the mean
/// on a 60° period) and the bonds missing within a horizon of the surface where the cut ends.
/// A crack that breaks bonds beyond those crossing its line (branches, a damaged band, crushing
/// at the plates) reads longer: the figure is the length of straight crack that breaks as many
/// bonds, a measure of the fracture work rather than of the crack path.
pub fn bonds_cut_per_length(kind: LatticeKind, family: &[(i32, i32)], spacing: f64) -> f64 {
    let sum: f64 = family.iter().map(|&(di, dj)| kind.offset_len(di, dj)).sum();
    // `offset_len` is in units of dx: Σ|ξ| = sum·dx, A = dx².
    sum / (std::f64::consts::PI * spacing)
}
