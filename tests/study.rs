//! The study runner end to end on the tiny study (`tests/scenes/ok/study_tiny.ron`: 3 sizes × 3
//! particles at 24 nodes per diameter): results, report, resume, kills, torn lines, the lock, and
//! shards merged against the unsharded run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use perigrain::study::table::{self, StudyLock, TestRow};
use perigrain::study::{self, RunOptions, Study, TestKey};

const TINY: &str = "tests/scenes/ok/study_tiny.ron";
/// Tests of the tiny study: 3 sizes × 3 samples.
const SAMPLES: usize = 9;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("study-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet() -> RunOptions {
    RunOptions {
        quiet: true,
        ..RunOptions::default()
    }
}

fn rows(dir: &Path, file: &str) -> Vec<TestRow> {
    let read = table::read_rows(&dir.join(file)).unwrap();
    assert_eq!(read.torn_bytes, 0, "{}", dir.display());
    let mut rows: Vec<TestRow> = read.rows.iter().map(TestRow::without_timing).collect();
    rows.sort_by_key(TestRow::key);
    rows
}

fn assert_each_test_once(dir: &Path) {
    let r = rows(dir, table::TESTS_CSV);
    let mut keys: Vec<TestKey> = r.iter().map(TestRow::key).collect();
    keys.dedup();
    assert_eq!(
        keys.len(),
        r.len(),
        "a test appears twice in {}",
        dir.display()
    );
    assert_eq!(r.len(), SAMPLES);
    assert_eq!(rows(dir, table::REFERENCES_CSV).len(), 1);
}

fn unsharded(name: &str) -> PathBuf {
    let dir = tmp(name);
    let plan = Study::load(Path::new(TINY)).unwrap().plan().unwrap();
    let r = study::run_study(&plan, &dir, &quiet()).unwrap();
    assert_eq!(
        (r.total, r.ran, r.skipped, r.failed),
        (SAMPLES + 1, SAMPLES + 1, 0, 0)
    );
    study::make_report(std::slice::from_ref(&dir), &dir).unwrap();
    dir
}

