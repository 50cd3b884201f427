//! Cases 11–17: the 3D engine (`src/dim3/`) against the same physical facts as the 2D cases,
//! on the body-centred cubic lattice at the horizon of `scenes/sphere.ron` (3.015 spacings),
//! whose family's quadrature error sets the tolerances (docs/LATTICE.md § A lattice for 3D:
//! `C11` 1.7% and `C12` 2.2% above the continuum's, the crack energy 3.7% above it across a cube
//! face, 5.0% on average over planes).
//!
//! | case | checks |
//! |---|---|
//! | 11 [`youngs_modulus_3d`] | `E` and `ν` of the interior under uniform strains, on the lattice's axes and turned |
//! | 12 [`wave_speed_3d`] | speed of a plane pulse down a bar vs `sqrt(C11/ρ)` and the dispersion relations |
//! | 13 [`energy_3d`] | energy of an undamped free box shaken at every wavelength; blow-up above the limit |
//! | 14 [`fracture_energy_3d`] | energy released pulling a slab apart across a plane vs `G` |
//! | 15 [`elastic_sphere_3d`] | centre stress of the elastic sphere between plates vs `2.8·F/(π·D²)` |
//! | 16 [`orientation_3d`] | stiffness and centre stress of the sphere between plates, lattice on its axes vs turned |
//! | 17 [`quasi_static_3d`] | peak force of the defect-free sphere, plate speed halved and damping added |

use glam::{DMat3, DQuat, DVec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::dim3::scene::{Body3, Defects3, Loading3, Orientation3, Scene3D};
use crate::dim3::verify::{ElasticSphere, elastic_sphere};
use crate::dim3::{
    Body, BoxSpec, CubicLattice, FamilyMeasures, Integrator, Material, POISSON_RATIO, SphereSpec,
    VolumeWeights, break_bonds, cubic_family, cubic_members, kinetic_energy, lattice_time_step,
    measure_family, strain_energy, strain_energy_density, virial_stress,
};
use crate::dim3::{End3, Sim3};

use super::{CaseReport, Chart, Check, Mode, Series, Style, Tolerance};

/// The 3D scene the sphere cases start from (`scenes/sphere.ron`).
pub const SPHERE: &str = include_str!("../../scenes/sphere.ron");

const SPHERE_FILE: &str = "scenes/sphere.ron";

/// The shipped sphere scene.
///
/// # Panics
/// If it does not parse (a test guards it).
pub fn sphere_scene() -> Scene3D {
    crate::dim3::scene::from_str(SPHERE).unwrap_or_else(|e| panic!("scenes/sphere.ron: {e}"))
}

/// The shipped sphere at `nodes_per_diameter` and `orientation`.
pub fn sphere_at(nodes_per_diameter: u32, orientation: Orientation3) -> Scene3D {
    let mut s = sphere_scene();
    let Body3::Sphere {
        nodes_per_diameter: n,
        orientation: o,
        ..
    } = &mut s.body;
    *n = nodes_per_diameter;
    *o = orientation;
    s
}

/// The material of the box and bar cases: the sphere's glass.
fn material() -> Material {
    let m = sphere_scene().material;
    Material {
        youngs_modulus: m.youngs_modulus,
        density: m.density,
        fracture_energy: m.fracture_energy,
    }
}

/// The spacing of the box and bar cases (m); the physics is scale-free.
const DX: f64 = 1e-3;

fn horizon_factor() -> f64 {
    let Body3::Sphere { horizon_factor, .. } = sphere_scene().body;
    horizon_factor
}

fn box_body(cubes: [u32; 3], periodic: [bool; 3]) -> Body {
    box_spec(cubes, periodic).build()
}

fn box_spec(cubes: [u32; 3], periodic: [bool; 3]) -> BoxSpec {
    BoxSpec {
        cubes,
        spacing: DX,
        horizon_factor: horizon_factor(),
        lattice: CubicLattice::BodyCentred,
        periodic,
        material: material(),
    }
}

/// The family's measures (src/dim3/family.rs), the lattice's exact quadrature.
pub fn family_measures() -> FamilyMeasures {
    let h = horizon_factor();
    let family = cubic_family(CubicLattice::BodyCentred, h, VolumeWeights::PartialVolume);
    measure_family(&cubic_members(&family), h)
}

/// A rotation off every symmetry of the lattice (the one `tests/dim3_core.rs` turns by).
pub fn odd_rotation() -> DQuat {
    DQuat::from_axis_angle(DVec3::new(0.3, -0.5, 0.81).normalize(), 0.7)
}

/// A rotation uniform over all orientations (Shoemake), from `seed`.
fn random_rotation(seed: u64) -> DQuat {
    use rand::RngExt;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    )
    .normalize()
}

// ---------------------------------------------------------------------------------------------
// Case 11

/// The elastic moduli of a body's interior along the world axes, from uniform strains.
#[derive(Debug, Clone, Copy)]
pub struct InteriorModuli {
    /// Young's modulus along x, y, z (Pa): `1/S_ii` of the compliance.
    pub youngs: [f64; 3],
    /// Poisson's ratios `−S_ij/S_ii` for the six ordered pairs (xy, xz, yx, yz, zx, zy).
    pub poisson: [f64; 6],
    /// Interior nodes averaged.
    pub nodes: usize,
}

