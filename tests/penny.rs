//! Penny-shaped defects (src/dim3/penny.rs): which bonds a penny cuts, case by case, and how
//! many it cuts in a lattice.

use glam::DVec3;
use perigrain::dim3::{
    CubicLattice, Penny, VolumeWeights, cubic_family, sample_pennies, segment_crosses_penny,
};
use perigrain::discretize::{LengthLaw, Normal};
use proptest::prelude::*;

fn unit_penny() -> Penny {
    Penny {
        centre: DVec3::ZERO,
        normal: DVec3::Z,
        radius: 1.0,
        modulus_ratio: 0.0,
    }
}

fn crosses(p: [f64; 3], q: [f64; 3], penny: &Penny) -> bool {
    segment_crosses_penny(DVec3::from(p), DVec3::from(q), penny)
}

#[test]
fn a_segment_through_the_penny_crosses_it_and_one_beside_it_does_not() {
    let d = unit_penny();
    assert!(crosses([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], &d));
    assert!(crosses([0.5, 0.5, -1.0], [-0.5, -0.5, 1.0], &d));
    assert!(!crosses([1.5, 0.0, -1.0], [1.5, 0.0, 1.0], &d));
    assert!(
        !crosses([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], &d),
        "both ends above"
    );
    assert!(
        !crosses([0.0, 0.0, -0.5], [0.0, 0.0, -1.0], &d),
        "both ends below"
    );
}

#[test]
fn touching_cases_do_not_count() {
    let d = unit_penny();
    // Parallel to the plane, off it; in the plane, across the centre; one end on the plane.
    assert!(!crosses([-0.5, 0.0, 0.3], [0.5, 0.0, 0.3], &d));
    assert!(!crosses([-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], &d));
    assert!(!crosses([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], &d));
    assert!(!crosses([0.2, 0.1, -1.0], [0.2, 0.1, 0.0], &d));
    // On the rim exactly (radius 1, crossing at (1, 0, 0)), just inside and just outside.
    assert!(!crosses([1.0, 0.0, -1.0], [1.0, 0.0, 1.0], &d));
    let e = 2f64.powi(-20);
    assert!(crosses([1.0 - e, 0.0, -1.0], [1.0 - e, 0.0, 1.0], &d));
    assert!(!crosses([1.0 + e, 0.0, -1.0], [1.0 + e, 0.0, 1.0], &d));
}

#[test]
fn a_tilted_penny_with_an_unnormalized_normal() {
    let d = Penny {
        centre: DVec3::new(1.0, 2.0, 3.0),
        normal: DVec3::new(2.0, 2.0, 2.0),
        radius: 0.5,
        modulus_ratio: 0.0,
    };
    let n = DVec3::ONE.normalize();
    let side = DVec3::new(1.0, -1.0, 0.0).normalize();
    let through = |offset: f64| {
        let c = d.centre + side * offset;
        segment_crosses_penny(c - n, c + n, &d)
    };
    assert!(through(0.0));
    assert!(through(0.49));
    assert!(!through(0.51));
}

proptest! {
    #[test]
    fn the_answer_does_not_depend_on_the_bond_direction_or_a_shift(
        p in prop::array::uniform3(-2.0f64..2.0),
        q in prop::array::uniform3(-2.0f64..2.0),
        c in prop::array::uniform3(-1.0f64..1.0),
        n in prop::array::uniform3(-1.0f64..1.0),
        r in 0.1f64..2.0,
    ) {
        let n = DVec3::from(n);
        prop_assume!(n.length() > 0.1);
        let d = Penny { centre: DVec3::from(c), normal: n, radius: r, modulus_ratio: 0.0 };
        let (p, q) = (DVec3::from(p), DVec3::from(q));
        prop_assert_eq!(segment_crosses_penny(p, q, &d), segment_crosses_penny(q, p, &d));
        let flipped = Penny { normal: -n, ..d };
        prop_assert_eq!(segment_crosses_penny(p, q, &d), segment_crosses_penny(p, q, &flipped));
    }
}

