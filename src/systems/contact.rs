//! Penalty contact between nodes and rigid plates, with regularized Coulomb friction. Runs in
//! [`StepSystems::Contact`](crate::sim::StepSystems::Contact), after the bond forces.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::components::{ContactLaw, ContactRadii, ContactSlip, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::Clock;
use crate::systems::forces::Simd;

/// Nodes per task of the contact pass; the partial sums of these fixed chunks are added in chunk
/// order, so the reaction does not depend on the thread count.
const CONTACT_CHUNK: usize = 4096;

/// Plates one contact pass handles: more are taken in groups of this many.
pub const PLATES_PER_PASS: usize = 4;

/// Adds the contact forces of `plate` to the nodes that touch it, advances their tangential
/// springs `slip` (one per node) over the step `dt`, and returns the reaction.
///
/// A node is a disk of radius `law.radius` (half the spacing), or `radii[i]` where the body has
/// per-node radii: its overlap with the plate is `δ = radius − (x − p)·n`. Where `δ > 0` it gets
/// the normal force `k_c·δ` along `n` and the tangential force of [`ContactLaw::tangential`], with
/// `v_t` its velocity along the plate relative to the plate; where `δ ≤ 0` its spring is reset.
/// `scratch` holds the per-chunk sums (reused, so the step allocates nothing once warm).
#[allow(
    clippy::too_many_arguments,
    reason = "the kernel's inputs are the body's slices, the law, the plate and the outputs"
)]
pub fn plate_contact(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    slip: &mut [Real],
    dt: Real,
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
        slip,
        dt,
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
/// would, `slip[i·plates.len() + p]` is node `i`'s spring on plate `p`, and `out[p]` gets plate
/// `p`'s reaction.
#[allow(
    clippy::too_many_arguments,
    reason = "the kernel's inputs are the body's slices, the law, the plates and the outputs"
)]
pub fn plates_contact(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    slip: &mut [Real],
    dt: Real,
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plates: &[Plate],
    out: &mut [PlateForce],
    scratch: &mut Vec<[PlateForce; PLATES_PER_PASS]>,
) {
    assert_eq!(plates.len(), out.len());
    let stride = plates.len();
    assert_eq!(slip.len(), pos.len() * stride);
    if stride == 0 {
        return;
    }
    for (g, (group, out)) in plates
        .chunks(PLATES_PER_PASS)
        .zip(out.chunks_mut(PLATES_PER_PASS))
        .enumerate()
    {
        let first = g * PLATES_PER_PASS;
        pos.par_chunks(CONTACT_CHUNK)
            .zip(vel.par_chunks(CONTACT_CHUNK))
            .zip(force.par_chunks_mut(CONTACT_CHUNK))
            .zip(slip.par_chunks_mut(CONTACT_CHUNK * stride))
            .enumerate()
            .map(|(c, (((p, v), f), s))| {
                let r = radii.map(|r| &r[c * CONTACT_CHUNK..c * CONTACT_CHUNK + p.len()]);
                let slip = Slip {
                    xi: s,
                    stride,
                    first,
                    dt,
                };
                contact_chunk(p, v, f, slip, law, r, group, true)
            })
            .collect_into_vec(scratch);
        for (k, o) in out.iter_mut().enumerate() {
            *o = scratch
                .iter()
                .fold(PlateForce::default(), |a, r| PlateForce {
                    normal: a.normal + r[k].normal,
                    tangential: a.tangential + r[k].tangential,
                    tangential_abs: a.tangential_abs + r[k].tangential_abs,
                    contacts: a.contacts + r[k].contacts,
                    sliding: a.sliding + r[k].sliding,
                });
        }
    }
}

/// A chunk's tangential springs: node `i`, plate `k` of the group at `xi[i·stride + first + k]`.
struct Slip<'a> {
    xi: &'a mut [Real],
    stride: usize,
    first: usize,
    dt: Real,
}

