//! 3D scenes (`Scene3D(…)`): read, refused with the field at fault, run between plates and onto
//! a wall through the step schedule, and through `perigrain run`.

use perigrain::dim3::scene::{self, Defects3, Loading3, Scene3D};
use perigrain::dim3::{End3, Sim3};

fn shipped() -> Scene3D {
    let text = include_str!("../scenes/sphere.ron");
    assert!(scene::is_3d(text));
    scene::from_str(text).unwrap()
}

/// The shipped scene, small: 12 spacings across.
fn small(defects: bool) -> Scene3D {
    let mut s = shipped();
    let scene::Body3::Sphere {
        nodes_per_diameter, ..
    } = &mut s.body;
    *nodes_per_diameter = 12;
    if !defects {
        s.defects = Defects3::None;
    }
    s
}

#[test]
fn a_3d_scene_is_told_from_a_2d_one_by_its_name() {
    assert!(scene::is_3d("// comment\n/* block */ Scene3D (version: 1)"));
    assert!(!scene::is_3d(include_str!("../scenes/brazilian.ron")));
    // A 2D scene read as 3D fails on its name, not on a field.
    let e = scene::from_str(include_str!("../scenes/brazilian.ron")).unwrap_err();
    assert!(e.to_string().contains("Scene3D"), "{e}");
}

#[test]
fn bad_3d_values_are_refused_by_field() {
    let text = include_str!("../scenes/sphere.ron");
    for (from, to, field) in [
        (
            "nodes_per_diameter: 32",
            "nodes_per_diameter: 2",
            "body.nodes_per_diameter",
        ),
        (
            "horizon_factor: 3.015",
            "horizon_factor: 0.5",
            "body.horizon_factor",
        ),
        (
            "fracture_energy: 5.9",
            "fracture_energy: -1.0",
            "material.fracture_energy",
        ),
        (
            "plate_speed: 0.5",
            "plate_speed: 0.0",
            "loading.plate_speed",
        ),
        ("friction: 0.5", "friction: -0.1", "contact.friction"),
        ("safety: 0.5", "safety: 1.5", "time_step.safety"),
        (
            "count_at_d0: 100.0",
            "count_at_d0: 1e9",
            "defects.count_at_d0",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let e = scene::from_str(&text.replace(from, to)).unwrap_err();
        assert!(e.to_string().contains(field), "{to}: {e}");
    }
    // A 2D-only field on a 3D body is an unknown field, named.
    let e =
        scene::from_str(&text.replace("lattice: BodyCentred", "lattice: Triangular")).unwrap_err();
    assert!(e.to_string().contains("Triangular"), "{e}");
    let e =
        scene::from_str(&text.replace("orientation: Random", "grid_rotation: 10.0")).unwrap_err();
    assert!(e.to_string().contains("grid_rotation"), "{e}");
}

#[test]
fn a_sphere_between_plates_breaks_and_ends_on_the_force_drop() {
    let s = small(true);
    let mut sim = Sim3::new(&s);
    assert!(sim.built.pennies_inside > 0 && sim.built.bonds_weakened > 0);
    let end = sim.run_with(1000, |_| {});
    let t = sim.test();
    assert_eq!(end, End3::ForceDrop, "after {} steps", t.step);
    let last = t.history.last().unwrap();
    assert!(last.force < 0.3 * t.peak);
    assert!(t.first_break_step.unwrap() < t.peak_step);
    // The interval mean is below the largest single step, which is noisier.
    assert!(t.peak <= t.peak_raw);
    println!(
        "12 n/D sphere: peak {:.1} N at {:.2e} m after {} steps, σ = {:.2} MPa",
        t.peak,
        t.peak_travel,
        t.step,
        sim.strength() / 1e6
    );
}

#[test]
fn the_wall_gives_the_sphere_the_impulse_it_records() {
    let mut s = small(false);
    s.loading = Loading3::Impact { speed: 2.0 };
    s.contact.friction = 0.0;
    s.output.record_every = 1;
    let mut sim = Sim3::new(&s);
    let mass: f64 = sim.body().nodes.mass.iter().sum();
    let end = sim.run_with(1000, |_| {});
    assert_eq!(end, End3::Rebound);
    let t = sim.test();
    let dt = sim.built.dt;
    let impulse: f64 = t.history.iter().map(|r| r.force * dt).sum();
    let b = sim.body();
    let momentum: f64 = (0..b.nodes.len())
        .map(|i| b.nodes.mass[i] * b.nodes.velocity[i].z)
        .sum();
    let change = momentum - mass * -2.0;
    println!(
        "impact at 2 m/s: impulse {impulse:.6e} N·s, momentum change {change:.6e}, restitution {:.3}",
        momentum / (mass * 2.0)
    );
    // Velocity Verlet applies each step's force over one step, half in each half-kick: the
    // wall's impulse is the momentum it gave, to rounding and the half step of the last force.
    assert!(
        (impulse - change).abs() < 1e-6 * change.abs(),
        "{impulse} vs {change}"
    );
    // It bounced, and no energy was created.
    assert!(momentum > 0.0 && momentum < mass * 2.0);
}

#[test]
fn a_3d_run_gives_the_same_bits_on_one_and_two_threads() {
    let s = small(true);
    let hash = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Sim3::new(&s);
            // Into the breaking, where an order-dependent sum would first show.
            while sim.test().first_break_step.is_none() {
                sim.step();
            }
            for _ in 0..300 {
                sim.step();
            }
            let broken = sim.world.resource::<perigrain::dim3::BrokenBonds3>().0;
            (sim.state_hash(), broken)
        })
    };
    let (one, two) = (hash(1), hash(2));
    assert!(one.1 > 0);
    assert_eq!(one, two);
}