#[test]
fn tiny_study_runs_end_to_end_and_reruns_nothing() {
    let dir = unsharded("end-to-end");
    assert_each_test_once(&dir);
    for r in rows(&dir, table::TESTS_CSV) {
        assert_eq!(r.status, "ok", "{r:?}");
        assert!(r.sigma_t > 0.0 && r.sigma_t_over_sigma_th > 0.0);
        assert_eq!(r.sigma_t_over_sigma_th, r.sigma_t / r.sigma_th);
        assert!(r.fragment_count >= 1);
        assert!(dir.join(study::runner::damage_path(r.key())).is_file());
        // The comminution columns: energies that grow to the end, specific = per mass, a
        // t_n family that falls with n towards the fines, and a crack at least a diameter long.
        assert!(
            r.energy_to_peak > 0.0 && r.energy_total >= r.energy_to_peak,
            "{r:?}"
        );
        assert_eq!(r.specific_energy_to_peak, r.energy_to_peak / r.mass);
        assert_eq!(r.specific_energy_total, r.energy_total / r.mass);
        let t = [r.t2, r.t4, r.t10, r.t25, r.t50, r.t75];
        assert!(
            t.windows(2).all(|w| w[0] >= w[1]) && r.t75 >= r.fines_fraction,
            "{t:?}"
        );
        assert!(r.t2 <= 1.0 && r.fines_fraction > 0.0);
        assert!(r.crack_length_over_d > 0.5, "{}", r.crack_length_over_d);
    }
    let fits: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("fits.json")).unwrap()).unwrap();
    assert_eq!(fits["points"].as_array().unwrap().len(), 3);
    assert_eq!(fits["tests_done"], SAMPLES);
    assert!(
        fits["size_effect"][0]["exponent"]
            .as_f64()
            .unwrap()
            .is_finite()
    );
    assert!(fits["references"][0]["e_s0"].as_f64().unwrap() > 0.0);
    // The fragment count at the scene's T from the saved fields equals the runs' own count.
    let t = fits["thresholds"].as_array().unwrap();
    let at_03 = t
        .iter()
        .position(|v| (v.as_f64().unwrap() - 0.3).abs() < 1e-9)
        .unwrap();
    for (k, p) in fits["points"].as_array().unwrap().iter().enumerate() {
        let from_rows: f64 = rows(&dir, table::TESTS_CSV)
            .iter()
            .filter(|r| r.point == k)
            .map(|r| r.fragment_count as f64)
            .sum::<f64>()
            / 3.0;
        let from_fields = p["fragments_vs_threshold"][at_03].as_f64().unwrap();
        assert!((from_rows - from_fields).abs() < 1e-12, "point {k}");
    }
    for f in [
        "fragment_size",
        "fragments_vs_threshold",
        "strength_size_effect",
        "weibull",
        "fragment_size_distribution",
        "defects_cracked",
    ] {
        for ext in ["png", "svg"] {
            let path = dir.join("figures").join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&path).unwrap().len() > 1000,
                "{}",
                path.display()
            );
        }
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("figures/weibull.png") && md.contains("b = "));
    // The comminution analyses: a master curve from the tests' energies, a breakage matrix
    // whose columns each hold a whole particle, and their figures.
    let master = &fits["comminution"]["master_curve"];
    assert!(master["f_mat"].as_f64().unwrap() > 0.0, "{master}");
    let w_min = master["w_min"].as_f64().unwrap();
    let lowest = rows(&dir, table::TESTS_CSV)
        .iter()
        .map(|r| r.specific_energy_to_peak)
        .fold(f64::INFINITY, f64::min);
    assert!(
        w_min <= lowest,
        "W_min {w_min} above the lowest energy {lowest}"
    );
    let matrix = std::fs::read_to_string(dir.join("breakage_matrix.csv")).unwrap();
    let columns = matrix.lines().next().unwrap().split(',').count();
    assert_eq!(columns, 3 + 3, "class, lower, upper and the three points");
    for c in 3..columns {
        let total: f64 = matrix
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(c).unwrap().parse::<f64>().unwrap())
            .sum();
        assert!((total - 1.0).abs() < 1e-9, "column {c} sums to {total}");
    }
    for f in ["breakage_probability", "breakage_functions"] {
        assert!(md.contains(&format!("figures/{f}.png")), "{f}");
    }
    // The crack patterns: a row per broken test, each a crack from plate to plate that is
    // straight within a few percent (a Brazilian disk splits along its loaded diameter), per
    // point in fits.json and in the report.
    let cracks = std::fs::read_to_string(dir.join("crack_patterns.csv")).unwrap();
    let header: Vec<&str> = cracks.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let broken = rows(&dir, table::TESTS_CSV)
        .iter()
        .filter(|r| r.broken_bonds > 0)
        .count();
    assert_eq!(cracks.lines().count() - 1, broken);
    for line in cracks.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let tortuosity: f64 = f[col("tortuosity")].parse().unwrap();
        let deviation: f64 = f[col("deviation_over_r")].parse().unwrap();
        assert_eq!(f[col("joins_plates")], "true", "{line}");
        assert!((1.0..1.3).contains(&tortuosity), "{line}");
        assert!(deviation < 0.3, "{line}");
    }
    assert_eq!(fits["crack_patterns"].as_array().unwrap().len(), 3);
    assert!(md.contains("## Crack patterns") && md.contains("figures/crack_tortuosity.png"));
    // A rerun finds every test done.
    let plan = Study::load(Path::new(TINY)).unwrap().plan().unwrap();
    let again = study::run_study(&plan, &dir, &quiet()).unwrap();
    assert_eq!((again.ran, again.skipped), (0, SAMPLES + 1));
}

