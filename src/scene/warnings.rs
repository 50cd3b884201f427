//! Warnings: scenes that are valid but unlikely to measure what their user wants. Printed by
//! `perigrain check` and, before stepping, by `perigrain run`; never an error.

use super::{Body, Defects, Derived, Scene};

/// Loading time under which a test cannot be quasi-static, in wave transit times `D/c`.
const MIN_LOADING_TRANSITS: f64 = 10.0;

/// Largest particle diameter (m) that is not taken for a unit mix-up: the engine's particles
/// are grains and pebbles (the reference disk is 10 mm); a diameter above a metre is far more
/// often millimetres written as metres than a boulder.
pub const MAX_PLAUSIBLE_DIAMETER: f64 = 1.0;

/// Frames of a movie (`output.movie`) above which a scene is warned about: a viewer plays 200
/// frames in 16 s, and until the run ends each frame keeps a byte per node on disk.
pub const MAX_MOVIE_FRAMES: u64 = 200;
/// The movie's frame rate (frames per second), as `src/output/movie.rs` writes it.
const MOVIE_FPS: f64 = 12.5;

/// The warnings of `scene`, whose derived quantities are `d`.
pub fn warnings(scene: &Scene, d: &Derived) -> Vec<String> {
    let mut out = Vec::new();
    out.extend(movie_warning(scene, d));
    if let Body::Disk { diameter, .. } = scene.body
        && diameter > MAX_PLAUSIBLE_DIAMETER
    {
        out.push(format!(
            "the disk's diameter is {diameter} m, above {MAX_PLAUSIBLE_DIAMETER} m: scene units are SI (metres); a diameter in mm or cm would be written as 0.01, not 10"
        ));
    }
    out.extend(defect_warnings(scene, d));
    if let Some(t) = d.loading_time
        && t / d.transit_time < MIN_LOADING_TRANSITS
    {
        out.push(format!(
            "the loading time ({:.1} wave transit times at the final speed) is under {MIN_LOADING_TRANSITS}; the test is unlikely to be quasi-static: lower the speed",
            t / d.transit_time
        ));
    }
    out.extend(
        scene
            .loading
            .spec()
            .warnings(&d.figures(scene), d.loading_time),
    );
    out
}

/// A movie of more than [`MAX_MOVIE_FRAMES`] frames over the estimated test length (or the step
/// cap, for a loading without an estimate). The frames are what the scene asks for: the run
/// writes them all.
fn movie_warning(scene: &Scene, d: &Derived) -> Option<String> {
    let every = scene.output.movie?;
    let (steps, what) = match super::estimate_duration(scene, d) {
        Some(e) => (
            e.steps.min(scene.stop.max_steps),
            "the estimated test length",
        ),
        None => (
            scene.stop.max_steps,
            "the step cap (no estimate for this loading)",
        ),
    };
    let frames = steps / every.max(1) + 1;
    (frames > MAX_MOVIE_FRAMES).then(|| {
        let disk = (frames * scene.footprint().nodes) as f64 / 1e6;
        format!(
            "`output.movie: Some({every})` makes about {frames} frames over {what}, {steps} steps (more than {MAX_MOVIE_FRAMES}): {:.0} s of movie, and {disk:.0} MB of frames on disk (a byte per node and frame) until the run ends; `Some({})` would make about 100",
            frames as f64 / MOVIE_FPS,
            steps.div_ceil(100).max(1)
        )
    })
}

