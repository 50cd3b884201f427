//! Checkpoint and resume of a single run: a run stopped (or killed) after a checkpoint and
//! resumed gives the bits of an uninterrupted run, through the library and through
//! `perigrain run --checkpoint-every N` / `--resume DIR`; a damaged or foreign checkpoint is
//! refused with exit status 2.

mod common;

use perigrain::scene::{BrazilianSpec, ImpactSpec};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use perigrain::checkpoint::{self, CheckpointError};
use perigrain::prelude::*;
use perigrain::resources::FailureStats;

/// 48 nodes per diameter, about 1 900 steps to the force drop; first bonds break at step 636,
/// the peak is at step 1 455.
const SCENE: &str = "small_defective.ron";

fn fingerprint(sim: &Sim) -> (u64, Vec<ForceSampleBits>, String, Option<EndReason>) {
    let rec = sim.world.resource::<Recorder>();
    let samples = rec
        .samples
        .iter()
        .map(|s| {
            [s.time, s.displacement, s.force, s.reaction]
                .map(f64::to_bits)
                .into_iter()
                .chain([s.step])
                .collect()
        })
        .collect();
    let stats = sim.world.resource::<FailureStats>();
    // The loading's own figures (the impact's energy budget, the shear forces) and history rows.
    let loading: Vec<(&str, u64)> = sim
        .loading_results()
        .into_iter()
        .map(|(k, v)| (k, v.to_bits()))
        .collect();
    let history = sim
        .world
        .get_resource::<perigrain::loading::history::LoadingHistory>()
        .map(|h| {
            h.rows
                .iter()
                .flatten()
                .fold(0u64, |a, v| a.rotate_left(7) ^ v.to_bits())
        });
    let other = format!(
        "peak {:x} at {} ({:x}), stats {stats:?}, clock {:?}, loading {loading:?}, history {history:?}",
        rec.peak_force.to_bits(),
        rec.peak_step,
        rec.peak_displacement.to_bits(),
        sim.clock()
    );
    (sim.state_hash(), samples, other, sim.ended())
}

type ForceSampleBits = Vec<u64>;

#[test]
fn a_run_resumed_from_a_checkpoint_has_the_bits_of_a_straight_run() {
    resumed_runs_match_the_straight_run(&common::ok_scene(SCENE), [400, 1_000]);
}

#[test]
fn a_fast_approach_resumes_in_the_middle_of_its_slow_down() {
    let mut scene = common::ok_scene(SCENE);
    scene.loading = perigrain::scene::Loading::Brazilian(BrazilianSpec {
        plate_speed: 1.0,
        approach: perigrain::scene::Approach::fast(4.0, 5.0),
    });
    // Measured: the first bond breaks near step 310 (the slow-down starts there and lasts about
    // 170 steps), the peak is near 790: a stop during the ramp-up, one during the slow-down, one
    // after.
    resumed_runs_match_the_straight_run(&scene, [200, 400, 650]);
}

#[test]
fn a_three_speed_approach_resumes_with_its_window_of_recent_breaks() {
    let mut scene = common::ok_scene(SCENE);
    scene.loading = perigrain::scene::Loading::Brazilian(BrazilianSpec {
        plate_speed: 1.0,
        approach: perigrain::scene::Approach::Fast {
            speed: 4.0,
            ramp: 2.0,
            slow_at_load: 0.5,
            on_first_break: true,
            between: Some(2.0),
            intense: 0.04,
            final_at_load: 0.75,
        },
    });
    // Measured: the first bonds break near step 265, the between speed holds from about 325, the
    // final slow-down runs from about 495 to 570, the peak is near 670: a stop at the between
    // speed, one in the final slow-down, one after.
    resumed_runs_match_the_straight_run(&scene, [400, 530, 620]);
}

