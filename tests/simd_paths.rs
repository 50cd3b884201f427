//! The force loop and the passes over the nodes give the same bits on every instruction set this
//! CPU runs: a small defective disk, run to its end by `perigrain run` once per path
//! (`PERIGRAIN_SIMD`), in `f32` and in `f64`, ends in the same state hash. A path the CPU lacks
//! falls back, with a warning, to the widest it has (so on a CPU without AVX-512 the `avx512` run
//! checks the fallback, not the AVX-512 code).

mod common;

use std::path::Path;
use std::process::Command;

use perigrain::scene::ForcePrecision;
use perigrain::systems::forces::{SIMD_VAR, Simd};

/// Runs `scene` with `PERIGRAIN_SIMD=simd`: the final state hash and what went to stderr.
fn run(scene: &Path, out: &Path, simd: &str) -> (String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["run", scene.to_str().unwrap(), "--quiet", "--out"])
        .arg(out)
        .env(SIMD_VAR, simd)
        .output()
        .unwrap();
    assert!(output.status.success(), "{simd}: {output:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let hash = summary["state_hash"].as_str().unwrap().to_string();
    (hash, String::from_utf8(output.stderr).unwrap())
}

#[test]
fn every_simd_path_ends_in_the_same_state() {
    let dir = common::temp_dir("simd-paths");
    for precision in [ForcePrecision::F32, ForcePrecision::F64] {
        let mut scene = common::ok_scene("small_defective.ron");
        scene.precision = precision;
        let path = dir.join(format!("{precision:?}.ron"));
        std::fs::write(&path, perigrain::checkpoint::scene_text(&scene)).unwrap();
        let out = dir.join(format!("{precision:?}"));
        let (portable, _) = run(&path, &out, "portable");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert!(
            summary["broken_bonds"].as_u64().unwrap() > 0,
            "the disk breaks, so failure's path is covered too: {summary}"
        );
        for simd in Simd::ALL {
            let (hash, stderr) = run(&path, &out, simd.name());
            assert_eq!(hash, portable, "{precision:?} on {}", simd.name());
            // A path this CPU lacks is said, and the run falls back to the widest it has.
            let lacks = format!("warning: {SIMD_VAR}={}: this CPU lacks", simd.name());
            assert_eq!(stderr.contains(&lacks), !simd.available(), "{stderr}");
            assert_eq!(stderr.contains(SIMD_VAR), !simd.available(), "{stderr}");
        }
        // A name the loop does not know is said, and the run goes on on the widest path.
        let (hash, stderr) = run(&path, &out, "avx1024");
        assert_eq!(hash, portable);
        assert!(
            stderr.contains(&format!("warning: {SIMD_VAR}=\"avx1024\" is not one of")),
            "{stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
