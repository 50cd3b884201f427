//! The verification suite in its quick sizes, the engine features it rests on (the
//! rectangle, the tension and pulse loadings, the rotated grid, the calibrated micromodulus), and
//! one case made to fail on purpose. The full sizes run with `perigrain validate`
//! (docs/VERIFICATION.md).

mod common;

use perigrain::prelude::*;
use perigrain::scene::TensionSpec;
use perigrain::scene::{Body, Derived, ForcePrecision, LatticeKind, Loading, Micromodulus};
use perigrain::validation::{self, CaseReport, Mode, elastic, scenes};

fn assert_pass(r: &CaseReport) {
    let failed: Vec<String> = r
        .checks
        .iter()
        .filter(|c| c.pass == Some(false))
        .map(|c| format!("{}: measured {} vs {}", c.name, c.measured, c.expected))
        .collect();
    assert!(
        failed.is_empty(),
        "case {} {} failed: {failed:?}; notes: {:?}",
        r.id,
        r.key,
        r.notes
    );
}

#[test]
fn every_verification_scene_parses_and_validates() {
    for text in [
        scenes::TENSION,
        scenes::BRAZILIAN_ELASTIC,
        scenes::WAVE,
        scenes::WAVE_STRIP,
        scenes::ENERGY,
        scenes::FRACTURE_ENERGY,
        scenes::BRAZILIAN_INTACT,
        scenes::BRAZILIAN_DEFECTS,
        scenes::FRICTION,
    ] {
        let s = validation::scene(text);
        Sim::from_scene(&s).unwrap();
    }
}

#[test]
fn quick_elastic_cases_pass() {
    assert_pass(&validation::elastic::youngs_modulus(Mode::Quick));
    assert_pass(&validation::elastic::poisson_ratio(Mode::Quick));
    assert_pass(&validation::brazilian::elastic_disk(Mode::Quick));
}

#[test]
fn quick_dynamic_cases_pass() {
    assert_pass(&validation::wave::wave_speed(Mode::Quick));
    assert_pass(&validation::energy::energy_conservation(Mode::Quick));
    assert_pass(&validation::fracture::fracture_energy(Mode::Quick));
}

/// The 3D engine's cases 11–16 at their quick sizes (about 15 s on one thread).
#[test]
fn quick_3d_cases_pass() {
    use validation::dim3;
    for r in [
        dim3::youngs_modulus_3d(Mode::Quick),
        dim3::wave_speed_3d(Mode::Quick),
        dim3::energy_3d(Mode::Quick),
        dim3::fracture_energy_3d(Mode::Quick),
        dim3::elastic_sphere_3d(Mode::Quick),
        dim3::orientation_3d(Mode::Quick),
    ] {
        assert_pass(&r);
    }
}

/// Case 17, the defect-free sphere crushed three times at 24 nodes per diameter (about 30 s on
/// one thread): its quick size is its full one.
#[test]
fn quasi_static_3d_case_passes() {
    assert_pass(&validation::dim3::quasi_static_3d(Mode::Quick));
}

/// Cases 7–9 at small resolutions (about 30 s on 2 cores). At 24–96 nodes per diameter the pole
/// nodes of the gridded disk carry a large part of the load before the next row of nodes touches
/// the cushion (docs/VERIFICATION.md), so these sizes are a smoke test of the machinery, not of
/// the physics: `perigrain validate` runs the cases at 128 and 256.
#[test]
#[ignore = "long: Brazilian tests to failure"]
fn quick_strength_cases_run() {
    let mut runs = validation::strength::Runs::default();
    assert_pass(&validation::strength::quasi_static(Mode::Quick, &mut runs));
    assert_pass(&validation::strength::resolution(Mode::Quick, &mut runs));
    assert_pass(&validation::strength::grid_orientation(
        Mode::Quick,
        &mut runs,
    ));
}

