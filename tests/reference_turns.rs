//! `reference: Turned(n)`: σ_th as the mean of `n` defect-free tests on turned lattices, on the
//! tiny studies (`tests/scenes/ok/study_tiny.ron`, 24 nodes per diameter, and
//! `study3d_tiny.ron`).

use std::path::{Path, PathBuf};

use perigrain::scene::Body;
use perigrain::study::table::{self, TestRow};
use perigrain::study::{self, RunOptions, Study, TestKey};

const TINY: &str = "tests/scenes/ok/study_tiny.ron";
const TINY_3D: &str = "tests/scenes/ok/study3d_tiny.ron";

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("turns-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The tiny study (square grid: its base is a version-1 scene) with `extra` fields and the base
/// scene's text edited by `base`.
fn tiny(extra: &str, base: &[(&str, &str)]) -> Study {
    let mut text = std::fs::read_to_string(TINY)
        .unwrap()
        .replace("bootstrap: 200,", &format!("bootstrap: 200,{extra}"));
    for (from, to) in base {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    Study::from_str(&text, |_| unreachable!("inline base")).unwrap()
}

fn rotation(plan: &study::Plan, key: TestKey) -> f64 {
    match plan.scene(key).body {
        Body::Disk { grid_rotation, .. } => grid_rotation,
        Body::Rect { .. } => unreachable!(),
    }
}

#[test]
fn turns_are_the_midpoints_of_half_the_lattices_period_shared_by_every_point() {
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    };
    // Square grid: P/2 = 45° in 4 parts.
    let plan = tiny(" reference: Turned(4),", &[]).plan().unwrap();
    assert_eq!(
        plan.references.len(),
        4,
        "one group for the pure D/D0 sweep"
    );
    let turns: Vec<f64> = (0..4)
        .map(|r| rotation(&plan, TestKey::Reference(r)))
        .collect();
    assert!(close(&turns, &[5.625, 16.875, 28.125, 39.375]), "{turns:?}");
    assert!(plan.points.iter().all(|p| p.references == [0, 1, 2, 3]));
    assert!((0..4).all(|r| plan.seed(TestKey::Reference(r)) == 0));
    // The samples are untouched: the same scenes as with one reference.
    let one = tiny("", &[]).plan().unwrap();
    assert_eq!(one.references.len(), 1);
    assert_eq!(one.points[1].references, [0]);
    let key = TestKey::Sample {
        point: 1,
        sample: 2,
    };
    assert_eq!(plan.scene(key), one.scene(key));

    // Triangular lattice: P/2 = 30° in 3 parts.
    let plan = tiny(
        " reference: Turned(3),",
        &[(
            "nodes_per_diameter: 24)",
            "nodes_per_diameter: 24, lattice: Triangular)",
        )],
    )
    .plan()
    .unwrap();
    let turns: Vec<f64> = (0..3)
        .map(|r| rotation(&plan, TestKey::Reference(r)))
        .collect();
    assert!(close(&turns, &[5.0, 15.0, 25.0]), "{turns:?}");

    // Two resolutions: a group of turns each.
    let plan = tiny(
        " reference: Turned(2),",
        &[(
            "sweep: [DOverD0([0.2, 1.0, 4.0])]",
            "sweep: [DOverD0([1.0]), NodesPerDiameter([24, 32])]",
        )],
    )
    .plan()
    .unwrap();
    assert_eq!(plan.references.len(), 4);
    assert_eq!(plan.points[0].references, [0, 1]);
    assert_eq!(plan.points[1].references, [2, 3]);
}

/// Why half a period is the whole range: the loading is symmetric about the plates' axis, so a
/// lattice turned by θ and one turned by −θ (≡ P − θ) are mirror images, and so are their tests.
#[test]
fn a_lattice_turned_by_minus_theta_gives_the_mirror_tests_peak() {
    let peak = |theta: f64| {
        let plan = tiny(
            "",
            &[(
                "nodes_per_diameter: 24)",
                &format!("nodes_per_diameter: 24, grid_rotation: {theta})"),
            )],
        )
        .plan()
        .unwrap();
        let (row, _) = study::runner::run_test(&plan, TestKey::Reference(0), f64::NAN, 1);
        assert!(row.ok(), "{row:?}");
        row.peak_force
    };
    let (a, b, c) = (peak(20.0), peak(70.0), peak(40.0));
    // Mirror images run the same arithmetic on mirrored data, up to the order of sums: equal to
    // far below the 1% that an other turn moves the peak here.
    assert!((a / b - 1.0).abs() < 1e-4, "20°: {a}, 70°: {b}");
    assert!(
        (a / c - 1.0).abs() > 1e-3,
        "20° and 40° should differ: {a}, {c}"
    );
}

#[test]
fn sigma_th_is_the_mean_of_the_turns_in_rows_fits_and_report() {
    let dir = tmp("run");
    let plan = tiny(" reference: Turned(3),", &[]).plan().unwrap();
    let opts = RunOptions {
        quiet: true,
        ..RunOptions::default()
    };
    let r = study::run_study(&plan, &dir, &opts).unwrap();
    assert_eq!((r.total, r.ran, r.failed), (12, 12, 0));
    let read = |f: &str| table::read_rows(&dir.join(f)).unwrap().rows;
    let refs: Vec<TestRow> = read(table::REFERENCES_CSV);
    assert_eq!(refs.len(), 3);
    let mean = refs.iter().map(|r| r.sigma_t).sum::<f64>() / 3.0;
    // The turns differ (else the mean would not be worth taking), and each sample row carries
    // the mean, to the bit as the runner computes it.
    assert!(refs[0].sigma_t != refs[1].sigma_t && refs[1].sigma_t != refs[2].sigma_t);
    for row in read(table::TESTS_CSV) {
        assert!(
            (row.sigma_th / mean - 1.0).abs() < 1e-15,
            "{} against {mean}",
            row.sigma_th
        );
        assert_eq!(row.sigma_t_over_sigma_th, row.sigma_t / row.sigma_th);
    }
    study::make_report(std::slice::from_ref(&dir), &dir).unwrap();
    let fits: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fits.json")).unwrap()).unwrap();
    for p in fits["points"].as_array().unwrap() {
        assert!((p["sigma_th"].as_f64().unwrap() / mean - 1.0).abs() < 1e-15);
        assert_eq!(p["references"], serde_json::json!([0, 1, 2]));
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("`reference: Turned(3)`"), "{report}");
    assert!(report.contains("References 0–2: σ_th = "), "{report}");
    // Rerunning reruns nothing, and the same σ_th comes back from references.csv.
    let again = study::run_study(&plan, &dir, &opts).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 12));
}

