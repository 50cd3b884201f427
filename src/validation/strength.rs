//! Cases 7–9: the Brazilian test to failure. Case 7 (quasi-static loading) halves the plate speed
//! and doubles the damping of the defect-free disk (`scenes/verification/brazilian_intact.ron`);
//! case 8 runs the same disk at three resolutions; case 9 rotates the grid by 30° under a
//! defective sample (`brazilian_defects.ron`) and under the defect-free disk. Runs are shared
//! between the cases through [`Runs`] (the same scene runs once).

use crate::scene::BrazilianSpec;
use std::collections::HashMap;
use std::time::Instant;

use crate::components::Lattice;
use crate::fit::line_fit;
use crate::math::Real;
use crate::resources::Recorder;
use crate::scene::{Body, Derived, Loading, Scene};
use crate::sim::Sim;

use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// A straight line fitted through the crack nodes of the central part of a disk.
#[derive(Debug, Clone, Copy)]
pub struct CrackLine {
    /// Angle of the line to the loaded (vertical) diameter (degrees).
    pub angle_degrees: Real,
    /// Offset of the line from the centre at y = 0, over the radius.
    pub offset_over_radius: Real,
    /// Crack nodes (damage at or above the threshold) within `|y| ≤ R/2`.
    pub nodes: usize,
}

/// What one Brazilian run gives.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Peak plate force (N/m).
    pub peak_force: Real,
    /// `2F/(πD)` (Pa).
    pub strength: Real,
    /// Steps run.
    pub steps: u64,
    /// Wall time (s).
    pub wall_seconds: Real,
    /// Why it ended.
    pub end_reason: &'static str,
    /// `(plate travel µm, force kN/m)`.
    pub curve: Vec<(Real, Real)>,
    /// The crack through the centre, if any.
    pub crack: Option<CrackLine>,
    /// The damage map (PNG bytes; grid frame).
    pub damage_png: Vec<u8>,
}

/// Brazilian runs by scene, so that cases sharing a scene run it once.
#[derive(Default)]
pub struct Runs {
    cache: HashMap<String, RunOutcome>,
}

impl Runs {
    /// The outcome of `scene`, run now or earlier.
    pub fn get(&mut self, scene: &Scene) -> RunOutcome {
        let key = ron::to_string(scene).expect("a scene serializes");
        self.cache
            .entry(key)
            .or_insert_with(|| run_brazilian(scene))
            .clone()
    }
}

/// Fits `x = a + b·y` through the nodes with damage at or above `threshold` within `|y| ≤ R/2`.
pub fn crack_line(
    ref_pos: &[crate::math::Vector],
    damage: &[Real],
    threshold: Real,
    radius: Real,
) -> Option<CrackLine> {
    let pts: Vec<(Real, Real)> = ref_pos
        .iter()
        .zip(damage)
        .filter(|(x, d)| **d >= threshold && x.y.abs() <= 0.5 * radius)
        .map(|(x, _)| (x.y, x.x))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    let line = line_fit(pts.iter().copied())?;
    Some(CrackLine {
        angle_degrees: line.slope.atan().to_degrees(),
        offset_over_radius: line.intercept / radius,
        nodes: pts.len(),
    })
}

/// Runs a Brazilian scene to its end.
pub fn run_brazilian(scene: &Scene) -> RunOutcome {
    let start = Instant::now();
    let mut sim = Sim::from_scene(scene).expect("a valid Brazilian scene");
    let reason = sim.run();
    let r = sim.results();
    let curve = sim
        .world
        .resource::<Recorder>()
        .samples
        .iter()
        .map(|s| (s.displacement * 1e6, s.force * 1e-3))
        .collect();
    let (nodes, _) = sim.body();
    let radius = 0.5 * scene.body.size();
    let crack = crack_line(
        &nodes.ref_pos,
        &r.damage,
        scene.output.damage_threshold,
        radius,
    );
    let mut q = sim
        .world
        .try_query::<&Lattice>()
        .expect("registered at spawn");
    let lattice = q.iter(&sim.world).next().expect("one body");
    let tmp = std::env::temp_dir().join(format!(
        "perigrain-validate-{}-{:x}.png",
        std::process::id(),
        sim.state_hash()
    ));
    let damage_png = crate::output::write_damage_png(&tmp, lattice, &r.damage, &sim.plates())
        .ok()
        .and_then(|()| std::fs::read(&tmp).ok())
        .unwrap_or_default();
    let _ = std::fs::remove_file(&tmp);
    RunOutcome {
        peak_force: r.peak_force,
        strength: crate::loading::brazilian::tensile_strength(r.peak_force, scene.body.size()),
        steps: r.steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        end_reason: reason.as_str(),
        curve,
        crack,
        damage_png,
    }
}

