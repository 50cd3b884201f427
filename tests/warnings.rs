//! `perigrain check` and `perigrain run` print the scene's warnings (the cases themselves are
//! tested in `src/scene/warnings.rs`): here a disk holding one defect longer than its diameter
//! and two shorter than its horizon.

mod common;

use std::process::Command;

#[test]
fn check_and_run_print_the_defect_warnings() {
    let dir = common::temp_dir("warnings");
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/ok/small_intact.ron"
    ))
    .unwrap();
    let scene = base
        .replacen(
            "loading:",
            "defects: List([\
             (a: (-0.006, 0.0001), b: (0.006, 0.0001), modulus_ratio: 0.2),\
             (a: (0.0, 0.001), b: (0.0002, 0.001), modulus_ratio: 0.2),\
             (a: (0.0, 0.002), b: (0.0004, 0.002), modulus_ratio: 0.2),\
             ]),\n    loading:",
            1,
        )
        .replacen("max_steps: 20000", "max_steps: 3", 1);
    let path = dir.join("scene.ron");
    std::fs::write(&path, scene).unwrap();
    let path = path.to_str().unwrap();
    let out_dir = dir.join("out");
    for args in [
        vec!["check", path],
        vec!["run", path, "--quiet", "--out", out_dir.to_str().unwrap()],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_perigrain"))
            .args(&args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}: {out:?}");
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        for want in [
            "warning: 1 of 3 defects are longer than the disk's diameter",
            "warning: 2 of 3 defects are shorter than the horizon h (1 of them shorter than the grid spacing dx)",
        ] {
            assert_eq!(
                text.matches(want).count(),
                1,
                "{args:?} lacks {want:?}:\n{text}"
            );
        }
    }
}
