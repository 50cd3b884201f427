//! Scalar and vector types used throughout the engine.

/// Floating-point type of every physical quantity.
pub type Real = f64;
/// 2D vector of [`Real`].
pub type Vector = glam::DVec2;
