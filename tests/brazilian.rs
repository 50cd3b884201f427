//! The Brazilian test on small disks, stepped headless: counts, elasticity, fracture,
//! determinism, defects.

mod common;

use common::{ok_scene, with_threads};
use perigrain::discretize::segments_cross;
use perigrain::prelude::*;
use perigrain::resources::{FailureStats, Recorder};
use perigrain::scene::BrazilianSpec;
use perigrain::scene::{DefectSpec, Defects, Fracture, Loading};

#[test]
fn node_and_bond_counts_are_what_the_grid_and_horizon_give() {
    let scene = ok_scene("small_intact.ron");
    let sim = Sim::from_scene(&scene).unwrap();
    let (nodes, bonds) = sim.body();
    // Brute force: integer points in the closed disk of radius 16 spacings, and pairs closer than
    // the horizon (3.015 spacings), counted once.
    let pts: Vec<(i32, i32)> = (-16..=16)
        .flat_map(|j| (-16..=16).map(move |i| (i, j)))
        .filter(|&(i, j)| i * i + j * j <= 256)
        .collect();
    assert_eq!(nodes.len(), pts.len());
    let mut pairs = 0;
    for (a, p) in pts.iter().enumerate() {
        for q in &pts[a + 1..] {
            let d2 = f64::from((p.0 - q.0).pow(2) + (p.1 - q.1).pow(2));
            if d2 <= 3.015f64 * 3.015 {
                pairs += 1;
            }
        }
    }
    assert_eq!(bonds.bond_count(), pairs);
}

/// (diametral compression of the disk, mean plate force) samples up to the first bond failure.
/// The compression is the closing of the top and bottom nodes, not the plate travel: the soft
/// contact (a cushion) adds its own, nonlinear, compression to the plate travel.
fn elastic_curve(scene: &Scene) -> Vec<(f64, f64)> {
    let mut sim = Sim::from_scene(scene).unwrap();
    let (top, bottom) = {
        let (nodes, _) = sim.body();
        let by_y = |a: &usize, b: &usize| nodes.ref_pos[*a].y.total_cmp(&nodes.ref_pos[*b].y);
        (
            (0..nodes.len()).max_by(by_y).unwrap(),
            (0..nodes.len()).min_by(by_y).unwrap(),
        )
    };
    let mut out = Vec::new();
    while sim.world.resource::<FailureStats>().broken_total == 0 && sim.ended().is_none() {
        sim.step();
        if sim.clock().step.is_multiple_of(10) {
            let r = sim.world.resource::<Recorder>();
            let s = *r.samples.last().unwrap();
            let (nodes, _) = sim.body();
            let closing = (nodes.ref_pos[top].y - nodes.pos[top].y)
                - (nodes.ref_pos[bottom].y - nodes.pos[bottom].y);
            out.push((closing, 0.5 * (s.force + s.reaction)));
        }
    }
    assert!(
        sim.world.resource::<FailureStats>().broken_total > 0,
        "no bond broke before the end"
    );
    out
}

/// Least-squares slope and the largest deviation from the fitted line relative to the largest force.
fn fit(points: &[(f64, f64)]) -> (f64, f64) {
    let line = perigrain::fit::line_fit(points.iter().copied()).expect("points that spread");
    let fmax = points.iter().map(|p| p.1).fold(0.0, f64::max);
    let dev = points
        .iter()
        .map(|p| (p.1 - (line.intercept + line.slope * p.0)).abs())
        .fold(0.0, f64::max)
        / fmax;
    (line.slope, dev)
}

