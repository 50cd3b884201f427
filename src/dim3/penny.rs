//! Penny-shaped (circular) microcracks: the 3D counterpart of the 2D segment defects. A bond is
//! weakened when the segment between its two nodes passes through the penny.

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Poisson};

use crate::discretize::{LengthLaw, Normal, positive_normal};

/// A flat circular crack: centre, unit normal and radius (a 2D defect of length `2a` becomes a
/// penny of radius `a`, the correspondence of the Griffith crack and the penny-shaped crack).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penny {
    pub centre: DVec3,
    pub normal: DVec3,
    pub radius: f64,
    /// `E_d / E` of the bonds through it.
    pub modulus_ratio: f64,
}

/// The random pennies of a sphere of diameter `diameter` centred on the origin, the 3D
/// counterpart of the 2D `Random` defects: a Poisson count of mean `count_at_d0·(D/D0)³` in the
/// circumscribing cube, then per penny its centre (x, y, z uniform in the cube), its normal
/// (uniform on the sphere: `z` uniform in `[−1, 1)`, then the azimuth), its diameter from
/// `length_over_d0` in units of `D0` (`× D/(D/D0)`; the radius is half of it) and its modulus
/// ratio (never above 1, as in 2D). One ChaCha8 stream seeded with `seed`.
pub fn sample_pennies(
    d_over_d0: f64,
    count_at_d0: f64,
    length_over_d0: &LengthLaw,
    modulus_ratio: &Normal,
    diameter: f64,
    seed: u64,
) -> Vec<Penny> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mean = count_at_d0 * d_over_d0.powi(3);
    let count = if mean > 0.0 {
        Poisson::new(mean)
            .expect("a finite, positive mean")
            .sample(&mut rng) as usize
    } else {
        0
    };
    let r = diameter / 2.0;
    (0..count)
        .map(|_| {
            let centre = DVec3::new(
                rng.random_range(-r..r),
                rng.random_range(-r..r),
                rng.random_range(-r..r),
            );
            let z: f64 = rng.random_range(-1.0..1.0);
            let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let s = (1.0 - z * z).sqrt();
            let normal = DVec3::new(s * phi.cos(), s * phi.sin(), z);
            let length = length_over_d0.sample(&mut rng) / d_over_d0 * diameter;
            let ratio = positive_normal(&mut rng, modulus_ratio).min(1.0);
            Penny {
                centre,
                normal,
                radius: 0.5 * length,
                modulus_ratio: ratio,
            }
        })
        .collect()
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
