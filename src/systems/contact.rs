//! Penalty contact between nodes and rigid plates, with regularized Coulomb friction. Runs in
//! [`StepSystems::Contact`](crate::sim::StepSystems::Contact), after the bond forces.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::components::{ContactLaw, ContactRadii, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};

/// Nodes per task of the contact pass; the partial sums of these fixed chunks are added in chunk
/// order, so the reaction does not depend on the thread count.
const CONTACT_CHUNK: usize = 4096;

/// Plates one contact pass handles: more are taken in groups of this many.
pub const PLATES_PER_PASS: usize = 4;

/// Adds the contact forces of `plate` to the nodes that touch it and returns the reaction.
///
/// A node is a disk of radius `law.radius` (half the spacing), or `radii[i]` where the body has
/// per-node radii: its overlap with the plate is `δ = radius − (x − p)·n`. Where `δ > 0` it gets the normal force `k_c·δ` along `n` and the
/// tangential force `−min(μ·k_c·δ, η·|v_t|)·sign(v_t)`, with `v_t` its velocity along the plate
/// relative to the plate: viscous for slow sliding, Coulomb once `η·|v_t|` reaches `μ·f_n`.
/// `scratch` holds the per-chunk sums (reused, so the step allocates nothing once warm).
pub fn plate_contact(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plate: &Plate,
    scratch: &mut Vec<[PlateForce; PLATES_PER_PASS]>,
) -> PlateForce {
    let mut out = [PlateForce::default()];
    plates_contact(
        pos,
        vel,
        force,
        law,
        radii,
        std::slice::from_ref(plate),
        &mut out,
        scratch,
    );
    out[0]
}

/// [`plate_contact`] for several plates in one pass over the nodes (up to [`PLATES_PER_PASS`]
/// at a time): each node adds the plates' forces in the order of `plates`, as one pass per plate
/// would, and `out[p]` gets plate `p`'s reaction.
#[allow(
    clippy::too_many_arguments,
    reason = "the kernel's inputs are the body's slices, the law, the plates and the outputs"
)]
pub fn plates_contact(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plates: &[Plate],
    out: &mut [PlateForce],
    scratch: &mut Vec<[PlateForce; PLATES_PER_PASS]>,
) {
    assert_eq!(plates.len(), out.len());
    for (group, out) in plates
        .chunks(PLATES_PER_PASS)
        .zip(out.chunks_mut(PLATES_PER_PASS))
    {
        pos.par_chunks(CONTACT_CHUNK)
            .zip(vel.par_chunks(CONTACT_CHUNK))
            .zip(force.par_chunks_mut(CONTACT_CHUNK))
            .enumerate()
            .map(|(c, ((p, v), f))| {
                let r = radii.map(|r| &r[c * CONTACT_CHUNK..c * CONTACT_CHUNK + p.len()]);
                contact_chunk(p, v, f, law, r, group)
            })
            .collect_into_vec(scratch);
        for (k, o) in out.iter_mut().enumerate() {
            *o = scratch
                .iter()
                .fold(PlateForce::default(), |a, r| PlateForce {
                    normal: a.normal + r[k].normal,
                    tangential: a.tangential + r[k].tangential,
                    contacts: a.contacts + r[k].contacts,
                });
        }
    }
}

fn contact_chunk(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plates: &[Plate],
) -> [PlateForce; PLATES_PER_PASS] {
    let mut out = [PlateForce::default(); PLATES_PER_PASS];
    for i in 0..pos.len() {
        let radius = radii.map_or(law.radius, |r| r[i]);
        for (plate, out) in plates.iter().zip(&mut out) {
            let n = plate.normal;
            let overlap = radius - (pos[i] - plate.point).dot(n);
            if overlap <= 0.0 {
                continue;
            }
            let t = n.perp();
            let fn_ = law.stiffness * overlap;
            let vt = (vel[i] - plate.velocity).dot(t);
            let ft = -(law.viscosity * vt.abs()).min(law.friction * fn_) * vt.signum();
            force[i] += n * fn_ + t * ft;
            out.normal += fn_;
            out.tangential -= ft;
            out.contacts += 1;
        }
    }
    out
}

/// Applies every plate's contact to every body, in one pass over each body's nodes, and stores
/// each plate's reaction.
pub fn apply_plate_contact(
    mut bodies: Query<(&mut Nodes, &ContactLaw, Option<&ContactRadii>)>,
    mut plates: Query<(&Plate, &mut PlateForce)>,
    mut scratch: Local<Vec<[PlateForce; PLATES_PER_PASS]>>,
    mut list: Local<(Vec<Plate>, Vec<PlateForce>)>,
) {
    let (list, sums) = &mut *list;
    list.clear();
    for (plate, mut reaction) in &mut plates {
        *reaction = PlateForce::default();
        list.push(*plate);
    }
    sums.resize(list.len(), PlateForce::default());
    for (mut nodes, law, radii) in &mut bodies {
        let Nodes {
            pos, vel, force, ..
        } = &mut *nodes;
        let radii = radii.map(|r| &r.0[..]);
        plates_contact(pos, vel, force, law, radii, list, sums, &mut scratch);
        for ((_, mut reaction), r) in plates.iter_mut().zip(sums.iter()) {
            reaction.normal += r.normal;
            reaction.tangential += r.tangential;
            reaction.contacts += r.contacts;
        }
    }
}