#[allow(
    clippy::too_many_arguments,
    reason = "a chunk's slices, the law, the plates, and whether quiet blocks may be skipped"
)]
fn contact_chunk(
    pos: &[Vector],
    vel: &[Vector],
    force: &mut [Vector],
    slip: Slip<'_>,
    law: &ContactLaw,
    radii: Option<&[Real]>,
    plates: &[Plate],
    skip_quiet: bool,
) -> [PlateForce; PLATES_PER_PASS] {
    let mut out = [PlateForce::default(); PLATES_PER_PASS];
    // The skip needs AVX-512 and one group of one or two plates holding the springs' whole rows.
    let simd = Simd::selected();
    let skip = skip_quiet
        && simd == Simd::Avx512
        && (1..=2).contains(&plates.len())
        && slip.stride == plates.len()
        && slip.first == 0;
    // Whole blocks only: a partial block at the end takes the law's path node by node.
    let blocks = if skip { pos.len() / QUIET_BLOCK } else { 0 };
    let mut i = 0;
    while i < pos.len() {
        if i % QUIET_BLOCK == 0 && i / QUIET_BLOCK < blocks {
            // No node of the blocks before `busy` touches a plate or holds a spring: the law has
            // nothing to do for any of them (the code below would leave each as it is). The law
            // changes only the springs of the node it visits, so the blocks ahead can be tested
            // before the nodes of this one are visited.
            let busy = next_busy_block(
                simd,
                i / QUIET_BLOCK,
                blocks,
                pos,
                radii,
                law.radius,
                slip.xi,
                plates,
            );
            if busy > i / QUIET_BLOCK {
                i = busy * QUIET_BLOCK;
                continue;
            }
        }
        let radius = radii.map_or(law.radius, |r| r[i]);
        let xi = &mut slip.xi[i * slip.stride + slip.first..];
        for ((plate, out), xi) in plates.iter().zip(&mut out).zip(xi.iter_mut()) {
            let n = plate.normal;
            let overlap = radius - (pos[i] - plate.point).dot(n);
            if overlap <= 0.0 {
                // Tested first: most nodes touch no plate, and their springs are already zero.
                if *xi != 0.0 {
                    *xi = 0.0;
                }
                continue;
            }
            let t = n.perp();
            let fn_ = law.stiffness * overlap;
            let vt = (vel[i] - plate.velocity).dot(t);
            let (ft, spring, sliding) = law.tangential(fn_, vt, *xi, slip.dt);
            *xi = spring;
            force[i] += n * fn_ + t * ft;
            out.normal += fn_;
            out.tangential -= ft;
            out.tangential_abs += ft.abs();
            out.contacts += 1;
            out.sliding += u32::from(sliding);
        }
        i += 1;
    }
    out
}

/// Nodes a [`next_busy_block`] test covers at once (8 lanes of `f64` in AVX-512).
const QUIET_BLOCK: usize = 8;

/// The first block at or after block `from` (of [`QUIET_BLOCK`] nodes of a contact chunk, whole
/// blocks `..blocks` only) that is not quiet, or `blocks` if all are. A block is quiet if no
/// node touches a plate (`δ <= 0` for every one, the test of the law's path, so a NaN overlap is
/// not quiet) and none holds a spring on one (`springs`: the chunk's, node-major, one per plate).
/// Tested on AVX-512, with the overlap computed term for term as [`Vector::dot`] does; on the
/// other paths no block is quiet, so every node takes the law's path: the skip changes no
/// result, only the time. `simd` must be a path this CPU runs ([`Simd::selected`]).
#[allow(
    clippy::too_many_arguments,
    reason = "the chunk's slices, the blocks to test, the law's radius and the plates"
)]
fn next_busy_block(
    simd: Simd,
    from: usize,
    blocks: usize,
    pos: &[Vector],
    radii: Option<&[Real]>,
    radius: Real,
    springs: &[Real],
    plates: &[Plate],
) -> usize {
    assert!(blocks * QUIET_BLOCK <= pos.len());
    match simd {
        // SAFETY: the caller passes a path this CPU runs, the one precondition of calling a
        // function compiled for its features.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe {
            next_busy_block_avx512(from, blocks, pos, radii, radius, springs, plates)
        },
        _ => from,
    }
}