#[test]
fn a_penny_cuts_bonds_in_proportion_to_its_area() {
    // In a lattice of one node per unit volume, the bonds of offset ξ that cross a unit area of
    // a plane of normal n number |ξ·n|, so a penny of radius a cuts π·a²·Σ'|ξ·n| bonds (Σ' over
    // half the family) up to the rim's discreteness. Radius 6 spacings, body-centred lattice,
    // h = 3.015, an orientation and centre off every lattice symmetry.
    let kind = CubicLattice::BodyCentred;
    let family = cubic_family(kind, 3.015, VolumeWeights::Full);
    let half: Vec<DVec3> = family
        .iter()
        .map(|(v, _)| *v)
        .filter(|v| (v.z, v.y, v.x) > (0.0, 0.0, 0.0))
        .collect();
    assert_eq!(half.len() * 2, family.len());
    let penny = Penny {
        centre: DVec3::new(0.31, 0.17, 0.23),
        normal: DVec3::new(0.3, -0.5, 0.81).normalize(),
        radius: 6.0,
        modulus_ratio: 0.0,
    };
    let expected: f64 = std::f64::consts::PI
        * penny.radius
        * penny.radius
        * half.iter().map(|v| v.dot(penny.normal).abs()).sum::<f64>();
    let a = kind.cube_edge();
    let reach = ((penny.radius + 3.1) / a).ceil() as i32;
    let mut cut = 0u64;
    for k in -reach..=reach {
        for j in -reach..=reach {
            for i in -reach..=reach {
                for b in [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]] {
                    let x = DVec3::new(
                        (f64::from(i) + b[0]) * a,
                        (f64::from(j) + b[1]) * a,
                        (f64::from(k) + b[2]) * a,
                    );
                    cut += half
                        .iter()
                        .filter(|v| segment_crosses_penny(x, x + **v, &penny))
                        .count() as u64;
                }
            }
        }
    }
    let ratio = cut as f64 / expected;
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "{cut} bonds cut, {expected:.0} expected"
    );
}

#[test]
fn random_pennies_fill_the_cube_with_isotropic_normals_and_scaled_sizes() {
    // D/D0 = 4 at 2 per D0³: a Poisson mean of 128 per sphere's cube; over 40 seeds the mean
    // count is within 4 standard errors (sqrt(128/40) = 1.8) of 128, the normals' second moment
    // <n_z²> within 0.02 of 1/3 (isotropy; its standard error over ~5 000 normals is 0.004), and
    // the radii are half the drawn lengths × D/(D/D0): a constant law of 0.4·D0 gives 0.05·D.
    let law = LengthLaw::Normal {
        mean: 0.4,
        std: 0.0,
    };
    let ratio = Normal {
        mean: 0.5,
        std: 0.1,
    };
    let d = 0.01;
    let mut total = 0usize;
    let mut nz2 = 0.0;
    for seed in 0..40 {
        let p = sample_pennies(4.0, 2.0, &law, &ratio, d, seed);
        assert_eq!(
            p,
            sample_pennies(4.0, 2.0, &law, &ratio, d, seed),
            "a seed is one population"
        );
        total += p.len();
        for q in &p {
            assert!((q.normal.length() - 1.0).abs() < 1e-12);
            assert!(q.centre.abs().max_element() <= d / 2.0);
            assert!((q.radius - 0.05 * d).abs() < 1e-15);
            assert!(q.modulus_ratio > 0.0 && q.modulus_ratio <= 1.0);
            nz2 += q.normal.z * q.normal.z;
        }
    }
    let mean = total as f64 / 40.0;
    assert!(
        (mean - 128.0).abs() < 4.0 * (128.0f64 / 40.0).sqrt(),
        "mean count {mean}"
    );
    assert!((nz2 / total as f64 - 1.0 / 3.0).abs() < 0.02);
}