fn resumed_runs_match_the_straight_run<const N: usize>(scene: &Scene, stops: [u64; N]) {
    let scene = scene.clone();
    let straight = common::with_threads(1, || {
        let mut sim = Sim::from_scene(&scene).unwrap();
        sim.run();
        fingerprint(&sim)
    });
    assert!(
        straight.1.len() > 20
            && matches!(
                straight.3,
                Some(EndReason::ForceDrop | EndReason::Separated | EndReason::PlateTravel)
            ),
        "{:?} after {} samples",
        straight.3,
        straight.1.len()
    );
    // Before any bond broke, and in the middle of the fracture (bonds broken, before the peak).
    for stop_at in stops {
        let (bytes, hash_at_stop) = common::with_threads(1, || {
            let mut sim = Sim::from_scene(&scene).unwrap();
            sim.run_steps(stop_at);
            assert!(
                sim.ended().is_none(),
                "ended by {:?} at step {} (stop {stop_at})",
                sim.ended(),
                sim.clock().step
            );
            (checkpoint::encode(&mut sim, 500, 1.0), sim.state_hash())
        });
        // Resumed on another thread count: the bits must not depend on it either.
        let resumed = common::with_threads(2, || {
            let mut sim = Sim::from_scene(&scene).unwrap();
            let fresh_hash = sim.state_hash();
            let meta = checkpoint::decode(&bytes, &mut sim, Path::new("mem")).unwrap();
            assert_eq!((meta.step, meta.checkpoint_every), (stop_at, 500));
            assert_eq!(sim.clock().step, stop_at);
            assert_ne!(sim.state_hash(), fresh_hash, "the restore changed nothing");
            assert_eq!(sim.state_hash(), hash_at_stop);
            sim.run();
            fingerprint(&sim)
        });
        assert_eq!(
            resumed.0, straight.0,
            "state hash after a stop at {stop_at}"
        );
        assert!(
            resumed.1 == straight.1,
            "force history after a stop at {stop_at}"
        );
        assert_eq!(resumed.2, straight.2, "after a stop at {stop_at}");
        assert_eq!(resumed.3, straight.3);
    }
}

/// 64-bit FNV-1a, the checksum of the file format (to forge a checkpoint whose checksum holds).
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn foreign_and_damaged_checkpoints_are_refused_and_leave_the_world_alone() {
    let scene = common::ok_scene(SCENE);
    let mut sim = Sim::from_scene(&scene).unwrap();
    sim.run_steps(300);
    let good = checkpoint::encode(&mut sim, 100, 0.0);
    let refuse = |bytes: &[u8], scene: &Scene, needle: &str| {
        let mut target = Sim::from_scene(scene).unwrap();
        let before = target.state_hash();
        match checkpoint::decode(bytes, &mut target, Path::new("ck.bin")) {
            Err(e @ CheckpointError::Invalid { .. }) => {
                assert!(e.is_bad_input());
                let msg = e.to_string();
                assert!(msg.contains(needle) && msg.contains("ck.bin"), "{msg}");
            }
            other => panic!("expected a refusal containing {needle:?}, got {other:?}"),
        }
        assert_eq!(
            target.state_hash(),
            before,
            "a refused checkpoint changed the world"
        );
        assert_eq!(target.clock().step, 0);
    };
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x10;
    refuse(&flipped, &scene, "checksum");
    refuse(&good[..good.len() - 7], &scene, "truncated");
    refuse(&good[..10], &scene, "truncated");
    refuse(b"Scene(version: 1)", &scene, "not a perigrain checkpoint");
    refuse(b"", &scene, "not a perigrain checkpoint");
    let mut newer = good.clone();
    let next = checkpoint::FORMAT_VERSION + 1;
    newer[8..12].copy_from_slice(&next.to_le_bytes());
    refuse(&newer, &scene, &format!("format {next}"));
    // The format before (6: the first central break in the engine's failure counters).
    let mut older = good.clone();
    let previous = checkpoint::FORMAT_VERSION - 1;
    older[8..12].copy_from_slice(&previous.to_le_bytes());
    refuse(&older, &scene, &format!("format {previous}"));
    let mut other = scene.clone();
    other.seed += 1;
    refuse(&good, &other, "another scene");
    // Another engine version, with a checksum that holds: postcard writes the version string as
    // its length, then its bytes, first in the payload.
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let at = 28 + 1;
    assert_eq!(&good[at..at + version.len()], version);
    let mut forged = good.clone();
    forged[at] = b'9';
    let sum = fnv(&forged[28..]);
    forged[20..28].copy_from_slice(&sum.to_le_bytes());
    refuse(&forged, &scene, "only the same version");
    // The untouched checkpoint is accepted.
    let mut target = Sim::from_scene(&scene).unwrap();
    checkpoint::decode(&good, &mut target, Path::new("ck.bin")).unwrap();
    assert_eq!(target.state_hash(), sim.state_hash());
}

fn perigrain(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_perigrain"));
    c.args(args)
        .arg("--quiet")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null());
    c
}

fn scene_path() -> String {
    format!("{}/tests/scenes/ok/{SCENE}", env!("CARGO_MANIFEST_DIR"))
}

/// `summary.json` without what depends on the machine and the run (wall time, threads).
fn summary(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in ["wall_seconds", "bond_updates_per_second", "threads"] {
        v.as_object_mut().unwrap().remove(k).expect(k);
    }
    v
}

