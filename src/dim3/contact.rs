//! Penalty contact between a 3D body's nodes and rigid plane plates, with the 2D engine's
//! elastic–plastic (Cundall–Strack) friction in vector form: a node that touches a plate holds
//! a tangential spring in the plate's plane, whose force, with a dashpot beside it, is capped at
//! `μ·f_n` in magnitude whatever its direction.
//!
//! The 2D law ([`ContactLaw::tangential`]) has one tangent and a scalar spring; in 3D the
//! tangent is any direction in the plate's plane, so the cap applies to the vector's length, not
//! to each component (two scalar springs along fixed axes would let a node sliding diagonally
//! carry `√2·μ·f_n`). Along a single tangent the vector law gives the scalar law's bits.

use bevy_ecs::prelude::Component;
use glam::DVec3;
use rayon::prelude::*;

use super::body::Nodes;
use crate::components::ContactLaw;

/// Nodes per task of the contact pass; the chunks' sums are added in chunk order, so the
/// reaction is the same bits with any thread count.
pub const CONTACT_CHUNK: usize = 4096;

/// A rigid plane plate (in a world, a plate entity's component).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Plate3 {
    /// A point of the plate's surface (m).
    pub point: DVec3,
    /// Unit normal into the free side, towards the body.
    pub normal: DVec3,
    /// Velocity (m/s).
    pub velocity: DVec3,
}

/// What a plate takes from the body in one contact pass (the reaction's parts; in a world, the
/// last step's, on the plate's entity).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct PlateReaction3 {
    /// Sum of the normal contact forces on the nodes (N, compressive positive).
    pub normal: f64,
    /// Sum of the friction forces on the plate (N): minus those on the nodes.
    pub tangential: DVec3,
    /// Sum of the friction forces' magnitudes (N).
    pub tangential_abs: f64,
    /// Nodes in contact.
    pub contacts: u32,
    /// Nodes in contact whose friction is at its Coulomb cap.
    pub sliding: u32,
}

impl PlateReaction3 {
    /// Counts one contact whose node got the normal force `f_n` and the friction `f_t`.
    fn record(&mut self, f_n: f64, f_t: DVec3, sliding: bool) {
        self.normal += f_n;
        self.tangential -= f_t;
        self.tangential_abs += f_t.length();
        self.contacts += 1;
        self.sliding += u32::from(sliding);
    }

    fn add(self, o: PlateReaction3) -> PlateReaction3 {
        PlateReaction3 {
            normal: self.normal + o.normal,
            tangential: self.tangential + o.tangential,
            tangential_abs: self.tangential_abs + o.tangential_abs,
            contacts: self.contacts + o.contacts,
            sliding: self.sliding + o.sliding,
        }
    }
}

/// The friction force on a node in contact, its spring's new elongation, and whether it slides:
/// [`ContactLaw::tangential`] with vectors in the plate's plane. `xi` is the spring's elongation
/// before the step, `v_t` the node's velocity relative to the plate in the plate's plane, `f_n`
/// the normal force. The spring stretches by `v_t·dt`; the trial force is `−k_t·ξ − η·v_t`. Where
/// its length passes `μ·f_n` the node slides: the force is `μ·f_n` along the trial, and the
/// spring is shortened to `k_t·|ξ| = μ·f_n` if it was longer, never lengthened (as in 2D). The
/// law's stiffness and viscosity are per node here (N/m, kg/s), not per unit thickness.
#[inline]
pub fn tangential_force(
    law: &ContactLaw,
    f_n: f64,
    v_t: DVec3,
    xi: DVec3,
    dt: f64,
) -> (DVec3, DVec3, bool) {
    let xi = xi + v_t * dt;
    let trial = xi * -law.tangential_stiffness - v_t * law.viscosity;
    let cap = law.friction * f_n;
    let size = trial.length();
    if size <= cap {
        return (trial, xi, false);
    }
    let limit = cap / law.tangential_stiffness;
    let len = xi.length();
    // Unit vector first, then the length: along one axis that is ±1 times the cap, the scalar
    // law's bits. A zero stiffness makes `limit` infinite or NaN, and the spring stays as it is.
    let spring = if len > limit { (xi / len) * limit } else { xi };
    ((trial / size) * cap, spring, true)
}