#[test]
fn merged_shards_equal_the_unsharded_study() {
    let whole = unsharded("whole");
    let plan = Study::load(Path::new(TINY)).unwrap().plan().unwrap();
    let shards: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let dir = tmp(&format!("shard-{k}"));
            let opts = RunOptions {
                shard: (k, 2),
                ..quiet()
            };
            study::run_study(&plan, &dir, &opts).unwrap();
            dir
        })
        .collect();
    let a = rows(&shards[0], table::TESTS_CSV).len();
    let b = rows(&shards[1], table::TESTS_CSV).len();
    assert_eq!((a, b), (5, 4), "disjoint slices of 9 tests");
    let merged = tmp("merged");
    study::make_report(&shards, &merged).unwrap();
    assert_each_test_once(&merged);
    assert_eq!(
        rows(&merged, table::TESTS_CSV),
        rows(&whole, table::TESTS_CSV)
    );
    assert_eq!(
        rows(&merged, table::REFERENCES_CSV),
        rows(&whole, table::REFERENCES_CSV)
    );
    assert_eq!(
        std::fs::read(merged.join("fits.json")).unwrap(),
        std::fs::read(whole.join("fits.json")).unwrap()
    );
    for r in rows(&whole, table::TESTS_CSV) {
        let p = study::runner::damage_path(r.key());
        assert_eq!(
            std::fs::read(merged.join(&p)).unwrap(),
            std::fs::read(whole.join(&p)).unwrap()
        );
    }
    // A merge into one of its own inputs is refused; so are folders of different studies.
    assert!(study::make_report(&shards, &shards[0]).is_err());
    let other = tmp("other");
    let mut s = Study::load(Path::new(TINY)).unwrap();
    s.seed += 1;
    study::run_study(
        &s.plan().unwrap(),
        &other,
        &RunOptions {
            shard: (2, 2),
            ..quiet()
        },
    )
    .unwrap();
    assert!(study::make_report(&[shards[0].clone(), other], &tmp("bad-merge")).is_err());
}

fn perigrain(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_perigrain"));
    c.args(args).stdin(Stdio::null());
    c
}

fn row_count(dir: &Path) -> usize {
    table::read_rows(&dir.join(table::TESTS_CSV)).map_or(0, |r| r.rows.len())
}