fn straight_run(dir: &Path) {
    let s = dir.to_str().unwrap();
    let out = perigrain(&["run", &scene_path(), "--out", s, "--threads", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_cli_resumes_a_killed_run_to_the_outputs_of_a_straight_run() {
    let root = common::temp_dir("checkpoint-cli");
    let (straight, killed) = (root.join("straight"), root.join("killed"));
    straight_run(&straight);
    let k = killed.to_str().unwrap();
    let mut child = perigrain(&[
        "run",
        &scene_path(),
        "--out",
        k,
        "--threads",
        "1",
        "--checkpoint-every",
        "400",
    ])
    .stdout(Stdio::null())
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    let ck = killed.join(checkpoint::CHECKPOINT_FILE);
    let start = Instant::now();
    while !ck.exists() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(1));
    }
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(running, "the run ended before it could be killed");
    assert!(!killed.join("summary.json").exists());
    let out = perigrain(&["run", "--resume", k, "--threads", "2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let step: u64 = err
        .split("at step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no `resuming ... at step N` line: {err}"));
    let done = summary(&straight)["steps"].as_u64().unwrap();
    assert!(
        step > 0 && step.is_multiple_of(400) && step < done,
        "resumed at step {step} of {done}"
    );
    assert_eq!(summary(&killed), summary(&straight));
    assert!(summary(&straight)["state_hash"].as_str().unwrap().len() == 16);
    for f in ["force.csv", "nodes.csv", "final.vtu"] {
        assert!(
            std::fs::read(killed.join(f)).unwrap() == std::fs::read(straight.join(f)).unwrap(),
            "{f} differs from the straight run's"
        );
    }
}

fn refused(dir: &Path) -> (Output, String) {
    let out = perigrain(&["run", "--resume", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, err)
}

#[test]
fn the_cli_refuses_bad_checkpoints_with_exit_status_2() {
    let root = common::temp_dir("checkpoint-bad");
    let good = root.join("good");
    let g = good.to_str().unwrap();
    let out = perigrain(&[
        "run",
        &scene_path(),
        "--out",
        g,
        "--threads",
        "1",
        "--checkpoint-every",
        "1000",
    ])
    .output()
    .unwrap();
    assert!(out.status.success());
    let bytes = std::fs::read(good.join(checkpoint::CHECKPOINT_FILE)).unwrap();
    let scene_text = std::fs::read_to_string(good.join(checkpoint::SCENE_FILE)).unwrap();
    let mut flipped = bytes.clone();
    let n = flipped.len();
    flipped[n - 100] ^= 1;
    let cases: Vec<(&str, Option<Vec<u8>>, String, &str)> = vec![
        ("flipped", Some(flipped), scene_text.clone(), "checksum"),
        (
            "truncated",
            Some(bytes[..n / 2].to_vec()),
            scene_text.clone(),
            "truncated",
        ),
        (
            "text",
            Some(b"not a checkpoint".to_vec()),
            scene_text.clone(),
            "not a perigrain checkpoint",
        ),
        (
            "other-scene",
            Some(bytes.clone()),
            scene_text.replace("seed: 7", "seed: 8"),
            "another scene",
        ),
        (
            "missing",
            None,
            scene_text.clone(),
            "cannot read checkpoint",
        ),
    ];
    for (name, ck, scene, needle) in cases {
        let dir: PathBuf = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(checkpoint::SCENE_FILE), scene).unwrap();
        if let Some(ck) = ck {
            std::fs::write(dir.join(checkpoint::CHECKPOINT_FILE), ck).unwrap();
        }
        let (out, err) = refused(&dir);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{name}: {err}"
        );
        assert!(!dir.join("summary.json").exists(), "{name}: wrote outputs");
    }
    // A folder without a scene: nothing to resume.
    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (out, err) = refused(&empty);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("scene.ron"), "{err}");
}

#[test]
fn impact_and_shear_runs_resume_with_the_bits_of_a_straight_run() {
    // The impact's energy ledger, end-of-test window and history and the shear servo's phase are
    // loader state that lives from step to step: the impact at 20 m/s breaks its first bonds near
    // step 12, peaks near step 125 and ends at 1 044 (stops during the contact, while the debris
    // flies, and late), the shear test confines, then shears (a stop in each phase).
    let mut impact = common::ok_scene("impact_small.ron");
    if let perigrain::scene::Loading::Impact(ImpactSpec { speed, .. }) = &mut impact.loading {
        *speed = 20.0;
    }
    resumed_runs_match_the_straight_run(&impact, [70, 270, 820]);
    resumed_runs_match_the_straight_run(&common::ok_scene("shear_small.ron"), [140, 1_030]);
}
