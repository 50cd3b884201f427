//! `perigrain check SCENE`.

use std::path::Path;

use crate::sim::Sim;

/// Prints what the scene implies: counts, bond constants, time steps and time scales; for a
/// study file, what the study will run.
pub fn check(path: &Path) -> anyhow::Result<i32> {
    if is_study(path) {
        return check_study(path);
    }
    if super::run3d::is_3d_file(path) {
        return super::run3d::check(path);
    }
    let scene = crate::scene::load(path)?;
    let sim = Sim::from_scene(&scene)?;
    let d = sim.derived();
    let (nodes, bonds) = sim.body();
    let r = sim.results();
    println!("scene            {} ({})", scene.name, path.display());
    println!("nodes            {}", nodes.len());
    println!(
        "bonds            {} ({} per interior node)",
        bonds.bond_count(),
        d.stencil.len()
    );
    println!(
        "defects          {} drawn, {} in the particle",
        r.defects_total, r.defects_in_disk
    );
    if let crate::scene::Defects::Random {
        d_over_d0,
        length_over_d0: law,
        orientation,
        rotation,
        ..
    } = scene.defects
    {
        let mean = law.mean() / d_over_d0 * scene.body.size();
        println!(
            "defect lengths   {} D0: mean {:.5}, std {:.5} D0; here mean {mean:.4e} m = {:.2} dx",
            law.label(),
            law.mean(),
            law.std(),
            mean / d.spacing
        );
        println!(
            "defect angles    {} (degrees to the x axis), the population turned by {rotation} degrees",
            orientation.label()
        );
    }
    println!("spacing dx       {:.6e} m", d.spacing);
    println!(
        "horizon h        {:.6e} m ({} dx)",
        d.horizon,
        scene.body.horizon_factor()
    );
    println!(
        "micromodulus c   {:.6e} N/m^6  (9E/(pi h^3)), bond stiffness c dx^4 = {:.6e} N",
        d.micromodulus, d.bond_stiffness
    );
    println!("critical stretch {:.6e}", d.critical_stretch);
    println!(
        "fracture energy  {:.6e} J/m^2  (9 E h s0^2 / (4 pi))",
        d.fracture_energy
    );
    println!(
        "E s0             {:.6e} Pa",
        scene.material.youngs_modulus * d.critical_stretch
    );
    println!(
        "dt critical      {:.6e} s (the grid's limit; Silling–Askari bound {:.6e} s)",
        d.dt_critical, d.dt_silling_askari
    );
    println!(
        "dt used          {:.6e} s ({:.3} of critical)",
        d.dt,
        d.dt / d.dt_critical
    );
    println!(
        "wave speed       {:.6e} m/s (plane stress), bar {:.6e} m/s",
        d.wave_speed, d.bar_wave_speed
    );
    println!(
        "transit time     {:.6e} s = {:.0} steps",
        d.transit_time,
        d.transit_time / d.dt
    );
    if let Some(t) = d.loading_time {
        println!(
            "loading time     {:.6e} s = {:.0} steps = {:.1} transit times (the defect-free splitting load's plate travel at the final plate speed)",
            t,
            t / d.dt,
            t / d.transit_time
        );
    }
    if let Some(e) = crate::scene::estimate_duration(&scene, d) {
        let peak = e.peak.map_or(String::new(), |(t, force)| {
            format!(", peak near step {:.0} at about {force:.3e} N/m", t / d.dt)
        });
        println!(
            "test length      {} {} steps = {:.6e} s{peak} ({})",
            about(e.at_least),
            e.steps,
            e.end_time,
            e.model
        );
    }
    println!(
        "damping gamma    {:.6e} 1/s ({} of critical at omega0 = pi c/D)",
        d.damping, scene.damping.ratio
    );
    println!(
        "contact k_c      {:.6e} N/m, k_t {:.6e} N/m, friction {}, viscosity {} of critical (tangential spring)",
        d.contact_stiffness,
        d.tangential_stiffness,
        scene.contact.friction,
        scene.contact.viscosity
    );
    println!("step cap         {}", scene.stop.max_steps);
    if let Some(every) = scene.output.movie {
        let (steps, what) = match crate::scene::estimate_duration(&scene, d) {
            Some(e) => (e.steps.min(scene.stop.max_steps), "over the test length"),
            None => (scene.stop.max_steps, "at most, over the step cap"),
        };
        println!(
            "movie            {}: a frame every {every} steps and at the end, about {} frames {what}",
            crate::output::MOVIE_FILE,
            steps / every + 1
        );
    }
    for w in crate::scene::warnings(&scene, d) {
        println!("warning: {w}");
    }
    Ok(0)
}

/// How sure an estimate is: "at least about" where the model leaves out what lengthens a test.
fn about(at_least: bool) -> &'static str {
    if at_least { "at least about" } else { "about" }
}

/// Whether the file holds a study (`Study(` after the comments), not a scene. Reads at most its
/// first 64 KiB, so a device or a huge file given by mistake goes on to the scene loader, which
/// refuses it with its size message.
fn is_study(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(64 << 10).read_to_end(&mut head));
    read.is_ok()
        && String::from_utf8_lossy(&head)
            .lines()
            .map(str::trim_start)
            .find(|l| !l.is_empty() && !l.starts_with("//"))
            .is_some_and(|l| l.starts_with("Study("))
}

