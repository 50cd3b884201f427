//! The 3D step as systems of the engine's step schedule (`perigrain::dim3::Dim3Plugin`): a
//! sphere crushed between two closing plates, stepped by the schedule, is the same bits as the
//! physics core's functions called in the schedule's order, on 1 and 2 threads.

use bevy_ecs::prelude::*;
use glam::{DQuat, DVec3};
use perigrain::components::ContactLaw;
use perigrain::dim3::{
    Body, BrokenBonds3, Contact3, CubicLattice, Dim3Plugin, Integrator, Material, Plate3,
    PlateReaction3, PlateSprings3, SphereSpec, break_bonds, lattice_time_step, plate_contact,
};
use perigrain::sim::{SimBuilder, SimPlugin, step_schedule};

const STEPS: usize = 300;

struct Setup {
    body: Body,
    plates: [Plate3; 2],
    law: ContactLaw,
    integrator: Integrator,
}

/// A 16-nodes-per-diameter sphere of glass with its plates touching its poles, closing at
/// 2 m/s each: enough to break bonds under the plates within [`STEPS`].
fn setup() -> Setup {
    let body = SphereSpec {
        diameter: 0.01,
        nodes_per_diameter: 16,
        horizon_factor: 3.015,
        lattice: CubicLattice::BodyCentred,
        rotation: DQuat::from_rotation_y(0.4),
        material: Material {
            youngs_modulus: 70e9,
            density: 2500.0,
            fracture_energy: 5.9,
        },
    }
    .build();
    let k = 70e9 * body.spacing;
    let law = ContactLaw {
        stiffness: k,
        tangential_stiffness: k,
        friction: 0.5,
        viscosity: 0.8 * 2.0 * (k * body.nodes.mass[0]).sqrt(),
        radius: 0.5 * body.spacing,
    };
    let z = body.nodes.reference.iter().map(|x| x.z);
    let (top, bottom) = (
        z.clone().fold(f64::MIN, f64::max),
        z.fold(f64::MAX, f64::min),
    );
    let plate = |z: f64, normal: DVec3| Plate3 {
        point: DVec3::new(0.0, 0.0, z),
        normal,
        velocity: normal * 2.0,
    };
    Setup {
        integrator: Integrator {
            dt: 0.5 * lattice_time_step(&body),
            damping: 0.0,
        },
        plates: [
            plate(top + law.radius, -DVec3::Z),
            plate(bottom - law.radius, DVec3::Z),
        ],
        law,
        body,
    }
}

/// The physics core's functions, in the schedule's order.
fn by_hand(threads: usize) -> (Body, [PlateReaction3; 2], u64) {
    let Setup {
        mut body,
        mut plates,
        law,
        integrator,
    } = setup();
    let mut springs = [
        vec![DVec3::ZERO; body.nodes.len()],
        vec![DVec3::ZERO; body.nodes.len()],
    ];
    let mut reactions = [PlateReaction3::default(); 2];
    let mut broken = 0;
    pool(threads).install(|| {
        for _ in 0..STEPS {
            integrator.kick_and_drift(&mut body.nodes);
            for p in &mut plates {
                p.point += p.velocity * integrator.dt;
            }
            body.update_forces();
            broken += break_bonds(&body.nodes, &mut body.bonds, body.critical_stretch);
            for ((p, s), r) in plates.iter().zip(&mut springs).zip(&mut reactions) {
                *r = plate_contact(&mut body.nodes, s, integrator.dt, &law, None, p);
            }
            integrator.kick(&mut body.nodes);
        }
    });
    (body, reactions, broken)
}

/// The same through the world and the step schedule.
fn scheduled(threads: usize) -> (Body, [PlateReaction3; 2], u64) {
    let Setup {
        body,
        plates,
        law,
        integrator,
    } = setup();
    let mut world = World::new();
    let mut schedule = step_schedule();
    Dim3Plugin.build(&mut SimBuilder {
        world: &mut world,
        schedule: &mut schedule,
    });
    world.insert_resource(integrator);
    world.insert_resource(Contact3(law));
    let body = world.spawn(body).id();
    let plates = plates.map(|p| {
        world
            .spawn((p, PlateSprings3::default(), PlateReaction3::default()))
            .id()
    });
    pool(threads).install(|| {
        for _ in 0..STEPS {
            schedule.run(&mut world);
        }
    });
    let reactions = plates.map(|p| *world.get::<PlateReaction3>(p).unwrap());
    let broken = world.resource::<BrokenBonds3>().0;
    (world.get::<Body>(body).unwrap().clone(), reactions, broken)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn the_scheduled_step_is_the_core_functions_in_order_on_any_thread_count() {
    let reference = by_hand(1);
    assert!(
        reference.2 > 0,
        "no bond broke: the failure pass is not exercised"
    );
    assert!(reference.1.iter().all(|r| r.contacts > 0 && r.normal > 0.0));
    println!(
        "{} bonds broken, plate forces {:.4e} and {:.4e} N",
        reference.2, reference.1[0].normal, reference.1[1].normal
    );
    for threads in [1, 2] {
        let run = scheduled(threads);
        assert_eq!(run.2, reference.2, "{threads} thread(s)");
        assert_eq!(run.1, reference.1, "{threads} thread(s)");
        assert!(
            run.0 == reference.0,
            "{threads} thread(s): the bodies differ"
        );
    }
}