#[test]
fn elastic_stage_is_linear_and_scales_with_youngs_modulus() {
    let scene = ok_scene("small_intact.ron");
    let curve = elastic_curve(&scene);
    // Skip the first fifth: the first contacts and the start-up wave.
    let tail = &curve[curve.len() / 5..];
    let (slope, dev) = fit(tail);
    assert!(
        tail.len() > 50,
        "only {} samples before the first break",
        tail.len()
    );
    // Linear within 3% of the peak force (contact stiffening and residual waves stay below that).
    assert!(
        dev < 0.03,
        "force departs from a line by {:.1}% of its peak",
        100.0 * dev
    );

    let mut stiffer = scene.clone();
    stiffer.material.youngs_modulus *= 2.0;
    // Same critical stretch, so the elastic range covers the same displacements.
    stiffer.material.fracture = Fracture::CriticalStretch(0.001);
    let curve2 = elastic_curve(&stiffer);
    // Over the same range of compression: the contact arc grows with the load, so the curve
    // is not exactly straight, but with the contact stiffness ∝ E the force at a given
    // compression is exactly ∝ E.
    let (lo, hi) = (tail[0].0, tail[tail.len() - 1].0);
    let same_range: Vec<_> = curve2
        .iter()
        .copied()
        .filter(|p| p.0 >= lo && p.0 <= hi)
        .collect();
    let (slope2, _) = fit(&same_range);
    let ratio = slope2 / slope;
    eprintln!(
        "elastic: {} samples, deviation {:.4}, slope ratio {ratio:.4}",
        tail.len(),
        dev
    );
    assert!(
        (ratio - 2.0).abs() < 0.04,
        "doubling E multiplied the slope by {ratio}"
    );
}