/// `s` at `nodes_per_diameter` and `grid_rotation` (degrees).
pub fn disk(s: &Scene, npd: u32, rotation: Real) -> Scene {
    let mut s = s.clone();
    if let Body::Disk {
        nodes_per_diameter,
        grid_rotation,
        ..
    } = &mut s.body
    {
        *nodes_per_diameter = npd;
        *grid_rotation = rotation;
    }
    s
}

fn npd_of(s: &Scene) -> u32 {
    match s.body {
        Body::Disk {
            nodes_per_diameter, ..
        } => nodes_per_diameter,
        Body::Rect { .. } => 0,
    }
}

fn describe(label: &str, o: &RunOutcome) -> String {
    format!(
        "{label}: peak {:.4e} N/m, σt = {:.4e} Pa, {} steps, {}, {:.1} s",
        o.peak_force, o.strength, o.steps, o.end_reason, o.wall_seconds
    )
}

/// Resolution of case 7 (nodes per diameter).
pub fn strength_resolution(mode: Mode) -> u32 {
    match mode {
        Mode::Full => 128,
        Mode::Quick => 48,
    }
}

/// Resolution of case 9: the reference study's 256 (its intact run is case 8's finest).
pub fn orientation_resolution(mode: Mode) -> u32 {
    match mode {
        Mode::Full => 256,
        Mode::Quick => 48,
    }
}

/// Case 7.
pub fn quasi_static(mode: Mode, runs: &mut Runs) -> CaseReport {
    let base = disk(
        &scene(scenes::BRAZILIAN_INTACT),
        strength_resolution(mode),
        0.0,
    );
    quasi_static_case(&base, runs)
}

/// Case 7 on the defect-free Brazilian scene `base`.
pub fn quasi_static_case(base: &Scene, runs: &mut Runs) -> CaseReport {
    let mut r = CaseReport::new(
        7,
        "quasi_static",
        "Quasi-static loading: peak force vs plate speed and damping",
        &["scenes/verification/brazilian_intact.ron"],
    );
    let Loading::Brazilian(BrazilianSpec {
        plate_speed,
        approach,
    }) = base.loading
    else {
        panic!("a Brazilian scene")
    };
    let mut slow = base.clone();
    slow.loading = Loading::Brazilian(BrazilianSpec {
        plate_speed: 0.5 * plate_speed,
        approach,
    });
    let mut damped = base.clone();
    damped.damping.ratio *= 2.0;
    let a = runs.get(base);
    let b = runs.get(&slow);
    let c = runs.get(&damped);
    r.check(Check::new(
        "peak change, plate speed halved",
        (b.peak_force - a.peak_force).abs() / a.peak_force,
        0.03,
        Tolerance::Below,
    ));
    r.check(Check::new(
        "peak change, damping doubled",
        (c.peak_force - a.peak_force).abs() / a.peak_force,
        0.03,
        Tolerance::Below,
    ));
    r.check(Check::info(
        "peak force (N/m), base",
        a.peak_force,
        a.peak_force,
    ));
    let n = npd_of(base);
    r.note(format!(
        "{n} nodes per diameter, v = {plate_speed} m/s, damping ratio {}.",
        base.damping.ratio
    ));
    r.note(describe("base", &a));
    r.note(describe("v/2", &b));
    r.note(describe("2× damping", &c));
    r.plot = Some(
        Chart::new(
            format!("Case 7: defect-free disk, {n} nodes per diameter"),
            "plate travel (µm)",
            "plate force (kN/m)",
        )
        .with(Series::new(
            format!("v = {plate_speed} m/s, ζ = {}", base.damping.ratio),
            a.curve.clone(),
            Style::Line,
        ))
        .with(Series::new(
            format!("v = {} m/s", 0.5 * plate_speed),
            b.curve.clone(),
            Style::Line,
        ))
        .with(Series::new(
            format!("ζ = {}", damped.damping.ratio),
            c.curve.clone(),
            Style::Line,
        )),
    );
    r
}

