//! The defect orientation law and the `LoadingAngle` study axis: `Uniform` draws what the
//! population drew before the law existed, bit for bit; a loading angle θ turns the particle, its
//! lattice and its defects, by −θ (a list's segments about the centre, a random population after
//! its draws) and 0 changes nothing; and an aligned population is weaker loaded along its
//! defects than across them.

use perigrain::discretize::{Segment, sample_defects};
use perigrain::math::Vector;
use perigrain::scene::{self, Body, Defects, Scene};
use perigrain::sim::Sim;
use perigrain::study::runner::run_test;
use perigrain::study::{Study, TestKey};

/// A 64-nodes-per-diameter study at D/D0 = 1 with `defects` and `sweep`, its base inline.
fn study(defects: &str, sweep: &str, extra: &str) -> Study {
    let text = study_text(
        "Disk(diameter: 0.01, nodes_per_diameter: 64)",
        defects,
        sweep,
        extra,
    );
    Study::from_str(&text, |_| unreachable!("inline base"))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn study_text(body: &str, defects: &str, sweep: &str, extra: &str) -> String {
    format!(
        "Study(version: 1, name: \"angle\", seed: 7, samples: 1, sweep: [{sweep}],{extra} \
         base: Inline(Scene(version: 3, name: \"angle\", seed: 1, \
         body: {body}, \
         material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)), \
         defects: {defects}, \
         loading: Brazilian(plate_speed: 0.5, approach: Fast(speed: 8.0, ramp: 2.0, between: Some(2.0))), \
         damping: (ratio: 0.02), stop: (max_steps: 200000))))"
    )
}

/// A random population at D/D0 = 1 with `orientation` written in (nothing: the field absent).
fn random(length: &str, orientation: &str) -> String {
    format!(
        "Random(d_over_d0: 1.0, count_at_d0: 100.0, length_over_d0: {length}, \
         modulus_ratio: (mean: 0.2, std: 0.005){orientation})"
    )
}

fn grid_rotation(s: &Scene) -> f64 {
    match s.body {
        Body::Disk { grid_rotation, .. } => grid_rotation,
        _ => unreachable!("a disk"),
    }
}

fn fnv(h: &mut u64, bits: u64) {
    for b in bits.to_le_bytes() {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x0100_0000_01b3);
    }
}

/// `tests/defect_laws.rs`'s hash of the reference population (20 seeds at D/D0 = 0.2, 1 and 4,
/// every coordinate and modulus ratio, FNV-1a) with `orientation` written after its laws.
fn population_hash(orientation: &str) -> (u64, usize) {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut n = 0;
    for d_over_d0 in ["0.2", "1.0", "4.0"] {
        // Read once per size (reading checks the scene, which takes most of the time): the
        // seed only enters the draws.
        let text = format!(
            "Scene(version: 3, body: Disk(diameter: 0.01, nodes_per_diameter: 32), \
             material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)), \
             defects: Random(d_over_d0: {d_over_d0}, count_at_d0: 100.0, \
             length_over_d0: (mean: 0.035, std: 0.005), modulus_ratio: (mean: 0.2, std: 0.005){orientation}), \
             loading: Brazilian(plate_speed: 2.0))"
        );
        let s = scene::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        for seed in 0..20u64 {
            for seg in sample_defects(&s.defects, 0.01, seed) {
                for v in [seg.a.x, seg.a.y, seg.b.x, seg.b.y, seg.modulus_ratio] {
                    fnv(&mut h, v.to_bits());
                }
                n += 1;
            }
        }
    }
    (h, n)
}

fn defects_of(text: &str) -> Defects {
    study(text, "DOverD0([1.0])", "")
        .base_scene()
        .defects
        .clone()
}

#[test]
fn the_uniform_law_draws_what_the_population_drew_before_it() {
    // Pinned in `tests/defect_laws.rs` with the engine before the length laws, and so before
    // the orientation law: written or left out, `Uniform` draws those numbers.
    let before = (0x4f5d_b731_afdb_3431, 33788);
    assert_eq!(population_hash(""), before);
    assert_eq!(population_hash(", orientation: Uniform"), before);
    assert_eq!(
        population_hash(", orientation: Uniform, rotation: 0.0"),
        before
    );
    let reference = "(mean: 0.035, std: 0.005)";
    // The default law and no turn are left out of the text: a scene (and a study's
    // `study.ron`) written before them serializes to the same text.
    let s = study(&random(reference, ""), "DOverD0([1.0])", "");
    let text = perigrain::checkpoint::scene_text(s.base_scene());
    assert!(
        !text.contains("orientation") && !text.contains(" rotation:"),
        "{text}"
    );
    // Folders this format wrote (older ones hold the fields of their day and are compared
    // after migration); docs/study-256 is resumed from its `study.ron`, the `-h3` ones rerun from theirs.
    for dir in ["docs/study-quick-h3", "docs/study-256-h3", "docs/study-256"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(dir)
            .join("study.ron");
        let stored = std::fs::read_to_string(&path).unwrap();
        let read = Study::from_str(&stored, |_| unreachable!("inline base")).unwrap();
        assert_eq!(
            perigrain::study::runner::study_text(&read),
            stored,
            "{}",
            path.display()
        );
    }
}