/// [`next_busy_block`] on AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn next_busy_block_avx512(
    from: usize,
    blocks: usize,
    pos: &[Vector],
    radii: Option<&[Real]>,
    radius: Real,
    springs: &[Real],
    plates: &[Plate],
) -> usize {
    let p = plates.len();
    for b in from..blocks {
        let (i, j) = (b * QUIET_BLOCK, (b + 1) * QUIET_BLOCK);
        let r = radii.map(|r| &r[i..j]);
        if !quiet_block_avx512(&pos[i..j], r, radius, &springs[i * p..j * p], plates) {
            return b;
        }
    }
    blocks
}

/// Whether 8 nodes are quiet ([`next_busy_block`]): `pos` and `radii` (else `radius` for all) of
/// the 8, `springs` their `8·plates.len()` springs, node-major.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn quiet_block_avx512(
    pos: &[Vector],
    radii: Option<&[Real]>,
    radius: Real,
    springs: &[Real],
    plates: &[Plate],
) -> bool {
    use std::arch::x86_64::*;
    assert!(
        pos.len() == QUIET_BLOCK
            && springs.len() == QUIET_BLOCK * plates.len()
            && radii.is_none_or(|r| r.len() == QUIET_BLOCK)
    );
    // SAFETY: every load reads within the slices whose lengths are asserted above: 16 `f64` of
    // the 8 positions, 8 radii, 8 springs of each plate.
    unsafe {
        let p = pos.as_ptr().cast::<f64>();
        let (lo, hi) = (_mm512_loadu_pd(p), _mm512_loadu_pd(p.add(8)));
        // x0 y0 x1 y1 … x7 y7 → x0…x7 and y0…y7.
        let x = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), hi);
        let y = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), hi);
        let r = match radii {
            Some(r) => _mm512_loadu_pd(r.as_ptr()),
            None => _mm512_set1_pd(radius),
        };
        let mut hit: __mmask8 = 0;
        for plate in plates {
            let (n, q) = (plate.normal, plate.point);
            let dx = _mm512_sub_pd(x, _mm512_set1_pd(q.x));
            let dy = _mm512_sub_pd(y, _mm512_set1_pd(q.y));
            let dot = _mm512_add_pd(
                _mm512_mul_pd(dx, _mm512_set1_pd(n.x)),
                _mm512_mul_pd(dy, _mm512_set1_pd(n.y)),
            );
            let overlap = _mm512_sub_pd(r, dot);
            // `!(δ <= 0)`: true where δ > 0 or δ is NaN.
            hit |= _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(overlap, _mm512_setzero_pd());
        }
        let s = springs.as_ptr();
        for k in 0..plates.len() {
            // `ξ != 0`: true where ξ is not zero or is NaN.
            let v = _mm512_loadu_pd(s.add(8 * k));
            hit |= _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(v, _mm512_setzero_pd());
        }
        hit == 0
    }
}

/// The plates of a step in their query order, their copies for the kernel, and their reactions:
/// buffers the contact system keeps between steps.
type PlateLists = (Vec<(Entity, Plate)>, Vec<Plate>, Vec<PlateForce>);