/// Voigt strain `k` (xx, yy, zz, yz, xz, xy; engineering shears) of size `eps`.
fn voigt_strain(k: usize, eps: f64) -> DMat3 {
    let mut m = [[0.0; 3]; 3];
    match k {
        0..=2 => m[k][k] = eps,
        _ => {
            let (a, b) = [(1, 2), (0, 2), (0, 1)][k - 3];
            m[a][b] = 0.5 * eps;
            m[b][a] = 0.5 * eps;
        }
    }
    DMat3::from_cols_array_2d(&m)
}

fn voigt_stress(s: DMat3) -> [f64; 6] {
    let a = s.to_cols_array_2d();
    [a[0][0], a[1][1], a[2][2], a[1][2], a[0][2], a[0][1]]
}

/// The inverse of a 6×6 matrix by Gauss–Jordan elimination with partial pivoting.
fn invert6(mut a: [[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut inv = [[0.0; 6]; 6];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..6 {
        let p = (c..6)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for k in 0..6 {
            a[c][k] /= d;
            inv[c][k] /= d;
        }
        for r in 0..6 {
            if r != c {
                let f = a[r][c];
                for k in 0..6 {
                    a[r][k] -= f * a[c][k];
                    inv[r][k] -= f * inv[c][k];
                }
            }
        }
    }
    inv
}

/// `E` and `ν` along the world axes of `body`'s interior (nodes with the whole family, more than
/// a horizon and a spacing inside): the mean virial stress under each of the six uniform strains
/// gives the stiffness `C`, whose inverse `S` is the compliance of uniaxial stress.
pub fn interior_moduli(body: &mut Body) -> InteriorModuli {
    let full = (0..body.nodes.len())
        .map(|i| body.bonds.row(i).len())
        .max()
        .unwrap_or(0);
    let c0 = body.nodes.reference.iter().sum::<DVec3>() / body.nodes.len() as f64;
    let radius = body
        .nodes
        .reference
        .iter()
        .map(|x| (*x - c0).abs().max_element())
        .fold(0.0, f64::max);
    let reach = radius - body.horizon - body.spacing;
    let interior: Vec<usize> = (0..body.nodes.len())
        .filter(|&i| {
            body.bonds.row(i).len() == full && (body.nodes.reference[i] - c0).length() < reach
        })
        .collect();
    let eps = 1e-6;
    // Column k of C is the stress of strain k.
    let mut columns = [[0.0; 6]; 6];
    for (k, column) in columns.iter_mut().enumerate() {
        let strain = voigt_strain(k, eps);
        let n = &mut body.nodes;
        for i in 0..n.len() {
            n.displacement[i] = strain * n.reference[i];
        }
        let sum = interior
            .iter()
            .fold(DMat3::ZERO, |m, &i| m + virial_stress(body, i));
        let s = voigt_stress(sum * (1.0 / interior.len() as f64));
        for (c, v) in column.iter_mut().zip(s) {
            *c = v / eps;
        }
    }
    let c: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|k| columns[k][r]));
    for u in &mut body.nodes.displacement {
        *u = DVec3::ZERO;
    }
    let s = invert6(c);
    InteriorModuli {
        youngs: [1.0 / s[0][0], 1.0 / s[1][1], 1.0 / s[2][2]],
        poisson: [
            -s[0][1] / s[0][0],
            -s[0][2] / s[0][0],
            -s[1][0] / s[1][1],
            -s[1][2] / s[1][1],
            -s[2][0] / s[2][2],
            -s[2][1] / s[2][2],
        ],
        nodes: interior.len(),
    }
}

