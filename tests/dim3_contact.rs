//! Friction of the 3D contact law on a body: a block pressed on a plate by a load `N` sticks
//! under a tangential load below `μ·N` and slides, at the acceleration Coulomb's law gives,
//! above it (the 3D counterpart of the 2D engine's friction verification case).

use glam::DVec3;
use perigrain::components::ContactLaw;
use perigrain::dim3::{
    Body, BoxSpec, CubicLattice, Integrator, Material, Plate3, PlateReaction3, lattice_time_step,
    plate_contact,
};

const DX: f64 = 1e-3;
const MU: f64 = 0.5;
/// Total pressing load (N): about 1e-3·dx of overlap per contact node at the law's stiffness.
const LOAD: f64 = 1000.0;

fn block() -> Body {
    BoxSpec {
        cubes: [3, 3, 2],
        spacing: DX,
        horizon_factor: 3.015,
        lattice: CubicLattice::BodyCentred,
        periodic: [false; 3],
        material: Material {
            youngs_modulus: 70e9,
            density: 2500.0,
            // Far tougher than glass: the test is of friction, and no bond may break under
            // the sudden pressing load.
            fracture_energy: 1e6,
        },
    }
    .build()
}

/// The contact law at the scale of the block's bonds: `k_c = E·dx`, `k_t = k_c`, the dashpot at
/// 0.8 of the tangential spring's critical damping for one node.
fn law(mass: f64) -> ContactLaw {
    let k = 70e9 * DX;
    ContactLaw {
        stiffness: k,
        tangential_stiffness: k,
        friction: MU,
        viscosity: 0.8 * 2.0 * (k * mass).sqrt(),
        radius: 0.5 * DX,
    }
}

struct Run {
    body: Body,
    slip: Vec<DVec3>,
    plate: Plate3,
    law: ContactLaw,
    integrator: Integrator,
}

impl Run {
    /// The block on a plate just touching its lowest layer, pressed by `LOAD` spread evenly over
    /// its nodes and settled under damping.
    fn settled() -> Run {
        let body = block();
        let n = body.nodes.len();
        let bottom = body
            .nodes
            .reference
            .iter()
            .map(|x| x.z)
            .fold(f64::INFINITY, f64::min);
        let law = law(body.nodes.mass[0]);
        let dt = 0.3 * lattice_time_step(&body);
        let mut run = Run {
            slip: vec![DVec3::ZERO; n],
            plate: Plate3 {
                point: DVec3::new(0.0, 0.0, bottom - law.radius),
                normal: DVec3::Z,
                velocity: DVec3::ZERO,
            },
            law,
            // Damping over a few periods of the block's lowest modes (a few µs).
            integrator: Integrator { dt, damping: 2e5 },
            body,
        };
        run.steps(4000, 0.0);
        run
    }

    /// `steps` steps under the pressing load and a tangential load `tangential` along x
    /// (both spread evenly over the nodes); returns the plate's last reaction.
    fn steps(&mut self, steps: usize, tangential: f64) -> PlateReaction3 {
        let n = self.body.nodes.len() as f64;
        let load = DVec3::new(tangential / n, 0.0, -LOAD / n);
        let mut reaction = PlateReaction3::default();
        for _ in 0..steps {
            let Run {
                body,
                slip,
                plate,
                law,
                integrator,
            } = self;
            integrator.step_with(body, |nodes| {
                reaction = plate_contact(nodes, slip, integrator.dt, law, None, plate);
                for f in &mut nodes.force {
                    *f += load;
                }
            });
        }
        reaction
    }

    fn assert_whole(&self) {
        let bonds = &self.body.bonds;
        assert_eq!(bonds.intact_halves(), bonds.halves(), "a bond broke");
    }
}

fn mean(v: &[DVec3]) -> DVec3 {
    v.iter().sum::<DVec3>() / v.len() as f64
}