/// Applies every plate's contact to every body, in one pass over each body's nodes, and stores
/// each plate's reaction. Plates are taken in entity order, the order of each body's
/// [`ContactSlip`] (sized here on the first step).
pub fn apply_plate_contact(
    clock: Res<Clock>,
    mut bodies: Query<(
        &mut Nodes,
        &mut ContactSlip,
        &ContactLaw,
        Option<&ContactRadii>,
    )>,
    mut plates: Query<(Entity, &Plate, &mut PlateForce)>,
    mut scratch: Local<Vec<[PlateForce; PLATES_PER_PASS]>>,
    mut list: Local<PlateLists>,
) {
    let (order, list, sums) = &mut *list;
    order.clear();
    for (entity, plate, mut reaction) in &mut plates {
        *reaction = PlateForce::default();
        order.push((entity, *plate));
    }
    order.sort_by_key(|(e, _)| *e);
    list.clear();
    list.extend(order.iter().map(|(_, p)| *p));
    sums.resize(list.len(), PlateForce::default());
    for (mut nodes, mut slip, law, radii) in &mut bodies {
        let Nodes {
            pos, vel, force, ..
        } = &mut *nodes;
        if slip.plates != list.len() || slip.xi.len() != pos.len() * list.len() {
            *slip = ContactSlip {
                plates: list.len(),
                xi: vec![0.0; pos.len() * list.len()],
            };
        }
        let radii = radii.map(|r| &r.0[..]);
        plates_contact(
            pos,
            vel,
            force,
            &mut slip.xi,
            clock.dt,
            law,
            radii,
            list,
            sums,
            &mut scratch,
        );
        for ((entity, _), r) in order.iter().zip(sums.iter()) {
            let (_, _, mut reaction) = plates.get_mut(*entity).expect("listed above");
            reaction.normal += r.normal;
            reaction.tangential += r.tangential;
            reaction.tangential_abs += r.tangential_abs;
            reaction.contacts += r.contacts;
            reaction.sliding += r.sliding;
        }
    }
}

/// Elastic energy stored in the normal contact springs of one plate (J per unit thickness).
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

