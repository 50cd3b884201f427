//! The work that the plates' contacts and the global damping do on a body, integrated step by
//! step, so that a loading can draw an energy balance without any change to the contact or
//! damping systems.
//!
//! [`account_energy`] runs in [`StepSystems::Contact`](crate::sim::StepSystems::Contact), after
//! the contact pass, where the positions are `x(n+1)` and the velocities the half-step
//! `v(n+1/2)` that contact and damping read. It recomputes each node's contact force with the
//! contact kernel itself ([`plate_contact`] on a zeroed array: the same bits as the force the
//! node got; the ledger advances its own copy of each plate's tangential springs in step with the
//! body's, since the kernel updates them) and its damping force with the damping kernel, and adds
//! the trapezoidal work
//! `½(f(n) + f(n+1))·(x(n+1) − x(n))`. That is the rule under which velocity-Verlet balances
//! kinetic energy exactly: `ΔKE = Σ ½(f(n) + f(n+1))·Δx` plus a term `Σ(|f(N)|² − |f(0)|²)·dt²/8m`
//! that telescopes to the end points and is negligible here.

use bevy_ecs::prelude::*;

use crate::components::{Bonds, ContactLaw, ContactRadii, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::{Clock, Damping};
use crate::saved_state::Saved;
use crate::systems::contact::{plate_contact, tangential_spring_energy};
use crate::systems::damping::viscous_damping;

/// One plate's last step, as the ledger keeps it: the plate (an entity, or its bits in a
/// checkpoint), each node's normal and tangential contact force, and each node's tangential
/// spring.
type PlateStep<P> = (P, Vec<Vector>, Vec<Vector>, Vec<Real>);

/// Running totals of the work done on one body (J per unit thickness), and the last step's
/// forces they integrate from.
#[derive(Resource, Debug, Clone)]
pub struct EnergyLedger {
    /// The body.
    pub body: Entity,
    /// Work of the normal contact forces on the body: minus the energy stored in the contact
    /// springs for fixed plates (the penalty is elastic).
    pub contact_normal_work: Real,
    /// Minus the work of the tangential contact forces over each node's slip relative to the
    /// plate: what friction dissipated plus what its springs hold ([`Self::friction_dissipated`]).
    pub tangential_work: Real,
    /// Elastic energy `Σ ½·k_t·ξ²` in the tangential contact springs now, over every plate.
    pub tangential_spring: Real,
    /// Energy dissipated by the global damping: minus the damping forces' work.
    pub damping_dissipated: Real,
    prev_pos: Vec<Vector>,
    prev_damping: Vec<Vector>,
    /// Per plate: its entity, the last normal and tangential contact force of each node, and
    /// each node's tangential spring.
    prev_contact: Vec<PlateStep<Entity>>,
    scratch: Vec<Vector>,
    chunks: Vec<[PlateForce; crate::systems::contact::PLATES_PER_PASS]>,
}

/// What a checkpoint keeps of an [`EnergyLedger`]: its totals and the last step's forces and
/// positions it integrates from (plates by entity bits; a world rebuilt from the same scene spawns
/// the same entities).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct LedgerState {
    totals: [Real; 4],
    prev_pos: Vec<Vector>,
    prev_damping: Vec<Vector>,
    prev_contact: Vec<PlateStep<u64>>,
}

impl EnergyLedger {
    /// The state a checkpoint saves.
    pub fn save(&self) -> LedgerState {
        LedgerState {
            totals: [
                self.contact_normal_work,
                self.tangential_work,
                self.tangential_spring,
                self.damping_dissipated,
            ],
            prev_pos: self.prev_pos.clone(),
            prev_damping: self.prev_damping.clone(),
            prev_contact: self
                .prev_contact
                .iter()
                .map(|(e, n, t, xi)| (e.to_bits(), n.clone(), t.clone(), xi.clone()))
                .collect(),
        }
    }

    /// Restores a saved state.
    ///
    /// # Errors
    /// If the saved arrays do not fit this ledger's body or a plate entity is not valid.
    pub fn restore_state(&mut self, s: LedgerState) -> Result<(), String> {
        let n = self.prev_pos.len();
        if s.prev_pos.len() != n
            || s.prev_damping.len() != n
            || s.prev_contact
                .iter()
                .any(|c| c.1.len() != n || c.2.len() != n || c.3.len() != n)
        {
            return Err(format!(
                "energy ledger saved for another body size (not {n} nodes)"
            ));
        }
        let mut contact = Vec::with_capacity(s.prev_contact.len());
        for (bits, normal, tangential, xi) in s.prev_contact {
            let e = Entity::try_from_bits(bits)
                .ok_or_else(|| format!("energy ledger names no valid entity ({bits:#x})"))?;
            contact.push((e, normal, tangential, xi));
        }
        [
            self.contact_normal_work,
            self.tangential_work,
            self.tangential_spring,
            self.damping_dissipated,
        ] = s.totals;
        self.prev_pos = s.prev_pos;
        self.prev_damping = s.prev_damping;
        self.prev_contact = contact;
        Ok(())
    }

