//! The bond family's measures (src/dim3/family.rs): on the 2D lattices against the figures a
//! direct count of their families gives, and on the 3D cubic lattices against the continuum
//! family, whose constants are those of a 3D PMB material (`c = 12E/(πh⁴)`, ν = 1/4).

use perigrain::components::LatticeKind;
use perigrain::dim3::{
    CubicLattice, FamilyMeasures, VolumeWeights, cubic_family, cubic_members, measure_family,
    planar_members,
};
use perigrain::scene::{EdgeWeights, family};

fn measure_2d(kind: LatticeKind, h: f64, weights: EdgeWeights) -> FamilyMeasures {
    measure_family(&planar_members(kind, &family(kind, h, weights)), h)
}

fn measure_3d(kind: CubicLattice, h: f64, weights: VolumeWeights) -> FamilyMeasures {
    measure_family(&cubic_members(&cubic_family(kind, h, weights)), h)
}

#[test]
fn the_square_family_is_cubic_and_the_triangular_one_isotropic() {
    // The figures of a direct count over the two families at h = 3.015·dx, full cells: the
    // square's C11 varies 2.3% with direction, C11/(3·C12) = 1.047, its crack energy 5.3% on a
    // 90° period; the triangular one's C11 is constant, C11/(3·C12) = 1, its crack energy varies
    // 2.3% (1.2% at 4.015).
    let sq = measure_2d(LatticeKind::Square, 3.015, EdgeWeights::Full);
    assert_eq!(sq.bonds, 28);
    assert!((sq.longitudinal_spread - 0.0229).abs() < 5e-4, "{sq:?}");
    assert!((sq.isotropy_ratio - 1.0474).abs() < 5e-4, "{sq:?}");
    assert!((sq.crack_energy_spread - 0.053).abs() < 1e-3, "{sq:?}");
    let tri = measure_2d(LatticeKind::Triangular, 3.015, EdgeWeights::Full);
    assert_eq!(tri.bonds, 30);
    assert!(
        tri.longitudinal_spread < 1e-12 && tri.young_spread < 1e-12,
        "{tri:?}"
    );
    assert!((tri.isotropy_ratio - 1.0).abs() < 1e-12, "{tri:?}");
    assert!((tri.crack_energy_spread - 0.0233).abs() < 5e-4, "{tri:?}");
    let tri4 = measure_2d(LatticeKind::Triangular, 4.015, EdgeWeights::Full);
    assert!((tri4.crack_energy_spread - 0.0116).abs() < 5e-4, "{tri4:?}");
}

#[test]
fn every_central_force_family_obeys_the_cauchy_relation() {
    // Pair forces along the bonds make C12 = C44 whatever the lattice and the weights.
    for k in CubicLattice::ALL {
        for w in [
            VolumeWeights::Full,
            VolumeWeights::Linear,
            VolumeWeights::PartialVolume,
        ] {
            let m = measure_3d(k, 3.015, w);
            assert!((m.c12 - m.c44).abs() < 1e-12 * m.c11, "{k:?} {w:?}: {m:?}");
        }
    }
}

#[test]
fn partial_volumes_sum_to_the_horizon_ball() {
    // The weights of a node's family, plus its own cell, fill the ball of radius h.
    for k in CubicLattice::ALL {
        for h in [3.015, 3.5] {
            let m = measure_3d(k, h, VolumeWeights::PartialVolume);
            let ball = 4.0 / 3.0 * std::f64::consts::PI * h * h * h;
            assert!(
                ((m.weight + 1.0) / ball - 1.0).abs() < 1e-3,
                "{k:?} {h}: {m:?}"
            );
        }
    }
}

#[test]
fn full_cells_make_the_cubic_lattices_anisotropic_and_partial_volumes_cure_it() {
    // With full cells the outer shell of neighbours sets the family's symmetry: at 3.015·dx the
    // simple and face-centred cubic families' Young's modulus varies by over 15% with direction.
    for k in [CubicLattice::Simple, CubicLattice::FaceCentred] {
        let m = measure_3d(k, 3.015, VolumeWeights::Full);
        assert!(m.young_spread > 0.15, "{k:?}: {m:?}");
    }
    // With partial volumes the body-centred family is isotropic to 1% at every horizon from
    // 3 to 4 spacings, its C11 within 2.5% of the continuum's (`6E/5` for `c = 12E/(πh⁴)`),
    // its crack energy within 6% of `πc·s0²·h⁵/10`, which `s0 = sqrt(5G/(9Kh))` calibrates.
    for h in [3.0, 3.015, 3.25, 3.5, 3.75, 4.0] {
        let m = measure_3d(CubicLattice::BodyCentred, h, VolumeWeights::PartialVolume);
        assert!(m.young_spread < 0.01, "{h}: {m:?}");
        assert!((m.isotropy_ratio - 1.0).abs() < 0.01, "{h}: {m:?}");
        assert!((m.c11 - 1.0).abs() < 0.025, "{h}: {m:?}");
        assert!((m.crack_energy - 1.0).abs() < 0.06, "{h}: {m:?}");
    }
}

#[test]
fn the_family_tends_to_the_continuum_as_the_horizon_grows() {
    // At 8 spacings (2 145 members) the simple cubic family with partial volumes is within 1% of
    // the continuum's stiffness and 1.5% of its crack energy: the 3D PMB constants are those of
    // the discrete family's limit.
    let m = measure_3d(CubicLattice::Simple, 8.0, VolumeWeights::PartialVolume);
    assert!((m.c11 - 1.0).abs() < 0.01, "{m:?}");
    assert!((m.isotropy_ratio - 1.0).abs() < 0.01, "{m:?}");
    assert!((m.crack_energy - 1.0).abs() < 0.015, "{m:?}");
}
