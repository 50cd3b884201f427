//! Case 10: friction (`scenes/verification/friction.ron`). A block on a fixed plate, pressed on it
//! by a uniform force per node of total `N` and pushed along it by one of total `T`, both ramped
//! up together (a half-cosine over [`RAMP_STEPS`]) and then held. Coulomb's law says the block
//! sticks for `T < μN`, held by the tangential springs alone (its contact row moves by the
//! springs' elastic stretch `T/(n_c·k_t)` and then not at all), and slides for `T > μN` with a
//! friction force `μN`, so its centre accelerates at `(T − μN)/M`. The case loads it at
//! `T = 0.8·μN` and `T = 1.2·μN`. A purely viscous regularization fails the first half: the block
//! creeps at `T/(n_c·η + γ·M)`, metres per second here.
//!
//! The scene keeps the engine's default damping (0.02 of critical at `ω0`): without it the
//! sliding block's bounce on its undamped normal springs rings up to ±25% of `N` within a few
//! thousand steps (friction feeds it). The velocity check allows for its drag `γ·M·v`.

use std::f64::consts::PI;

use bevy_ecs::prelude::*;

use crate::components::{ContactLaw, Measured, Nodes, Plate, PlateForce};
use crate::math::{Real, Vector};
use crate::resources::Clock;
use crate::scene::{Body, Scene};
use crate::sim::{Sim, StepSystems};

use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// Steps of the load's ramp: about 25 periods of the block's bounce on its contact springs, slow
/// enough that it excites little of the bounce.
pub const RAMP_STEPS: u64 = 8000;

/// Steps the load is held after the ramp in the sticking run: about 60 bounce periods and many
/// relaxation times of the tangential springs' dashpots, where a viscous law would creep by
/// hundreds of times the elastic stretch.
pub const HOLD_STEPS: u64 = 20_000;

/// The normal load of the case (N per m of thickness): an overlap of about 0.05 of the spacing.
pub const NORMAL_LOAD: Real = 1.75e5;

/// A uniform force per node, `(tangential, −normal)/n` in all, ramped up by a half-cosine over
/// `ramp_steps` and held: the block's pressing and pushing load.
#[derive(Resource, Debug, Clone, Copy)]
pub struct BlockLoad {
    /// Total normal load `N`, pressing the block down on the plate (N per m).
    pub normal: Real,
    /// Total tangential load `T` along +x (N per m).
    pub tangential: Real,
    /// Steps of the ramp.
    pub ramp_steps: u64,
}

impl BlockLoad {
    /// The fraction of the full load applied at `step`.
    pub fn ramp(&self, step: u64) -> Real {
        let s = (step as Real / self.ramp_steps as Real).min(1.0);
        0.5 - 0.5 * (PI * s).cos()
    }
}

/// Adds the [`BlockLoad`] to every node, after the contact pass and before the damping.
pub fn load_block(clock: Res<Clock>, load: Res<BlockLoad>, mut bodies: Query<&mut Nodes>) {
    let ramp = load.ramp(clock.step);
    for mut nodes in &mut bodies {
        let f = Vector::new(load.tangential, -load.normal) * (ramp / nodes.len() as Real);
        for x in &mut nodes.force {
            *x += f;
        }
    }
}

/// The friction scene of `mode` (Quick: the same block; Full: one of 80 × 16 nodes at half the
/// spacing, the same size).
pub fn friction_scene(mode: Mode) -> Scene {
    let mut s = scene(scenes::FRICTION);
    if mode == Mode::Full
        && let Body::Rect { spacing, .. } = &mut s.body
    {
        *spacing *= 0.5;
    }
    s
}

/// The block of `scene` at rest on a fixed plate touching its lowest row with zero overlap, with
/// `load` applied. The plate is the measured one.
pub fn block_on_plate(scene: &Scene, load: BlockLoad) -> Sim {
    let mut sim = Sim::from_scene(scene).expect("a valid friction scene");
    let bottom = {
        let (nodes, _) = sim.body();
        nodes
            .ref_pos
            .iter()
            .map(|p| p.y)
            .fold(Real::INFINITY, Real::min)
    };
    let radius = {
        let mut q = sim.world.query::<&ContactLaw>();
        q.iter(&sim.world).next().expect("one body").radius
    };
    sim.world.spawn((
        Plate::new(Vector::new(0.0, bottom - radius), Vector::new(0.0, 1.0)),
        PlateForce::default(),
        Measured,
    ));
    sim.world.insert_resource(load);
    sim.add_systems(
        load_block
            .after(StepSystems::Contact)
            .before(StepSystems::Damping),
    );
    sim
}