    /// A ledger for `body` starting at `pos` with no force (the engine's forces start at zero).
    pub fn new(body: Entity, pos: &[Vector]) -> Self {
        Self {
            body,
            contact_normal_work: 0.0,
            tangential_work: 0.0,
            tangential_spring: 0.0,
            damping_dissipated: 0.0,
            prev_pos: pos.to_vec(),
            prev_damping: vec![Vector::ZERO; pos.len()],
            prev_contact: Vec::new(),
            scratch: vec![Vector::ZERO; pos.len()],
            chunks: Vec::new(),
        }
    }

    /// Energy dissipated by friction and its dashpot (J per unit thickness): the tangential
    /// forces' work less the elastic energy their springs still hold, which is returned if the
    /// springs unload and lost only when a node slides or leaves the plate.
    pub fn friction_dissipated(&self) -> Real {
        self.tangential_work - self.tangential_spring
    }

    /// The tangential springs of `plate`'s contacts as the ledger last advanced them (the body's
    /// own, node by node), if the ledger has met the plate.
    pub fn slip(&self, plate: Entity) -> Option<&[Real]> {
        self.prev_contact
            .iter()
            .find(|c| c.0 == plate)
            .map(|c| &c.3[..])
    }
}

/// Adds the step's contact and damping work to the [`EnergyLedger`].
pub fn account_energy(
    clock: Res<Clock>,
    damping: Res<Damping>,
    mut ledger: ResMut<EnergyLedger>,
    bodies: Query<(&Nodes, &ContactLaw, Option<&ContactRadii>)>,
    plates: Query<(Entity, &Plate)>,
) -> Result {
    let ledger = &mut *ledger;
    let (nodes, law, radii) = bodies.get(ledger.body)?;
    let radii = radii.map(|r| &r.0[..]);
    let n = nodes.len();
    let mut spring = 0.0;
    for (entity, plate) in &plates {
        let at = match ledger.prev_contact.iter().position(|p| p.0 == entity) {
            Some(at) => at,
            None => {
                let zero = vec![Vector::ZERO; n];
                ledger
                    .prev_contact
                    .push((entity, zero.clone(), zero, vec![0.0; n]));
                ledger.prev_contact.len() - 1
            }
        };
        ledger.scratch.fill(Vector::ZERO);
        plate_contact(
            &nodes.pos,
            &nodes.vel,
            &mut ledger.scratch,
            &mut ledger.prev_contact[at].3,
            clock.dt,
            law,
            radii,
            plate,
            &mut ledger.chunks,
        );
        let (_, prev_n, prev_t, slip) = &mut ledger.prev_contact[at];
        spring += tangential_spring_energy(slip, law);
        let slip_of_plate = plate.velocity * clock.dt;
        let (mut normal_work, mut tangential_work) = (0.0, 0.0);
        for i in 0..n {
            let f = ledger.scratch[i];
            if f == Vector::ZERO && prev_n[i] == Vector::ZERO && prev_t[i] == Vector::ZERO {
                continue;
            }
            let f_n = plate.normal * f.dot(plate.normal);
            let f_t = f - f_n;
            let dx = nodes.pos[i] - ledger.prev_pos[i];
            normal_work += 0.5 * (prev_n[i] + f_n).dot(dx);
            tangential_work += 0.5 * (prev_t[i] + f_t).dot(dx - slip_of_plate);
            prev_n[i] = f_n;
            prev_t[i] = f_t;
        }
        ledger.contact_normal_work += normal_work;
        ledger.tangential_work -= tangential_work;
    }
    ledger.tangential_spring = spring;
    if damping.gamma != 0.0 {
        ledger.scratch.fill(Vector::ZERO);
        viscous_damping(&mut ledger.scratch, &nodes.vel, &nodes.mass, damping.gamma);
        let mut work = 0.0;
        for i in 0..n {
            let dx = nodes.pos[i] - ledger.prev_pos[i];
            work += 0.5 * (ledger.prev_damping[i] + ledger.scratch[i]).dot(dx);
        }
        ledger.prev_damping.copy_from_slice(&ledger.scratch);
        ledger.damping_dissipated -= work;
    }
    ledger.prev_pos.copy_from_slice(&nodes.pos);
    Ok(())
}

/// Energy that the broken bonds took to break: `Σ ½·k_b·|ξ_b|·s0²` over the broken bonds, each
/// counted once (J per unit thickness), the work to failure of a PMB bond, as in the fracture
/// energy case of the verification suite (`validation::fracture::cut_energy`).
pub fn fracture_energy(bonds: &Bonds, s0: Real) -> Real {
    let halves: Real = (0..bonds.neighbor.len())
        .filter(|&b| !bonds.intact[b])
        .map(|b| 0.5 * bonds.stiffness[b] * bonds.rest_len[b] * s0 * s0)
        .sum();
    // Every bond is stored from both ends.
    0.5 * halves
}

impl Saved for EnergyLedger {
    type State = LedgerState;
    fn save(&self) -> LedgerState {
        EnergyLedger::save(self)
    }
    fn check(&self, state: &LedgerState) -> Result<(), String> {
        // Restoring a copy checks exactly what restoring the ledger would.
        self.clone().restore_state(state.clone())
    }
    fn restore(&mut self, state: LedgerState) {
        self.restore_state(state).expect("checked");
    }
}