#[test]
fn a_small_defective_disk_breaks_into_fragments() {
    let scene = ok_scene("small_defective.ron");
    let mut sim = Sim::from_scene(&scene).unwrap();
    let reason = sim.run();
    let r = sim.results();
    assert_eq!(
        reason,
        EndReason::ForceDrop,
        "ended by {reason:?} after {} steps",
        r.steps
    );
    assert!(
        r.fragments.count() >= 2,
        "{} fragments",
        r.fragments.count()
    );
    assert!(r.damage.iter().all(|d| (0.0..=1.0).contains(d)));
    assert!(r.damage.iter().any(|&d| d > 0.3));
    let d = scene.body.size();
    let sigma_t = sim
        .loading_results()
        .into_iter()
        .find(|(k, _)| *k == "tensile_strength")
        .expect("a Brazilian test reports its tensile strength")
        .1;
    assert!((sigma_t - 2.0 * r.peak_force / (std::f64::consts::PI * d)).abs() <= 1e-12 * sigma_t);
    assert!(r.defects_in_disk > 0 && r.defects_in_disk <= r.defects_total);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let scene = ok_scene("small_defective.ron");
    let run = |n| {
        with_threads(n, || {
            let mut sim = Sim::from_scene(&scene).unwrap();
            sim.run();
            let r = sim.results();
            (
                sim.state_hash(),
                r.peak_force.to_bits(),
                r.steps,
                r.fragments.label.clone(),
                r.damage.clone(),
                r.stress.clone(),
            )
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0, two.0, "state hashes differ");
    assert_eq!(one.1, two.1, "peak forces differ");
    assert_eq!(one.2, two.2);
    assert_eq!(one.3, two.3);
    assert_eq!(
        one.4.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        two.4.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(one.5.len(), two.5.len());
    assert!(
        one.5
            .iter()
            .zip(&two.5)
            .all(|(a, b)| a.map(f64::to_bits) == b.map(f64::to_bits))
    );
}

#[test]
fn same_seed_same_defects_other_seed_other_defects() {
    let scene = ok_scene("small_defective.ron");
    let hash = |s: &Scene| {
        let sim = Sim::from_scene(s).unwrap();
        let (_, bonds) = sim.body();
        bonds
            .stiffness
            .iter()
            .map(|k| k.to_bits())
            .fold(0u64, |h, b| h.rotate_left(5) ^ b)
    };
    let mut other = scene.clone();
    other.seed += 1;
    assert_eq!(hash(&scene), hash(&scene.clone()));
    assert_ne!(hash(&scene), hash(&other));
}

/// Crossing by solving `p + t(q − p) = a + u(b − a)` for `t, u` in `(0, 1)`: independent of the
/// orientation test the engine uses.
fn crosses_by_solving(p: Vector, q: Vector, a: Vector, b: Vector) -> bool {
    let (r, s) = (q - p, b - a);
    let den = r.perp_dot(s);
    if den == 0.0 {
        return false;
    }
    let t = (a - p).perp_dot(s) / den;
    let u = (a - p).perp_dot(r) / den;
    t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0
}

#[test]
fn a_defect_lowers_the_stiffness_of_exactly_the_bonds_crossing_it() {
    let mut scene = ok_scene("small_intact.ron");
    let (a, b) = ((-0.0021, -0.0013), (0.0017, 0.0024));
    scene.defects = Defects::List(vec![DefectSpec {
        a,
        b,
        modulus_ratio: 0.2,
    }]);
    let sim = Sim::from_scene(&scene).unwrap();
    let k = sim.derived().bond_stiffness;
    let (nodes, bonds) = sim.body();
    let (a, b) = (Vector::from(a), Vector::from(b));
    let mut crossing = 0;
    for i in 0..nodes.len() {
        for e in bonds.row(i) {
            let j = bonds.neighbor[e] as usize;
            let cross = crosses_by_solving(nodes.ref_pos[i], nodes.ref_pos[j], a, b);
            assert_eq!(
                cross,
                segments_cross(nodes.ref_pos[i], nodes.ref_pos[j], a, b)
            );
            let expected = if cross { 0.2 * k } else { k };
            assert_eq!(bonds.stiffness[e], expected, "bond {i}-{j}");
            crossing += usize::from(cross);
        }
    }
    // A segment of about 1.7 mm at 0.3125 mm spacing crosses dozens of bonds.
    assert!(crossing > 50, "{crossing} half-bonds cross");
    assert!(matches!(
        scene.loading,
        Loading::Brazilian(BrazilianSpec { .. })
    ));
}

#[test]
fn the_smallest_modulus_governs_where_defects_overlap() {
    let mut scene = ok_scene("small_intact.ron");
    scene.defects = Defects::List(vec![
        DefectSpec {
            a: (-0.002, 0.0001),
            b: (0.002, 0.0001),
            modulus_ratio: 0.5,
        },
        DefectSpec {
            a: (-0.002, 0.0001),
            b: (0.002, 0.0001),
            modulus_ratio: 0.1,
        },
    ]);
    let sim = Sim::from_scene(&scene).unwrap();
    let k = sim.derived().bond_stiffness;
    let (_, bonds) = sim.body();
    let weakened: Vec<f64> = bonds
        .stiffness
        .iter()
        .copied()
        .filter(|&s| s != k)
        .collect();
    assert!(!weakened.is_empty());
    assert!(weakened.iter().all(|&s| s == 0.1 * k));
}

#[test]
fn a_rotated_grid_at_rest_feels_no_bond_force_in_either_precision() {
    // Regression: the f32 loop once measured displacements from the unrotated grid, so
    // the rotation itself counted as a displacement and cost f32 precision.
    for precision in [
        perigrain::scene::ForcePrecision::F32,
        perigrain::scene::ForcePrecision::F64,
    ] {
        let mut scene = ok_scene("small_defective.ron");
        scene.precision = precision;
        if let perigrain::scene::Body::Disk { grid_rotation, .. } = &mut scene.body {
            *grid_rotation = 30.0;
        }
        let mut sim = Sim::from_scene(&scene).unwrap();
        let k = sim.derived().bond_stiffness;
        let s0 = sim.derived().critical_stretch;
        sim.world
            .run_system_cached(perigrain::systems::forces::accumulate_bond_forces)
            .unwrap();
        let (nodes, _) = sim.body();
        let worst = nodes.force.iter().map(|f| f.length()).fold(0.0, f64::max);
        // A bond at the critical stretch carries k·s0; rounding at rest must stay far below that.
        assert!(
            worst < 1e-4 * k * s0,
            "{precision:?}: largest force at rest {worst:e} N/m (k·s0 = {:e})",
            k * s0
        );
    }
}