#[test]
fn an_aligned_population_keeps_the_draws_and_turns_the_angles() {
    let length = "(mean: 0.1, std: 0.01)";
    let uniform = sample_defects(&defects_of(&random(length, "")), 0.01, 3);
    let aligned = sample_defects(
        &defects_of(&random(
            length,
            ", orientation: Aligned(mean: 90.0, spread: 5.0)",
        )),
        0.01,
        3,
    );
    let exact = sample_defects(
        &defects_of(&random(
            length,
            ", orientation: Aligned(mean: 90.0, spread: 0.0)",
        )),
        0.01,
        3,
    );
    assert!(uniform.len() > 50);
    assert_eq!(uniform.len(), aligned.len());
    let centre = |s: &Segment| 0.5 * (s.a + s.b);
    let angle = |s: &Segment| {
        let d = s.b - s.a;
        d.y.atan2(d.x).to_degrees().rem_euclid(180.0)
    };
    let mut sum = 0.0;
    for ((u, a), e) in uniform.iter().zip(&aligned).zip(&exact) {
        // One number per defect whatever the law: the same centres, lengths and moduli.
        assert!((centre(u) - centre(a)).length() < 1e-18);
        assert!(((u.b - u.a).length() - (a.b - a.a).length()).abs() < 1e-15);
        assert_eq!(u.modulus_ratio, a.modulus_ratio);
        assert!((angle(e) - 90.0).abs() < 1e-9, "{}", angle(e));
        sum += angle(a) - 90.0;
    }
    // The mean deviation of n draws of spread 5° is within 5·5/√n of 0.
    let mean = sum / aligned.len() as f64;
    assert!(mean.abs() < 25.0 / (aligned.len() as f64).sqrt(), "{mean}");
}

#[test]
fn a_zero_loading_angle_is_the_base_scene() {
    for orientation in ["", " orientation: Random,"] {
        let defects = random(
            "(mean: 0.1, std: 0.01)",
            ", orientation: Aligned(mean: 90.0, spread: 5.0)",
        );
        let base = study(&defects, "DOverD0([1.0])", orientation)
            .plan()
            .unwrap();
        let turned = study(&defects, "DOverD0([1.0]), LoadingAngle([0.0])", orientation)
            .plan()
            .unwrap();
        for key in [
            TestKey::Reference(0),
            TestKey::Sample {
                point: 0,
                sample: 0,
            },
        ] {
            assert_eq!(turned.scene(key), base.scene(key), "{orientation}");
        }
    }
    let list = "List([(a: (-0.002, 0.0001), b: (0.002, 0.0013), modulus_ratio: 0.0)])";
    let base = study(list, "NodesPerDiameter([64])", "").plan().unwrap();
    let turned = study(list, "NodesPerDiameter([64]), LoadingAngle([0.0])", "")
        .plan()
        .unwrap();
    assert_eq!(turned.points[0].scene, base.points[0].scene);
}

