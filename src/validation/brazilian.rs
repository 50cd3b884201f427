//! Case 3: the elastic Brazilian disk (`scenes/verification/brazilian_elastic.ron`).
//!
//! The top plate moves to a small travel and then holds; with damping at the disk's fundamental
//! frequency the disk settles until the top and bottom plate forces agree. The critical stretch is
//! large, so no bond breaks and the test stays elastic. The virial stress of the nodes within
//! 1.5 spacings of the centre is compared, in units of `2F/(πD)`, with the solution for a load
//! spread over the measured contact arc of half-angle `α` (`σ_xx = (sin 2α − α)/α`,
//! `σ_yy = −(sin 2α + α)/α`), within 5%; the point-load solution (`σ_xx = 1`, `σ_yy = −3`) is
//! reported beside it: the soft contact spreads the load over about ±10°, where the two differ by
//! 4%, so the point load is not the prediction for this test.

use std::f64::consts::PI;

use crate::analysis::virial_stress;
use bevy_ecs::query::Has;

use crate::components::{ContactLaw, ContactRadii, Measured, Plate};
use crate::math::Real;
use crate::resources::{Damping, EndReason, FailureStats};
use crate::scene::{Body, Scene};
use crate::sim::Sim;

use super::measure::{plate_forces, stop_plates, top_plate};
use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// The elastic Brazilian scene of `mode` (Full: the file's 128 nodes per diameter; Quick: 64, with
/// the plate travelling 300 µm, past the 2 × 156 µm in which its pole nodes sink into the
/// cushions).
pub fn elastic_scene(mode: Mode) -> Scene {
    let mut s = scene(scenes::BRAZILIAN_ELASTIC);
    if mode == Mode::Quick {
        if let Body::Disk {
            nodes_per_diameter, ..
        } = &mut s.body
        {
            *nodes_per_diameter = 64;
        }
        s.stop.max_travel = Some(3e-4);
    }
    s
}

/// The contact law of the body.
fn contact_law(sim: &Sim) -> ContactLaw {
    let mut q = sim
        .world
        .try_query::<&ContactLaw>()
        .expect("registered at spawn");
    *q.iter(&sim.world).next().expect("one body")
}

/// The nodes overlapping each plate: `(measured, node indices)`.
fn touching_nodes(sim: &Sim, law: &ContactLaw) -> Vec<(bool, Vec<usize>)> {
    let (nodes, _) = sim.body();
    let mut radii = sim.world.try_query::<&ContactRadii>();
    let radii = radii.as_mut().and_then(|q| q.iter(&sim.world).next());
    let radius = |i: usize| radii.map_or(law.radius, |r| r.0[i]);
    let mut q = sim
        .world
        .try_query::<(&Plate, Has<Measured>)>()
        .expect("registered at spawn");
    q.iter(&sim.world)
        .map(|(p, m)| {
            let n = (0..nodes.len())
                .filter(|&i| radius(i) - (nodes.pos[i] - p.point).dot(p.normal) > 0.0)
                .collect();
            (m, n)
        })
        .collect()
}

/// `σ_yy(0, y)` of the point-load solution along the loaded diameter, in units of `2F/(πD)`,
/// at `η = y/R`.
fn sigma_yy_point(eta: Real) -> Real {
    -(2.0 / (1.0 - eta) + 2.0 / (1.0 + eta) - 1.0)
}

/// Case 3.
pub fn elastic_disk(mode: Mode) -> CaseReport {
    elastic_disk_case(&elastic_scene(mode))
}

