//! What a test reports for comminution models: the plates' work on the particle (an energy
//! balance), and the crack length that broken bonds stand for (a straight cut of known length).

mod common;

use common::{ok_scene, shipped_scene};
use perigrain::analysis::{bonds_cut_per_length, kinetic_energy, strain_energy};
use perigrain::components::{ContactLaw, ContactRadii};
use perigrain::discretize::segments_cross;
use perigrain::prelude::*;
use perigrain::resources::FailureStats;
use perigrain::systems::contact::contact_energy;

fn broken(sim: &Sim) -> u64 {
    sim.world.resource::<FailureStats>().broken_total
}

/// Without damping and friction nothing dissipates before the first bond breaks, so the plates'
/// work is the energy the system holds: strain, kinetic and contact-spring energy.
#[test]
fn the_plates_work_is_the_energy_the_elastic_disk_holds() {
    let mut scene = ok_scene("small_intact.ron");
    scene.damping.ratio = 0.0;
    scene.contact.friction = 0.0;
    let mut probe = Sim::from_scene(&scene).unwrap();
    while broken(&probe) == 0 {
        probe.run_steps(50);
    }
    let first_break = probe.world.resource::<Clock>().step;
    let mut sim = Sim::from_scene(&scene).unwrap();
    sim.run_steps(first_break * 8 / 10);
    assert_eq!(broken(&sim), 0);
    let (nodes, bonds) = sim.body();
    let body = sim.world.entity(sim.body_entity());
    let law = body.get::<ContactLaw>().unwrap();
    let radii = body.get::<ContactRadii>().map(|r| &r.0[..]);
    let mut plates = sim.world.try_query::<&Plate>().unwrap();
    let contact: Real = plates
        .iter(&sim.world)
        .map(|p| contact_energy(&nodes.pos, law, radii, p))
        .sum();
    let held = strain_energy(nodes, bonds) + kinetic_energy(nodes) + contact;
    let work = sim.world.resource::<Recorder>().work.unwrap();
    let r = sim.results();
    assert_eq!(r.energy_total, Some(work));
    // The trapezoid over the step against velocity-Verlet's own balance: they differ by
    // O(dt²) terms (3e-7 of the work, measured), far below the 1e-4 allowed here.
    assert!(
        (work - held).abs() < 1e-4 * held,
        "work {work:.6e} J/m, held {held:.6e} J/m (strain {:.3e}, contact {contact:.3e})",
        strain_energy(nodes, bonds)
    );
    // The work is not trivially small: the disk is loaded to 80% of its first break.
    assert!(r.peak_force > 0.0 && work > 0.1 * r.peak_force * r.peak_displacement);
    // Mass: ρ times the nodes' area, π D²/4 up to the lattice's edge (2% at 32 nodes/D).
    let area = std::f64::consts::PI * 0.25 * 0.01f64.powi(2);
    assert!(
        (r.mass / (2500.0 * area) - 1.0).abs() < 0.02,
        "mass {}",
        r.mass
    );
    assert_eq!(r.specific_energy_total(), Some(work / r.mass));
}

/// Bonds crossing a straight cut, counted on the built body, over the count per unit length:
/// the cut's length. Away from the surface (the middle half of a diameter) the estimate is right
/// up to the lattice's variation with direction; the whole diameter reads short by the bonds
/// missing within a horizon of the surface at its two ends.
#[test]
fn broken_bonds_across_a_straight_cut_measure_its_length() {
    // The default discretization: triangular lattice, partial-area weights.
    let mut scene = shipped_scene("brazilian_intact.ron");
    if let perigrain::scene::Body::Disk {
        nodes_per_diameter, ..
    } = &mut scene.body
    {
        *nodes_per_diameter = 128;
    }
    let sim = Sim::from_scene(&scene).unwrap();
    let d = sim.derived();
    let per_length = bonds_cut_per_length(d.lattice, &d.stencil, d.spacing);
    let (nodes, bonds) = sim.body();
    let diameter = 0.01;
    let centre = nodes.ref_pos.iter().copied().sum::<Vector>() / nodes.len() as Real;
    for angle in [0.0f64, 17.0, 30.0, 45.0, 90.0] {
        let t = Vector::new(angle.to_radians().cos(), angle.to_radians().sin());
        let cut = |half: f64| -> f64 {
            // Off the node rows, so that no bond ends on the cut.
            let c = centre + Vector::new(-t.y, t.x) * (0.3137 * d.spacing);
            let (a, b) = (c - t * half, c + t * half);
            let mut n = 0u64;
            for i in 0..nodes.len() {
                for k in bonds.row(i) {
                    let j = bonds.neighbor[k] as usize;
                    if i < j && segments_cross(nodes.ref_pos[i], nodes.ref_pos[j], a, b) {
                        n += 1;
                    }
                }
            }
            n as f64 / per_length
        };
        let middle = cut(0.25 * diameter) / (0.5 * diameter);
        // The count per unit length varies with the cut's normal on a 60° period, from 0.975
        // (normal at 30° to a lattice row) to 1.007 of its mean at h = 3.015·dx.
        assert!(
            (0.965..1.012).contains(&middle),
            "{angle}°: the middle half reads {middle:.4}"
        );
        let whole = cut(0.6 * diameter) / diameter;
        assert!(
            (0.93..1.0).contains(&whole),
            "{angle}°: the diameter reads {whole:.4}"
        );
    }
}