#[test]
fn killed_studies_resume_with_every_test_exactly_once() {
    let whole = unsharded("uninterrupted");
    let dir = tmp("killed");
    let d = dir.to_str().unwrap();
    let mut kills = 0;
    // One test at a time (about 0.1 s each), killed by SIGKILL once 2, then 5 rows are on disk.
    for after in [2, 5] {
        let mut child = perigrain(&["study", TINY, "--out", d, "--jobs", "1", "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while row_count(&dir) < after && start.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(2));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let n = row_count(&dir);
        assert!(n >= after && n < SAMPLES, "killed after {n} rows");
        kills += 1;
    }
    assert_eq!(kills, 2);
    // A power cut in the middle of a row: a torn last line.
    let csv = dir.join(table::TESTS_CSV);
    let mut text = std::fs::read(&csv).unwrap();
    text.extend_from_slice(b"sample,2,4,24,0.5,2,1234,3");
    std::fs::write(&csv, &text).unwrap();
    let out = perigrain(&["study", TINY, "--out", d, "--quiet"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_each_test_once(&dir);
    assert_eq!(rows(&dir, table::TESTS_CSV), rows(&whole, table::TESTS_CSV));
    assert_eq!(
        std::fs::read(dir.join("fits.json")).unwrap(),
        std::fs::read(whole.join("fits.json")).unwrap()
    );
}

#[test]
fn a_second_study_on_the_same_folder_is_refused() {
    let dir = tmp("locked");
    std::fs::create_dir_all(&dir).unwrap();
    let lock = StudyLock::acquire(&dir).unwrap();
    let out = perigrain(&["study", TINY, "--out", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("in use by another study"), "{err}");
    assert!(
        err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    assert!(!dir.join(table::TESTS_CSV).exists());
    drop(lock);
    // Once released (as the kernel does when a holder is killed), the folder is usable. Other
    // tests spawn processes meanwhile: a fork that happens while the lock is open holds a copy of
    // its descriptor until the child's exec closes it, so allow a moment for that.
    let start = std::time::Instant::now();
    while StudyLock::acquire(&dir).is_err() {
        assert!(
            start.elapsed().as_secs() < 5,
            "the folder stays locked after the holder released it"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn bad_studies_exit_with_status_2_and_name_the_place() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(TINY).unwrap();
    let cases = [
        ("typo", good.replace("samples: 3", "sampels: 3"), "sampels"),
        ("zero", good.replace("samples: 3", "samples: 0"), "samples"),
        (
            "axis",
            good.replace("DOverD0([0.2, 1.0, 4.0])", "DOverD0([])"),
            "sweep[0]",
        ),
        (
            "threshold",
            good.replace("start: 0.05", "start: 0.0"),
            "thresholds",
        ),
        (
            "scene",
            good.replace("nodes_per_diameter: 24", "nodes_per_diameter: 0"),
            "nodes_per_diameter",
        ),
    ];
    for (name, text, needle) in cases {
        let path = dir.join(format!("{name}.ron"));
        std::fs::write(&path, text).unwrap();
        let out = perigrain(&[
            "study",
            path.to_str().unwrap(),
            "--out",
            dir.join(name).to_str().unwrap(),
        ])
        .output()
        .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(needle) && err.contains(&*path.to_string_lossy()),
            "{name}: {err}"
        );
    }
    let out = perigrain(&["study", TINY, "--shard", "3/2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_summary_prints_what_the_study_asks_for() {
    // An impact study asks for fragments and the breakage threshold: no strengths or Weibull fits
    // (σ_t = 2F/(πD) is the Brazilian test's); the Brazilian study prints them.
    let dir = tmp("impact-summary");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("impact_tiny.ron");
    std::fs::write(
        &spec,
        "Study(version: 1, name: \"impact_tiny\",
            base: Inline(Scene(version: 1, name: \"impact_tiny\", seed: 3,
                body: Disk(diameter: 0.01, nodes_per_diameter: 24),
                material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)),
                defects: Random(d_over_d0: 1.0, count_at_d0: 100.0,
                    length_over_d0: (mean: 0.035, std: 0.005), modulus_ratio: (mean: 0.2, std: 0.005)),
                loading: Impact(speed: 2.0), damping: (ratio: 0.0), stop: (max_steps: 20000))),
            seed: 5, samples: 2, sweep: [ImpactSpeed([2.0, 20.0])],
            analyses: [FragmentCount, BreakageThreshold], bootstrap: 50)",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let o = perigrain(&[
        "study",
        spec.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ])
    .output()
    .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("breakage          impact speed"), "{text}");
    assert!(text.contains("fragments"), "{text}");
    assert!(
        !text.contains("sigma_t") && !text.contains("sigma_th"),
        "{text}"
    );
    let brazilian = tmp("brazilian-summary");
    let o = perigrain(&[
        "study",
        TINY,
        "--out",
        brazilian.to_str().unwrap(),
        "--quiet",
    ])
    .output()
    .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("sigma_th ") && text.contains("sigma_t/sigma_th"),
        "{text}"
    );
    assert!(!text.contains("breakage"), "{text}");
}

/// `fits.json`'s `E·s0` is the study's resolution's: with `Fracture::Energy(G)` fixed,
/// `s0 = sqrt(4πG/(9Eh))` falls as the horizon grows with fewer nodes per diameter, so a study at
/// 48 nodes per diameter of a base scene at 256 has `E·s0` sqrt(48/256) = 0.43 times the base's.
#[test]
fn fits_report_e_s0_at_the_studys_resolution() {
    let study = |sweep: &str| {
        let text = std::fs::read_to_string(TINY)
            .unwrap()
            .replace("nodes_per_diameter: 24", "nodes_per_diameter: 256")
            .replace("sweep: [DOverD0([0.2, 1.0, 4.0])]", sweep);
        Study::from_str(&text, |_| unreachable!("inline base"))
            .unwrap()
            .plan()
            .unwrap()
    };
    let e_s0 = |n: f64| {
        // E = 70 GPa, G = 5.9 J/m², h = 3.015·D/n with D = 10 mm.
        let h = 3.015 * 0.01 / n;
        70e9 * (4.0 * std::f64::consts::PI * 5.9 / (9.0 * 70e9 * h)).sqrt()
    };
    let merged = |plan: study::Plan| study::report::Merged {
        plan,
        references: Vec::new(),
        rows: Vec::new(),
        damage: Default::default(),
        torn: 0,
    };
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;

    let (fits, _) = study::report::fits(&merged(study(
        "sweep: [DOverD0([1.0, 4.0]), NodesPerDiameter([48])]",
    )));
    let e = fits.e_s0.expect("one resolution");
    assert!(close(e, e_s0(48.0)), "{e} against {}", e_s0(48.0));
    assert!(close(e / e_s0(256.0), (48.0f64 / 256.0).sqrt()));
    assert!(fits.points.iter().all(|p| close(p.e_s0, e_s0(48.0))));

    // Two resolutions: no single value, each point its own.
    let (fits, _) = study::report::fits(&merged(study("sweep: [NodesPerDiameter([48, 96])]")));
    assert_eq!(fits.e_s0, None);
    assert!(close(fits.points[0].e_s0, e_s0(48.0)));
    assert!(close(fits.points[1].e_s0, e_s0(96.0)));
}

/// The tiny study with `sweep` and `extra` fields, parsed (its base inline, version 1: square).
fn tiny_with(sweep: &str, extra: &str) -> Study {
    let text = std::fs::read_to_string(TINY).unwrap().replace(
        "sweep: [DOverD0([0.2, 1.0, 4.0])],",
        &format!("sweep: [{sweep}],{extra}"),
    );
    Study::from_str(&text, |_| unreachable!("inline base")).unwrap()
}

#[test]
fn random_orientation_turns_each_sample_by_its_own_seeded_angle() {
    use perigrain::scene::Body;
    let plan = tiny_with("DOverD0([1.0])", " orientation: Random,")
        .plan()
        .unwrap();
    let angle = |k: TestKey| match plan.scene(k).body {
        Body::Disk { grid_rotation, .. } => grid_rotation,
        _ => unreachable!(),
    };
    let angles: Vec<f64> = (0..3)
        .map(|sample| angle(TestKey::Sample { point: 0, sample }))
        .collect();
    assert!(
        angles.iter().all(|a| (0.0..360.0).contains(a)),
        "{angles:?}"
    );
    assert!(
        angles[0] != angles[1] && angles[1] != angles[2],
        "{angles:?}"
    );
    // The same study gives the same angles; the reference keeps the point's orientation.
    let again = tiny_with("DOverD0([1.0])", " orientation: Random,")
        .plan()
        .unwrap();
    assert_eq!(
        angle(TestKey::Sample {
            point: 0,
            sample: 1
        }),
        match again
            .scene(TestKey::Sample {
                point: 0,
                sample: 1
            })
            .body
        {
            Body::Disk { grid_rotation, .. } => grid_rotation,
            _ => unreachable!(),
        }
    );
    assert_eq!(angle(TestKey::Reference(0)), 0.0);
    // Uniform on [0, 360): the mean of many draws is near 180 (sd of the mean 104/√2000 = 2.3).
    let mean = (0..2000u64).map(study::spec::sample_rotation).sum::<f64>() / 2000.0;
    assert!((mean - 180.0).abs() < 10.0, "{mean}");
}

#[test]
fn fidelity_axes_set_what_they_name() {
    use perigrain::scene::{Body, Defects, LatticeKind};
    let plan = tiny_with(
        "Lattice([Square, Triangular]), GridRotation([0.0, 30.0]), Horizon([0.0015])",
        "",
    )
    .plan()
    .unwrap();
    assert_eq!(plan.points.len(), 4);
    let p = &plan.points[3].scene;
    assert_eq!(p.body.lattice(), LatticeKind::Triangular);
    assert!((p.body.horizon_factor() * p.body.spacing() - 0.0015).abs() < 1e-15);
    assert!(matches!(p.body, Body::Disk { grid_rotation, .. } if grid_rotation == 30.0));
    assert_eq!(plan.points[0].scene.body.lattice(), LatticeKind::Square);
    // A true size change: twice the diameter at the same spacing and horizon in metres, with the
    // same defects in metres (D/D0 doubles).
    let plan = tiny_with("Diameter([0.01, 0.02])", "").plan().unwrap();
    let (a, b) = (&plan.points[0].scene, &plan.points[1].scene);
    assert!((a.body.spacing() - b.body.spacing()).abs() < 1e-15);
    let h = |s: &perigrain::scene::Scene| s.body.horizon_factor() * s.body.spacing();
    assert!((h(a) - h(b)).abs() < 1e-15);
    let d = |s: &perigrain::scene::Scene| match s.defects {
        Defects::Random { d_over_d0, .. } => d_over_d0,
        _ => unreachable!(),
    };
    assert_eq!((d(a), d(b)), (1.0, 2.0));
    assert!(matches!(
        b.body,
        Body::Disk {
            nodes_per_diameter: 48,
            ..
        }
    ));
}

#[test]
fn check_on_a_study_prints_what_it_will_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["check", TINY])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    // 3 sizes × 3 samples and the one defect-free reference of the pure D/D0 sweep.
    assert!(
        text.contains("tests            10 (3 points × 3 samples, 1 defect-free references)"),
        "{text}"
    );
    assert_eq!(text.matches("steps per test").count(), 3, "{text}");
    for line in ["bond updates", "h on one core", "MB of damage fields"] {
        assert!(text.contains(line), "{line}: {text}");
    }
}

#[test]
fn an_extracted_test_reruns_to_the_row_it_gave() {
    // Random orientation too, so the extracted scene must carry the sample's own grid angle.
    let dir = tmp("extract");
    let mut s = Study::load(Path::new(TINY)).unwrap();
    s.orientation = perigrain::study::spec::Orientation::Random;
    let plan = s.plan().unwrap();
    study::run_study(&plan, &dir, &quiet()).unwrap();
    let row = rows(&dir, table::TESTS_CSV)
        .into_iter()
        .find(|r| r.point == 2 && r.sample == 1)
        .unwrap();
    let out = dir.join("one.ron");
    let st = perigrain(&[
        "extract",
        dir.to_str().unwrap(),
        "--point",
        "2",
        "--sample",
        "1",
        "--out",
        out.to_str().unwrap(),
    ])
    .status()
    .unwrap();
    assert!(st.success());
    let scene = perigrain::scene::load(&out).unwrap();
    let mut sim = perigrain::prelude::Sim::from_scene(&scene).unwrap();
    sim.run();
    let peak = sim
        .world
        .resource::<perigrain::resources::Recorder>()
        .peak_force;
    assert_eq!(
        peak, row.peak_force,
        "rerun {peak} vs row {}",
        row.peak_force
    );
    // A point or sample the study does not have is bad input, named.
    let bad = perigrain(&[
        "extract",
        dir.to_str().unwrap(),
        "--point",
        "7",
        "--sample",
        "0",
    ])
    .output()
    .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("points 0 to 2"));
}

