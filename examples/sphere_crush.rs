//! A defect-free 3D sphere crushed between two rigid plates on the 3D physics core (src/dim3/):
//! the first end-to-end 3D test, before the 3D engine has scenes, loadings or outputs.
//!
//!     cargo run --release --example sphere_crush -- [NODES_PER_DIAMETER] [PLATE_SPEED]
//!
//! (defaults 32 and 0.5 m/s). The 2D default's glass (E = 70 GPa, ρ = 2500 kg/m³, G = 5.9 J/m²)
//! in a 10 mm sphere on the body-centred cubic lattice with partial volumes, `h = 3.015·dx`,
//! turned off its axes; the plates start touching its poles and close, each at the plate speed;
//! contact `k_c = k_t = E·dx` per node, `μ = 0.5`, the dashpot at 0.8 of critical. The test ends
//! when the top plate's force has fallen to 0.3 of its peak (the 2D engine's end of test). It
//! prints the peak force, the point-load strength `σ = 2.8·F/(π·D²)` (Hiramatsu and Oka 1966),
//! and the bonds broken. A demonstration, not a calibrated test: at 32 nodes per diameter a few
//! nodes touch each plate, the force is noisy from step to step and its peak is one step's
//! (docs/DIM3.md § A first crush).

use std::time::Instant;

use glam::{DQuat, DVec3};
use perigrain::components::ContactLaw;
use perigrain::dim3::{
    CubicLattice, Integrator, Material, Plate3, SphereSpec, lattice_time_step, plate_contact,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let across: u32 = args
        .next()
        .map_or(32, |a| a.parse().expect("nodes per diameter"));
    let speed: f64 = args
        .next()
        .map_or(0.5, |a| a.parse().expect("plate speed (m/s)"));
    let diameter = 0.01;
    let youngs_modulus = 70e9;
    let start = Instant::now();
    let mut body = SphereSpec {
        diameter,
        nodes_per_diameter: across,
        horizon_factor: 3.015,
        lattice: CubicLattice::BodyCentred,
        rotation: DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 0.5, 0.7),
        material: Material {
            youngs_modulus,
            density: 2500.0,
            fracture_energy: 5.9,
        },
    }
    .build();
    let n = body.nodes.len();
    let dx = body.spacing;
    let k = youngs_modulus * dx;
    let law = ContactLaw {
        stiffness: k,
        tangential_stiffness: k,
        friction: 0.5,
        viscosity: 0.8 * 2.0 * (k * body.nodes.mass[0]).sqrt(),
        radius: 0.5 * dx,
    };
    // The contact springs stiffen the lattice's highest mode; half its limit leaves room.
    let integrator = Integrator {
        dt: 0.5 * lattice_time_step(&body),
        damping: 0.0,
    };
    let (top, bottom) = body
        .nodes
        .reference
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(t, b), x| {
            (t.max(x.z), b.min(x.z))
        });
    let mut plates = [
        Plate3 {
            point: DVec3::new(0.0, 0.0, top + law.radius),
            normal: -DVec3::Z,
            velocity: -DVec3::Z * speed,
        },
        Plate3 {
            point: DVec3::new(0.0, 0.0, bottom - law.radius),
            normal: DVec3::Z,
            velocity: DVec3::Z * speed,
        },
    ];
    let mut slip = [vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]];
    println!(
        "sphere of {across} nodes per diameter: {n} nodes, {} bonds, dt {:.3e} s, built in {:.2} s",
        body.bonds.halves() / 2,
        integrator.dt,
        start.elapsed().as_secs_f64()
    );

    let start = Instant::now();
    let (mut peak, mut peak_step, mut broken, mut step) = (0.0f64, 0, 0u64, 0);
    let max_steps = (0.2 * diameter / (2.0 * speed) / integrator.dt) as usize;
    let mut force = 0.0;
    while step < max_steps {
        for p in &mut plates {
            p.point += p.velocity * integrator.dt;
        }
        broken += integrator.step_with(&mut body, |nodes| {
            for (k, (p, s)) in plates.iter().zip(slip.iter_mut()).enumerate() {
                let r = plate_contact(nodes, s, integrator.dt, &law, None, p);
                // The top plate, the first, is the one recorded.
                if k == 0 {
                    force = r.normal;
                }
            }
        });
        step += 1;
        if force > peak {
            (peak, peak_step) = (force, step);
        }
        if step % 200 == 0 {
            println!(
                "step {step}: closing {:.3e} m, force {force:.4e} N, bonds broken {broken}",
                2.0 * speed * integrator.dt * step as f64
            );
        }
        if peak > 0.0 && force < 0.3 * peak {
            break;
        }
    }
    let closing = 2.0 * speed * integrator.dt * peak_step as f64;
    println!(
        "end after {step} steps ({:.1} s): peak force {peak:.4e} N at step {peak_step} (closing {closing:.3e} m), \
         point-load strength 2.8F/(πD²) = {:.4e} Pa, {broken} bonds broken of {}",
        start.elapsed().as_secs_f64(),
        2.8 * peak / (std::f64::consts::PI * diameter * diameter),
        body.bonds.halves() / 2
    );
}