/// What a block run shows at one moment.
#[derive(Debug, Clone, Copy)]
pub struct BlockState {
    /// Step.
    pub step: u64,
    /// Mean x displacement of the nodes in contact (m).
    pub contact_slip: Real,
    /// The centre of mass's x velocity (m/s).
    pub centre_vx: Real,
    /// Friction on the block along x (N per m).
    pub friction: Real,
    /// The plate's normal force (N per m).
    pub normal: Real,
    /// Nodes in contact, and of those, sliding.
    pub contacts: (u32, u32),
}

/// The state of the block `sim` now.
pub fn block_state(sim: &mut Sim) -> BlockState {
    let (plate, force) = {
        let mut q = sim.world.query::<(&Plate, &PlateForce)>();
        let (p, f) = q.iter(&sim.world).next().expect("the plate");
        (*p, *f)
    };
    let (nodes, _) = sim.body();
    let (mut slip, mut touching) = (0.0, 0usize);
    let (mut momentum, mut mass) = (0.0, 0.0);
    for i in 0..nodes.len() {
        if nodes.pos[i].y - plate.point.y < 0.5 * sim.derived().spacing {
            slip += nodes.pos[i].x - nodes.ref_pos[i].x;
            touching += 1;
        }
        momentum += nodes.mass[i] * nodes.vel[i].x;
        mass += nodes.mass[i];
    }
    BlockState {
        step: sim.clock().step,
        contact_slip: slip / touching.max(1) as Real,
        centre_vx: momentum / mass,
        // The plate takes `tangential` along its tangent; the block the opposite.
        friction: -force.tangential * plate.normal.perp().x,
        normal: force.normal,
        contacts: (force.contacts, force.sliding),
    }
}

/// Runs `sim` for `steps`, sampling its [`BlockState`] every `every` steps.
pub fn run_block(sim: &mut Sim, steps: u64, every: u64) -> Vec<BlockState> {
    let mut out = vec![block_state(sim)];
    while sim.clock().step < steps {
        sim.run_steps(every.min(steps - sim.clock().step));
        out.push(block_state(sim));
    }
    out
}

/// What the case measures of the sticking run.
#[derive(Debug, Clone, Copy)]
pub struct Stick {
    /// The contact row's slip at the end over the springs' elastic stretch `T/(n_c·k_t)`.
    pub slip_over_elastic: Real,
    /// The slip over the second half of the hold, over the elastic stretch.
    pub creep_over_elastic: Real,
    /// Friction over `T` at the end (equilibrium: 1).
    pub friction_over_load: Real,
    /// The elastic stretch (m).
    pub elastic: Real,
    /// Contact nodes and those sliding at the end.
    pub contacts: (u32, u32),
}

/// Loads the block of `scene` at `T = ratio·μ·N` for [`RAMP_STEPS`] + [`HOLD_STEPS`].
pub fn stick(scene: &Scene, ratio: Real) -> (Stick, Vec<BlockState>) {
    let load = BlockLoad {
        normal: NORMAL_LOAD,
        tangential: ratio * scene.contact.friction * NORMAL_LOAD,
        ramp_steps: RAMP_STEPS,
    };
    let mut sim = block_on_plate(scene, load);
    let end = RAMP_STEPS + HOLD_STEPS;
    let states = run_block(&mut sim, end, 100);
    let last = *states.last().expect("sampled");
    let mid = states
        .iter()
        .find(|s| s.step >= RAMP_STEPS + HOLD_STEPS / 2)
        .expect("sampled");
    let kt = sim.derived().tangential_stiffness;
    let elastic = load.tangential / (Real::from(last.contacts.0) * kt);
    let s = Stick {
        slip_over_elastic: last.contact_slip / elastic,
        creep_over_elastic: (last.contact_slip - mid.contact_slip) / elastic,
        friction_over_load: -last.friction / load.tangential,
        elastic,
        contacts: last.contacts,
    };
    (s, states)
}

/// What the case measures of the sliding run.
#[derive(Debug, Clone, Copy)]
pub struct Slide {
    /// Mean friction over `μ·N` over the hold.
    pub friction_over_mu_n: Real,
    /// The centre's x velocity at the end over Coulomb's: `∫(T − μN)dt/M`, less the global
    /// damping's drag `γ·v`.
    pub velocity_over_coulomb: Real,
    /// The largest `|friction/μN − 1|` over the hold's second half: how far the normal force
    /// rings about `N`.
    pub ringing: Real,
    /// The fraction of the contact nodes sliding at the end.
    pub sliding: Real,
}