/// Elastic energy `Σ ½·k_t·ξ²` stored in tangential contact springs (J per unit thickness).
pub fn tangential_spring_energy(slip: &[Real], law: &ContactLaw) -> Real {
    0.5 * law.tangential_stiffness * slip.iter().map(|x| x * x).sum::<Real>()
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: Real = 0.01;

    #[test]
    fn skipping_quiet_blocks_changes_nothing() {
        // 70 nodes (8 whole blocks and a partial one) on a column from y = −1.2 to 1.2 between
        // plates at y = ±1 facing in, some touching either plate, one with a NaN position, one
        // off both plates still holding a spring (to be reset), with per-node radii or without.
        let n = 70;
        let plates = [
            Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0)),
            Plate::new(Vector::new(0.0, -1.0), Vector::new(0.0, 1.0)),
        ];
        let mut pos: Vec<Vector> = (0..n)
            .map(|i| Vector::new(0.01 * i as Real, -1.2 + 2.4 * i as Real / (n - 1) as Real))
            .collect();
        pos[37] = Vector::new(Real::NAN, 0.0);
        let vel: Vec<Vector> = (0..n)
            .map(|i| Vector::new(0.1 * (i as Real).sin(), 0.0))
            .collect();
        let radii: Vec<Real> = (0..n).map(|i| 0.1 + 0.001 * i as Real).collect();
        let mut slip0 = vec![0.0; 2 * n];
        slip0[2 * 34 + 1] = 0.003;
        for radii in [None, Some(&radii[..])] {
            let run = |skip: bool| {
                let mut force = vec![Vector::new(1.0, -2.0); n];
                let mut slip = slip0.clone();
                let s = Slip {
                    xi: &mut slip,
                    stride: 2,
                    first: 0,
                    dt: DT,
                };
                let out = contact_chunk(&pos, &vel, &mut force, s, &law(), radii, &plates, skip);
                let bits: Vec<u64> = force
                    .iter()
                    .flat_map(|f| [f.x.to_bits(), f.y.to_bits()])
                    .chain(slip.iter().map(|x| x.to_bits()))
                    .chain(out.iter().flat_map(|o| {
                        [
                            o.normal.to_bits(),
                            o.tangential.to_bits(),
                            o.contacts.into(),
                        ]
                    }))
                    .collect();
                (bits, out[0].contacts + out[1].contacts, slip[2 * 34 + 1])
            };
            let (plain, contacts, reset) = run(false);
            assert!(contacts > 4, "{contacts}");
            assert_eq!(reset, 0.0);
            assert!(run(true).0 == plain, "radii {:?}", radii.is_some());
            // Where the skip runs, it skips: the middle blocks are quiet, the one holding the
            // NaN position and the spring (nodes 32–39) is not, nor the first, which touches a
            // plate; the partial last block is never tested.
            if Simd::selected() == Simd::Avx512 {
                let blocks = n / QUIET_BLOCK;
                let busy = |b| {
                    let r = law().radius;
                    next_busy_block(Simd::Avx512, b, blocks, &pos, radii, r, &slip0, &plates)
                };
                assert_eq!(busy(0), 0);
                assert_eq!(busy(3), 4);
                assert_eq!(busy(4), 4);
                assert!(busy(5) > 5);
                assert_eq!(busy(blocks), blocks);
            }
        }
    }

    fn law() -> ContactLaw {
        ContactLaw {
            stiffness: 10.0,
            tangential_stiffness: 8.0,
            friction: 0.5,
            viscosity: 2.0,
            radius: 0.5,
        }
    }

    /// One step of one node against a plate at `y = 1` facing down, the node at `y = 0.8`
    /// (overlap 0.3, `f_n = 3`, cap `μ·f_n = 1.5`), moving at `vx` with its spring at `xi`.
    fn touch(vx: Real, xi: Real) -> (Vector, Real, PlateForce) {
        let plate = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        let mut f = [Vector::ZERO];
        let mut slip = [xi];
        let r = plate_contact(
            &[Vector::new(0.0, 0.8)],
            &[Vector::new(vx, 0.0)],
            &mut f,
            &mut slip,
            DT,
            &law(),
            None,
            &plate,
            &mut Vec::new(),
        );
        (f[0], slip[0], r)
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
            &mut [0.0; 2],
            DT,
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
    fn a_sticking_contact_is_a_spring_and_a_dashpot() {
        // The plate's tangent `n.perp()` is +x. At 0.05 the spring goes from 0.1 to 0.1005 and the
        // force −8·0.1005 − 2·0.05 = −0.904 stays under the cap 1.5.
        let (f, xi, r) = touch(0.05, 0.1);
        let expect = -8.0 * 0.1005 - 2.0 * 0.05;
        assert!((xi - 0.1005).abs() < 1e-15, "spring {xi}");
        assert!((f.x - expect).abs() < 1e-12, "force {f:?}");
        assert_eq!(r.sliding, 0);
        assert!((r.tangential + expect).abs() < 1e-12);
        // At rest the spring alone holds: a node sticks with no velocity at all, which a purely
        // viscous law cannot do.
        let (f, xi, _) = touch(0.0, 0.15);
        assert_eq!(xi, 0.15);
        assert!((f.x + 8.0 * 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_contact_past_the_cap_slides_at_mu_fn_and_its_spring_is_set_back() {
        // ξ = 0.3 + 0.001 > μ·f_n/k_t = 0.1875: the force is the cap against the stretch and the
        // spring holds exactly the cap.
        let (f, xi, r) = touch(0.1, 0.3);
        assert!((f.x + 1.5).abs() < 1e-12, "force {f:?}");
        assert!((xi - 1.5 / 8.0).abs() < 1e-15, "spring {xi}");
        assert_eq!(r.sliding, 1);
        // Sliding the other way flips both.
        let (f, xi, _) = touch(-0.1, -0.3);
        assert!((f.x - 1.5).abs() < 1e-12 && (xi + 1.5 / 8.0).abs() < 1e-15);
        // A fast reversal: the dashpot alone passes the cap. The force is capped, the spring
        // keeps what it had (0.05 − 0.01) and is not lengthened to the cap.
        let (f, xi, r) = touch(-1.0, 0.05);
        assert!((f.x - 1.5).abs() < 1e-12, "force {f:?}");
        assert!((xi - 0.04).abs() < 1e-15, "spring {xi}");
        assert_eq!(r.sliding, 1);
    }

    #[test]
    fn the_spring_resets_when_the_node_leaves_the_plate() {
        let plate = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        let mut slip = [0.1, -0.2];
        let mut f = [Vector::ZERO; 2];
        // The first node touches (its spring lives on), the second is 0.1 off the plate.
        plate_contact(
            &[Vector::new(0.0, 0.8), Vector::new(1.0, 0.4)],
            &[Vector::ZERO; 2],
            &mut f,
            &mut slip,
            DT,
            &law(),
            None,
            &plate,
            &mut Vec::new(),
        );
        assert_eq!(slip, [0.1, 0.0]);
        assert_eq!(f[1], Vector::ZERO);
    }

    #[test]
    fn without_friction_there_is_no_tangential_force_and_no_spring() {
        let mut l = law();
        l.friction = 0.0;
        let (f, xi, sliding) = l.tangential(3.0, 0.7, 0.2, DT);
        assert_eq!((f.abs(), xi.abs(), sliding), (0.0, 0.0, true));
    }

    #[test]
    fn one_pass_over_several_plates_gives_the_bits_of_one_pass_per_plate() {
        let mut top = Plate::new(Vector::new(0.0, 1.0), Vector::new(0.0, -1.0));
        top.velocity = Vector::new(0.3, -0.1);
        let bottom = Plate::new(Vector::new(0.0, -1.0), Vector::new(0.0, 1.0));
        let plates = [top, bottom, top, bottom, bottom];
        let np = plates.len();
        // Nodes in a column across both plates, over more than one chunk.
        let n = 2 * CONTACT_CHUNK + 17;
        let pos: Vec<Vector> = (0..n)
            .map(|i| Vector::new(0.01 * i as f64, -1.3 + 2.6 * i as f64 / n as f64))
            .collect();
        let vel: Vec<Vector> = (0..n)
            .map(|i| Vector::new((0.1 * i as f64).sin(), 0.0))
            .collect();
        let radii: Vec<Real> = (0..n).map(|i| 0.4 + 0.1 * (i % 3) as f64).collect();
        // Springs at all sorts of stretches, some past the cap, some on nodes off the plate.
        let start = |i: usize, p: usize| 0.05 * ((0.37 * (i * np + p) as f64).sin());
        let mut scratch = Vec::new();
        let mut one = vec![Vector::new(1.0, 2.0); n];
        let mut one_slip: Vec<Real> = (0..n * np).map(|k| start(k / np, k % np)).collect();
        let mut sums = [PlateForce::default(); 5];
        let mut each = vec![Vector::new(1.0, 2.0); n];
        let mut each_slip: Vec<Vec<Real>> = (0..np)
            .map(|p| (0..n).map(|i| start(i, p)).collect())
            .collect();
        // Two steps, so the second starts from the springs the first left.
        for _ in 0..2 {
            plates_contact(
                &pos,
                &vel,
                &mut one,
                &mut one_slip,
                DT,
                &law(),
                Some(&radii),
                &plates,
                &mut sums,
                &mut scratch,
            );
            for ((p, sum), slip) in plates.iter().zip(&sums).zip(&mut each_slip) {
                let r = plate_contact(
                    &pos,
                    &vel,
                    &mut each,
                    slip,
                    DT,
                    &law(),
                    Some(&radii),
                    p,
                    &mut scratch,
                );
                assert!(r.contacts > 0 && r.sliding > 0 && r.sliding < r.contacts);
                assert_eq!(
                    (
                        r.normal,
                        r.tangential,
                        r.tangential_abs,
                        r.contacts,
                        r.sliding
                    ),
                    (
                        sum.normal,
                        sum.tangential,
                        sum.tangential_abs,
                        sum.contacts,
                        sum.sliding
                    )
                );
            }
            assert_eq!(one, each);
            for (p, slip) in each_slip.iter().enumerate() {
                for i in 0..n {
                    assert_eq!(one_slip[i * np + p].to_bits(), slip[i].to_bits());
                }
            }
        }
    }
}