/// Defects longer than the particle, and defects too short to be cracks on this grid. The
/// defects are the run's own (the same draw of the scene's seed).
fn defect_warnings(scene: &Scene, d: &Derived) -> Vec<String> {
    let mut out = Vec::new();
    if matches!(scene.defects, Defects::None) {
        return out;
    }
    let size = scene.body.size();
    let lengths: Vec<f64> = crate::discretize::sample_defects(&scene.defects, size, scene.seed)
        .iter()
        .map(|s| (s.b - s.a).length())
        .collect();
    let n = lengths.len();
    let what = match scene.body {
        Body::Disk { .. } => "the disk's diameter",
        Body::Rect { .. } => "the body's longer side",
    };
    let long = lengths.iter().filter(|&&l| l > size).count();
    if long > 0 {
        out.push(format!(
            "{long} of {n} defects are longer than {what} ({size} m): a defect is a microcrack inside the particle; check the lengths (`length_over_d0` is in units of D0, `List` ends in metres)"
        ));
    }
    let (dx, h) = (d.spacing, d.horizon);
    let short: Vec<f64> = lengths.iter().copied().filter(|&l| l < h).collect();
    if !short.is_empty() {
        let below_dx = short.iter().filter(|&&l| l < dx).count();
        let mean = short.iter().sum::<f64>() / short.len() as f64;
        out.push(format!(
            "{} of {n} defects are shorter than the horizon h ({below_dx} of them shorter than the grid spacing dx), mean length {mean:.3e} m = {:.2} dx = {:.2} h: they weaken the few bonds that cross them rather than act as cracks; refine the grid (nodes_per_diameter) to resolve them",
            short.len(),
            mean / dx,
            mean / h
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DampingSpec, DefectSpec, LengthLaw, Normal, OrientationLaw};

    const BASE: &str = include_str!("../../tests/scenes/ok/small_intact.ron");

    fn base() -> Scene {
        crate::scene::from_str(BASE).expect("a valid scene")
    }

    fn of(scene: &Scene) -> Vec<String> {
        warnings(scene, &Derived::new(scene))
    }

    fn list(lengths: &[f64]) -> Defects {
        Defects::List(
            lengths
                .iter()
                .map(|&l| DefectSpec {
                    a: (-0.5 * l, 1e-4),
                    b: (0.5 * l, 1e-4),
                    modulus_ratio: 0.2,
                })
                .collect(),
        )
    }

    #[test]
    fn the_shipped_scenes_warn_only_where_they_should() {
        for text in [
            include_str!("../../scenes/brazilian.ron"),
            include_str!("../../scenes/brazilian_intact.ron"),
            BASE,
        ] {
            let s = crate::scene::from_str(text).expect("a valid scene");
            assert_eq!(of(&s), Vec::<String>::new(), "{}", s.name);
        }
        // The impact scene's 64 nodes per diameter do not resolve the reference defects
        // (0.35 mm = 2.27 dx, 0.57 h at 4.015 dx): that warning is its only one.
        let s = crate::scene::from_str(include_str!("../../scenes/impact.ron")).unwrap();
        let w = of(&s);
        assert!(
            w.len() == 1 && w[0].starts_with("97 of 97 defects are shorter than the horizon"),
            "{w:?}"
        );
    }

    #[test]
    fn a_movie_of_too_many_frames_is_flagged() {
        let mut s = crate::scene::from_str(include_str!("../../scenes/brazilian.ron")).unwrap();
        s.output.movie = Some(100);
        assert_eq!(of(&s), Vec::<String>::new());
        s.output.movie = Some(10);
        let w = of(&s);
        assert!(
            w.len() == 1
                && w[0].starts_with("`output.movie: Some(10)` makes about 508 frames")
                && w[0].contains("the estimated test length"),
            "{w:?}"
        );
    }

    #[test]
    fn defects_longer_than_the_disk_are_counted() {
        // D = 10 mm, dx = 0.3125 mm: two of three defects are longer than the diameter.
        let mut s = base();
        s.defects = list(&[0.002, 0.011, 0.03]);
        let w = of(&s);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("2 of 3 defects are longer than the disk's diameter"),
            "{w:?}"
        );
    }

    #[test]
    fn a_diameter_above_a_metre_looks_like_a_unit_mix_up() {
        let mut s = base();
        s.body = Body::Disk {
            diameter: 10.0,
            nodes_per_diameter: 32,
            lattice: None,
            horizon_factor: Some(3.015),
            horizon: None,
            grid_rotation: 0.0,
            defect_tip_ramp: 0.0,
        };
        s.material.fracture = crate::scene::Fracture::CriticalStretch(1e-3);
        let w = of(&s);
        assert!(
            w.iter()
                .any(|m| m.contains("diameter is 10 m") && m.contains("SI")),
            "{w:?}"
        );
        s.body = Body::Disk {
            diameter: 1.0,
            nodes_per_diameter: 32,
            lattice: None,
            horizon_factor: Some(3.015),
            horizon: None,
            grid_rotation: 0.0,
            defect_tip_ramp: 0.0,
        };
        assert!(!of(&s).iter().any(|m| m.contains("SI")));
    }

    #[test]
    fn damping_in_an_impact_is_flagged() {
        let mut s = crate::scene::from_str(include_str!("../../scenes/impact.ron")).unwrap();
        s.damping = DampingSpec { ratio: 0.02 };
        let w = of(&s);
        assert_eq!(
            w.iter().filter(|m| m.contains("damping")).count(),
            1,
            "{w:?}"
        );
        assert!(
            w.iter()
                .any(|m| m.contains("damping is on (ratio 0.02) in an impact")),
            "{w:?}"
        );
    }

    #[test]
    fn defects_below_the_horizon_are_counted_against_dx_and_h() {
        // dx = 0.3125 mm, h = 0.942 mm: 0.2 mm is below dx, 0.6 mm below h, 2 mm neither.
        let mut s = base();
        s.defects = list(&[0.0002, 0.0006, 0.002]);
        let w = of(&s);
        assert_eq!(w.len(), 1, "{w:?}");
        let mean = 0.0004;
        let want = format!(
            "2 of 3 defects are shorter than the horizon h (1 of them shorter than the grid spacing dx), mean length {mean:.3e} m = {:.2} dx = {:.2} h",
            mean / 3.125e-4,
            mean / (3.015 * 3.125e-4)
        );
        assert!(w[0].starts_with(&want), "{w:?}\n{want}");
        // A random population is judged on its own draw: at D/D0 = 10 the reference lengths
        // (0.035 D0 = 0.0035 D) are a tenth of a spacing at 32 nodes per diameter.
        s.defects = Defects::Random {
            d_over_d0: 10.0,
            count_at_d0: 1.0,
            length_over_d0: LengthLaw::Normal {
                mean: 0.035,
                std: 0.005,
            },
            modulus_ratio: Normal {
                mean: 0.2,
                std: 0.005,
            },
            orientation: OrientationLaw::Uniform,
            rotation: 0.0,
        };
        let w = of(&s);
        assert!(
            w.iter().any(|m| m.contains("shorter than the horizon")),
            "{w:?}"
        );
    }
}
