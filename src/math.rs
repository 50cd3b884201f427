//! Scalar and vector types used throughout the engine, and the arithmetic of angles in degrees.

/// Floating-point type of every physical quantity.
pub type Real = f64;
/// 2D vector of [`Real`].
pub type Vector = glam::DVec2;

/// `angle + by` in degrees, brought back within ±360 (what a scene accepts) only when the sum
/// leaves that range, so that adding 0 changes no bit.
pub fn add_degrees(angle: Real, by: Real) -> Real {
    let sum = angle + by;
    if sum.abs() > 360.0 { sum % 360.0 } else { sum }
}
