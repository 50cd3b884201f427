//! Scene → world: builds the body (grid, bonds, defects applied to the bonds), the loaders and
//! the resources. Runs once, before stepping.

use bevy_ecs::prelude::*;

use super::{Body, Derived, Loading, Scene};
use crate::components::{ContactLaw, Defect, Material, Nodes, Particle};
use crate::discretize::{apply_defects, build_bonds, disk_lattice, sample_defects};
use crate::loading::plates::spawn_brazilian;
use crate::math::Vector;
use crate::resources::{Clock, Damping, EndCondition, FailureStats, Recorder, RunSeed, Status};

/// Spawns everything `scene` describes into `world`; returns the body entity.
pub fn spawn(world: &mut World, scene: &Scene, d: &Derived) -> Entity {
    let Body::Disk {
        diameter,
        nodes_per_diameter,
        ..
    } = scene.body;
    let lattice = disk_lattice(nodes_per_diameter, d.spacing);
    let ref_pos: Vec<Vector> = lattice
        .cell
        .iter()
        .map(|c| Vector::new(f64::from(c[0]), f64::from(c[1])) * d.spacing)
        .collect();
    let nodes = Nodes::at_rest(ref_pos, d.node_mass);
    let mut bonds = build_bonds(&lattice, &d.stencil, d.bond_stiffness);
    let segments = sample_defects(&scene.defects, diameter, scene.seed);
    let crossed = apply_defects(
        &segments,
        &nodes,
        &lattice,
        d.horizon,
        &mut bonds,
        d.bond_stiffness,
    );

    let material = Material {
        youngs_modulus: scene.material.youngs_modulus,
        density: scene.material.density,
        micromodulus: d.micromodulus,
        critical_stretch: d.critical_stretch,
        horizon: d.horizon,
    };
    let contact = ContactLaw {
        stiffness: d.contact_stiffness,
        friction: scene.contact.friction,
        viscosity: d.friction_viscosity,
        radius: 0.5 * d.spacing,
    };
    let loading_lattice = lattice.clone();
    let body = world
        .spawn((
            nodes,
            bonds,
            lattice,
            material,
            contact,
            Particle {
                diameter,
                spacing: d.spacing,
            },
            Name::new("particle"),
        ))
        .id();
    for (s, n) in segments.iter().zip(crossed) {
        world.spawn(Defect {
            body,
            a: s.a,
            b: s.b,
            modulus_ratio: s.modulus_ratio,
            inside: crate::discretize::segment_meets_disk(s.a, s.b, diameter / 2.0),
            bonds_crossed: n,
        });
    }
    match scene.loading {
        Loading::Brazilian { plate_speed } => spawn_brazilian(world, &loading_lattice, plate_speed),
    }

    world.insert_resource(Clock {
        step: 0,
        time: 0.0,
        dt: d.dt,
    });
    world.insert_resource(Damping { gamma: d.damping });
    world.insert_resource(RunSeed(scene.seed));
    world.insert_resource(EndCondition {
        force_below_peak_fraction: scene.stop.force_below_peak_fraction,
        max_plate_travel: scene.stop.max_plate_travel,
        max_steps: scene.stop.max_steps,
    });
    world.insert_resource(Status::default());
    world.insert_resource(FailureStats::default());
    world.insert_resource(Recorder {
        every: scene.output.record_every,
        ..Default::default()
    });
    body
}