#[test]
fn a_changed_study_is_refused_naming_what_changed() {
    let dir = unsharded("changed");
    let mut study = Study::load(Path::new(TINY)).unwrap();
    study.bootstrap += 1;
    let err = study::run_study(&study.plan().unwrap(), &dir, &quiet()).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("bootstrap") && message.contains("line"),
        "{message}"
    );
    // A change inside the base scene names the struct it is in.
    let mut study = Study::load(Path::new(TINY)).unwrap();
    let mut base = study.base_scene().clone();
    base.damping.ratio *= 2.0;
    study.base = perigrain::study::Base::Inline(Box::new(base));
    let err = study::run_study(&study.plan().unwrap(), &dir, &quiet()).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("ratio") && message.contains("in `damping`"),
        "{message}"
    );
}

#[test]
fn the_stop_axis_ends_the_same_run_sooner_with_the_same_peak() {
    use perigrain::prelude::{Recorder, Sim};
    let plan = tiny_with("DOverD0([1.0]), StopFraction([0.3, 0.8])", "")
        .plan()
        .unwrap();
    assert_eq!(plan.points.len(), 2);
    assert_eq!(plan.points[1].values[1].label(), "stop=0.8");
    let key = |point| TestKey::Sample { point, sample: 0 };
    let (early, late) = (plan.scene(key(1)), plan.scene(key(0)));
    assert_eq!(early.stop.force_below_peak_fraction, Some(0.8));
    // The same particle at both points (the seed does not depend on the stop).
    assert_eq!(early.seed, late.seed);
    let run = |scene| {
        let mut sim = Sim::from_scene(scene).unwrap();
        sim.run();
        let r = sim.world.resource::<Recorder>();
        (r.peak_force, sim.clock().step)
    };
    let ((peak_early, steps_early), (peak_late, steps_late)) = (run(&early), run(&late));
    assert_eq!(peak_early.to_bits(), peak_late.to_bits());
    assert!(steps_early < steps_late, "{steps_early} vs {steps_late}");
    // A fraction outside (0, 1) is refused when the study is read, naming the field.
    let text = std::fs::read_to_string(TINY).unwrap().replace(
        "sweep: [DOverD0([0.2, 1.0, 4.0])],",
        "sweep: [StopFraction([1.5])],",
    );
    let bad = Study::from_str(&text, |_| unreachable!("inline base"))
        .unwrap_err()
        .to_string();
    assert!(bad.contains("force_below_peak_fraction"), "{bad}");
}
