//! `perigrain run` writes every output of DESIGN.md, in forms other tools read.

mod common;

use std::process::Command;

#[test]
fn run_writes_every_output() {
    let out = common::temp_dir("run-outputs");
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/ok/small_defective.ron"
    );
    let status = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args([
            "run",
            scene,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
        ])
        .status()
        .unwrap();
    assert!(status.success());

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scene",
        "seed",
        "node_count",
        "bond_count",
        "dt",
        "steps",
        "peak_force",
        "tensile_strength",
        "fragment_count",
        "mean_fragment_area_ratio",
        "end_reason",
        "wall_seconds",
        "bond_updates_per_second",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    let nodes = summary["node_count"].as_u64().unwrap() as usize;

    let force = std::fs::read_to_string(out.join("force.csv")).unwrap();
    assert!(force.starts_with("step,time,displacement,force,reaction,tangential,tangential_abs\n"));
    assert!(force.lines().count() > 10);

    let table = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
    assert!(table.starts_with("x,y,ux,uy,damage,fragment,sxx,syy,sxy"));
    assert_eq!(table.lines().count(), nodes + 1);

    for png in ["damage.png", "fragments.png"] {
        let img = image::open(out.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert!(img.width() >= 96 && img.height() >= 96);
    }

    // The VTK file: well-formed (balanced tags) with one point per node and every array present.
    let vtu = std::fs::read_to_string(out.join("final.vtu")).unwrap();
    assert!(vtu.contains(&format!("NumberOfPoints=\"{nodes}\"")));
    for name in ["displacement", "velocity", "damage", "fragment", "stress"] {
        assert!(
            vtu.contains(&format!("Name=\"{name}\"")),
            "final.vtu lacks {name}"
        );
    }
    assert_eq!(
        vtu.matches("<DataArray").count(),
        vtu.matches("</DataArray>").count()
    );
    assert!(vtu.trim_end().ends_with("</VTKFile>"));
}
