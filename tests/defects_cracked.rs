//! The study's `defects_cracked` count on turned grids: a defect is in the plates' frame, its
//! bonds in the grid's, and the count must find them at any rotation and on either lattice.

use perigrain::components::Bonds;
use perigrain::discretize::segments_cross;
use perigrain::math::Vector;
use perigrain::scene::{self, Body, DefectSpec, Defects, LatticeKind};
use perigrain::sim::Sim;
use perigrain::study::runner::defects_cracked;

fn sim(lattice: LatticeKind, rotation: f64, defect: DefectSpec) -> Sim {
    let mut s = scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/ok/base.ron"
    )))
    .unwrap();
    if let Body::Disk {
        grid_rotation,
        nodes_per_diameter,
        ..
    } = &mut s.body
    {
        *grid_rotation = rotation;
        *nodes_per_diameter = 64;
    }
    *s.body.lattice_mut() = Some(lattice);
    s.defects = Defects::List(vec![defect]);
    Sim::from_scene(&s).unwrap()
}

#[test]
fn a_defect_whose_bonds_broke_counts_as_cracked_on_any_grid() {
    // Off-centre, so that reading its plates-frame box as grid cells (the old bug) on a turned
    // grid looks in the wrong place.
    let defect = DefectSpec {
        a: (0.0025, 0.0025),
        b: (0.0033, 0.0029),
        modulus_ratio: 0.2,
    };
    let (a, b) = (Vector::new(0.0025, 0.0025), Vector::new(0.0033, 0.0029));
    for lattice in [LatticeKind::Square, LatticeKind::Triangular] {
        for rotation in [0.0, 30.0, 45.0, 100.0] {
            let mut sim = sim(lattice, rotation, defect);
            assert_eq!(
                defects_cracked(&sim),
                0,
                "{lattice:?} {rotation}°: nothing broke yet"
            );
            let ref_pos = sim.body().0.ref_pos.clone();
            let mut q = sim.world.query::<&mut Bonds>();
            let mut bonds = q.single_mut(&mut sim.world).unwrap();
            let mut cut = 0;
            for i in 0..ref_pos.len() {
                for k in bonds.row(i) {
                    let j = bonds.neighbor[k] as usize;
                    if segments_cross(ref_pos[i], ref_pos[j], a, b) {
                        bonds.break_half(i, k);
                        cut += 1;
                    }
                }
            }
            assert!(cut > 0, "{lattice:?} {rotation}°: the defect crosses bonds");
            assert_eq!(defects_cracked(&sim), 1, "{lattice:?} {rotation}°");
        }
    }
}
