//! `output.movie: Some(N)`: `perigrain run` writes `movie.gif`, a frame on each multiple of `N`
//! and one at the last state (decoded here with the `image` crate; each frame's step read from
//! the comment before it), without changing the run; a run killed and resumed writes the
//! straight run's movie byte for byte, and one whose frames are gone starts its movie after the
//! checkpoint and says so.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use image::AnimationDecoder;

fn perigrain(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_perigrain"));
    c.args(args)
        .arg("--quiet")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null());
    c
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A scene of `tests/scenes/ok/` with each `(from, to)` replaced once, written into `dir`.
fn scene(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/scenes/ok")
            .join(name),
    )
    .unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} lacks {from}");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(format!("in_{name}"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    args.extend(extra);
    let o = perigrain(&args).output().unwrap();
    ok(&o);
    o
}

/// The steps the comments of a GIF name (`perigrain step N`, one before each frame).
fn comment_steps(gif: &[u8]) -> Vec<u64> {
    const PREFIX: &[u8] = b"perigrain step ";
    let mut steps = Vec::new();
    for k in 0..gif.len().saturating_sub(3) {
        if gif[k] == 0x21 && gif[k + 1] == 0xFE {
            let len = gif[k + 2] as usize;
            let text = &gif[k + 3..(k + 3 + len).min(gif.len())];
            if let Some(n) = text.strip_prefix(PREFIX) {
                steps.push(std::str::from_utf8(n).unwrap().parse().unwrap());
            }
        }
    }
    steps
}

/// The frames of a GIF, composited, by the `image` crate.
fn frames(path: &Path) -> Vec<image::Frame> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    image::codecs::gif::GifDecoder::new(f)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn frames_land_on_the_multiples_of_the_interval_and_the_last_state() {
    let dir = common::temp_dir("movie-steps");
    for (every, want) in [
        (7u64, vec![7u64, 14, 21, 28, 35, 42, 49, 50]),
        // A last step on a multiple is one frame, not two.
        (10, vec![10, 20, 30, 40, 50]),
    ] {
        let path = scene(
            &dir,
            "small_intact.ron",
            &[
                ("max_steps: 20000", "max_steps: 50"),
                (
                    "stop:",
                    &format!("output: (movie: Some({every})),\n    stop:"),
                ),
            ],
        );
        let out = dir.join(format!("every{every}"));
        let o = run(&path, &out, &[]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains(&format!("movie.gif ({} frames", want.len())),
            "{text}"
        );
        let gif = std::fs::read(out.join("movie.gif")).unwrap();
        assert!(gif.starts_with(b"GIF89a"));
        assert_eq!(comment_steps(&gif), want);
        let frames = frames(&out.join("movie.gif"));
        assert_eq!(frames.len(), want.len());
        for (k, f) in frames.iter().enumerate() {
            assert_eq!(f.buffer().dimensions(), perigrain::output::FRAME_SIZE);
            let (num, den) = f.delay().numer_denom_ms();
            let last = k + 1 == frames.len();
            assert_eq!(num / den, if last { 2500 } else { 80 }, "frame {k}");
        }
        // The frames' log is gone once the movie is written.
        assert!(!out.join("movie.frames").exists());
    }
    // No movie unless asked for.
    let path = scene(
        &dir,
        "small_intact.ron",
        &[("max_steps: 20000", "max_steps: 20")],
    );
    let plain = dir.join("plain");
    run(&path, &plain, &[]);
    assert!(!plain.join("movie.gif").exists() && plain.join("summary.json").exists());
}

#[test]
fn the_movie_changes_nothing_else_and_frames_change_with_the_damage() {
    let dir = common::temp_dir("movie-same");
    let (with, without) = (dir.join("with"), dir.join("without"));
    let scene = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/scenes/ok")
            .join(name)
    };
    run(&scene("small_movie.ron"), &with, &[]);
    run(&scene("small_defective.ron"), &without, &[]);
    assert_eq!(
        summary(&with)["state_hash"],
        summary(&without)["state_hash"]
    );
    assert_eq!(
        std::fs::read(with.join("force.csv")).unwrap(),
        std::fs::read(without.join("force.csv")).unwrap()
    );
    let steps = summary(&with)["steps"].as_u64().unwrap();
    let gif = std::fs::read(with.join("movie.gif")).unwrap();
    let mut want: Vec<u64> = (1..=steps / 30).map(|k| 30 * k).collect();
    want.push(steps);
    assert_eq!(comment_steps(&gif), want);
    // The disk breaks: the last frame differs from the first, in the damage map's half.
    let frames = frames(&with.join("movie.gif"));
    let (first, last) = (frames[0].buffer(), frames[frames.len() - 1].buffer());
    let changed = (0..320)
        .flat_map(|y| (0..300).map(move |x| (x, y)))
        .filter(|&(x, y)| first.get_pixel(x, y) != last.get_pixel(x, y))
        .count();
    assert!(changed > 1000, "{changed} pixels of the damage map changed");
}

fn resumed_step(stderr: &str) -> u64 {
    stderr
        .split("at step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no `resuming ... at step N` line: {stderr}"))
}

#[test]
fn a_resumed_run_writes_the_straight_runs_movie() {
    let root = common::temp_dir("movie-resume");
    // Four times the nodes of small_movie.ron, so the run is still going when it is killed.
    let path = scene(
        &root,
        "small_movie.ron",
        &[("nodes_per_diameter: 48", "nodes_per_diameter: 96")],
    );
    let (straight, killed) = (root.join("straight"), root.join("killed"));
    run(&path, &straight, &["--checkpoint-every", "400"]);
    let movie = std::fs::read(straight.join("movie.gif")).unwrap();
    let steps = summary(&straight)["steps"].as_u64().unwrap();

    let k = killed.to_str().unwrap();
    let mut child = perigrain(&[
        "run",
        path.to_str().unwrap(),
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
    let ck = killed.join("checkpoint.bin");
    let start = Instant::now();
    while !ck.exists() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(1));
    }
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(running, "the run ended before it could be killed");
    assert!(killed.join("movie.frames").exists() && !killed.join("movie.gif").exists());
    let out = perigrain(&["run", "--resume", k, "--threads", "2"])
        .output()
        .unwrap();
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    let at = resumed_step(&err);
    assert!(at > 0 && at < steps, "resumed at step {at} of {steps}");
    assert!(!err.contains("warning: the movie"), "{err}");
    assert!(
        std::fs::read(killed.join("movie.gif")).unwrap() == movie,
        "the resumed run's movie differs from the straight run's"
    );

    // The straight run's folder keeps its last checkpoint but not its frames: resumed, its
    // movie starts after the checkpoint, and it says so.
    let out = perigrain(&["run", "--resume", straight.to_str().unwrap()])
        .output()
        .unwrap();
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    let at = resumed_step(&err);
    assert!(
        err.contains(&format!(
            "warning: the movie's frames up to step {at} cannot be kept"
        )),
        "{err}"
    );
    let gif = std::fs::read(straight.join("movie.gif")).unwrap();
    let mut want: Vec<u64> = (at / 30 + 1..=steps / 30).map(|k| 30 * k).collect();
    if !steps.is_multiple_of(30) {
        want.push(steps);
    }
    assert_eq!(comment_steps(&gif), want);
    assert_eq!(frames(&straight.join("movie.gif")).len(), want.len());
}

#[test]
fn check_says_how_many_frames_a_movie_will_have() {
    let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["check", "tests/scenes/ok/small_movie.ron"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.lines()
            .any(|l| l.starts_with("movie") && l.contains("a frame every 30 steps")),
        "{text}"
    );
}
