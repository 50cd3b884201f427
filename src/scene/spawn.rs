//! Scene → world: builds the body (grid, bonds, defects applied to the bonds), the loaders and
//! the resources. Runs once, before stepping.

use bevy_ecs::prelude::*;

use super::{Body, ContactSurface, Derived, EdgeWeights, Scene, edge_weight};
use crate::components::{ContactLaw, ContactRadii, Defect, Material, Nodes, Particle};
use crate::discretize::{
    Segment, apply_defects, build_bonds, disk_lattice, rect_lattice, sample_defects,
};
use crate::loading::SpawnAt;
use crate::math::Vector;
use crate::resources::{Clock, Damping, EndCondition, FailureStats, Recorder, RunSeed, Status};

/// Rotates `v` by the angle whose cosine and sine are `cs`.
fn rotate(v: Vector, cs: (f64, f64)) -> Vector {
    Vector::new(cs.0 * v.x - cs.1 * v.y, cs.1 * v.x + cs.0 * v.y)
}

/// Spawns everything `scene` describes into `world`; returns the body entity.
///
/// With a grid rotation `θ` the bonds are built and the defects applied in the grid's frame (the
/// defects rotated by `−θ` into it; crossing is invariant under rotation), then the nodes are
/// rotated by `θ` into the frame of the plates and defects.
pub fn spawn(world: &mut World, scene: &Scene, d: &Derived) -> Entity {
    let diameter = scene.body.size();
    let kind = scene.body.lattice();
    let mut lattice = match scene.body {
        Body::Disk {
            nodes_per_diameter, ..
        } => disk_lattice(kind, nodes_per_diameter, d.spacing),
        Body::Rect { .. } => {
            let (nx, ny) = scene.body.rect_cells().expect("a rectangle");
            rect_lattice(kind, nx, ny, d.spacing)
        }
    };
    let ref_pos: Vec<Vector> = lattice.cell.iter().map(|&c| lattice.position(c)).collect();
    let mut nodes = Nodes::at_rest(ref_pos, d.node_mass);
    let mut bonds = build_bonds(&lattice, &d.stencil, d.bond_stiffness);
    bonds.grid.precision = match scene.precision {
        super::ForcePrecision::F32 => crate::components::Precision::F32,
        super::ForcePrecision::F64 => crate::components::Precision::F64,
    };
    let segments = sample_defects(&scene.defects, diameter, scene.seed);
    let theta = scene.body.grid_rotation();
    let cs = (theta.cos(), theta.sin());
    let in_grid_frame: Vec<Segment> = segments
        .iter()
        .map(|s| Segment {
            a: rotate(s.a, (cs.0, -cs.1)),
            b: rotate(s.b, (cs.0, -cs.1)),
            modulus_ratio: s.modulus_ratio,
        })
        .collect();
    let crossed = apply_defects(
        &in_grid_frame,
        &nodes,
        &lattice,
        d.horizon,
        &mut bonds,
        d.bond_stiffness,
        scene.body.defect_tip_ramp() * d.spacing,
    );
    if scene.material.edge_weights() == EdgeWeights::PartialArea {
        // A cut cell's weight depends on the bond's direction as well as its length: look it up
        // by the bond's grid offset.
        let weight: std::collections::HashMap<(i32, i32), f64> = d
            .stencil
            .iter()
            .copied()
            .zip(d.stencil_weights.iter().copied())
            .collect();
        for u in 0..nodes.len() {
            let cu = lattice.cell[u];
            for b in bonds.row(u) {
                let cv = lattice.cell[bonds.neighbor[b] as usize];
                let w = weight[&(cv[0] - cu[0], cv[1] - cu[1])];
                if w != 1.0 {
                    let k = bonds.stiffness[b] * w;
                    bonds.set_stiffness(b, k);
                }
            }
        }
    } else if scene.material.edge_weights() != EdgeWeights::Full {
        let hf = scene.body.horizon_factor();
        for b in 0..bonds.neighbor.len() {
            let w = edge_weight(
                bonds.rest_len[b] / d.spacing,
                hf,
                scene.material.edge_weights(),
            );
            if w != 1.0 {
                let k = bonds.stiffness[b] * w;
                bonds.set_stiffness(b, k);
            }
        }
    }
    // The grid holds one stiffness per bond: defects and edge weights must treat both halves
    // alike.
    assert!(bonds.stiffness_is_symmetric(), "asymmetric bond stiffness");
    if theta != 0.0 {
        for x in &mut nodes.ref_pos {
            *x = rotate(*x, cs);
        }
        nodes.pos.clone_from(&nodes.ref_pos);
        bonds.grid.rotate(cs);
        lattice.rotation = cs;
    }
    let radii = contact_radii(scene, &nodes.ref_pos, d.spacing);
    // Where the plates start: touching the outermost contact surface with zero overlap.
    let (bottom, top) = nodes.ref_pos.iter().enumerate().fold(
        (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), (i, p)| {
            let r = radii.as_ref().map_or(0.5 * d.spacing, |r| r.0[i]);
            (lo.min(p.y - r), hi.max(p.y + r))
        },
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
        tangential_stiffness: d.tangential_stiffness,
        friction: scene.contact.friction,
        viscosity: d.friction_viscosity,
        radius: 0.5 * d.spacing,
    };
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
    if let Some(r) = radii {
        world.entity_mut(body).insert(r);
    }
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
    let figures = d.figures(scene);
    let at = SpawnAt {
        figures: &figures,
        body,
        bounds: (bottom, top),
        diametral_cut: diametral_cut(scene),
    };
    scene.loading.spec().spawn(world, &at);

    world.insert_resource(Clock {
        step: 0,
        time: 0.0,
        dt: d.dt,
    });
    world.insert_resource(Damping { gamma: d.damping });
    world.insert_resource(RunSeed(scene.seed));
    world.insert_resource(EndCondition {
        force_below_peak_fraction: scene
            .stop
            .force_below_peak_fraction
            .filter(|_| scene.loading.ends_on_force_drop()),
        max_travel: scene.stop.max_travel,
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

/// The per-node contact radii of [`ContactSurface::Circle`] for a disk (`None` for other bodies
/// or the `Grid` surface): nodes within one spacing of the edge reach out to the circle of
/// radius `D/2 + dx/2`, so the plates meet the same round outline at every grid orientation.
fn contact_radii(scene: &Scene, ref_pos: &[Vector], dx: f64) -> Option<ContactRadii> {
    if scene.contact.surface != ContactSurface::Circle || !matches!(scene.body, Body::Disk { .. }) {
        return None;
    }
    let r = 0.5 * scene.body.size();
    Some(ContactRadii(
        ref_pos
            .iter()
            .map(|x| ContactRadii::to_outline(x.length(), r, dx))
            .collect(),
    ))
}

/// Bonds that a straight crack across the body's diameter cuts. On the square grid: per grid
/// column, the stencil's bonds that cross a line between two rows, `Σ dj` over the slots with
/// `dj > 0` (18 for the 3.015·dx horizon), times the nodes per diameter. On another lattice: the
/// bonds crossing a line of length `D` along the loaded (y) axis, `D·Σ|ξ_x|/dx²` over half the
/// family (each node stands for `dx²`).
fn diametral_cut(scene: &Scene) -> usize {
    let kind = scene.body.lattice();
    let st = crate::scene::stencil(kind, scene.body.horizon_factor());
    let columns = (scene.body.size() / scene.body.spacing()).round();
    match kind {
        crate::components::LatticeKind::Square => {
            let per_column: i32 = st
                .iter()
                .filter(|&&(_, dj)| dj > 0)
                .map(|&(_, dj)| dj)
                .sum();
            (f64::from(per_column) * columns) as usize
        }
        crate::components::LatticeKind::Triangular => {
            let per_length: f64 = st
                .iter()
                .map(|&(i, j)| kind.offset(i, j).0.abs())
                .sum::<f64>()
                / 2.0;
            (per_length * columns) as usize
        }
    }
}