/// Case 11: Young's modulus and Poisson's ratio of the 3D lattice, on its axes and turned.
pub fn youngs_modulus_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        11,
        "youngs_modulus_3d",
        "3D: Young's modulus and Poisson's ratio of the interior, lattice on its axes and turned",
        &[SPHERE_FILE],
    );
    let (across, rotations): (u32, Vec<(String, DQuat)>) = match mode {
        Mode::Quick => (
            16,
            vec![
                ("axes".into(), DQuat::IDENTITY),
                ("turned".into(), odd_rotation()),
            ],
        ),
        Mode::Full => {
            let mut v = vec![
                ("axes".to_string(), DQuat::IDENTITY),
                ("turned".into(), odd_rotation()),
            ];
            v.extend((1..=4).map(|k| (format!("random {k}"), random_rotation(k))));
            (24, v)
        }
    };
    let m = family_measures();
    let mat = material();
    let e_in = mat.youngs_modulus;
    let mut all_e = Vec::new();
    let mut chart = Vec::new();
    for (name, q) in &rotations {
        let mut body = SphereSpec {
            diameter: f64::from(across) * DX,
            nodes_per_diameter: across,
            horizon_factor: horizon_factor(),
            lattice: CubicLattice::BodyCentred,
            rotation: *q,
            material: mat,
        }
        .build();
        let im = interior_moduli(&mut body);
        let nu_mean = im.poisson.iter().sum::<f64>() / 6.0;
        let nu_worst = im
            .poisson
            .iter()
            .copied()
            .max_by(|a, b| {
                (a - POISSON_RATIO)
                    .abs()
                    .total_cmp(&(b - POISSON_RATIO).abs())
            })
            .unwrap_or(f64::NAN);
        // E within 3% of the input: the family's quadrature puts it 1.5% above along the axes
        // (docs/LATTICE.md) and turns it by less than its spread (0.8%).
        r.check(Check::new(
            format!("{name}: E_x / E"),
            im.youngs[0] / e_in,
            1.0,
            Tolerance::Relative(0.03),
        ));
        // ν: 1/4 to the quadrature's isotropy error, C11/(3·C12) = 0.995 (0.4% on ν).
        r.check(Check::new(
            format!("{name}: ν (farthest of the six from 1/4)"),
            nu_worst,
            POISSON_RATIO,
            Tolerance::Relative(0.01),
        ));
        if *name == "axes" {
            // On its axes the interior is the family's quadrature exactly (to the strain's
            // second-order stretch, ε = 1e-6, and rounding).
            r.check(Check::new(
                "axes: E_x vs the family's E along its axis",
                im.youngs[0] / e_in,
                m.young_axis,
                Tolerance::Relative(1e-4),
            ));
        }
        r.note(format!(
            "{name}: {} interior nodes of a sphere of {across} nodes per diameter; E/E = {:.5}, {:.5}, {:.5} along x, y, z; ν mean {nu_mean:.5}, from {:.5} to {:.5}",
            im.nodes,
            im.youngs[0] / e_in,
            im.youngs[1] / e_in,
            im.youngs[2] / e_in,
            im.poisson.iter().copied().fold(f64::INFINITY, f64::min),
            im.poisson.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ));
        for (k, e) in im.youngs.iter().enumerate() {
            chart.push((all_e.len() as f64 + 1.0, e / e_in));
            let _ = k;
            all_e.push(e / e_in);
        }
    }
    let max = all_e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = all_e.iter().copied().fold(f64::INFINITY, f64::min);
    let mean = all_e.iter().sum::<f64>() / all_e.len() as f64;
    // The directions measured are some of all directions: their spread cannot exceed the
    // family's over every direction (measure_family), up to the linearization's 1e-5.
    r.check(Check::new(
        "spread of E over the directions measured, (max − min)/mean",
        (max - min) / mean,
        m.young_spread + 1e-5,
        Tolerance::Below,
    ));
    r.check(Check::info(
        "the family's E: spread over all directions",
        m.young_spread,
        0.0,
    ));
    r.note(format!(
        "The body's bonds and virial stress (src/dim3/energy.rs) under six uniform strains (ε = 1e-6) give the interior's stiffness C; its inverse S is the compliance of uniaxial stress: E = 1/S_ii, ν = −S_ij/S_ii along the world axes. The family: E along its axis {:.5}·E, C11 {:.5}, C12 {:.5} of the continuum's, C11/(3·C12) = {:.5}, E varying by {:.2}% over all directions.",
        m.young_axis,
        m.c11,
        m.c12,
        m.isotropy_ratio,
        100.0 * m.young_spread
    ));
    r.plot = Some(
        Chart::new(
            "Case 11: Young's modulus of the 3D interior by direction",
            "direction (x, y, z of each orientation)",
            "E / E input",
        )
        .with(Series::new("engine", chart.clone(), Style::Markers))
        .with(Series::new(
            "family along its axis",
            vec![
                (0.5, m.young_axis),
                (all_e.len() as f64 + 0.5, m.young_axis),
            ],
            Style::Dashed,
        )),
    );
    r
}

// ---------------------------------------------------------------------------------------------
// Case 12

/// The speed of the energy of a plane pulse `u_x = A·exp(−((x − x0)/w)²)` along x in the body's
/// infinite lattice, stepped by leapfrog at `dt`: the mean group velocity of its waves, weighted
/// by their energy `∝ Ω²·exp(−q²w²/2)`. `Ω(q)` is the dispersion relation of longitudinal waves
/// along a cube axis, `m·Ω² = Σ_j k_j/|ξ_j|·n_x²·(1 − cos q·ξ_x)`, and leapfrog turns it into
/// `sin(ω·dt/2) = Ω·dt/2`, whose group velocity is `1/cos(ω·dt/2)` times the lattice's.
pub fn pulse_group_velocity(body: &Body, w: f64, dt: f64) -> f64 {
    let b = &body.bonds;
    let dx = body.spacing;
    let k = body.micromodulus * dx.powi(6);
    let mass = body.nodes.mass[0];
    let big_omega = |q: f64| -> f64 {
        let sum: f64 = (0..b.members.len())
            .map(|m| {
                let v = b.members[m];
                let nx = v.x / b.length[m];
                k * b.weight[m] / b.length[m] * nx * nx * (1.0 - (q * v.x).cos())
            })
            .sum();
        (sum / mass).sqrt()
    };
    let omega = |q: f64| 2.0 / dt * (0.5 * dt * big_omega(q)).asin();
    let (mut num, mut den) = (0.0, 0.0);
    let dq = 1e-3 / w;
    for i in 1..6000 {
        let q = f64::from(i) * dq;
        let weight = big_omega(q).powi(2) * (-0.5 * q * q * w * w).exp();
        num += weight * (omega(q + 0.5 * dq) - omega(q - 0.5 * dq)) / dq;
        den += weight;
    }
    num / den
}

