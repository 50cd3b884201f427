//! Case 5: energy conservation (`scenes/verification/energy.ron`): a free rectangle set in motion
//! by a velocity pulse, without damping, plates or contact. Velocity-Verlet is symplectic, so the
//! total energy (kinetic + bond strain energy) oscillates by `O(dt²)` without drifting; at twice
//! the stability limit the explicit step is unstable and the energy explodes, and the scene check
//! refuses such a fixed `dt` before anything runs.

use crate::fit::line_fit;
use crate::math::Real;
use crate::resources::{Clock, EndReason};
use crate::scene::{Body, Derived, Scene, SceneError, TimeStepSpec};
use crate::sim::Sim;

use super::measure::{kinetic_energy, strain_energy};
use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// Energy growth that counts as a blow-up: at the default step the energy stays within 1e-3 of
/// its start, and an unstable step multiplies it by more than this within a few hundred steps.
pub const BLOW_UP: Real = 1e3;

/// Steps of the conservation run (the case requires 10 000 at the default dt).
pub const STEPS: u64 = 10_000;

/// The energy scene of `mode` (Quick: a smaller rectangle, the same pulse and 10 000 steps; a
/// narrower pulse would show the integrator's bounded `(c·dt/w)²` error rather than conservation).
pub fn energy_scene(mode: Mode) -> Scene {
    let mut s = scene(scenes::ENERGY);
    if mode == Mode::Quick
        && let Body::Rect {
            width,
            height,
            spacing,
            ..
        } = &mut s.body
    {
        *width = 61.0 * *spacing;
        *height = 11.0 * *spacing;
    }
    s
}

fn total(sim: &Sim) -> Real {
    let (n, b) = sim.body();
    kinetic_energy(n) + strain_energy(n, b)
}

/// A conservation run: the start's total energy, `ΔE/E0` every 10 steps from step 0, the largest
/// `|ΔE|/E0`, and the steps run (fewer than [`STEPS`] if the run ended, i.e. blew up).
struct Conservation {
    e0: Real,
    drift: Vec<(Real, Real)>,
    worst: Real,
    steps: u64,
}

fn conservation_run(s: &Scene) -> Conservation {
    let mut sim = Sim::from_scene(s).expect("a valid energy scene");
    let e0 = total(&sim);
    let mut drift: Vec<(Real, Real)> = vec![(0.0, 0.0)];
    let mut worst: Real = 0.0;
    while sim.clock().step < STEPS {
        sim.run_steps(10);
        if sim.ended().is_some() && sim.clock().step < STEPS {
            break;
        }
        let rel = (total(&sim) - e0) / e0;
        worst = worst.max(rel.abs());
        drift.push((sim.clock().step as Real, rel));
    }
    Conservation {
        e0,
        drift,
        worst,
        steps: sim.clock().step,
    }
}

/// The step safety of the shipped Brazilian scenes (`scenes/brazilian.ron`), read from the scene.
fn brazilian_safety() -> Real {
    let scene = crate::scene::from_str(include_str!("../../scenes/brazilian.ron"))
        .expect("the shipped scene");
    match scene.time_step {
        TimeStepSpec::Auto { safety } => safety,
        TimeStepSpec::Fixed(_) => unreachable!("the default scene's step is Auto"),
    }
}

/// Case 5.
pub fn energy_conservation(mode: Mode) -> CaseReport {
    energy_case(&energy_scene(mode))
}

/// Case 5 on `s` (a scene without damping whose loading is a `Pulse`).
pub fn energy_case(s: &Scene) -> CaseReport {
    let mut r = CaseReport::new(
        5,
        "energy",
        "Energy conservation without damping and contact",
        &["scenes/verification/energy.ron"],
    );
    let d = Derived::new(s);
    let Conservation {
        e0,
        drift,
        worst,
        steps,
    } = conservation_run(s);
    let slope = line_fit(drift.iter().copied()).map_or(Real::NAN, |l| l.slope);
    r.check(Check::new(
        format!(
            "max |ΔE|/E0 over {STEPS} steps, dt = {:.2} dt_crit",
            d.dt / d.dt_critical
        ),
        worst,
        1e-3,
        Tolerance::Below,
    ));
    r.check(Check::new(
        format!("drift: fitted trend of ΔE/E0 over {STEPS} steps"),
        (slope * STEPS as Real).abs(),
        1e-3,
        Tolerance::Below,
    ));
    r.check(Check::new(
        "steps run without a blow-up",
        steps as Real,
        STEPS as Real,
        Tolerance::Absolute(0.0),
    ));
    // Twice the stability limit: forced into the clock of a valid scene (the scene check refuses it).
    let mut fast = Sim::from_scene(s).expect("a valid energy scene");
    fast.world.resource_mut::<Clock>().dt = 2.0 * d.dt_critical;
    let mut growth: Real = 1.0;
    let mut blown_at = None;
    for k in 0..40 {
        fast.run_steps(50);
        let e = total(&fast);
        let g = if e.is_finite() {
            e / e0
        } else {
            Real::INFINITY
        };
        growth = growth.max(g);
        if fast.ended() == Some(EndReason::NumericalFailure) || !g.is_finite() || g > BLOW_UP {
            blown_at = Some(50 * (k + 1));
            break;
        }
    }
    r.check(Check::new(
        "energy growth E/E0 at dt = 2 dt_crit (2000 steps)",
        growth,
        BLOW_UP,
        Tolerance::Above,
    ));
    let mut refused = s.clone();
    refused.time_step = TimeStepSpec::Fixed(2.0 * d.dt_critical);
    let verdict = match refused.validate() {
        Err(SceneError::Invalid { field, .. }) if field == "time_step.Fixed" => 1.0,
        _ => 0.0,
    };
    r.check(Check::new(
        "scene check refuses Fixed(2 dt_crit)",
        verdict,
        1.0,
        Tolerance::Absolute(0.0),
    ));
    // The shipped Brazilian scenes take a longer step than this case's; what it costs here.
    let safety = brazilian_safety();
    let mut longer = s.clone();
    longer.time_step = TimeStepSpec::Auto { safety };
    r.note(format!(
        "at {safety} of dt_crit (the Brazilian scenes' step) max |ΔE|/E0 over {STEPS} steps is {:.2e}, above this case's limit, which is set for the default 0.7; the Brazilian tests' peaks and fragments were measured against 0.7 instead (docs/LOADING.md § The time step).",
        conservation_run(&longer).worst
    ));
    let (nx, ny) = s.body.rect_cells().unwrap_or((0, 0));
    r.note(format!(
        "{nx} × {ny} nodes, dt = {:.4e} s ({:.2} of dt_crit = {:.4e} s), E0 = {e0:.4e} J/m; at 2 dt_crit the energy passed {BLOW_UP:e} E0 {} (it stops growing once the overstretched bonds break).",
        d.dt,
        d.dt / d.dt_critical,
        d.dt_critical,
        blown_at.map_or("never (within 2000 steps)".to_string(), |k| format!("within {k} steps"))
    ));
    r.plot = Some(
        Chart::new(
            "Case 5: total energy error without damping or contact (limit ±1e-3)",
            "step",
            "(E − E0) / E0",
        )
        .with(Series::new(
            format!("dt = {:.2} dt_crit", d.dt / d.dt_critical),
            drift,
            Style::Line,
        )),
    );
    r
}