#[test]
fn a_loading_angle_turns_the_particle_by_minus_theta() {
    // A list's segments turn about the centre, and the lattice with them.
    let list = "List([(a: (-0.002, 0.0001), b: (0.002, 0.0013), modulus_ratio: 0.0), \
                (a: (0.001, -0.003), b: (0.0015, 0.002), modulus_ratio: 0.5)])";
    let plan = study(list, "LoadingAngle([0.0, 30.0, 90.0])", "")
        .plan()
        .unwrap();
    let Defects::List(base) = &plan.points[0].scene.defects else {
        unreachable!("a list")
    };
    for (p, theta) in [(1, 30.0f64), (2, 90.0)] {
        let s = &plan.points[p].scene;
        assert_eq!(grid_rotation(s), -theta);
        let Defects::List(turned) = &s.defects else {
            unreachable!("a list")
        };
        let (c, sn) = ((-theta).to_radians().cos(), (-theta).to_radians().sin());
        let rot = |(x, y): (f64, f64)| (c * x - sn * y, sn * x + c * y);
        for (d, t) in base.iter().zip(turned) {
            for (want, got) in [(rot(d.a), t.a), (rot(d.b), t.b)] {
                assert!(
                    (want.0 - got.0).abs() < 1e-17 && (want.1 - got.1).abs() < 1e-17,
                    "θ = {theta}: {want:?} against {got:?}"
                );
            }
            assert_eq!(d.modulus_ratio, t.modulus_ratio);
        }
    }
    // A random population is the same draws turned, whatever the law; the references turn
    // their lattice too, so each angle has its own.
    let defects = random(
        "(mean: 0.1, std: 0.01)",
        ", orientation: Aligned(mean: 90.0, spread: 5.0)",
    );
    let plan = study(&defects, "LoadingAngle([0.0, 30.0])", "")
        .plan()
        .unwrap();
    assert_eq!(plan.references.len(), 2);
    assert_eq!(grid_rotation(&plan.references[1]), -30.0);
    let draw = |p: usize| {
        let s = plan.scene(TestKey::Sample {
            point: p,
            sample: 0,
        });
        sample_defects(&s.defects, 0.01, s.seed)
    };
    let (at0, at30) = (draw(0), draw(1));
    assert_eq!(at0.len(), at30.len());
    let turn = Vector::from_angle((-30.0f64).to_radians());
    for (a, b) in at0.iter().zip(&at30) {
        assert!((turn.rotate(a.a) - b.a).length() < 1e-17);
        assert!((turn.rotate(a.b) - b.b).length() < 1e-17);
    }
    // After the other axes whatever the order, and on top of a random grid angle.
    let plan = study(&defects, "LoadingAngle([30.0]), GridRotation([10.0])", "")
        .plan()
        .unwrap();
    assert_eq!(grid_rotation(&plan.points[0].scene), -20.0);
    let random = study(
        &defects,
        "LoadingAngle([0.0, 30.0])",
        " orientation: Random,",
    )
    .plan()
    .unwrap();
    let key = |point| TestKey::Sample { point, sample: 0 };
    let own = perigrain::study::spec::sample_rotation(random.seed(key(1)));
    assert_eq!(random.seed(key(0)), random.seed(key(1)));
    assert_eq!(grid_rotation(&random.scene(key(0))), own);
    assert_eq!(grid_rotation(&random.scene(key(1))), own - 30.0);
    // Beyond a turn the angles come back within ±360, as scenes take them.
    let plan = study(&defects, "LoadingAngle([400.0])", "").plan().unwrap();
    assert_eq!(grid_rotation(&plan.points[0].scene), -40.0);
}

#[test]
fn a_loading_angle_needs_a_disk() {
    let rect = "Rect(width: 0.01, height: 0.005, spacing: 0.0005)";
    let text = study_text(rect, "None", "LoadingAngle([0.0, 30.0])", "");
    let e = Study::from_str(&text, |_| unreachable!("inline base"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sweep[0]") && e.contains("loading angle") && e.contains("`Disk`"),
        "{e}"
    );
}

#[test]
fn defects_along_the_loaded_diameter_weaken_the_disk_more_than_across_it() {
    // Defects at 90° ± 5° to the x axis: at θ = 0 parallel to the loaded diameter, across the
    // tensile stress σxx that splits the disk; at θ = 90° along it. Ten times the reference
    // length (0.1·D0, 6.4 dx, twice the horizon), since the reference's 2.2 dx are below the
    // horizon and show little orientation at this resolution. On the square lattice, which a
    // quarter turn maps onto itself: both angles see the same discretized particle, so the
    // difference is the defects' orientation alone and σ_th is the same (the triangular
    // lattice turned by 90° is its 30° turn, whose defect-free disk is 4.7% weaker).
    let defects = random(
        "(mean: 0.1, std: 0.01)",
        ", orientation: Aligned(mean: 90.0, spread: 5.0)",
    );
    let text = study_text(
        "Disk(diameter: 0.01, nodes_per_diameter: 64, lattice: Square)",
        &defects,
        "LoadingAngle([0.0, 90.0])",
        "",
    );
    let plan = Study::from_str(&text, |_| unreachable!("inline base"))
        .unwrap()
        .plan()
        .unwrap();
    let key = |point| TestKey::Sample { point, sample: 0 };
    let stiffness = |point| {
        let sim = Sim::from_scene(&plan.scene(key(point))).unwrap();
        let mut k = sim.body().1.stiffness.clone();
        k.sort_by(f64::total_cmp);
        k
    };
    assert_eq!(stiffness(0), stiffness(1), "the same bonds, weakened alike");
    let sigma_t: Vec<f64> = (0..2)
        .map(|point| {
            let row = run_test(&plan, key(point), f64::NAN, 1).0;
            assert_eq!(row.status, "ok", "{}", row.failure);
            row.sigma_t
        })
        .collect();
    let ratio = sigma_t[0] / sigma_t[1];
    println!(
        "σ_t at θ = 0: {:.4e} Pa, at θ = 90°: {:.4e} Pa, ratio {ratio:.4}",
        sigma_t[0], sigma_t[1]
    );
    // Measured: σ_t/σ_th 0.505 at θ = 0 against 0.648 at 90° (ratio 0.780). Over the ten
    // samples of this study seed the ratio ran from 0.67 to 0.89 (mean 0.83), so 0.9 lies just
    // above the weakest effect any of them showed; near 1 the orientation would not matter.
    assert!(ratio < 0.9, "{sigma_t:?}");
}
