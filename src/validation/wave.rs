//! Case 4: wave speed in a long strip (`scenes/verification/wave.ron`, `wave_strip.ron`).
//!
//! An initial Gaussian velocity pulse `v_x(x)` splits into two halves; the right-going half's peak
//! (the maximum of the column-mean `v_x`, refined by a parabola through the three best columns) is
//! followed by continuity and its position fitted against time over the stretch where it is clear
//! of its start and of the far end. `wave.ron` holds every node at its reference y: a plane wave in
//! uniaxial strain, whose speed is the plane-stress P-wave speed `sqrt(E/(ρ(1−ν²)))` with ν = 1/3.
//! `wave_strip.ron` leaves the sides free and the pulse long against the strip's height: a bar
//! wave, `sqrt(E/ρ)`.

use crate::fit::line_fit;
use crate::math::Real;
use crate::scene::PulseSpec;
use crate::scene::{Body, Derived, Loading, Scene};
use crate::sim::Sim;

use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance, scene, scenes};

/// A measured pulse track.
#[derive(Debug, Clone)]
pub struct Track {
    /// `(t, x_peak)` samples used in the fit (s, m).
    pub samples: Vec<(Real, Real)>,
    /// Fitted speed (m/s).
    pub speed: Real,
}

/// Shrinks a wave scene for quick runs: half the length, the same pulse.
fn quick(mut s: Scene) -> Scene {
    if let Body::Rect { width, spacing, .. } = &mut s.body {
        let n = (*width / *spacing).round();
        *width = ((n - 1.0) / 2.0).round() * *spacing + *spacing;
    }
    if let (Loading::Pulse(PulseSpec { centre, .. }), Body::Rect { width, .. }) =
        (&mut s.loading, &s.body)
    {
        *centre = -0.25 * *width;
    }
    s
}

/// The two wave scenes of `mode`: (plane wave, free strip).
pub fn wave_scenes(mode: Mode) -> (Scene, Scene) {
    let (a, b) = (scene(scenes::WAVE), scene(scenes::WAVE_STRIP));
    match mode {
        Mode::Full => (a, b),
        Mode::Quick => (quick(a), quick(b)),
    }
}

/// Runs `s` (a `Pulse` scene on a rectangle) and tracks the right-going peak.
pub fn track_pulse(s: &Scene) -> Track {
    let Loading::Pulse(PulseSpec { width, centre, .. }) = s.loading else {
        panic!("a wave scene has a Pulse loading")
    };
    let mut sim = Sim::from_scene(s).expect("a valid wave scene");
    let d = sim.derived().clone();
    let dx = d.spacing;
    let (nodes, _) = sim.body();
    let xmin = nodes
        .ref_pos
        .iter()
        .map(|p| p.x)
        .fold(Real::INFINITY, Real::min);
    let xmax = nodes
        .ref_pos
        .iter()
        .map(|p| p.x)
        .fold(Real::NEG_INFINITY, Real::max);
    let columns = ((xmax - xmin) / dx).round() as usize + 1;
    let column: Vec<usize> = nodes
        .ref_pos
        .iter()
        .map(|p| ((p.x - xmin) / dx).round() as usize)
        .collect();
    let mut count = vec![0.0; columns];
    for &c in &column {
        count[c] += 1.0;
    }
    // Sample often enough that the peak moves about a spacing between samples.
    let every = ((dx / (d.wave_speed * d.dt)).round() as u64).max(1);
    let (lo, hi) = (centre + 3.0 * width, xmax - 3.0 * width);
    let mut guess = centre;
    let mut samples = Vec::new();
    let mut mean = vec![0.0; columns];
    let cap = s.stop.max_steps;
    while sim.clock().step < cap {
        sim.run_steps(every);
        let t = sim.clock().time;
        let (nodes, _) = sim.body();
        mean.iter_mut().for_each(|m| *m = 0.0);
        for (v, &c) in nodes.vel.iter().zip(&column) {
            mean[c] += v.x;
        }
        // Search ahead of the last peak (the pulse only moves right), within a few widths.
        let from = (((guess - xmin) / dx).floor().max(0.0) as usize).min(columns - 1);
        let to = (((guess + 3.0 * width - xmin) / dx).ceil() as usize).min(columns - 1);
        let (mut best, mut k) = (Real::NEG_INFINITY, from);
        for c in from..=to {
            let v = mean[c] / count[c];
            if v > best {
                best = v;
                k = c;
            }
        }
        let mut x = xmin + k as Real * dx;
        if k > 0 && k + 1 < columns {
            let (a, b, c) = (mean[k - 1] / count[k - 1], best, mean[k + 1] / count[k + 1]);
            let den = a - 2.0 * b + c;
            if den < 0.0 {
                x += 0.5 * dx * (a - c) / den;
            }
        }
        guess = x;
        if x > hi {
            break;
        }
        if x >= lo {
            samples.push((t, x));
        }
    }
    let speed = line_fit(samples.iter().copied()).map_or(Real::NAN, |l| l.slope);
    Track { samples, speed }
}