/// What [`pulse_run`] measured.
#[derive(Debug, Clone)]
pub struct PulseRun {
    /// `(t, x)` of the energy centroid (s, m).
    pub samples: Vec<(f64, f64)>,
    /// Speed of the centroid from a third of the run to its end (m/s).
    pub speed: f64,
    /// The dispersion relations' prediction (m/s).
    pub predicted: f64,
    /// Energy at the end over the start.
    pub energy_ratio: f64,
    /// Nodes, steps.
    pub nodes: usize,
    /// Steps run.
    pub steps: u32,
}

/// A bar periodic across (6 × 6 cubes) and `cubes` long holding a rightward plane pulse of
/// half-width `w` 60 spacings from its left end, run until it has moved `travel` at the
/// continuum's P-wave speed, at 0.8 of the lattice's stable step.
pub fn pulse_run(cubes: u32, w: f64, travel: f64) -> PulseRun {
    let mut body = box_body([cubes, 6, 6], [false, true, true]);
    let c = body.material.p_wave_speed();
    let (x0, amp) = (60.0 * DX, 1e-6 * DX);
    let n = &mut body.nodes;
    for i in 0..n.len() {
        let z = (n.reference[i].x - x0) / w;
        let g = amp * (-z * z).exp();
        n.displacement[i] = DVec3::X * g;
        n.velocity[i] = DVec3::X * (c * 2.0 * z / w * g);
    }
    body.update_forces();
    let integrator = Integrator::stable(&body, 0.8);
    let e0 = strain_energy(&body) + kinetic_energy(&body);
    let total = (travel / c / integrator.dt).ceil() as u32;
    let centroid = |body: &Body| {
        let n = &body.nodes;
        let (mut sum, mut weight) = (0.0, 0.0);
        for i in 0..n.len() {
            let e = 0.5 * n.mass[i] * n.velocity[i].length_squared()
                + strain_energy_density(body, i) * n.volume[i];
            sum += e * n.reference[i].x;
            weight += e;
        }
        sum / weight
    };
    let mut samples = vec![(0.0, centroid(&body))];
    let mut marks = Vec::new();
    let every = (total / 12).max(1);
    for k in 1..=total {
        integrator.step(&mut body);
        let t = f64::from(k) * integrator.dt;
        let mark = k == total / 3 || k == total;
        if mark || k.is_multiple_of(every) {
            let x = centroid(&body);
            samples.push((t, x));
            if mark {
                marks.push((t, x));
            }
        }
    }
    let speed = (marks[1].1 - marks[0].1) / (marks[1].0 - marks[0].0);
    PulseRun {
        samples,
        speed,
        predicted: pulse_group_velocity(&body, w, integrator.dt),
        energy_ratio: (strain_energy(&body) + kinetic_energy(&body)) / e0,
        nodes: body.nodes.len(),
        steps: total,
    }
}

/// Case 12: the P-wave speed of a pulse down a bar.
pub fn wave_speed_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        12,
        "wave_speed_3d",
        "3D: P-wave speed of a plane pulse down a bar",
        &[],
    );
    // (bar length in cubes, pulse half-width in spacings, travel in spacings)
    let runs: &[(u32, f64, f64)] = match mode {
        Mode::Quick => &[(220, 12.0, 150.0)],
        Mode::Full => &[(220, 12.0, 150.0), (300, 8.0, 200.0), (400, 16.0, 260.0)],
    };
    let mat = material();
    let c = mat.p_wave_speed();
    let m = family_measures();
    let mut chart = Chart::new("Case 12: energy centroid of the pulse", "t (µs)", "x (mm)");
    for &(cubes, w, travel) in runs {
        let p = pulse_run(cubes, w * DX, travel * DX);
        let tag = format!("w = {w} dx");
        // Within 3% of the continuum's: the family's long-wave speed is 0.86% above it
        // (C11 1.017 times), the lattice's dispersion at these wavelengths takes some of it
        // back, leapfrog's adds a little.
        r.check(Check::new(
            format!("{tag}: speed / sqrt(C11/ρ) continuum"),
            p.speed / c,
            1.0,
            Tolerance::Relative(0.03),
        ));
        // Within 0.1% of what the family's and the integrator's dispersion relations give the
        // pulse's spectrum (the centroid's timing: 2e-5 measured in tests/dim3_core.rs).
        r.check(Check::new(
            format!("{tag}: speed / the dispersion relations' group velocity"),
            p.speed / p.predicted,
            1.0,
            Tolerance::Relative(1e-3),
        ));
        // Energy kept to the integrator's oscillation, (Ω·dt)²/8 ≈ 4e-3 for the pulse's shortest
        // waves and far less over its spectrum.
        r.check(Check::new(
            format!("{tag}: E/E0 at the end"),
            p.energy_ratio,
            1.0,
            Tolerance::Absolute(1e-3),
        ));
        r.check(Check::info(
            format!("{tag}: the family's long-wave speed sqrt(C11_family/C11)"),
            p.speed / c,
            m.c11.sqrt(),
        ));
        r.note(format!(
            "{tag}: a bar of {cubes} × 6 × 6 cubes ({} nodes, periodic across: uniaxial strain), {} steps at 0.8 of the lattice's limit; centroid speed {:.1} m/s, predicted {:.1} m/s, continuum sqrt(C11/ρ) = {c:.1} m/s, family {:.1} m/s",
            p.nodes,
            p.steps,
            p.speed,
            p.predicted,
            c * m.c11.sqrt()
        ));
        let us = |t: f64| t * 1e6;
        let mm = |x: f64| x * 1e3;
        chart = chart.with(Series::new(
            format!("engine, {tag}"),
            p.samples.iter().map(|s| (us(s.0), mm(s.1))).collect(),
            Style::Markers,
        ));
        if let (Some(a), Some(b)) = (p.samples.first(), p.samples.last()) {
            chart = chart.with(Series::new(
                format!("slope sqrt(C11/ρ), {tag}"),
                vec![(us(a.0), mm(a.1)), (us(b.0), mm(a.1 + c * (b.0 - a.0)))],
                Style::Dashed,
            ));
        }
    }
    r.plot = Some(chart);
    r
}