/// Every case must be able to fail. A micromodulus 10% too large (what a wrong factor
/// in `c = 9E/(πh³)` does: `c ∝ E`) must fail case 1, with the calibrated and with the analytic `c`.
#[test]
fn issue_3_youngs_modulus_case_fails_with_a_wrong_micromodulus() {
    let s = elastic::tension_scene(Mode::Quick);
    let e = s.material.youngs_modulus;
    let mut wrong = s.clone();
    wrong.material.youngs_modulus = 1.1 * e;
    let r = elastic::youngs_modulus_case(&wrong, e);
    assert!(!r.pass(), "a 10% micromodulus error went unnoticed");
    let verdict = |name: &str| {
        r.checks
            .iter()
            .find(|c| c.name.starts_with(name))
            .unwrap()
            .pass
    };
    assert_eq!(verdict("E bulk / E, calibrated c"), Some(false));
    assert_eq!(
        verdict("E bulk / E, analytic c (default) vs family"),
        Some(false)
    );
    // And the right input passes.
    assert_pass(&elastic::youngs_modulus_case(&s, e));
}

#[test]
fn calibrated_micromodulus_divides_the_analytic_one_by_the_family_modulus() {
    let mut s = validation::scene(scenes::TENSION);
    s.material.micromodulus = Micromodulus::Analytic;
    let a = Derived::new(&s);
    s.material.micromodulus = Micromodulus::Calibrated;
    let c = Derived::new(&s);
    assert!((a.micromodulus / c.micromodulus - a.family.youngs_modulus_ratio).abs() < 1e-12);
    assert_eq!(a.micromodulus, a.analytic_micromodulus);
    // The time step follows the stiffer (analytic) bonds down, never up past the limit.
    assert!(c.dt_critical > a.dt_critical);
}

#[test]
fn rectangle_has_columns_times_rows_nodes_and_tension_pulls_it() {
    let s = validation::scene(scenes::TENSION);
    let (nx, ny) = s.body.rect_cells().unwrap();
    // 16.1 × 4.1 mm on the triangular lattice of dx = 0.1 mm: columns a = 1.0746 dx apart
    // (149.8 → 150), rows a·√3/2 = 0.9306 dx apart (44.06 → 44).
    assert_eq!(s.body.lattice(), LatticeKind::Triangular);
    assert_eq!((nx, ny), (150, 44));
    let mut sim = Sim::from_scene(&s).unwrap();
    assert_eq!(sim.body().0.len(), (nx * ny) as usize);
    sim.run_steps(300);
    let rec = sim.world.resource::<Recorder>();
    // Both grips hold a tensile force after the start-up wave has reached them.
    let last = rec.samples.last().unwrap();
    assert!(last.force > 0.0 && last.reaction > 0.0, "{last:?}");
    let Loading::Tension(TensionSpec { grip_speed, .. }) = s.loading else {
        unreachable!()
    };
    assert!((rec.last_displacement - grip_speed * sim.clock().time).abs() < 1e-12);
}