#[test]
fn turned_takes_1_to_360_turns_and_says_so() {
    let text = std::fs::read_to_string(TINY).unwrap();
    for n in [0, 361] {
        let t = text.replace(
            "bootstrap: 200,",
            &format!("bootstrap: 200, reference: Turned({n}),"),
        );
        let e = Study::from_str(&t, |_| unreachable!("inline base")).unwrap_err();
        let e = e.to_string();
        assert!(e.contains("reference") && e.contains("1 to 360"), "{e}");
    }
}

#[test]
fn a_3d_studys_turns_are_rotations_drawn_from_seeds_0_to_n_minus_1() {
    let text = std::fs::read_to_string(TINY_3D).unwrap();
    let marker = "samples:";
    assert!(text.contains(marker));
    let text = text.replacen(marker, &format!("reference: Turned(3),\n    {marker}"), 1);
    let s = Study::from_str(&text, |_| unreachable!("inline base")).unwrap();
    let plan = s.plan3().unwrap();
    assert_eq!(plan.references.len(), 3);
    let seeds: Vec<u64> = (0..3).map(|r| plan.seed(TestKey::Reference(r))).collect();
    assert_eq!(seeds, [0, 1, 2]);
    assert!(plan.points.iter().all(|p| p.references == [0, 1, 2]));
}

/// Changing a finished study's reference reruns the references only: the sample rows are kept
/// and take the new σ_th, the same rows as a study run with that reference from the start. A
/// references.csv left from the old reference is refused by name.
#[test]
fn a_changed_reference_reruns_the_references_and_restates_the_samples() {
    let opts = RunOptions {
        quiet: true,
        ..RunOptions::default()
    };
    let sorted = |dir: &Path, f: &str| {
        let mut rows: Vec<TestRow> = table::read_rows(&dir.join(f))
            .unwrap()
            .rows
            .iter()
            .map(TestRow::without_timing)
            .collect();
        rows.sort_by_key(TestRow::key);
        rows
    };
    let fresh = tmp("fresh");
    let turned = tiny(" reference: Turned(2),", &[]).plan().unwrap();
    study::run_study(&turned, &fresh, &opts).unwrap();

    let dir = tmp("changed");
    study::run_study(&tiny("", &[]).plan().unwrap(), &dir, &opts).unwrap();
    // The folder's study.ron is the record of its study: the old one is replaced, here by
    // removing it, and the old reference row refused.
    std::fs::remove_file(dir.join("study.ron")).unwrap();
    let e = study::run_study(&turned, &dir, &opts)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("references.csv") && e.contains("turned by 0°"),
        "{e}"
    );
    std::fs::remove_file(dir.join("references.csv")).unwrap();
    let r = study::run_study(&turned, &dir, &opts).unwrap();
    assert_eq!((r.ran, r.skipped), (2, 9));
    assert_eq!(
        sorted(&dir, table::REFERENCES_CSV),
        sorted(&fresh, table::REFERENCES_CSV)
    );
    assert_eq!(
        sorted(&dir, table::TESTS_CSV),
        sorted(&fresh, table::TESTS_CSV)
    );
}
