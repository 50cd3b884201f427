//! Friction (`systems::contact`, verification case 10), stepped headless: a block pressed on a
//! plate by a known normal load `N` sticks under a push of `0.8·μN` and slides against `μN` under
//! one of `1.2·μN`; the case passes, and its measures tell one from the other.

use perigrain::validation::friction::{self, SLIDE_HOLD_STEPS};
use perigrain::validation::{Mode, Tolerance};

fn scene() -> perigrain::scene::Scene {
    friction::friction_scene(Mode::Quick)
}

#[test]
fn a_block_pushed_below_mu_n_sticks_and_does_not_creep() {
    let (s, _) = friction::stick(&scene(), 0.8);
    eprintln!("stick: {s:?}");
    // While every contact sticks, equilibrium makes the springs carry T: Σ k_t·ξ_i = T, so the
    // contact row's mean slip is T/(n_c·k_t) exactly (measured: 1 − 1e-8). 1% leaves room for
    // the ringing the ramp leaves; an edge that slipped would add its slip on top.
    assert!(
        (s.slip_over_elastic - 1.0).abs() < 0.01,
        "slip {} of the elastic stretch",
        s.slip_over_elastic
    );
    // No creep over 10 000 steps of hold (measured 1e-8 of the stretch). The viscous law this
    // replaced would carry T only while sliding, at T/(n_c·η + γ·M) ≈ 7 m/s here: 7e-4 m over
    // the same time, about 300 times the stretch.
    assert!(
        s.creep_over_elastic.abs() < 1e-3,
        "creep {} of the elastic stretch",
        s.creep_over_elastic
    );
    assert!((s.friction_over_load - 1.0).abs() < 1e-3, "{s:?}");
    // 20% under the cap on average, and no node of the row reaches its own (measured: none),
    // although the push's moment tilts the pressure under the block by about ±24% at its edges.
    assert_eq!(
        s.contacts.1, 0,
        "{} of {} contacts slide",
        s.contacts.1, s.contacts.0
    );
}

#[test]
fn a_block_pushed_above_mu_n_slides_against_mu_n() {
    let (s, _) = friction::slide(&scene(), 1.2, SLIDE_HOLD_STEPS);
    eprintln!("slide: {s:?}");
    // Every contact slides, so the friction is μ·F_n to the bit; what remains is F_n against the
    // applied N, the ringing of the block's bounce (measured 2e-8 on the mean of every step,
    // 3e-5 at worst; 1% would still catch a cap other than μ·f_n or a contact that sticks).
    assert_eq!(s.sliding, 1.0);
    assert!(
        (s.friction_over_mu_n - 1.0).abs() < 0.01,
        "friction {} of μN",
        s.friction_over_mu_n
    );
    // Momentum: the centre gains ∫(T − μN − γ·M·v)dt/M (measured within 3e-7; 1% leaves room
    // for the block's own vibration, which its velocity carries).
    assert!(
        (s.velocity_over_coulomb - 1.0).abs() < 0.01,
        "velocity {} of Coulomb's",
        s.velocity_over_coulomb
    );
    assert!(s.ringing < 0.01, "friction rings by {} of μN", s.ringing);
}

#[test]
fn the_measures_tell_sticking_from_sliding() {
    // Case 10 judges creep and velocity; pushed past μN the block must fail the first, and held
    // below it the second, or the case could not fail.
    let (s, _) = friction::stick(&scene(), 1.2);
    assert!(s.creep_over_elastic > 100.0, "{s:?}");
    let (s, _) = friction::slide(&scene(), 0.8, SLIDE_HOLD_STEPS);
    assert!(s.velocity_over_coulomb.abs() < 0.01, "{s:?}");
}

#[test]
fn verification_case_10_passes_quick() {
    let r = friction::friction(Mode::Quick);
    for c in &r.checks {
        eprintln!("{}: {} vs {}", c.name, c.measured, c.expected);
    }
    assert!(r.checks.iter().any(|c| c.tolerance != Tolerance::Info));
    assert!(r.pass(), "{:?}", r.checks);
}