#[test]
fn a_rotated_grid_is_at_rest_and_the_plates_touch_its_outermost_nodes() {
    let mut s = common::ok_scene("small_intact.ron");
    if let Body::Disk { grid_rotation, .. } = &mut s.body {
        *grid_rotation = 30.0;
    }
    // The f32 force loop takes displacements from the unrotated grid, which a rotated grid turns
    // into offsets of up to R·sin 30°: at rest that is a stretch noise of ~2e-6 (reported in
    // docs/VERIFICATION.md); the f64 loop is exact.
    s.precision = ForcePrecision::F64;
    let mut sim = Sim::from_scene(&s).unwrap();
    let (nodes, _) = sim.body();
    let ymax = nodes
        .pos
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max);
    let ref_pos = nodes.ref_pos.clone();
    // Rotation keeps every bond at its rest length: no force, no motion without the plates.
    let mut q = sim.world.query::<&mut Plate>();
    for mut p in q.iter_mut(&mut sim.world) {
        p.velocity = Vector::ZERO;
    }
    sim.run_steps(20);
    let (nodes, _) = sim.body();
    let moved = nodes
        .pos
        .iter()
        .zip(&ref_pos)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(moved < 1e-15, "a node moved by {moved:e} m");
    let top = validation::strength::disk(&s, 32, 30.0);
    let sim = Sim::from_scene(&top).unwrap();
    let mut q = sim
        .world
        .try_query::<(
            &Plate,
            bevy_ecs::query::Has<perigrain::components::Measured>,
        )>()
        .unwrap();
    let (plate, _) = q.iter(&sim.world).find(|(_, m)| *m).unwrap();
    // The plate starts touching the contact surface with zero overlap: the circle of radius
    // D/2 + dx/2 the edge nodes reach out to (ContactSurface::Circle), not the staircase.
    let mut radii = sim
        .world
        .try_query::<&perigrain::components::ContactRadii>()
        .unwrap();
    let radii = radii.iter(&sim.world).next().unwrap().0.clone();
    let reach = sim
        .body()
        .0
        .pos
        .iter()
        .zip(&radii)
        .map(|(p, r)| p.y + r)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(plate.point.y, reach);
    let (dx, r) = (sim.derived().spacing, 0.005);
    assert!(
        (reach - (r + 0.5 * dx)).abs() < 0.05 * dx,
        "the plate is {:.3} dx from the circle",
        (reach - r - 0.5 * dx) / dx
    );
    assert!(ymax > 0.0);
}

#[test]
fn suite_runs_a_selection_and_tabulates_it() {
    let report = validation::run(Mode::Quick, &[6], |_, _| {});
    assert_eq!(report.cases.len(), 1);
    assert!(report.all_pass);
    let table = report.table();
    assert!(
        table.contains("6 fracture_energy") && table.contains("pass"),
        "{table}"
    );
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["cases"][0]["id"], 6);
    assert!(
        validation::plot::png(report.cases[0].plot.as_ref().unwrap())
            .unwrap()
            .starts_with(b"\x89PNG")
    );
}

#[test]
fn the_triangular_lattice_has_the_same_moduli_along_every_direction_and_the_square_one_does_not() {
    // The engine's bonds and virial stress under uniform strains of a turned disk: E and ν along
    // the loading axis. The triangular family is isotropic (to the linearization, 1e-6, and the
    // rounding of the mean over interior nodes) at any horizon; the square one is cubic, E
    // varying by several percent between its axis and its diagonal at the reference study's
    // 3.015 spacings (1.3% at the default 4.015).
    let mut s = elastic::tension_scene(Mode::Quick);
    for (lattice, horizon_factor, isotropic) in [
        (LatticeKind::Triangular, 4.015, true),
        (LatticeKind::Triangular, 3.015, true),
        (LatticeKind::Square, 3.015, false),
    ] {
        *s.body.lattice_mut() = Some(lattice);
        *s.body.horizon_fields_mut().1 = Some(horizon_factor);
        let m: Vec<(f64, f64)> = elastic::DIRECTIONS
            .iter()
            .map(|&a| elastic::directional_moduli(&s, a))
            .collect();
        let spread_e = m
            .iter()
            .map(|p| (p.0 / m[0].0 - 1.0).abs())
            .fold(0.0, f64::max);
        let spread_nu = m
            .iter()
            .map(|p| (p.1 / m[0].1 - 1.0).abs())
            .fold(0.0, f64::max);
        println!("{lattice:?}: {m:?}");
        if isotropic {
            assert!(spread_e < 1e-4 && spread_nu < 1e-4, "{lattice:?}: {m:?}");
            assert!((m[0].1 - 1.0 / 3.0).abs() < 1e-4, "{m:?}");
        } else {
            assert!(spread_e > 0.02, "{lattice:?}: {m:?}");
        }
    }
}
