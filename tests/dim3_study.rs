//! The study runner on a 3D base scene (`tests/scenes/ok/study3d_tiny.ron`: 2 sizes × 2 spheres
//! at 12 nodes per diameter): rows, damage fields, resume, thread-count independence, shards,
//! the report, and a 2D-only axis refused by name.

use std::path::{Path, PathBuf};
use std::process::Command;

use perigrain::dim3::Sim3;
use perigrain::study::dim3::{Damage3, damage3_path};
use perigrain::study::report3d::make_report3;
use perigrain::study::table::{self, TestRow};
use perigrain::study::{self, RunOptions, Study, TestKey};

const TINY: &str = "tests/scenes/ok/study3d_tiny.ron";
/// Sample tests of the tiny study: 2 sizes × 2 samples.
const SAMPLES: usize = 4;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("study3d-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn rows(dir: &Path, file: &str) -> Vec<TestRow> {
    let read = table::read_rows(&dir.join(file)).unwrap();
    assert_eq!(read.torn_bytes, 0);
    let mut rows: Vec<TestRow> = read.rows.iter().map(TestRow::without_timing).collect();
    rows.sort_by_key(TestRow::key);
    rows
}

fn run(dir: &Path, threads: usize, jobs: usize) -> study::RunReport {
    let s = Study::load(Path::new(TINY)).unwrap();
    assert!(s.is_3d());
    let plan = s.plan3().unwrap();
    let opts = RunOptions {
        threads,
        jobs,
        quiet: true,
        ..RunOptions::default()
    };
    study::run_study(&plan, dir, &opts).unwrap()
}

#[test]
fn a_3d_study_runs_resumes_and_reports() {
    let dir = tmp("run");
    let r = run(&dir, 1, 1);
    assert_eq!(
        (r.total, r.ran, r.skipped, r.failed),
        (SAMPLES + 1, SAMPLES + 1, 0, 0)
    );
    let refs = rows(&dir, table::REFERENCES_CSV);
    assert_eq!(refs.len(), 1);
    let sigma_th = refs[0].sigma_t;
    assert!(sigma_th > 0.0 && refs[0].defects_total == 0);
    // Hiramatsu–Oka's measure of the peak force, on the sphere of the scene (D = 10 mm).
    let d = 0.01_f64;
    let hiramatsu = 2.8 * refs[0].peak_force / (std::f64::consts::PI * d * d);
    assert!(
        (sigma_th / hiramatsu - 1.0).abs() < 1e-12,
        "{sigma_th} vs {hiramatsu}"
    );

    let plan = Study::load(Path::new(TINY)).unwrap().plan3().unwrap();
    let samples = rows(&dir, table::TESTS_CSV);
    assert_eq!(samples.len(), SAMPLES);
    for row in &samples {
        assert!(row.ok(), "{row:?}");
        assert_eq!(row.sigma_th, sigma_th);
        assert!(row.sigma_t > 0.0 && row.sigma_t_over_sigma_th.is_finite());
        assert!(row.defects_in_disk <= row.defects_total);
        assert!(row.defects_cracked <= row.defects_in_disk);
        assert!(row.fragment_count >= 1);
        // Every sample's lattice is turned by its own rotation.
        assert!(row.grid_rotation > 0.0);
        // The damage field holds one byte per node of the sphere its scene builds.
        let field = Damage3::read(&dir.join(damage3_path(row.key()))).unwrap();
        let nodes = Sim3::new(&plan.scene(row.key())).body().nodes.len();
        assert_eq!(field.bytes.len(), nodes);
        assert!(
            field.bytes.iter().any(|&b| b > 0),
            "a broken sphere is damaged"
        );
    }
    // Twice the pennies' count at D/D0 = 2 (8× per volume): more pennies in the sphere.
    let mean_in = |point: usize| {
        let r: Vec<&TestRow> = samples.iter().filter(|r| r.point == point).collect();
        r.iter().map(|r| r.defects_in_disk as f64).sum::<f64>() / r.len() as f64
    };
    assert!(
        mean_in(1) > 3.0 * mean_in(0),
        "{} {}",
        mean_in(0),
        mean_in(1)
    );

    // A second run finds everything done.
    let again = run(&dir, 1, 1);
    assert_eq!((again.ran, again.skipped), (0, SAMPLES + 1));
    assert_eq!(rows(&dir, table::TESTS_CSV), samples);

    let fits = make_report3(std::slice::from_ref(&dir), &dir).unwrap();
    assert_eq!((fits.dimension, fits.tests_done), (3, SAMPLES));
    assert_eq!(fits.points.len(), 2);
    for (p, point) in fits.points.iter().zip(0..) {
        assert_eq!((p.tests_ok, p.damage_fields), (2, 2));
        let mean = samples
            .iter()
            .filter(|r| r.point == point)
            .map(|r| r.sigma_t / sigma_th)
            .sum::<f64>()
            / 2.0;
        assert!((p.mean_sigma_ratio - mean).abs() < 1e-12);
    }
    assert_eq!(fits.size_effect.len(), 1);
    for f in [
        "fits.json",
        "report.md",
        "figures/size_effect.png",
        "figures/weibull.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fits.json")).unwrap()).unwrap();
    assert_eq!(json["dimension"], 3);

    // The CLI's report reads the folder as a 3D study too, and merging it elsewhere copies the
    // damage fields.
    let merged = tmp("merged");
    let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["report"])
        .arg(&dir)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("3D"));
    assert_eq!(rows(&merged, table::TESTS_CSV), samples);
    let key = TestKey::Sample {
        point: 1,
        sample: 1,
    };
    assert_eq!(
        std::fs::read(merged.join(damage3_path(key))).unwrap(),
        std::fs::read(dir.join(damage3_path(key))).unwrap()
    );
}