/// Bytes of a test's damage field per node: the committed 256-node study holds 14 MB of fields
/// for 701 tests of 51 433 nodes (about 0.4 B per node, PNG-compressed).
const DAMAGE_BYTES_PER_NODE: f64 = 0.4;

/// `perigrain check STUDY`: validates the study and prints its points, its tests, the estimated
/// steps and bond updates, a single-core time measured on the first point's scene, and the
/// disk space of its damage fields.
fn check_study(path: &Path) -> anyhow::Result<i32> {
    use crate::study::{Study, TestKey};
    let study = Study::load(path)?;
    if study.is_3d() {
        return check_study_3d(path, &study);
    }
    let plan = study.plan().map_err(|e| e.with_path(path.into()))?;
    let tests = plan.tests();
    println!("study            {} ({})", study.name, path.display());
    println!(
        "tests            {} ({} points × {} samples, {} defect-free references)",
        tests.len(),
        plan.points.len(),
        study.samples,
        plan.references.len()
    );
    let (mut updates, mut unknown, mut nodes_total) = (0.0, 0usize, 0.0);
    let mut at_least = false;
    let mut per_scene = |scene: &crate::scene::Scene, count: usize| {
        let d = crate::scene::Derived::new(scene);
        let fp = scene.footprint();
        nodes_total += fp.nodes as f64 * count as f64;
        let estimate = crate::scene::estimate_duration(scene, &d);
        match estimate {
            Some(e) => {
                updates += e.steps as f64 * fp.half_bonds as f64 / 2.0 * count as f64;
                at_least |= e.at_least;
            }
            None => unknown += count,
        }
        (estimate, fp.nodes)
    };
    for p in &plan.points {
        let (estimate, nodes) = per_scene(&p.scene, study.samples as usize);
        println!(
            "point {:>3}        {:<40} {:>7} nodes, {} steps per test",
            p.index,
            p.label,
            nodes,
            estimate.map_or("about ?".to_string(), |e| format!(
                "{} {}",
                about(e.at_least),
                e.steps
            ))
        );
    }
    for r in &plan.references {
        per_scene(r, 1);
    }
    // What one core does on this study's bodies: 50 steps of the first test's scene.
    let first = plan.scene(tests.first().copied().unwrap_or(TestKey::Reference(0)));
    let rate = {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        pool.install(|| -> anyhow::Result<f64> {
            let mut sim = crate::sim::Sim::from_scene(&first)?;
            sim.run_steps(5);
            let bonds = sim.body().1.bond_count() as f64;
            let start = std::time::Instant::now();
            sim.run_steps(50);
            Ok(50.0 * bonds / start.elapsed().as_secs_f64())
        })?
    };
    println!(
        "bond updates     {} {updates:.3e} in all{}",
        about(at_least),
        if unknown > 0 {
            format!(" ({unknown} tests of a loading without a step estimate left out)")
        } else {
            String::new()
        }
    );
    println!(
        "time             {} {:.1} h on one core ({:.3e} bond updates/s measured here on the first test's scene; a study runs one test per core)",
        about(at_least),
        updates / rate / 3600.0,
        rate
    );
    println!(
        "disk             about {:.1} MB of damage fields",
        nodes_total * DAMAGE_BYTES_PER_NODE / 1e6
    );
    Ok(0)
}

/// `perigrain check STUDY` for a study of 3D scenes: validates it (every point's scene, the axes
/// a 3D study can sweep) and prints its points with their node counts, penny counts and memory,
/// the tests, and the disk space of their damage fields (a byte per node).
fn check_study_3d(path: &Path, study: &crate::study::Study) -> anyhow::Result<i32> {
    use crate::dim3::scene::Defects3;
    let plan = study.plan3().map_err(|e| e.with_path(path.into()))?;
    let tests = plan.tests();
    println!("study            {} ({}, 3D)", study.name, path.display());
    println!(
        "tests            {} ({} points × {} samples, {} defect-free references)",
        tests.len(),
        plan.points.len(),
        study.samples,
        plan.references.len()
    );
    let mut nodes_total = 0.0;
    for p in &plan.points {
        let (nodes, halves, bytes) = p.scene.footprint();
        nodes_total += nodes * f64::from(study.samples);
        let pennies = match &p.scene.defects {
            Defects3::Random {
                d_over_d0,
                count_at_d0,
                ..
            } => format!(
                "{:.1} pennies in the cube on average",
                count_at_d0 * d_over_d0.powi(3)
            ),
            Defects3::List(list) => format!("{} pennies", list.len()),
            Defects3::None => "no pennies".into(),
        };
        println!(
            "point {:>3}        {:<28} about {nodes:.0} nodes, {:.3e} bond halves, {:.2} GiB; {pennies}",
            p.index,
            p.label,
            halves,
            bytes / f64::from(1u32 << 30)
        );
    }
    println!(
        "disk             about {:.1} MB of damage fields (a byte per node)",
        nodes_total / 1e6
    );
    println!(
        "time             not estimated for 3D scenes: `perigrain check` on the base scene gives its steps to 1% of closing"
    );
    Ok(0)
}