#[test]
fn a_pressed_block_sticks_below_mu_n() {
    let mut run = Run::settled();
    let normal = run.steps(1, 0.0).normal;
    assert!(
        (normal - LOAD).abs() < 1e-3 * LOAD,
        "settled reaction {normal}"
    );
    // The block is not mirror-symmetric (a box of whole body-centred cubes), so it settles a
    // little off its start; its shift is measured from there. The load rises in even
    // increments, so that no overshoot of a sudden load reaches the cap, to half and then to
    // all of `T`, each held.
    let u0 = mean(&run.body.nodes.displacement).x;
    let tangential = 0.5 * MU * LOAD;
    let shift = |run: &mut Run, from: f64, to: f64| {
        for k in 1..=10 {
            run.steps(300, from + (to - from) * f64::from(k) / 10.0);
        }
        run.steps(3000, to);
        let u1 = mean(&run.body.nodes.displacement).x - u0;
        let r = run.steps(3000, to);
        let u2 = mean(&run.body.nodes.displacement).x - u0;
        (u1, u2, r)
    };
    let (h1, h2, half) = shift(&mut run, 0.0, 0.5 * tangential);
    let (u1, u2, full) = shift(&mut run, 0.5 * tangential, tangential);
    println!(
        "stick: {} contacts, none sliding; the block's shift {h1:.4e} m at T/2, {u1:.4e} m at T \
         (ratio {:.4}), then {u2:.4e} m after 3000 more steps",
        full.contacts,
        h1 / u1
    );
    // Every contact sticks, and the shift is elastic: it stops (under 1% more over 3000 steps)
    // and is proportional to the load, which any slip would break (its own scale is the
    // spacing, 1e-3 m, against a shift of a few µm).
    assert_eq!(half.sliding + full.sliding, 0);
    assert!(full.contacts > 0);
    assert!((h2 - h1).abs() < 0.01 * h1 && (u2 - u1).abs() < 0.01 * u1);
    // (Not exactly a half: the load's moment tilts the block and moves normal load between the
    // contacts, so their stiffness in sum is not quite constant.)
    assert!((h1 / u1 - 0.5).abs() < 0.05, "{h1} and {u1}");
    assert!(u1 > 0.0 && u1 < 0.01 * DX);
    run.assert_whole();
}

#[test]
fn above_mu_n_it_slides_at_the_coulomb_acceleration() {
    let mut run = Run::settled();
    // Undamped while it slides, so that the plate's friction alone resists the load.
    run.integrator.damping = 0.0;
    let tangential = 1.5 * MU * LOAD;
    run.steps(500, tangential);
    let v1 = mean(&run.body.nodes.velocity).x;
    let steps = 2000;
    let r = run.steps(steps, tangential);
    let v2 = mean(&run.body.nodes.velocity).x;
    assert!(r.contacts > 0 && r.sliding == r.contacts, "{r:?}");
    let mass: f64 = run.body.nodes.mass.iter().sum();
    let measured = (v2 - v1) / (steps as f64 * run.integrator.dt);
    let coulomb = (tangential - MU * LOAD) / mass;
    let sliding = r.sliding;
    println!(
        "slide: acceleration {measured:.5e} m/s² against (T − μN)/M = {coulomb:.5e} ({:.4}), {sliding} contacts",
        measured / coulomb
    );
    run.assert_whole();
    // The normal reaction oscillates about N as the block rocks; over 2000 steps (many periods)
    // its mean is N to a per cent.
    assert!(
        (measured / coulomb - 1.0).abs() < 0.02,
        "{measured} against {coulomb}"
    );
}

/// With `surface: Sphere` the plates meet the sphere of radius `D/2 + dx/2` however the lattice
/// is turned, so the elastic sphere closed by 1% of its diameter carries a force on its axes
/// much nearer that of a turned one than with `surface: Lattice`, whose poles are a facet or a
/// few nodes (verification case 16).
#[test]
fn plates_that_meet_the_sphere_see_the_same_sphere_whatever_its_turn() {
    use perigrain::dim3::Surface3;
    use perigrain::dim3::scene::Orientation3;
    use perigrain::dim3::verify::elastic_sphere;
    use perigrain::validation::dim3::sphere_at;
    let force = |surface: Surface3, o: Orientation3| {
        let mut s = sphere_at(16, o);
        s.contact.surface = Some(surface);
        let e = elastic_sphere(&s, 0.01 * s.diameter());
        0.5 * (e.plate_forces[0] + e.plate_forces[1])
    };
    let turned = Orientation3::Euler(40.1, -23.7, 61.3);
    let lattice = force(Surface3::Lattice, Orientation3::Axes) / force(Surface3::Lattice, turned);
    let sphere = force(Surface3::Sphere, Orientation3::Axes) / force(Surface3::Sphere, turned);
    // Measured at 16 nodes per diameter: 3.10 on the lattice's outline, 0.61 on the sphere (a
    // few nodes touch at this closing, so the lattice still shows at the contact; over 16
    // rotations at 32 nodes per diameter the defect-free strength spreads 3.8% instead of 12.5%,
    // docs/convergence/reference-turns-3d).
    assert!(
        !(0.5..2.0).contains(&lattice),
        "the lattice's outline: {lattice}"
    );
    assert!(
        sphere.ln().abs() < 0.5 * lattice.ln().abs(),
        "the sphere: {sphere} (the lattice's outline: {lattice})"
    );
}