/// Case 4.
pub fn wave_speed(mode: Mode) -> CaseReport {
    let (plane, strip) = wave_scenes(mode);
    wave_speed_case(&plane, &strip)
}

/// Case 4 on a plane-wave scene and a free-strip scene.
pub fn wave_speed_case(plane: &Scene, strip: &Scene) -> CaseReport {
    let mut r = CaseReport::new(
        4,
        "wave_speed",
        "Wave speed of a pulse in a long strip",
        &[
            "scenes/verification/wave.ron",
            "scenes/verification/wave_strip.ron",
        ],
    );
    let d = Derived::new(plane);
    let cp = d.wave_speed;
    let cb = d.bar_wave_speed;
    let a = track_pulse(plane);
    let b = track_pulse(strip);
    r.check(Check::new(
        "plane wave speed / sqrt(E/(ρ(1−ν²)))",
        a.speed / cp,
        1.0,
        Tolerance::Relative(0.05),
    ));
    r.check(Check::new(
        "free strip (bar) speed / sqrt(E/ρ)",
        b.speed / cb,
        1.0,
        Tolerance::Relative(0.05),
    ));
    r.check(Check::info(
        "plane wave vs family sqrt(C11/ρ)",
        a.speed / cp,
        d.family.c11_ratio.sqrt(),
    ));
    r.check(Check::info(
        "free strip vs family sqrt(E_family/ρ)",
        b.speed / cb,
        d.family.youngs_modulus_ratio.sqrt(),
    ));
    let describe = |s: &Scene| {
        let (nx, ny) = s.body.rect_cells().unwrap_or((0, 0));
        let w = match s.loading {
            Loading::Pulse(PulseSpec { width, .. }) => width / s.body.spacing(),
            _ => 0.0,
        };
        format!("{nx} × {ny} nodes, pulse half-width {w} dx")
    };
    r.note(format!(
        "plane wave: {}, {} samples, c = {:.1} m/s (c_p = {cp:.1} m/s); free strip: {}, {} samples, c = {:.1} m/s (c_bar = {cb:.1} m/s).",
        describe(plane),
        a.samples.len(),
        a.speed,
        describe(strip),
        b.samples.len(),
        b.speed
    ));
    let us = |t: Real| t * 1e6;
    let mm = |x: Real| x * 1e3;
    let line = |tr: &Track, c: Real| -> Vec<(Real, Real)> {
        match (tr.samples.first(), tr.samples.last()) {
            (Some(p), Some(q)) => vec![(us(p.0), mm(p.1)), (us(q.0), mm(p.1 + c * (q.0 - p.0)))],
            _ => Vec::new(),
        }
    };
    r.plot = Some(
        Chart::new(
            "Case 4: position of the pulse peak",
            "t (µs)",
            "x peak (mm)",
        )
        .with(Series::new(
            "plane wave, engine",
            a.samples.iter().map(|p| (us(p.0), mm(p.1))).collect(),
            Style::Markers,
        ))
        .with(Series::new(
            "slope sqrt(E/(ρ(1−ν²)))",
            line(&a, cp),
            Style::Dashed,
        ))
        .with(Series::new(
            "free strip, engine",
            b.samples.iter().map(|p| (us(p.0), mm(p.1))).collect(),
            Style::Markers,
        ))
        .with(Series::new("slope sqrt(E/ρ)", line(&b, cb), Style::Dashed)),
    );
    r
}