/// Adds `plate`'s contact forces to the nodes that touch it and returns its reaction. A node is
/// a ball of radius `radii[i]` (`law.radius` without `radii`); its overlap with the plate is
/// `δ = radius − (x − p)·n`. Where
/// `δ > 0` it gets `k_c·δ` along `n` and the friction of [`tangential_force`] (its velocity
/// relative to the plate, projected on the plate's plane, and its spring `slip[i]` advanced over
/// `dt`); where `δ ≤ 0` its spring is reset to zero. `slip` holds one spring per node.
pub fn plate_contact(
    nodes: &mut Nodes,
    slip: &mut [DVec3],
    dt: f64,
    law: &ContactLaw,
    radii: Option<&[f64]>,
    plate: &Plate3,
) -> PlateReaction3 {
    assert_eq!(slip.len(), nodes.len());
    if let Some(r) = radii {
        assert_eq!(r.len(), nodes.len());
    }
    let Nodes {
        reference,
        displacement,
        velocity,
        force,
        ..
    } = nodes;
    let n = plate.normal;
    let sums: Vec<PlateReaction3> = force
        .par_chunks_mut(CONTACT_CHUNK)
        .zip(slip.par_chunks_mut(CONTACT_CHUNK))
        .enumerate()
        .map(|(c, (force, slip))| {
            let first = c * CONTACT_CHUNK;
            let mut out = PlateReaction3::default();
            for (k, (f, xi)) in force.iter_mut().zip(slip.iter_mut()).enumerate() {
                let i = first + k;
                let x = reference[i] + displacement[i];
                let radius = radii.map_or(law.radius, |r| r[i]);
                let overlap = radius - (x - plate.point).dot(n);
                if overlap <= 0.0 {
                    *xi = DVec3::ZERO;
                    continue;
                }
                let f_n = law.stiffness * overlap;
                let v = velocity[i] - plate.velocity;
                let v_t = v - n * v.dot(n);
                let (f_t, spring, sliding) = tangential_force(law, f_n, v_t, *xi, dt);
                *xi = spring;
                *f += n * f_n + f_t;
                out.record(f_n, f_t, sliding);
            }
            out
        })
        .collect();
    sums.into_iter()
        .fold(PlateReaction3::default(), PlateReaction3::add)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn law(friction: f64) -> ContactLaw {
        ContactLaw {
            stiffness: 1.0e6,
            tangential_stiffness: 4.0e5,
            friction,
            viscosity: 30.0,
            radius: 5.0e-4,
        }
    }

    #[test]
    fn along_one_tangent_the_vector_law_is_the_scalar_law() {
        // Sticking, sliding either way, a spring longer than the cap, a fast reversal, no
        // friction and no tangential stiffness: every branch of the 2D law.
        let dt = 1e-7;
        for l in [
            law(0.5),
            law(0.0),
            ContactLaw {
                tangential_stiffness: 0.0,
                ..law(0.5)
            },
        ] {
            for f_n in [0.0, 1.0, 250.0] {
                for v in [-3.0, -1e-3, 0.0, 2e-4, 5.0] {
                    for xi in [-1e-3, -2e-7, 0.0, 1e-6, 4e-3] {
                        let (fs, xs, ss) = l.tangential(f_n, v, xi, dt);
                        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
                            let (fv, xv, sv) = tangential_force(&l, f_n, axis * v, axis * xi, dt);
                            assert_eq!(sv, ss);
                            assert_eq!(fv.dot(axis), fs, "force, v {v} xi {xi} f_n {f_n}");
                            assert_eq!(xv.dot(axis), xs, "spring, v {v} xi {xi} f_n {f_n}");
                            assert_eq!((fv - axis * fv.dot(axis)).length(), 0.0);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_cap_bounds_the_force_in_every_direction_of_the_plane() {
        // A node sliding diagonally carries μ·f_n, not √2·μ·f_n; and turning the motion about
        // the normal turns the force and the spring with it (no tangent is preferred).
        let l = law(0.5);
        let f_n = 100.0;
        let cap = 0.5 * f_n;
        for (k, angle) in [0.0f64, 0.3, 0.785, 1.9, 4.0].into_iter().enumerate() {
            let turn = DQuat::from_rotation_z(angle);
            let v = turn * DVec3::new(2.0, 0.0, 0.0);
            let xi = turn * DVec3::new(3e-4, 1e-4, 0.0);
            let (f, spring, sliding) = tangential_force(&l, f_n, v, xi, 1e-7);
            assert!(sliding);
            assert!((f.length() - cap).abs() <= 1e-13 * cap, "{}", f.length());
            assert!(l.tangential_stiffness * spring.length() <= cap * (1.0 + 1e-13));
            // The force opposes the trial −k_t·ξ − η·v, which here points against the motion.
            assert!(f.dot(v) < 0.0);
            let (f0, s0, _) = tangential_force(
                &l,
                f_n,
                DVec3::new(2.0, 0.0, 0.0),
                DVec3::new(3e-4, 1e-4, 0.0),
                1e-7,
            );
            assert!((turn * f0 - f).length() <= 1e-12 * cap, "angle {k}");
            assert!(
                (turn * s0 - spring).length() <= 1e-12 * s0.length(),
                "angle {k}"
            );
        }
        // Below the cap it is the spring and the dashpot.
        let (f, spring, sliding) = tangential_force(
            &l,
            f_n,
            DVec3::new(0.0, 1e-3, 0.0),
            DVec3::new(1e-5, 0.0, 0.0),
            1e-7,
        );
        assert!(!sliding);
        let v = DVec3::new(0.0, 1e-3, 0.0);
        assert_eq!(spring, DVec3::new(1e-5, 0.0, 0.0) + v * 1e-7);
        assert_eq!(f, spring * -4.0e5 - v * 30.0);
    }

    /// A row of nodes along x at heights `z`, moving with `velocity`, above a plate at z = 0.
    fn row(z: &[f64], velocity: DVec3) -> Nodes {
        let n = z.len();
        Nodes {
            reference: z
                .iter()
                .enumerate()
                .map(|(i, &z)| DVec3::new(i as f64 * 1e-3, 0.0, z))
                .collect(),
            displacement: vec![DVec3::ZERO; n],
            velocity: vec![velocity; n],
            force: vec![DVec3::ZERO; n],
            max_stretch: vec![f64::NEG_INFINITY; n],
            volume: vec![1e-9; n],
            mass: vec![2.5e-6; n],
        }
    }

    #[test]
    fn the_pass_pushes_the_overlapping_nodes_and_the_plate_takes_the_reaction() {
        let l = law(0.5);
        let plate = Plate3 {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            velocity: DVec3::new(0.0, 0.0, 0.1),
        };
        // Overlaps 5e-4 − z: 3e-4, 1e-4, none, none (the last holds a spring, to be reset).
        let mut nodes = row(&[2e-4, 4e-4, 5e-4, 9e-4], DVec3::new(0.0, 0.02, 0.0));
        let mut slip = vec![DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::X * 1e-6];
        let r = plate_contact(&mut nodes, &mut slip, 1e-7, &l, None, &plate);
        assert_eq!(r.contacts, 2);
        assert_eq!(slip[3], DVec3::ZERO);
        assert_eq!(nodes.force[2], DVec3::ZERO);
        for (i, overlap) in [(0, 3e-4), (1, 1e-4)] {
            let f = nodes.force[i];
            assert!((f.z - 1.0e6 * overlap).abs() <= 1e-9 * f.z, "node {i}: {f}");
            // The plate's own motion along its normal is no slip.
            assert_eq!(slip[i], DVec3::new(0.0, 0.02 * 1e-7, 0.0));
            assert!(f.y < 0.0 && f.x == 0.0);
        }
        let total: DVec3 = nodes.force.iter().sum();
        assert!((r.normal - total.z).abs() <= 1e-12 * r.normal);
        assert_eq!(r.tangential, -DVec3::new(0.0, total.y, 0.0));
        assert_eq!(r.sliding, 0);
    }

    #[test]
    fn the_reaction_is_the_same_bits_on_any_thread_count() {
        // More nodes than a chunk, at heights from touching to clear, moving obliquely.
        let z: Vec<f64> = (0..3 * CONTACT_CHUNK + 17)
            .map(|i| 1e-4 + 6e-4 * ((i * 7919) % 1000) as f64 / 1000.0)
            .collect();
        let plate = Plate3 {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            velocity: DVec3::ZERO,
        };
        let run = |threads: usize| {
            let mut nodes = row(&z, DVec3::new(0.3, -0.2, -0.05));
            let mut slip = vec![DVec3::ZERO; z.len()];
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let r = pool.install(|| {
                (0..5)
                    .map(|_| plate_contact(&mut nodes, &mut slip, 1e-7, &law(0.5), None, &plate))
                    .last()
                    .unwrap()
            });
            (r, nodes.force, slip)
        };
        let (a, b) = (run(1), run(2));
        assert!(a.0.contacts > 0 && a.0.sliding > 0);
        assert_eq!(a.0.normal.to_bits(), b.0.normal.to_bits());
        assert_eq!(a.0.tangential, b.0.tangential);
        assert_eq!(a.1, b.1);
        assert_eq!(a.2, b.2);
    }
}