/// Resolutions of case 8.
pub fn resolutions(mode: Mode) -> [u32; 3] {
    match mode {
        Mode::Full => [64, 128, 256],
        Mode::Quick => [24, 48, 96],
    }
}

/// Case 8.
pub fn resolution(mode: Mode, runs: &mut Runs) -> CaseReport {
    resolution_case(&scene(scenes::BRAZILIAN_INTACT), resolutions(mode), runs)
}

/// Case 8 on the defect-free scene `base` at the resolutions `ns` (each twice the last).
pub fn resolution_case(base: &Scene, ns: [u32; 3], runs: &mut Runs) -> CaseReport {
    let mut r = CaseReport::new(
        8,
        "resolution",
        "Resolution: defect-free strength at three resolutions",
        &["scenes/verification/brazilian_intact.ron"],
    );
    let scenes: Vec<Scene> = ns.iter().map(|&n| disk(base, n, 0.0)).collect();
    let out: Vec<RunOutcome> = scenes.iter().map(|sc| runs.get(sc)).collect();
    let s: Vec<Real> = out.iter().map(|o| o.strength).collect();
    // With the fracture energy fixed, s0 = sqrt(4πG/(9Eh)) grows as the grid is refined; the
    // strength of a flawless disk scales with E·s0, so σt/(E·s0) is the quantity that can converge.
    let q: Vec<Real> = scenes
        .iter()
        .zip(&s)
        .map(|(sc, st)| st / (sc.material.youngs_modulus * Derived::new(sc).critical_stretch))
        .collect();
    for ((n, st), qn) in ns.iter().zip(&s).zip(&q) {
        r.check(Check::info(
            format!("σt at {n} nodes/D (MPa)"),
            st * 1e-6,
            s[2] * 1e-6,
        ));
        r.check(Check::info(format!("σt/(E·s0) at {n} nodes/D"), *qn, q[2]));
    }
    let (d1, d2) = (q[1] - q[0], q[2] - q[1]);
    // Observed order for a refinement ratio of 2, and the Richardson extrapolation.
    let p = (d1 / d2).abs().log2();
    let extrapolated = q[2] + d2 / (2f64.powf(p) - 1.0);
    r.check(Check::info(
        format!("σt/(E·s0): change from {} to {} nodes/D", ns[1], ns[2]),
        d2.abs() / q[2],
        0.0,
    ));
    // Converging means the change per doubling shrinks.
    r.check(Check::new(
        "|Δ(σt/(E·s0))| last doubling / first doubling",
        (d2 / d1).abs(),
        1.0,
        Tolerance::Below,
    ));
    r.check(Check::info("observed order p of σt/(E·s0)", p, 1.0));
    r.check(Check::info(
        "Richardson σt/(E·s0) extrapolated",
        extrapolated,
        q[2],
    ));
    r.note(format!(
        "σt/(E·s0): trend {} (differences {d1:+.4} then {d2:+.4}, {}); σt itself changes by ×{:.3} then ×{:.3} \
         per doubling (×√2 = 1.414 if σt ∝ E·s0 at fixed G).",
        if d1.signum() == d2.signum() {
            "monotone"
        } else {
            "not monotone"
        },
        if d2.abs() < d1.abs() {
            "contracting"
        } else {
            "not contracting"
        },
        s[1] / s[0],
        s[2] / s[1]
    ));
    for (n, o) in ns.iter().zip(&out) {
        r.note(describe(&format!("{n} nodes/D"), o));
    }
    let pts: Vec<(Real, Real)> = ns
        .iter()
        .zip(&q)
        .map(|(&n, &v)| (f64::from(n), v))
        .collect();
    r.plot = Some(Chart {
        log_x: true,
        ..Chart::new(
            "Case 8: defect-free Brazilian strength vs resolution (fixed G)",
            "nodes per diameter",
            "σt / (E·s0)",
        )
        .with(Series::new("engine", pts, Style::Markers))
        .with(Series::new(
            "Richardson extrapolation",
            vec![
                (f64::from(ns[0]), extrapolated),
                (f64::from(ns[2]), extrapolated),
            ],
            Style::Dashed,
        ))
    });
    r
}

