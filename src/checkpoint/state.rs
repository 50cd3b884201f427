//! The mutable state of a world: what a checkpoint saves and a resumed run overwrites in a world
//! rebuilt from the same scene. Everything the scene alone determines (reference positions,
//! masses, CSR topology, stiffnesses, defects, grips, constants) is rebuilt, not stored.
//!
//! Left out on purpose, because every step overwrites them before anything reads them: the force
//! loop's grid scratch (positions, displacements, forces and stretches of the padded cells) and the
//! contact pass's per-chunk sums (`Local` scratch of `apply_plate_contact`). No system draws random
//! numbers after spawn, so there is no generator state to keep.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::components::{Bonds, ContactSlip, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, FailureStats, Recorder, Status};
use crate::saved_state::SavedParts;

/// The state of one body.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BodyState {
    pos: Vec<Vector>,
    vel: Vec<Vector>,
    /// The last step's forces: the first half-kick of the next step reads them.
    force: Vec<Vector>,
    intact: Vec<bool>,
    broken: Vec<u32>,
    max_stretch: Vec<Real>,
    /// The force loop's stiffness mirror, stored rather than rebuilt from `intact` so that it
    /// comes back exactly as it was, whatever wrote it.
    grid_k: Vec<f32>,
    /// The tangential contact springs: plates per node and their elongations.
    slip: (usize, Vec<Real>),
}

/// The state of one plate.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PlateState {
    plate: Plate,
    force: PlateForce,
}

/// The mutable state of a whole world, bodies and plates in entity order.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldState {
    bodies: Vec<BodyState>,
    plates: Vec<PlateState>,
    clock: Clock,
    status: Status,
    stats: FailureStats,
    recorder: Recorder,
    /// The parts the loading's plugin registered ([`SavedParts`]): name and encoded state.
    loading: Vec<(String, Vec<u8>)>,
}

fn capture_parts(world: &mut World) -> Vec<(String, Vec<u8>)> {
    let parts = world
        .get_resource::<SavedParts>()
        .cloned()
        .unwrap_or_default();
    parts
        .0
        .iter()
        .map(|p| (p.name.to_string(), (p.save)(world)))
        .collect()
}

/// Checks every saved part against the world before writing any, so a mismatch leaves the
/// world as it was.
fn restore_parts(world: &mut World, saved: Vec<(String, Vec<u8>)>) -> Result<(), String> {
    let parts = world
        .get_resource::<SavedParts>()
        .cloned()
        .unwrap_or_default();
    let names = |v: &mut dyn Iterator<Item = String>| v.collect::<Vec<_>>().join(", ");
    if parts.0.len() != saved.len()
        || parts
            .0
            .iter()
            .zip(&saved)
            .any(|(p, (name, _))| p.name != name)
    {
        return Err(format!(
            "the loading's state saved ({}) is not the scene's loading's ({})",
            names(&mut saved.iter().map(|(n, _)| n.clone())),
            names(&mut parts.0.iter().map(|p| p.name.to_string())),
        ));
    }
    for (p, (_, bytes)) in parts.0.iter().zip(&saved) {
        (p.check)(world, bytes).map_err(|e| format!("{}: {e}", p.name))?;
    }
    for (p, (_, bytes)) in parts.0.iter().zip(&saved) {
        (p.restore)(world, bytes);
    }
    Ok(())
}

impl WorldState {
    /// The step the state was taken at.
    pub fn step(&self) -> u64 {
        self.clock.step
    }
}

/// Takes the mutable state of `world`.
pub fn capture(world: &mut World) -> WorldState {
    let mut bodies: Vec<(Entity, BodyState)> = world
        .query::<(Entity, &Nodes, &Bonds, Option<&ContactSlip>)>()
        .iter(world)
        .map(|(e, n, b, slip)| {
            (
                e,
                BodyState {
                    pos: n.pos.clone(),
                    vel: n.vel.clone(),
                    force: n.force.clone(),
                    intact: b.intact.clone(),
                    broken: b.broken.clone(),
                    max_stretch: b.max_stretch.clone(),
                    grid_k: b.grid.k.clone(),
                    slip: slip.map_or((0, Vec::new()), |s| (s.plates, s.xi.clone())),
                },
            )
        })
        .collect();
    bodies.sort_by_key(|(e, _)| *e);
    let mut plates: Vec<(Entity, PlateState)> = world
        .query::<(Entity, &Plate, &PlateForce)>()
        .iter(world)
        .map(|(e, p, f)| {
            (
                e,
                PlateState {
                    plate: *p,
                    force: *f,
                },
            )
        })
        .collect();
    plates.sort_by_key(|(e, _)| *e);
    WorldState {
        bodies: bodies.into_iter().map(|(_, b)| b).collect(),
        plates: plates.into_iter().map(|(_, p)| p).collect(),
        clock: *world.resource::<Clock>(),
        status: world.resource::<Status>().clone(),
        stats: *world.resource::<FailureStats>(),
        recorder: world.resource::<Recorder>().clone(),
        loading: capture_parts(world),
    }
}