#[test]
fn perigrain_run_writes_the_3d_outputs_and_refuses_bad_input_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("perigrain-3d-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("small.ron");
    let text = include_str!("../scenes/sphere.ron")
        .replace("nodes_per_diameter: 32", "nodes_per_diameter: 10");
    std::fs::write(&scene_path, &text).unwrap();
    let out = dir.join("out");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&scene_path)
        .status()
        .unwrap();
    assert!(status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["loading"], "plates");
    assert!(summary["peak_force"].as_f64().unwrap() > 0.0);
    let force = std::fs::read_to_string(out.join("force.csv")).unwrap();
    assert!(force.starts_with("step,time,travel,force,"));
    assert_eq!(
        force.lines().count() as u64 - 1,
        summary["steps"].as_u64().unwrap() / 10
    );
    for file in ["nodes.csv", "fragments.csv", "final.vtu", "damage.png"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let nodes = std::fs::read_to_string(out.join("nodes.csv")).unwrap();
    assert!(nodes.starts_with("x,y,z,ux,uy,uz,"));
    assert_eq!(
        nodes.lines().count() - 1,
        summary["built"]["nodes"].as_u64().unwrap() as usize
    );
    // Broken by the end: more than one fragment, the largest less than the whole.
    assert!(summary["fragments"].as_u64().unwrap() >= 2, "{summary}");
    assert!(summary["largest_fragment_volume_ratio"].as_f64().unwrap() < 1.0);
    // The stored scene reads back as the same scene.
    let stored = scene::from_str(&std::fs::read_to_string(out.join("scene.ron")).unwrap()).unwrap();
    assert_eq!(stored, scene::from_str(&text).unwrap());

    let check = std::process::Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .arg("check")
        .arg(&scene_path)
        .output()
        .unwrap();
    assert!(check.status.success());
    let printed = String::from_utf8_lossy(&check.stdout);
    let nodes = summary["built"]["nodes"].as_u64().unwrap();
    assert!(
        printed.contains("3D") && printed.contains(&format!("nodes            {nodes} ")),
        "{printed}"
    );
    // The shipped sphere is a version-2 scene: its plates meet the sphere, and `check` says so.
    assert!(printed.contains("(surface: Sphere)"), "{printed}");

    let bad = dir.join("bad.ron");
    std::fs::write(&bad, text.replace("diameter: 0.01", "diameter: -0.01")).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(["run", "--quiet"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("body.diameter"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_elastic_sphere_between_plates_is_in_tension_at_its_centre_as_the_strength_measure_says() {
    let mut s = shipped();
    let scene::Body3::Sphere {
        nodes_per_diameter, ..
    } = &mut s.body;
    *nodes_per_diameter = 24;
    let r = perigrain::dim3::verify::elastic_sphere(&s, 0.002 * s.diameter());
    let c = r.centre_stress;
    println!(
        "24 n/D: centre stress / (2.8F/(πD²)) xx {:.4} yy {:.4} zz {:.4}, plates {:?} N",
        c.x_axis.x, c.y_axis.y, c.z_axis.z, r.plate_forces
    );
    // Held until the plates agree.
    let [a, b] = r.plate_forces;
    assert!((a - b).abs() < 2e-3 * a);
    // The measure is Hiramatsu and Oka's rounding of the centre's tensile stress over
    // ν = 0.2–0.3 for point loads; measured 0.88 and 0.90 here (0.85–0.90 from 24 to 40 nodes
    // per diameter), so 15% is the measure's own precision and the contact's few nodes.
    for (name, v) in [("xx", c.x_axis.x), ("yy", c.y_axis.y)] {
        assert!((v - 1.0).abs() < 0.15, "σ{name} = {v}");
    }
    // The two directions across the load agree (the lattice is turned at random, the sphere is
    // isotropic to 2% in its moduli), and along the load the centre is in compression.
    assert!((c.x_axis.x - c.y_axis.y).abs() < 0.06, "{c}");
    assert!(c.z_axis.z < -3.0, "{c}");
}