/// Grid rotations case 9 compares with 0° (degrees).
pub const ORIENTATIONS: [Real; 3] = [15.0, 30.0, 45.0];

/// Case 9.
pub fn grid_orientation(mode: Mode, runs: &mut Runs) -> CaseReport {
    let n = orientation_resolution(mode);
    grid_orientation_case(
        &disk(&scene(scenes::BRAZILIAN_DEFECTS), n, 0.0),
        &disk(&scene(scenes::BRAZILIAN_INTACT), n, 0.0),
        &ORIENTATIONS,
        runs,
    )
}

/// Defective samples of case 9 (seeds `seed … seed + 7`).
pub const DEFECTIVE_SAMPLES: u64 = 8;

/// The small grid turn (degrees) whose peak changes case 9 takes as the re-discretization
/// scatter of the same samples.
pub const REDISCRETIZATION_TURN: Real = 1.0;

/// Case 9: `defective` (eight samples) and `intact` with the grid at 0° and at each of `angles`.
pub fn grid_orientation_case(
    defective: &Scene,
    intact: &Scene,
    angles: &[Real],
    runs: &mut Runs,
) -> CaseReport {
    let mut r = CaseReport::new(
        9,
        "grid_orientation",
        "Grid orientation: the sample turned relative to the grid",
        &[
            "scenes/verification/brazilian_defects.ron",
            "scenes/verification/brazilian_intact.ron",
        ],
    );
    let n = npd_of(defective);
    // A defective disk's fracture path is bistable: one sample's peak moves by several percent
    // (sd) under any perturbation (another time step, another order of the force sums), so one
    // sample cannot tell the grid's anisotropy from that scatter. The check is on the mean signed
    // change over samples, the grid's systematic effect; the mean |change| adds the samples' own
    // scatter, which re-meshing alone (the 1° turn) already puts above 2% at 256 nodes per
    // diameter (2.3% ± 0.5% over 16 samples, docs/convergence/orientation-noise-256), so it is
    // reported beside the 1° turn's, not judged.
    let at = |s: &Scene, a: Real, runs: &mut Runs| runs.get(&disk(s, n, a));
    let seeds: Vec<Scene> = (0..DEFECTIVE_SAMPLES)
        .map(|k| {
            let mut s = defective.clone();
            s.seed = defective.seed.wrapping_add(k);
            s
        })
        .collect();
    let base: Vec<RunOutcome> = seeds.iter().map(|s| at(s, 0.0, runs)).collect();
    let n_i = npd_of(intact);
    let i0 = runs.get(&disk(intact, n_i, 0.0));
    let change = |a: &RunOutcome, b: &RunOutcome| (b.peak_force - a.peak_force) / a.peak_force;
    // The re-discretization reference: a turn of REDISCRETIZATION_TURN leaves the lattice's
    // orientation to the load almost as it is (a bias periodic in 60° moves by under a tenth of
    // its amplitude) but moves the nodes under every defect by about a spacing a quarter
    // diameter from the centre, so its peak changes are what re-meshing the same sample costs.
    // What an orientation adds to that is its own.
    let fine: Vec<Real> = seeds
        .iter()
        .zip(&base)
        .map(|(s, b)| change(b, &at(s, REDISCRETIZATION_TURN, runs)))
        .collect();
    let k = fine.len() as Real;
    let floor = fine.iter().map(|c| c.abs()).sum::<Real>() / k;
    let i_fine = runs.get(&disk(intact, n_i, REDISCRETIZATION_TURN));
    let i_floor = change(&i0, &i_fine).abs();
    r.check(Check::info(
        format!(
            "defective: mean |peak change| over {DEFECTIVE_SAMPLES}, grid at {REDISCRETIZATION_TURN}° (re-discretization)"
        ),
        floor,
        0.0,
    ));
    r.check(Check::info(
        format!("defect-free: |peak change|, grid at {REDISCRETIZATION_TURN}° (re-discretization)"),
        i_floor,
        0.0,
    ));
    r.note(format!(
        "grid at {REDISCRETIZATION_TURN}°: defective peak changes {}",
        fine.iter()
            .map(|c| format!("{:+.2}%", 100.0 * c))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let mut turned = Vec::new();
    for &angle in angles {
        let rotated: Vec<RunOutcome> = seeds.iter().map(|s| at(s, angle, runs)).collect();
        let changes: Vec<Real> = base
            .iter()
            .zip(&rotated)
            .map(|(a, b)| change(a, b))
            .collect();
        let mean = changes.iter().sum::<Real>() / k;
        let sd = (changes.iter().map(|c| (c - mean).powi(2)).sum::<Real>() / (k - 1.0)).sqrt();
        let mean_abs = changes.iter().map(|c| c.abs()).sum::<Real>() / k;
        r.check(Check::new(
            format!(
                "defective: |mean signed peak change|, grid at {angle}° (s.e. {:.4})",
                sd / k.sqrt()
            ),
            mean.abs(),
            0.02,
            Tolerance::Below,
        ));
        r.check(Check::info(
            format!("defective: mean |peak change| over {DEFECTIVE_SAMPLES}, grid at {angle}°"),
            mean_abs,
            0.0,
        ));
        r.check(Check::info(
            format!(
                "defective: mean |peak change| at {angle}° less that at {REDISCRETIZATION_TURN}°"
            ),
            mean_abs - floor,
            0.0,
        ));
        let i1 = runs.get(&disk(intact, n_i, angle));
        r.check(Check::new(
            format!("defect-free: |peak change|, grid at {angle}°"),
            change(&i0, &i1).abs(),
            0.02,
            Tolerance::Below,
        ));
        r.note(format!(
            "grid at {angle}°: defective peak changes {}",
            changes
                .iter()
                .map(|c| format!("{:+.2}%", 100.0 * c))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        turned.push((angle, rotated, i1));
    }
    let (angle, rotated, i1) = turned
        .iter()
        .find(|t| t.0 == 30.0)
        .or(turned.first())
        .cloned()
        .expect("at least one angle");
    let (d0, d1) = (base[0].clone(), rotated[0].clone());
    for (label, o) in [("0°", &i0), (&format!("{angle}°")[..], &i1)] {
        let (angle, offset) = o.crack.map_or((Real::NAN, Real::NAN), |c| {
            (c.angle_degrees, c.offset_over_radius)
        });
        r.check(Check::new(
            format!("defect-free, grid at {label}: crack angle to the loaded diameter (°)"),
            angle.abs(),
            10.0,
            Tolerance::Below,
        ));
        r.check(Check::new(
            format!("defect-free, grid at {label}: crack offset from the centre / R"),
            offset.abs(),
            0.1,
            Tolerance::Below,
        ));
    }
    r.note(format!(
        "{n} nodes per diameter; the grid is rotated under the sample (disk, defects and plates stay); \
         crack line fitted through the nodes with damage ≥ T within |y| ≤ R/2."
    ));
    for (label, o) in [
        ("defective, 0°", &d0),
        ("defective, rotated", &d1),
        ("defect-free, 0°", &i0),
        ("defect-free, rotated", &i1),
    ] {
        let crack = o.crack.map_or("no crack".to_string(), |c| {
            format!(
                "crack {:.1}° from vertical, offset {:.3} R, {} nodes",
                c.angle_degrees, c.offset_over_radius, c.nodes
            )
        });
        r.note(format!("{}; {crack}", describe(label, o)));
    }
    for (name, o) in [
        ("damage_intact_0.png", &i0),
        ("damage_intact_rotated.png", &i1),
        ("damage_defects_0.png", &d0),
        ("damage_defects_rotated.png", &d1),
    ] {
        if !o.damage_png.is_empty() {
            r.images.push((name.to_string(), o.damage_png.clone()));
        }
    }
    r.plot = Some(
        Chart::new(
            format!("Case 9: grid at 0° and {angle}°, {n} nodes per diameter"),
            "plate travel (µm)",
            "plate force (kN/m)",
        )
        .with(Series::new("defective, 0°", d0.curve.clone(), Style::Line))
        .with(Series::new(
            format!("defective, {angle}°"),
            d1.curve.clone(),
            Style::Line,
        ))
        .with(Series::new(
            "defect-free, 0°",
            i0.curve.clone(),
            Style::Line,
        ))
        .with(Series::new(
            format!("defect-free, {angle}°"),
            i1.curve.clone(),
            Style::Line,
        )),
    );
    r
}