// ---------------------------------------------------------------------------------------------
// Case 13

/// A free box of `cubes` a side set vibrating by a field of every wavelength (a hash of the
/// node's index), so that the lattice's fastest modes are in it.
pub fn rough_box(cubes: u32) -> Body {
    let mut body = box_body([cubes; 3], [false; 3]);
    for (i, u) in body.nodes.displacement.iter_mut().enumerate() {
        let h = |k: u64| {
            let x = (i as u64 * 3 + k).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        *u = DVec3::new(h(0), h(1), h(2)) * 1e-7 * DX;
    }
    body.update_forces();
    body
}

/// `E/E0` after each of `steps` undamped steps of `body` at `safety` of its lattice limit.
pub fn energy_history(mut body: Body, safety: f64, steps: usize) -> Vec<f64> {
    let integrator = Integrator {
        dt: safety * lattice_time_step(&body),
        damping: 0.0,
    };
    let e0 = strain_energy(&body) + kinetic_energy(&body);
    (0..steps)
        .map(|_| {
            integrator.step(&mut body);
            (strain_energy(&body) + kinetic_energy(&body)) / e0
        })
        .collect()
}

/// Case 13: energy of the undamped 3D step.
pub fn energy_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        13,
        "energy_3d",
        "3D: energy of an undamped free box shaken at every wavelength",
        &[],
    );
    let (cubes, steps) = match mode {
        Mode::Quick => (6, 1200),
        Mode::Full => (10, 6000),
    };
    let body = rough_box(cubes);
    let safety = 0.5;
    let h = energy_history(body.clone(), safety, steps);
    let third = |k: usize| {
        let part = &h[k * steps / 3..(k + 1) * steps / 3];
        part.iter().sum::<f64>() / part.len() as f64
    };
    let worst = h.iter().map(|e| (e - 1.0).abs()).fold(0.0, f64::max);
    // Velocity Verlet on a linear system keeps a modified energy exactly; the energy itself
    // oscillates about it within (Ω·dt/2)²/(1 − (Ω·dt/2)²) of a mode's, at most s²/(1 − s²)
    // = 1/3 at s = 0.5 of the limit (Ω_max·dt = 2s), whatever the number of steps.
    r.check(Check::new(
        format!("largest |E/E0 − 1| over {steps} steps at 0.5 of the limit"),
        worst,
        safety * safety / (1.0 - safety * safety),
        Tolerance::Below,
    ));
    // No drift: the mean of the energy over the last third of the run is the first third's.
    let drift = third(2) - third(0);
    r.check(Check::new(
        "drift: mean E/E0, last third − first third",
        drift,
        0.0,
        Tolerance::Absolute(1e-3),
    ));
    // Above the limit (1.1 times) the fastest modes grow without bound: 100 times the energy
    // within 300 steps.
    let blow = energy_history(body.clone(), 1.1, 300);
    let peak = blow
        .iter()
        .copied()
        .filter(|e| e.is_finite())
        .fold(0.0, f64::max);
    r.check(Check::new(
        "largest E/E0 within 300 steps at 1.1 of the limit",
        peak,
        100.0,
        Tolerance::Above,
    ));
    r.note(format!(
        "a free box of {cubes} cubes a side ({} nodes), displaced by a hash of each node's index (every wavelength, the lattice's fastest modes included), stepped undamped at 0.5 of the lattice's limit ({:.3e} s, what the scenes use); energy error by thirds {:.2e}, {:.2e}, {:.2e} (mean E/E0 − 1)",
        body.nodes.len(),
        lattice_time_step(&body),
        third(0) - 1.0,
        third(1) - 1.0,
        third(2) - 1.0
    ));
    let every = (steps / 400).max(1);
    r.plot = Some(
        Chart::new(
            "Case 13: energy of the undamped free box at 0.5 of the limit",
            "step",
            "E / E0",
        )
        .with(Series::new(
            "engine",
            h.iter()
                .enumerate()
                .step_by(every)
                .map(|(k, e)| ((k + 1) as f64, *e))
                .collect(),
            Style::Line,
        )),
    );
    r
}

