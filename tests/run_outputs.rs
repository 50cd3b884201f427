//! `perigrain run` writes every output the README lists, in forms other tools read.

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
        "fragment_count",
        "mean_fragment_area_ratio",
        "end_reason",
        "wall_seconds",
        "bond_updates_per_second",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    assert!(summary["loading_results"]["tensile_strength"].is_number());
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

/// The arrays of a VTK file: name and component count, in order.
fn vtu_arrays(vtu: &str) -> Vec<(String, usize)> {
    vtu.split("<DataArray")
        .skip(1)
        .filter_map(|tag| {
            let attr = |key: &str| {
                let rest = &tag[tag.find(&format!("{key}=\""))? + key.len() + 2..];
                Some(rest[..rest.find('"')?].to_string())
            };
            let comps = attr("NumberOfComponents").map_or(1, |c| c.parse().unwrap());
            attr("Name").map(|n| (n, comps))
        })
        .collect()
}

#[test]
fn snapshots_land_on_their_steps_and_form_a_paraview_series() {
    let out = common::temp_dir("snapshots");
    // A stale snapshot of an earlier run into the same folder must not join the series.
    std::fs::write(out.join("snapshot_00000003.vtu"), "stale").unwrap();
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/scenes/ok/small_intact.ron"
    ))
    .unwrap()
    .replacen("max_steps: 20000", "max_steps: 50", 1)
    .replacen("stop:", "output: (snapshot_every: Some(7)),\n    stop:", 1);
    let path = out.join("scene_in.ron");
    std::fs::write(&path, scene).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 50);
    let dt = summary["dt"].as_f64().unwrap();
    let nodes = summary["node_count"].as_u64().unwrap() as usize;

    // Exactly the multiples of 7, whatever the progress interval.
    let mut snapshots: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("snapshot_"))
        .collect();
    snapshots.sort();
    let want: Vec<String> = (1..=7)
        .map(|k| format!("snapshot_{:08}.vtu", 7 * k))
        .collect();
    assert_eq!(snapshots, want);

    // The series: each snapshot at step·dt, then the final state at step 50.
    let pvd = std::fs::read_to_string(out.join("snapshots.pvd")).unwrap();
    assert!(
        pvd.contains(r#"<VTKFile type="Collection""#) && pvd.trim_end().ends_with("</VTKFile>")
    );
    let listed: Vec<(String, f64)> = pvd
        .lines()
        .filter(|l| l.starts_with("<DataSet "))
        .map(|l| {
            let attr = |key: &str| {
                let rest = &l[l.find(&format!("{key}=\"")).unwrap() + key.len() + 2..];
                rest[..rest.find('"').unwrap()].to_string()
            };
            (attr("file"), attr("timestep").parse().unwrap())
        })
        .collect();
    let mut expected: Vec<(String, f64)> = (1..=7u32)
        .map(|k| (format!("snapshot_{:08}.vtu", 7 * k), f64::from(7 * k) * dt))
        .collect();
    expected.push(("final.vtu".into(), 50.0 * dt));
    // Times to the rounding of the summary's printed dt.
    let names = |v: &[(String, f64)]| v.iter().map(|(f, _)| f.clone()).collect::<Vec<_>>();
    assert_eq!(names(&listed), names(&expected));
    for ((file, t), (_, want)) in listed.iter().zip(&expected) {
        assert!(
            (t / want - 1.0).abs() < 1e-12,
            "{file}: time {t}, expected {want}"
        );
    }

    // Every file of the series holds the fields, the stress as a symmetric 3×3 tensor.
    for (file, _) in &listed {
        let vtu = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(
            vtu.contains(&format!("NumberOfPoints=\"{nodes}\"")),
            "{file}"
        );
        let arrays = vtu_arrays(&vtu);
        for (name, comps) in [
            ("displacement", 3),
            ("damage", 1),
            ("fragment", 1),
            ("stress", 9),
        ] {
            assert!(
                arrays.contains(&(name.to_string(), comps)),
                "{file} lacks {name} with {comps} components: {arrays:?}"
            );
        }
        let stress = &vtu[vtu.find("Name=\"stress\"").unwrap()..];
        let first: Vec<f64> = stress
            .lines()
            .nth(1)
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(first.len(), 9);
        assert_eq!(first[1], first[3], "{file}: σxy = σyx");
    }
    // The final file's tensor is the virial stress of nodes.csv.
    let table = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
    let row: Vec<f64> = table
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let vtu = std::fs::read_to_string(out.join("final.vtu")).unwrap();
    let stress = &vtu[vtu.find("Name=\"stress\"").unwrap()..];
    let first: Vec<f64> = stress
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!([first[0], first[4], first[1]], [row[6], row[7], row[8]]);
}