#[test]
fn a_3d_study_gives_the_same_rows_on_one_and_two_threads() {
    let (one, two) = (tmp("one-thread"), tmp("two-threads"));
    run(&one, 1, 1);
    // Two threads on one test at a time: the bond loop split across threads.
    run(&two, 2, 1);
    assert_eq!(rows(&one, table::TESTS_CSV), rows(&two, table::TESTS_CSV));
    assert_eq!(
        rows(&one, table::REFERENCES_CSV),
        rows(&two, table::REFERENCES_CSV)
    );
}

#[test]
fn damage3_files_round_trip_and_refuse_another_length() {
    let dir = tmp("damage3");
    std::fs::create_dir_all(&dir).unwrap();
    let damage = [0.0, 0.25, 0.5, 1.0, 1.5, -0.1];
    let field = Damage3::of(&damage);
    assert_eq!(field.bytes, [0, 64, 128, 255, 255, 0]);
    let path = dir.join("a.damage3");
    field.write(&path).unwrap();
    assert_eq!(Damage3::read(&path).unwrap(), field);
    for (d, back) in damage.iter().zip(field.damage()) {
        assert!((d.clamp(0.0, 1.0) - back).abs() <= 0.5 / 255.0);
    }
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.pop();
    std::fs::write(&path, &bytes).unwrap();
    let err = Damage3::read(&path).unwrap_err().to_string();
    assert!(err.contains("5 bytes") && err.contains("6"), "{err}");
    std::fs::write(&path, b"a PNG, perhaps\n\x01").unwrap();
    assert!(Damage3::read(&path).is_err());
}

#[test]
fn a_2d_only_axis_on_a_3d_study_is_refused_by_name() {
    let dir = tmp("refused");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(TINY).unwrap().replace(
        "sweep: [DOverD0([1.0, 2.0])]",
        "sweep: [GridRotation([0.0, 15.0])]",
    );
    let path = dir.join("study.ron");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .arg("study")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("GridRotation") && err.contains("2D"), "{err}");
    assert!(!dir.join("out").join(table::TESTS_CSV).exists());
}

#[test]
fn check_describes_a_3d_study_without_running_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["check", TINY])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("3D"), "{text}");
    assert!(
        text.contains("5 (2 points × 2 samples, 1 defect-free references)"),
        "{text}"
    );
    // 20·(D/D0)³ pennies in the cube: 20 and 160.
    assert!(
        text.contains("20.0 pennies") && text.contains("160.0 pennies"),
        "{text}"
    );
}

#[test]
fn a_3d_study_in_two_shards_merges_to_the_unsharded_rows() {
    let s = Study::load(Path::new(TINY)).unwrap();
    let plan = s.plan3().unwrap();
    let whole = tmp("whole");
    run(&whole, 1, 1);
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let dir = tmp(&format!("shard{k}"));
        let opts = RunOptions {
            threads: 1,
            jobs: 1,
            shard: (k, 2),
            quiet: true,
        };
        let r = study::run_study(&plan, &dir, &opts).unwrap();
        assert!(r.ran > 0 && r.ran < SAMPLES + 1, "shard {k} ran {}", r.ran);
        dirs.push(dir);
    }
    let merged = tmp("shards-merged");
    let fits = make_report3(&dirs, &merged).unwrap();
    assert_eq!(fits.tests_done, SAMPLES);
    assert_eq!(
        rows(&merged, table::TESTS_CSV),
        rows(&whole, table::TESTS_CSV)
    );
    // The fits are a function of the rows alone: the merged shards give the unsharded file.
    make_report3(std::slice::from_ref(&whole), &whole).unwrap();
    assert_eq!(
        std::fs::read(merged.join("fits.json")).unwrap(),
        std::fs::read(whole.join("fits.json")).unwrap()
    );
}

#[test]
fn an_extracted_3d_test_reruns_to_the_row_it_gave() {
    let dir = tmp("extract");
    run(&dir, 1, 1);
    let row = rows(&dir, table::TESTS_CSV)
        .into_iter()
        .find(|r| r.point == 1 && r.sample == 1)
        .unwrap();
    let scene = dir.join("one.ron");
    let perigrain = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_perigrain"))
            .args(args)
            .output()
            .unwrap()
    };
    let args = ["--point", "1", "--sample", "1", "--out"];
    let d = dir.to_str().unwrap();
    let out = perigrain(&[&["extract", d][..], &args, &[scene.to_str().unwrap()]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("Scene3D("), "{text}");
    // The sample's own seed, hence its own rotation and pennies.
    assert!(text.contains(&format!("seed: {}", row.seed)), "{text}");
    let run_dir = dir.join("one");
    let out = perigrain(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["peak_force"].as_f64(), Some(row.peak_force));
    assert_eq!(summary["steps"].as_u64(), Some(row.steps));
}