// ---------------------------------------------------------------------------------------------
// Case 14

/// What [`pull_apart`] measured.
#[derive(Debug, Clone, Copy)]
pub struct PullApart {
    /// Energy released per unit area (J/m²).
    pub g: f64,
    /// The family's crack energy across the plane (J/m²).
    pub family_g: f64,
    /// Bonds broken.
    pub cut: usize,
    /// Bonds broken that do not cross the plane, and bonds across it left intact.
    pub wrong: usize,
}

/// A slab periodic in x and y, `cubes` thick, its upper half (above a plane between two layers
/// of nodes) pulled rigidly away in `increments`: the bonds across the plane break, each at
/// `s0`, releasing `½·k·s0²·|ξ|`.
pub fn pull_apart(cubes: u32, increments: u32) -> PullApart {
    let spec = box_spec([cubes; 3], [true, true, false]);
    let mut body = spec.build();
    let a = CubicLattice::BodyCentred.cube_edge() * DX;
    let plane = f64::from(cubes / 2) * a - 0.25 * a;
    let s0 = body.critical_stretch;
    let upper: Vec<bool> = body.nodes.reference.iter().map(|x| x.z > plane).collect();
    let d_max = 0.02 * DX;
    for k in 1..=increments {
        let d = d_max * f64::from(k) / f64::from(increments);
        for (u, up) in body.nodes.displacement.iter_mut().zip(&upper) {
            *u = if *up { DVec3::Z * d } else { DVec3::ZERO };
        }
        body.update_forces();
        break_bonds(&body.nodes, &mut body.bonds, s0);
    }
    let (mut released, mut cut, mut wrong) = (0.0, 0, 0);
    for i in 0..body.nodes.len() {
        let z = body.nodes.reference[i].z;
        for b in body.bonds.row(i) {
            let zj = z + body.bonds.reference_vector(b).z;
            let crosses = (z < plane) != (zj < plane);
            wrong += usize::from(body.bonds.broken[b] != crosses);
            if body.bonds.broken[b] {
                cut += 1;
                released +=
                    0.25 * body.bonds.stiffness[b] * s0 * s0 * body.bonds.reference_length(b);
            }
        }
    }
    let size = spec.size();
    let h = horizon_factor();
    let family = cubic_family(CubicLattice::BodyCentred, h, VolumeWeights::PartialVolume);
    let family_g = 0.25
        * body.micromodulus
        * s0
        * s0
        * DX.powi(3)
        * family
            .iter()
            .map(|(v, w)| w * v.length() * v.z.abs() * DX * DX)
            .sum::<f64>();
    PullApart {
        g: released / (size.x * size.y),
        family_g,
        cut: cut / 2,
        wrong: wrong / 2,
    }
}

/// Case 14: the energy to pull a slab apart across a plane.
pub fn fracture_energy_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        14,
        "fracture_energy_3d",
        "3D: energy released pulling a slab apart across a plane",
        &[],
    );
    let (cubes, increments) = match mode {
        Mode::Quick => (8, 200),
        Mode::Full => (12, 800),
    };
    let p = pull_apart(cubes, increments);
    let g = material().fracture_energy;
    let m = family_measures();
    r.check(Check::new(
        "bonds broken that do not cross the plane, or across it intact",
        p.wrong as f64,
        0.0,
        Tolerance::Absolute(0.0),
    ));
    // The periodic slab counts the family's crack energy across (001) exactly.
    r.check(Check::new(
        "G released / the family's crack energy across (001)",
        p.g / p.family_g,
        1.0,
        Tolerance::Relative(1e-9),
    ));
    // Against the input G, the family's quadrature error for that plane (3.7%; 5.0% on average
    // over planes with a 2.6% spread): within 6%.
    r.check(Check::new(
        "G released / G input",
        p.g / g,
        1.0,
        Tolerance::Relative(0.06),
    ));
    r.check(Check::info(
        "the family's crack energy, mean over planes / G",
        m.crack_energy,
        1.0,
    ));
    r.check(Check::info(
        "the family's crack energy, spread over planes",
        m.crack_energy_spread,
        0.0,
    ));
    r.note(format!(
        "a slab of {cubes} cubes a side, periodic in x and y; its upper half pulled rigidly along z in {increments} increments to 0.02 dx, bonds broken past s0 = {:.3e} after each; {} bonds cut",
        box_spec([cubes; 3], [true, true, false]).build().critical_stretch,
        p.cut
    ));
    r
}

// ---------------------------------------------------------------------------------------------
// Cases 15–16

fn lateral(e: &ElasticSphere) -> (f64, f64, f64) {
    let c = e.centre_stress;
    (c.x_axis.x, c.y_axis.y, c.z_axis.z)
}