/// Elastic energy stored in the contact springs of one plate (J per unit thickness).
pub fn contact_energy(
    pos: &[Vector],
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plate: &Plate,
) -> Real {
    pos.iter()
        .enumerate()
        .map(|(i, x)| {
            let radius = radii.map_or(law.radius, |r| r[i]);
            let overlap = radius - (*x - plate.point).dot(plate.normal);
            if overlap > 0.0 {
                0.5 * law.stiffness * overlap * overlap
            } else {
                0.0
            }
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ContactLaw {
        ContactLaw {
            stiffness: 10.0,
            friction: 0.5,
            viscosity: 100.0,
            radius: 0.5,
        }
    }

    #[test]
    fn normal_force_is_the_penalty_on_the_overlap() {
        let plate = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        let pos = [Vector::new(0.0, 0.8), Vector::new(3.0, 0.0)];
        let mut f = [Vector::ZERO; 2];
        let r = plate_contact(
            &pos,
            &[Vector::ZERO; 2],
            &mut f,
            &law(),
            None,
            &plate,
            &mut Vec::new(),
        );
        // overlap = 0.5 − (0.8 − 1)·(−1) = 0.3, force 10·0.3 downwards; the far node is untouched.
        assert!((f[0].y + 3.0).abs() < 1e-12 && f[0].x == 0.0);
        assert_eq!(f[1], Vector::ZERO);
        assert_eq!(r.contacts, 1);
        assert!((r.normal - 3.0).abs() < 1e-12);
    }

    #[test]
    fn friction_is_capped_by_coulomb() {
        let plate = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        let pos = [Vector::new(0.0, 0.8)];
        let mut f = [Vector::ZERO];
        // Fast sliding: viscous force 100·1 ≫ μ·f_n = 1.5, so friction is 1.5 against the motion.
        plate_contact(
            &pos,
            &[Vector::new(1.0, 0.0)],
            &mut f,
            &law(),
            None,
            &plate,
            &mut Vec::new(),
        );
        assert!((f[0].x + 1.5).abs() < 1e-12);
        // Slow sliding: viscous 100·0.001 = 0.1 < 1.5.
        let mut f = [Vector::ZERO];
        plate_contact(
            &pos,
            &[Vector::new(0.001, 0.0)],
            &mut f,
            &law(),
            None,
            &plate,
            &mut Vec::new(),
        );
        assert!((f[0].x + 0.1).abs() < 1e-12);
    }

    #[test]
    fn one_pass_over_several_plates_gives_the_bits_of_one_pass_per_plate() {
        let mut top = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        top.velocity = Vector::new(0.3, -0.1);
        let bottom = Plate::new(Vector::new(0.0, -1.0), Vector::new(0.0, 1.0));
        let plates = [top, bottom, top, bottom, bottom];
        // Nodes in a column across both plates, over more than one chunk.
        let n = 2 * CONTACT_CHUNK + 17;
        let pos: Vec<Vector> = (0..n)
            .map(|i| Vector::new(0.01 * i as f64, -1.3 + 2.6 * i as f64 / n as f64))
            .collect();
        let vel: Vec<Vector> = (0..n)
            .map(|i| Vector::new((0.1 * i as f64).sin(), 0.0))
            .collect();
        let radii: Vec<Real> = (0..n).map(|i| 0.4 + 0.1 * (i % 3) as f64).collect();
        let mut scratch = Vec::new();
        let mut one = vec![Vector::new(1.0, 2.0); n];
        let mut sums = [PlateForce::default(); 5];
        plates_contact(
            &pos,
            &vel,
            &mut one,
            &law(),
            Some(&radii),
            &plates,
            &mut sums,
            &mut scratch,
        );
        let mut each = vec![Vector::new(1.0, 2.0); n];
        for (p, sum) in plates.iter().zip(&sums) {
            let r = plate_contact(&pos, &vel, &mut each, &law(), Some(&radii), p, &mut scratch);
            assert!(r.contacts > 0);
            assert_eq!(
                (r.normal, r.tangential, r.contacts),
                (sum.normal, sum.tangential, sum.contacts)
            );
        }
        assert_eq!(one, each);
    }
}
