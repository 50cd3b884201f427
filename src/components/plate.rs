//! Rigid plates.

use bevy_ecs::prelude::Component;
use serde::{Deserialize, Serialize};

use crate::math::{Real, Vector};

/// A rigid half-plane bounded by a line through `point` with unit `normal` pointing into the space
/// the bodies occupy. Loading systems move it; contact pushes nodes out of it.
#[derive(Component, Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Plate {
    /// A point of the surface line (m).
    pub point: Vector,
    /// Where `point` started (m).
    pub start: Vector,
    /// Unit normal into the free side.
    pub normal: Vector,
    /// Velocity (m/s), set by the loading.
    pub velocity: Vector,
}

impl Plate {
    /// A plate at rest.
    pub fn new(point: Vector, normal: Vector) -> Self {
        Self {
            point,
            start: point,
            normal: normal.normalize(),
            velocity: Vector::ZERO,
        }
    }
    /// How far the plate has moved along its normal, positive into the bodies (m).
    pub fn travel(&self) -> Real {
        (self.point - self.start).dot(self.normal)
    }
}

/// The reaction the contacts exert on a plate during the last step (N per unit thickness).
#[derive(Component, Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct PlateForce {
    /// Sum of the normal contact forces (compressive positive).
    pub normal: Real,
    /// Sum of the tangential (friction) forces along the plate's tangent.
    pub tangential: Real,
    /// Sum of the tangential forces' magnitudes: what friction carries where the net
    /// `tangential` cancels (the two halves of a Brazilian disk push a plate's contact arc apart).
    pub tangential_abs: Real,
    /// Nodes in contact.
    pub contacts: u32,
    /// Nodes in contact whose tangential force is at its Coulomb cap.
    pub sliding: u32,
}

/// Marks the plate whose force and travel the recorder follows (the top plate of the Brazilian test).
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct Measured;