/// Case 15: centre stress of the elastic sphere between plates.
pub fn elastic_sphere_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        15,
        "elastic_sphere_3d",
        "3D: centre stress of the elastic sphere between plates vs 2.8F/(πD²)",
        &[SPHERE_FILE],
    );
    let runs: &[(u32, f64)] = match mode {
        Mode::Quick => &[(24, 0.002)],
        Mode::Full => &[(24, 0.002), (32, 0.002), (40, 0.003)],
    };
    let mut points = Vec::new();
    for &(across, travel) in runs {
        let s = sphere_at(across, Orientation3::Random);
        let e = elastic_sphere(&s, travel * s.diameter());
        let (xx, yy, zz) = lateral(&e);
        let tag = format!("{across} n/D");
        for (name, v) in [("σxx", xx), ("σyy", yy)] {
            // Against the measure's 1: 15%, the measure's own rounding (Hiramatsu and Oka's
            // 0.9/d² over ν = 0.2–0.3) and the few nodes a plate touches.
            r.check(Check::new(
                format!("{tag}: centre {name} / (2.8F/(πD²))"),
                v,
                1.0,
                Tolerance::Relative(0.15),
            ));
            // Against what this engine gives at 24–40 nodes per diameter (0.92–0.95 with the
            // plates on the sphere's outline, scene version 2; 0.85–0.90 on the lattice's,
            // version 1: docs/DIM3.md): a change of the engine's elastic response by more than
            // 0.05 of the measure.
            r.check(Check::new(
                format!("{tag}: centre {name} vs the engine's 0.92–0.95"),
                v,
                0.935,
                Tolerance::Absolute(0.05),
            ));
        }
        // Along the load the centre is in compression, several times the lateral tension.
        r.check(Check::new(
            format!("{tag}: centre σzz / (2.8F/(πD²)) (along the load)"),
            zz,
            -3.0,
            Tolerance::Below,
        ));
        let [a, b] = e.plate_forces;
        r.check(Check::new(
            format!("{tag}: plates' forces agree, |F1 − F2|/F1"),
            (a - b).abs() / a,
            2e-3,
            Tolerance::Below,
        ));
        r.note(format!(
            "{tag}, travel {travel} D: plates {a:.2} and {b:.2} N ({} and {} nodes touching), {} steps; centre ({} nodes) σ/(2.8F/(πD²)) = {xx:.4}, {yy:.4}, {zz:.3}",
            e.contacts[0], e.contacts[1], e.steps, e.centre_nodes
        ));
        points.push((f64::from(across), 0.5 * (xx + yy)));
    }
    r.note(
        "The strength measure σ = 2.8F/(πD²) = 0.891F/D² is Hiramatsu and Oka's rounding of the centre's tensile stress under two opposite point loads over ν = 0.2–0.3; it is an idealization (point loads, continuum), so 1 is the expected value only to its own precision. This engine's sphere gives 0.92–0.95 of it at 24–40 nodes per diameter with the plates on the sphere's outline (0.85–0.90 on the lattice's, scene version 1; docs/DIM3.md), whatever the travel: hence two bands, ±15% about the measure (what it claims) and ±0.05 about the engine's 0.935 (what would notice a change of the elastic response). The sphere is the shipped one, defect-free and unbreakable, the lattice turned at random, held until the plates agree (src/dim3/verify.rs).",
    );
    r.plot = Some(
        Chart::new(
            "Case 15: centre tension of the elastic sphere",
            "nodes per diameter",
            "lateral centre stress / (2.8F/(πD²))",
        )
        .with(Series::new(
            "engine (mean of xx, yy)",
            points.clone(),
            Style::Markers,
        ))
        .with(Series::new(
            "Hiramatsu–Oka measure",
            vec![(20.0, 1.0), (44.0, 1.0)],
            Style::Dashed,
        )),
    );
    r
}

/// Case 16: the sphere between plates with its lattice on its axes and turned.
pub fn orientation_3d(mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        16,
        "orientation_3d",
        "3D: the elastic sphere between plates, lattice on its axes vs turned",
        &[SPHERE_FILE],
    );
    let (across, travel, turned): (u32, f64, Vec<Orientation3>) = match mode {
        Mode::Quick => (
            16,
            0.01,
            vec![
                Orientation3::Random,
                Orientation3::Euler(40.1, -23.7, 61.3),
                Orientation3::Euler(12.0, 71.0, -33.0),
                Orientation3::Euler(45.0, 35.264, 0.0),
            ],
        ),
        Mode::Full => (
            24,
            0.01,
            vec![
                Orientation3::Random,
                Orientation3::Euler(40.1, -23.7, 61.3),
                Orientation3::Euler(12.0, 71.0, -33.0),
                Orientation3::Euler(45.0, 35.264, 0.0),
            ],
        ),
    };
    let run = |o: Orientation3| {
        let s = sphere_at(across, o);
        let e = elastic_sphere(&s, travel * s.diameter());
        let (xx, yy, _) = lateral(&e);
        (
            e,
            0.5 * (e.plate_forces[0] + e.plate_forces[1]),
            0.5 * (xx + yy),
        )
    };
    let (ea, fa, sa) = run(Orientation3::Axes);
    r.note(format!(
        "axes: F = {fa:.2} N ({} and {} nodes touching), centre lateral σ/(2.8F/(πD²)) = {sa:.4}, {} steps",
        ea.contacts[0], ea.contacts[1], ea.steps
    ));
    for o in turned {
        let (e, f, s) = run(o);
        let tag = match o {
            Orientation3::Random => "random (seed 1)".to_string(),
            Orientation3::Euler(x, y, z) => format!("Euler ({x}, {y}, {z})°"),
            Orientation3::Axes => "axes".into(),
        };
        r.check(Check::info(
            format!("{tag}: F at travel {travel} D / F on the axes"),
            f / fa,
            1.0,
        ));
        r.check(Check::info(
            format!("{tag}: centre lateral stress per 2.8F/(πD²) / on the axes"),
            s / sa,
            1.0,
        ));
        let c = e.centre_stress;
        r.note(format!(
            "{tag}: F = {f:.2} N ({} and {} nodes touching), centre lateral σ/(2.8F/(πD²)) = {s:.4} (xx {:.4} yy {:.4} zz {:.3}), {} steps",
            e.contacts[0], e.contacts[1], c.x_axis.x, c.y_axis.y, c.z_axis.z, e.steps
        ));
    }
    r.note(format!(
        "the shipped sphere at {across} nodes per diameter, defect-free and unbreakable, closed by {travel} D and held (src/dim3/verify.rs)."
    ));
    r
}

