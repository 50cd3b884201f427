//! Penny-shaped (circular) microcracks: the 3D counterpart of the 2D segment defects. A bond is
//! weakened when the segment between its two nodes passes through the penny.

use glam::DVec3;

/// A flat circular crack: centre, unit normal and radius (a 2D defect of length `2a` becomes a
/// penny of radius `a`, the correspondence of the Griffith crack and the penny-shaped crack).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penny {
    pub centre: DVec3,
    pub normal: DVec3,
    pub radius: f64,
}

/// Whether the segment `p–q` passes through the penny: its ends strictly on both sides of the
/// penny's plane, and the point where it meets the plane strictly inside the rim. Touching cases
/// (an end on the plane, a segment in the plane, a crossing on the rim) do not count, as for the
/// 2D segments; with nodes on a lattice and pennies drawn from continuous distributions they have
/// probability zero. The normal need not be of unit length.
pub fn segment_crosses_penny(p: DVec3, q: DVec3, penny: &Penny) -> bool {
    let dp = (p - penny.centre).dot(penny.normal);
    let dq = (q - penny.centre).dot(penny.normal);
    // NaN (a degenerate penny) counts as no crossing.
    if (dp * dq).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) {
        return false;
    }
    let t = dp / (dp - dq);
    let x = p + (q - p) * t;
    let r = x - penny.centre;
    // The in-plane part of `r` (the rounding of `t` leaves a tiny normal component).
    let n2 = penny.normal.length_squared();
    let in_plane = r - penny.normal * (r.dot(penny.normal) / n2);
    in_plane.length_squared() < penny.radius * penny.radius
}
