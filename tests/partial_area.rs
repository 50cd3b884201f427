//! Partial-area quadrature (`edge_weights: PartialArea`): the weights reach the bonds, and the
//! body's measured moduli are those of the weighted family, close to the continuum's.

mod common;

use std::f64::consts::PI;

use common::ok_scene;
use perigrain::components::LatticeKind;
use perigrain::prelude::*;
use perigrain::scene::EdgeWeights;
use perigrain::validation::elastic::directional_moduli;

fn weighted(kind: LatticeKind) -> Scene {
    let mut s = ok_scene("small_intact.ron");
    *s.body.lattice_mut() = Some(kind);
    s.material.edge_weights = Some(EdgeWeights::PartialArea);
    s
}

#[test]
fn an_interior_node_carries_the_horizon_area_in_weighted_bonds() {
    // Σ_j w_j = πh²/dx² − 1 (the horizon's area less the node's own cell), so the stiffness of
    // a full row is k·(π·3.015² − 1) whatever the lattice; without weights it is k times the
    // member count (28 or 30), 1.5–2% off.
    for kind in [LatticeKind::Square, LatticeKind::Triangular] {
        let s = weighted(kind);
        let sim = Sim::from_scene(&s).unwrap();
        let k = sim.derived().bond_stiffness;
        let (nodes, bonds) = sim.body();
        let centre = (0..nodes.len())
            .min_by(|&a, &b| {
                nodes.ref_pos[a]
                    .length()
                    .total_cmp(&nodes.ref_pos[b].length())
            })
            .unwrap();
        let row = bonds.row(centre);
        let want = PI * 3.015f64.powi(2) - 1.0;
        let got: f64 = row.clone().map(|b| bonds.stiffness[b] / k).sum();
        assert!(
            (got - want).abs() < 1e-9,
            "{kind:?}: Σk/k = {got}, want {want}"
        );
        let members = if kind == LatticeKind::Square { 44 } else { 36 };
        assert_eq!(row.len(), members, "{kind:?}");
    }
}

#[test]
fn weighted_triangular_body_is_isotropic_and_near_the_input_modulus() {
    // The family predicts E = 1.015·E_input under the analytic micromodulus (28- and 30-member
    // full-cell families: 1.049 and 1.126); the interior virial stress of a turned disk under
    // uniform strain measures it along every direction, to the linearization's 1e-6.
    let s = weighted(LatticeKind::Triangular);
    let e_in = s.material.youngs_modulus;
    let predicted = perigrain::scene::Derived::new(&s)
        .family
        .youngs_modulus_ratio;
    assert!((predicted - 1.015).abs() < 1e-3, "{predicted}");
    let (e0, nu0) = directional_moduli(&s, 0.0);
    assert!(
        (e0 / e_in / predicted - 1.0).abs() < 2e-3,
        "E {e0} vs {predicted}·E"
    );
    assert!((nu0 - 1.0 / 3.0).abs() < 2e-3, "ν {nu0}");
    for deg in [15.0, 30.0, 45.0] {
        let (e, nu) = directional_moduli(&s, deg);
        assert!(
            (e / e0 - 1.0).abs() < 1e-5 && (nu - nu0).abs() < 1e-5,
            "{deg}°: {e} {nu}"
        );
    }
    // The body must be built with the weights, not only the constants computed with them.
    let mut plain = s.clone();
    plain.material.edge_weights = Some(EdgeWeights::Full);
    let (e_plain, _) = directional_moduli(&plain, 0.0);
    assert!(e_plain / e0 > 1.09, "full cells {e_plain} vs weighted {e0}");
}

#[test]
fn older_scenes_keep_full_cells_and_version_3_defaults_to_partial_areas() {
    let scene = |version: u32, weights: &str| {
        format!(
            "Scene(version: {version}, body: Disk(diameter: 0.01, nodes_per_diameter: 32), \
             material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9){weights}), \
             loading: Brazilian(plate_speed: 1.0))"
        )
    };
    let read = |v: u32, w: &str| {
        perigrain::scene::from_str(&scene(v, w))
            .unwrap_or_else(|e| panic!("{e}"))
            .material
            .edge_weights()
    };
    assert_eq!(read(1, ""), EdgeWeights::Full);
    assert_eq!(read(2, ""), EdgeWeights::Full);
    // The name older files were written with.
    assert_eq!(read(2, ", edge_weights: r#None"), EdgeWeights::Full);
    assert_eq!(read(3, ""), EdgeWeights::PartialArea);
    assert_eq!(read(3, ", edge_weights: Full"), EdgeWeights::Full);
    assert_eq!(read(3, ", edge_weights: Linear"), EdgeWeights::Linear);
}