/// The defect-free sphere crushed to its peak: (peak force, steps, how it ended).
fn crush(scene: &Scene3D) -> (f64, u64, End3) {
    let mut sim = Sim3::new(scene);
    let end = sim.run_with(u64::MAX, |_| {});
    (sim.test().peak, sim.test().step, end)
}

/// Case 17: the peak force of the defect-free sphere between plates, with the plate speed halved
/// and with light damping added: a quasi-static test does not depend on either.
pub fn quasi_static_3d(_mode: Mode) -> CaseReport {
    let mut r = CaseReport::new(
        17,
        "quasi_static_3d",
        "3D: peak force of the defect-free sphere, plate speed halved and damping added",
        &[SPHERE_FILE],
    );
    // One size in both modes: at 16 nodes per diameter the halved speed moved the peak by −4.0%
    // (1 140 steps to it), at 24 by −2.7% (2 510 steps; both with the lattice's outline as the
    // contact), so a quicker size would judge the resolution, not the rate (docs/VERIFICATION.md
    // § The 3D cases).
    let across = 24;
    // The turns of case 16. One turn's ratios scatter by about 2% from turn to turn (the sphere
    // at 0.05 damping: +0.7%, +3.1%, +2.1%, −1.3%), so the check is on their mean: what a study
    // of randomly turned spheres sees.
    let turns = [
        Orientation3::Axes,
        Orientation3::Euler(40.1, -23.7, 61.3),
        Orientation3::Euler(12.0, 71.0, -33.0),
        Orientation3::Euler(45.0, 35.264, 0.0),
    ];
    let mut ratios = [Vec::new(), Vec::new()];
    let mut plate_speed = 0.0;
    for turn in turns {
        let mut base = sphere_at(across, turn);
        base.defects = Defects3::None;
        let Loading3::Plates { plate_speed: v } = base.loading else {
            unreachable!("the shipped sphere is crushed between plates")
        };
        plate_speed = v;
        let mut slow = base.clone();
        slow.loading = Loading3::Plates {
            plate_speed: 0.5 * plate_speed,
        };
        let mut damped = base.clone();
        damped.damping.ratio = 0.05;
        let (f0, n0, e0) = crush(&base);
        let mut line =
            format!("{turn:?}: undamped at {plate_speed} m/s {f0:.2} N after {n0} steps ({e0:?})");
        for (k, scene) in [&slow, &damped].into_iter().enumerate() {
            let (f, n, end) = crush(scene);
            ratios[k].push(f / f0);
            line += &format!(
                "; {} {f:.2} N after {n} steps ({end:?})",
                ["speed halved", "damping 0.05"][k]
            );
        }
        r.note(line);
    }
    r.note(format!(
        "{across} nodes per diameter, defect-free, the four turns of case 16 (src/dim3/verify.rs)."
    ));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (k, tag) in ["plate speed halved", "damping ratio 0.05"]
        .into_iter()
        .enumerate()
    {
        // The 2D case's 3%: the loading takes thousands of steps against a wave transit of
        // tens, so what is left is the contact's and the failure's own rate dependence.
        r.check(Check::new(
            format!("{tag}: peak / undamped peak at {plate_speed} m/s, mean of 4 turns"),
            mean(&ratios[k]),
            1.0,
            Tolerance::Relative(0.03),
        ));
    }
    let points: Vec<(f64, f64)> = std::iter::once((plate_speed, 1.0))
        .chain(ratios[0].iter().map(|&q| (0.5 * plate_speed, q)))
        .collect();
    r.plot = Some(
        Chart::new(
            "Case 17: peak force of the defect-free sphere against the plate speed",
            "plate speed (m/s)",
            "peak / peak at the scene's speed",
        )
        .with(Series::new("engine", points, Style::Markers))
        .with(Series::new(
            "rate-independent",
            vec![(0.2, 1.0), (0.55, 1.0)],
            Style::Dashed,
        )),
    );
    r
}