/// Case 3 on `s` (a Brazilian scene with `stop.max_travel` set: the travel at which the plate
/// stops).
pub fn elastic_disk_case(s: &Scene) -> CaseReport {
    let mut r = CaseReport::new(
        3,
        "elastic_brazilian",
        "Elastic Brazilian disk: centre stress vs point-load and arc-load solutions",
        &["scenes/verification/brazilian_elastic.ron"],
    );
    let mut sim = Sim::from_scene(s).expect("a valid Brazilian scene");
    let reason = sim.run();
    let loading_steps = sim.clock().step;
    if reason != EndReason::PlateTravel {
        r.note(format!(
            "the loading ended by {} instead of the plate travel",
            reason.as_str()
        ));
    }
    stop_plates(&mut sim);
    let d = sim.derived().clone();
    // Hold with the slowest mode critically damped: the disk bouncing on the contact springs of
    // both plates, ω_c = sqrt((k_top + k_bottom)/M). The elastic modes (ω ≥ π·sqrt(E/ρ)/D) are
    // then lightly damped and decay on the same time scale 1/ω_c.
    let law = contact_law(&sim);
    let springs = touching_nodes(&sim, &law)
        .iter()
        .map(|(_, n)| n.len())
        .sum::<usize>()
        .max(1) as f64
        * law.stiffness;
    let mass: f64 = sim.body().0.mass.iter().sum();
    let omega_c = (springs / mass).sqrt();
    sim.world.resource_mut::<Damping>().gamma = 2.0 * omega_c;
    let settle_steps = (1.0 / (omega_c * d.dt)).ceil() as u64;
    let mut held = 0;
    let mut last = plate_forces(&sim).0;
    loop {
        for _ in 0..settle_steps {
            sim.step();
        }
        held += settle_steps;
        let (top, bottom) = plate_forces(&sim);
        let settled = (top - bottom).abs() < 2e-4 * top && (top - last).abs() < 2e-4 * top;
        last = top;
        if (held >= 5 * settle_steps && settled) || held >= 20 * settle_steps {
            break;
        }
    }
    let (top, bottom) = plate_forces(&sim);
    let diameter = s.body.size();
    let radius = 0.5 * diameter;
    let unit = 2.0 * top / (PI * diameter);
    let (nodes, bonds) = sim.body();
    let dx = d.spacing;
    let stress = virial_stress(&nodes.pos, bonds, dx * dx);
    let (mut sxx, mut syy, mut n) = (0.0, 0.0, 0.0);
    for (i, x) in nodes.ref_pos.iter().enumerate() {
        if x.length() <= 1.5 * dx {
            sxx += stress[i][0];
            syy += stress[i][1];
            n += 1.0;
        }
    }
    let (sxx, syy) = (sxx / n / unit, syy / n / unit);
    // Contact arc: the nodes that overlap the top plate.
    let contacts = touching_nodes(&sim, &law);
    let touching: Vec<Real> = contacts
        .iter()
        .find(|(measured, _)| *measured)
        .map(|(_, n)| n.iter().map(|&i| nodes.pos[i].x).collect())
        .unwrap_or_default();
    let plate = top_plate(&sim).expect("a Brazilian test has a measured plate");
    let half_width = touching.iter().map(|x| x.abs()).fold(0.0, Real::max) + 0.5 * dx;
    let alpha = (half_width / radius).min(1.0).asin();
    let arc_xx = ((2.0 * alpha).sin() - alpha) / alpha;
    let arc_yy = -((2.0 * alpha).sin() + alpha) / alpha;
    // Along the loaded diameter: the column of nodes nearest x = 0.
    let mut diam: Vec<(Real, Real, Real)> = nodes
        .ref_pos
        .iter()
        .enumerate()
        .filter(|(_, x)| x.x.abs() < 0.5 * dx)
        .map(|(i, x)| (x.y / radius, stress[i][0] / unit, stress[i][1] / unit))
        .collect();
    diam.sort_by(|a, b| a.0.total_cmp(&b.0));
    let central_min = diam
        .iter()
        .filter(|p| p.0.abs() <= 0.5)
        .map(|p| p.1)
        .fold(Real::INFINITY, Real::min);
    let tensile_extent = diam
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|p| p.0.abs())
        .fold(0.0, Real::max);
    // The tensile part must be contiguous from the centre: the largest |y|/R below which every
    // sample is tensile.
    let contiguous = diam
        .iter()
        .filter(|p| p.1 <= 0.0)
        .map(|p| p.0.abs())
        .fold(1.0, Real::min);
    let broken = sim.world.resource::<FailureStats>().broken_total;

    r.check(Check::new(
        "plate forces |F_top − F_bottom| / F",
        (top - bottom).abs() / top,
        0.01,
        Tolerance::Below,
    ));
    r.check(Check::info("centre σxx / (2F/πD), point load", sxx, 1.0));
    r.check(Check::info("centre σyy / (2F/πD), point load", syy, -3.0));
    r.check(Check::new(
        "centre σxx / (2F/πD), arc load",
        sxx,
        arc_xx,
        Tolerance::Relative(0.05),
    ));
    r.check(Check::new(
        "centre σyy / (2F/πD), arc load",
        syy,
        arc_yy,
        Tolerance::Relative(0.05),
    ));
    r.check(Check::info(
        "contact half-angle α (degrees)",
        alpha.to_degrees(),
        0.0,
    ));
    r.check(Check::new(
        "min σxx / (2F/πD) on the loaded diameter, |y| ≤ R/2",
        central_min,
        0.0,
        Tolerance::Above,
    ));
    r.check(Check::info(
        "σxx tensile from the centre out to |y|/R",
        contiguous,
        1.0,
    ));
    r.check(Check::new(
        "broken bonds",
        broken as Real,
        0.0,
        Tolerance::Absolute(0.0),
    ));
    let npd = match s.body {
        Body::Disk {
            nodes_per_diameter, ..
        } => nodes_per_diameter,
        Body::Rect { .. } => 0,
    };
    r.note(format!(
        "{npd} nodes per diameter, {} nodes; plate stopped at {:.3e} m travel after {loading_steps} steps, held {held} steps; \
         F = {top:.4e} N/m (bottom {bottom:.4e} N/m); hold damping γ = 2ω_c = {:.3e} 1/s.",
        nodes.len(),
        plate.travel(),
        2.0 * omega_c
    ));
    r.note(format!(
        "{} node(s) touch the top plate: contact half-width {half_width:.3e} m, α = {:.3}° \
         (arc solution σxx = {arc_xx:.4}, σyy = {arc_yy:.4}); the σxx > 0 samples reach |y|/R = {tensile_extent:.3}.",
        touching.len(),
        alpha.to_degrees()
    ));
    let eta: Vec<Real> = (0..=200).map(|k| -0.95 + 1.9 * k as Real / 200.0).collect();
    r.plot = Some(Chart {
        y_range: Some((-8.0, 2.0)),
        ..Chart::new(
            "Case 3: stress along the loaded diameter, units of 2F/(πD)",
            "y / R",
            "σ / (2F/(πD))",
        )
        .with(Series::new(
            "σxx, engine",
            diam.iter().map(|p| (p.0, p.1)).collect(),
            Style::Markers,
        ))
        .with(Series::new(
            "σyy, engine",
            diam.iter().map(|p| (p.0, p.2)).collect(),
            Style::Markers,
        ))
        .with(Series::hline("σxx, point load (1)", 1.0, -1.0, 1.0))
        .with(Series::new(
            "σyy, point load",
            eta.iter().map(|&e| (e, sigma_yy_point(e))).collect(),
            Style::Dashed,
        ))
    });
    r
}