/// Loads the block of `scene` at `T = ratio·μ·N` for [`RAMP_STEPS`] + `hold` steps.
pub fn slide(scene: &Scene, ratio: Real, hold: u64) -> (Slide, Vec<BlockState>) {
    let mu = scene.contact.friction;
    let load = BlockLoad {
        normal: NORMAL_LOAD,
        tangential: ratio * mu * NORMAL_LOAD,
        ramp_steps: RAMP_STEPS,
    };
    let mut sim = block_on_plate(scene, load);
    let end = RAMP_STEPS + hold;
    // Every step: the normal force rings at the block's bounce period (about 300 steps), which a
    // sparser sampling would alias into the mean.
    let states = run_block(&mut sim, end, 1);
    let (nodes, _) = sim.body();
    let mass: Real = nodes.mass.iter().sum();
    let dt = sim.clock().dt;
    let gamma = sim.derived().damping;
    // The loads each step's kick applies (the force array of step k holds the ramp of step k);
    // the damping `−γ·m_i·v_i` sums to `−γ·M·v` on the centre.
    let coulomb = (0..end).fold(0.0, |v: Real, k| {
        v + dt * ((load.tangential - mu * load.normal) * load.ramp(k) / mass - gamma * v)
    });
    let held: Vec<&BlockState> = states.iter().filter(|s| s.step > RAMP_STEPS).collect();
    let friction = held.iter().map(|s| -s.friction).sum::<Real>() / held.len() as Real;
    let last = states.last().expect("sampled");
    let s = Slide {
        friction_over_mu_n: friction / (mu * load.normal),
        velocity_over_coulomb: last.centre_vx / coulomb,
        ringing: held[held.len() / 2..]
            .iter()
            .map(|s| (-s.friction / (mu * load.normal) - 1.0).abs())
            .fold(0.0, Real::max),
        sliding: Real::from(last.contacts.1) / Real::from(last.contacts.0.max(1)),
    };
    (s, states)
}

/// Steps the sliding run holds its load: the block reaches tens of metres per second, and
/// Coulomb's force does not depend on the speed.
pub const SLIDE_HOLD_STEPS: u64 = 4000;

/// Case 10.
pub fn friction(mode: Mode) -> CaseReport {
    let s = friction_scene(mode);
    let mut r = CaseReport::new(
        10,
        "friction",
        "Friction: a block sticks below μN and slides at μN",
        &["scenes/verification/friction.ron"],
    );
    let (st, stick_states) = stick(&s, 0.8);
    r.check(Check::new(
        "T = 0.8 μN: contact slip / elastic stretch T/(n_c k_t)",
        st.slip_over_elastic,
        1.0,
        Tolerance::Relative(0.01),
    ));
    r.check(Check::new(
        "T = 0.8 μN: creep over the hold's second half / elastic stretch",
        st.creep_over_elastic.abs(),
        0.01,
        Tolerance::Below,
    ));
    r.check(Check::new(
        "T = 0.8 μN: friction / T",
        st.friction_over_load,
        1.0,
        Tolerance::Relative(0.01),
    ));
    let (sl, slide_states) = slide(&s, 1.2, SLIDE_HOLD_STEPS);
    r.check(Check::new(
        "T = 1.2 μN: friction / μN while sliding",
        sl.friction_over_mu_n,
        1.0,
        Tolerance::Relative(0.01),
    ));
    r.check(Check::new(
        "T = 1.2 μN: centre velocity / Coulomb's ∫(T − μN − γMv)dt/M",
        sl.velocity_over_coulomb,
        1.0,
        Tolerance::Relative(0.01),
    ));
    r.check(Check::new(
        "T = 1.2 μN: largest |friction/μN − 1| over the hold's second half",
        sl.ringing,
        0.01,
        Tolerance::Below,
    ));
    r.check(Check::info(
        "T = 1.2 μN: fraction of the contacts sliding at the end",
        sl.sliding,
        1.0,
    ));
    let (nx, ny) = s.body.rect_cells().unwrap_or((0, 0));
    r.note(format!(
        "{nx} × {ny} nodes, μ = {}, N = {NORMAL_LOAD:e} N/m ramped over {RAMP_STEPS} steps; sticking: \
         held {HOLD_STEPS} steps, elastic stretch {:.3e} m, {} of {} contacts at the Coulomb cap \
         at the end; sliding: held {SLIDE_HOLD_STEPS} steps.",
        s.contact.friction, st.elastic, st.contacts.1, st.contacts.0
    ));
    let series = |states: &[BlockState], name: &str, norm: Real| {
        Series::new(
            name.to_string(),
            states
                .iter()
                .map(|b| (b.step as Real, -b.friction / norm))
                .collect(),
            Style::Line,
        )
    };
    let mu_n = s.contact.friction * NORMAL_LOAD;
    r.plot = Some(
        Chart::new(
            "Case 10: friction on the block over μN (load ramped, then held)",
            "step",
            "friction / μN",
        )
        .with(series(&stick_states, "T = 0.8 μN (sticks)", mu_n))
        .with(series(&slide_states, "T = 1.2 μN (slides)", mu_n)),
    );
    r
}
