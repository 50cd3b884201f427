//! A defect (microcrack) of a body.

use bevy_ecs::prelude::{Component, Entity};

use crate::math::{Real, Vector};

/// A straight segment that lowers the modulus of every bond crossing it.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct Defect {
    /// The body it lies in.
    pub body: Entity,
    /// One end (m).
    pub a: Vector,
    /// The other end (m).
    pub b: Vector,
    /// `E_d / E`.
    pub modulus_ratio: Real,
    /// Whether any part of it lies inside the body.
    pub inside: bool,
    /// Bonds it crosses.
    pub bonds_crossed: u32,
}