/// Overwrites the mutable state of `world` (rebuilt from the scene `state` was taken from) with
/// `state`.
///
/// # Errors
/// A message saying what does not match (body or plate count, array lengths, time step) if the
/// world is not the one the state came from; `world` is left untouched then.
pub fn restore(world: &mut World, state: WorldState) -> Result<(), String> {
    let plate_count = world.query::<&Plate>().iter(world).count();
    if plate_count != state.plates.len() {
        return Err(format!(
            "{} plates saved, the scene makes {plate_count}",
            state.plates.len()
        ));
    }
    let dt = world.resource::<Clock>().dt;
    if dt.to_bits() != state.clock.dt.to_bits() {
        return Err(format!(
            "time step {:e} s saved, the scene makes {dt:e} s",
            state.clock.dt
        ));
    }
    let mut q = world.query::<(Entity, &mut Nodes, &mut Bonds, Has<ContactSlip>)>();
    let mut bodies: Vec<_> = q.iter_mut(world).collect();
    bodies.sort_by_key(|(e, ..)| *e);
    if bodies.len() != state.bodies.len() {
        return Err(format!(
            "{} bodies saved, the scene makes {}",
            state.bodies.len(),
            bodies.len()
        ));
    }
    for (k, ((_, n, b, has_slip), s)) in bodies.iter().zip(&state.bodies).enumerate() {
        let (plates, xi) = &s.slip;
        // Empty before the first contact pass sizes it; otherwise one per node and plate.
        if !(xi.is_empty() || (*has_slip && xi.len() == n.pos.len() * plates)) {
            return Err(format!(
                "body {k}: {} tangential contact springs saved for {plates} plates, the scene \
                 makes {} nodes",
                xi.len(),
                n.pos.len()
            ));
        }
        let lengths = [
            ("positions", s.pos.len(), n.pos.len()),
            ("velocities", s.vel.len(), n.vel.len()),
            ("forces", s.force.len(), n.force.len()),
            ("bond states", s.intact.len(), b.intact.len()),
            ("broken counts", s.broken.len(), b.broken.len()),
            ("max stretches", s.max_stretch.len(), b.max_stretch.len()),
            ("grid stiffnesses", s.grid_k.len(), b.grid.k.len()),
        ];
        for (what, saved, built) in lengths {
            if saved != built {
                return Err(format!(
                    "body {k}: {saved} {what} saved, the scene makes {built}"
                ));
            }
        }
    }
    drop(bodies);
    restore_parts(world, state.loading)?;
    let mut q = world.query::<(Entity, &mut Nodes, &mut Bonds, Option<&mut ContactSlip>)>();
    let mut bodies: Vec<_> = q.iter_mut(world).collect();
    bodies.sort_by_key(|(e, ..)| *e);
    for ((_, n, b, slip), s) in bodies.iter_mut().zip(state.bodies) {
        if let Some(slip) = slip {
            (slip.plates, slip.xi) = s.slip;
        }
        n.pos = s.pos;
        n.vel = s.vel;
        n.force = s.force;
        b.intact = s.intact;
        b.broken = s.broken;
        b.max_stretch = s.max_stretch;
        b.top_stretch = Real::INFINITY;
        b.grid.k = s.grid_k;
    }
    let mut q = world.query::<(Entity, &mut Plate, &mut PlateForce)>();
    let mut plates: Vec<_> = q.iter_mut(world).collect();
    plates.sort_by_key(|(e, ..)| *e);
    for ((_, p, f), s) in plates.iter_mut().zip(state.plates) {
        **p = s.plate;
        **f = s.force;
    }
    world.insert_resource(state.clock);
    world.insert_resource(state.status);
    world.insert_resource(state.stats);
    world.insert_resource(state.recorder);
    Ok(())
}
