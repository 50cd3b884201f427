//! The 3D physics core (src/dim3/): bodies and their bonds, the force loop, failure and the
//! velocity-Verlet step, each against a physical fact. The body-centred cubic lattice with partial
//! volumes at `h = 3.015·dx` is the 3D engine's choice (docs/LATTICE.md § A lattice for 3D); its
//! family's quadrature error sets the tolerances: `C11` 1.7% and `C12` 2.2% above the continuum's,
//! the crack energy 3.7% above it across a cube face (5.0% on average over planes, with a 2.6%
//! spread). docs/DIM3.md has the figures these tests print with `--nocapture`.

use std::f64::consts::PI;

use glam::{DMat3, DQuat, DVec3};
use perigrain::components::Precision;
use perigrain::dim3::{
    Body, BoxSpec, CubicLattice, Integrator, Material, POISSON_RATIO, Penny, SphereSpec,
    VolumeWeights, bond_forces_f32, break_bonds, cubic_family, kinetic_energy, lattice_time_step,
    sample_pennies, segment_crosses_penny, silling_askari_time_step, strain_energy,
    strain_energy_density, virial_stress,
};
use perigrain::discretize::{LengthLaw, Normal};
// The verification cases build on the same helpers: one copy, so the two cannot drift apart.
use perigrain::validation::dim3::{family_measures, odd_rotation, pulse_group_velocity};

const MATERIAL: Material = Material {
    youngs_modulus: 70e9,
    density: 2500.0,
    fracture_energy: 20.0,
};

const H: f64 = 3.015;
const DX: f64 = 1e-3;

fn cube(cubes: [u32; 3], periodic: [bool; 3]) -> Body {
    BoxSpec {
        cubes,
        spacing: DX,
        horizon_factor: H,
        lattice: CubicLattice::BodyCentred,
        periodic,
        material: MATERIAL,
    }
    .build()
}

fn sphere(nodes_per_diameter: u32, rotation: DQuat) -> Body {
    SphereSpec {
        diameter: f64::from(nodes_per_diameter) * DX,
        nodes_per_diameter,
        horizon_factor: H,
        lattice: CubicLattice::BodyCentred,
        rotation,
        material: MATERIAL,
    }
    .build()
}

/// The node nearest the body's centroid.
fn central_node(body: &Body) -> usize {
    let n = &body.nodes;
    let c = n.reference.iter().sum::<DVec3>() / n.len() as f64;
    (0..n.len())
        .min_by(|&a, &b| {
            (n.reference[a] - c)
                .length_squared()
                .total_cmp(&(n.reference[b] - c).length_squared())
        })
        .expect("a body has nodes")
}

fn set_uniform_strain(body: &mut Body, strain: DMat3) {
    let n = &mut body.nodes;
    for i in 0..n.len() {
        n.displacement[i] = strain * n.reference[i];
    }
    body.update_forces();
}

#[test]
fn bonds_are_symmetric_and_an_interior_node_has_the_whole_family() {
    let body = sphere(16, odd_rotation());
    let b = &body.bonds;
    let family = cubic_family(CubicLattice::BodyCentred, H, VolumeWeights::PartialVolume);
    let mut full_rows = 0;
    for i in 0..body.nodes.len() {
        for k in b.row(i) {
            let j = b.neighbour[k] as usize;
            let t = b.twin(i, k);
            assert_eq!(b.stiffness[k], b.stiffness[t], "both halves alike");
            assert_eq!(b.reference_vector(k), -b.reference_vector(t));
            let xi = body.nodes.reference[j] - body.nodes.reference[i];
            assert!((xi - b.reference_vector(k)).length() < 1e-12 * DX);
        }
        full_rows += usize::from(b.row(i).len() == family.len());
    }
    // Every node more than h + the cell's reach from the surface has all 180 members.
    let r_inner = 8.0 - H - 1.0;
    let inner = body
        .nodes
        .reference
        .iter()
        .filter(|x| x.length() < r_inner * DX)
        .count();
    assert!(
        full_rows >= inner,
        "{full_rows} full rows, {inner} inner nodes"
    );
    assert_eq!(family.len(), 180);
}

#[test]
fn a_sphere_holds_its_volume_in_nodes() {
    // One node per dx³: a sphere of 32 spacings across holds π/6·32³ = 17 157 nodes, to the
    // surface's discreteness (a shell a spacing thick is 19% of the volume; the count is well
    // within 2%).
    let body = sphere(32, DQuat::IDENTITY);
    let want = PI / 6.0 * 32f64.powi(3);
    let n = body.nodes.len() as f64;
    println!("32 nodes per diameter: {n} nodes, {want:.0} expected");
    assert!((n / want - 1.0).abs() < 0.02);
    // A turned lattice has the same sites (a ball about a site), turned.
    let turned = sphere(32, odd_rotation());
    assert_eq!(turned.nodes.len(), body.nodes.len());
    assert_eq!(turned.bonds.neighbour, body.bonds.neighbour);
    let r = odd_rotation();
    for (a, b) in turned.nodes.reference.iter().zip(&body.nodes.reference) {
        assert!((*a - r * *b).length() < 1e-15);
    }
}

#[test]
fn a_sphere_of_64_nodes_per_diameter_spawns_in_seconds() {
    // 137 483 nodes and 11.6 million bonds. The neighbours come from a lattice lookup, linear in
    // the bonds (about 1 s on 2 busy cores); a pairwise search would take minutes, so a generous
    // limit on a loaded machine still tells the two apart.
    let start = std::time::Instant::now();
    let body = sphere(64, odd_rotation());
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "64 nodes per diameter: {} nodes, {} bonds, spawned in {seconds:.2} s",
        body.nodes.len(),
        body.bonds.halves() / 2
    );
    assert!((body.nodes.len() as f64 / (PI / 6.0 * 64f64.powi(3)) - 1.0).abs() < 0.01);
    assert!(body.nodes.force.iter().all(|f| *f == DVec3::ZERO));
    assert!(seconds < 30.0);
}

#[test]
fn rigid_motions_stretch_no_bond() {
    // A translation changes no bond at all (the bond is built from displacement differences),
    // in either precision; a rotation by 40° of a turned sphere only to rounding: in f64 every
    // stretch within 1e-14 (the rounding of displacements 10 spacings long, over bonds of one)
    // and every force within the sum of its bonds' forces at that stretch; in f32 (the default)
    // every stretch within the f32 loop's own bound (`StretchError`: displacements rounded to
    // f32, over bonds of one spacing).
    for precision in [Precision::F32, Precision::F64] {
        let mut body = cube([6, 6, 6], [false; 3]);
        body.set_precision(precision);
        for u in &mut body.nodes.displacement {
            *u = DVec3::new(0.37, -1.1, 2.5) * DX;
        }
        body.update_forces();
        assert!(body.nodes.force.iter().all(|f| *f == DVec3::ZERO));
        assert!(body.nodes.max_stretch.iter().all(|s| *s == 0.0));
    }

    let mut body = sphere(16, odd_rotation());
    body.set_precision(Precision::F64);
    let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 40f64.to_radians());
    let shift = DVec3::new(3.0, -1.0, 0.5) * DX;
    let n = &mut body.nodes;
    for i in 0..n.len() {
        n.displacement[i] = q * n.reference[i] + shift - n.reference[i];
    }
    body.update_forces();
    let k_max = body.bonds.stiffness.iter().cloned().fold(0.0, f64::max);
    let s_max = body
        .nodes
        .max_stretch
        .iter()
        .map(|s| s.abs())
        .fold(0.0, f64::max);
    let f_max = body
        .nodes
        .force
        .iter()
        .map(|f| f.length())
        .fold(0.0, f64::max);
    println!(
        "rigid rotation: max |s| = {s_max:e}, max |f| = {:e} k",
        f_max / k_max
    );
    // |f| ≤ Σ_j k_j·|s_j| over the 180 bonds of a row.
    assert!(s_max < 1e-14);
    assert!(f_max < 180.0 * 1e-14 * k_max);

    let n = body.nodes.len();
    let (mut force, mut stretch) = (vec![DVec3::ZERO; n], vec![0.0; n]);
    let error = bond_forces_f32(
        &mut body.grid,
        &body.nodes.displacement,
        &body.bonds,
        f64::INFINITY,
        &mut force,
        &mut stretch,
    );
    let s_max = stretch.iter().map(|s| s.abs()).fold(0.0, f64::max);
    println!(
        "rigid rotation in f32: max |s| = {s_max:e} (bound {:e})",
        error.at(0.0)
    );
    assert!(s_max <= error.at(0.0));
}

#[test]
fn homogeneous_strain_stores_the_continuum_energy_to_the_quadrature_error() {
    // An interior node of a box under a uniform strain ε stores W = ½·C_ijkl·ε_ij·ε_kl. Against
    // the continuum (C11 = 6E/5, C12 = C44 = 2E/5) it is off by the family's quadrature error
    // (docs/LATTICE.md: C11 1.017 times the continuum's), which the family's own measures give
    // exactly: the body's node matches them to 1e-6 (the strain's second-order stretch, ε = 1e-6)
    // and the continuum within 3%.
    let m = family_measures();
    let mut body = cube([10, 10, 10], [false; 3]);
    let i = central_node(&body);
    assert_eq!(body.bonds.row(i).len(), 180, "an interior node");
    let eps = 1e-6;

    set_uniform_strain(&mut body, DMat3::from_diagonal(DVec3::new(eps, 0.0, 0.0)));
    let w = strain_energy_density(&body, i);
    let continuum = 0.5 * MATERIAL.c11() * eps * eps;
    println!("uniaxial strain: W/W_continuum = {:.5}", w / continuum);
    assert!(
        (w / continuum / m.c11 - 1.0).abs() < 1e-5,
        "{} {}",
        w / continuum,
        m.c11
    );
    assert!((w / continuum - 1.0).abs() < 0.03);

    // Simple shear u_x = γ·y: ε_xy = γ/2, W = ½·C44·γ².
    let mut shear = DMat3::ZERO;
    shear.y_axis.x = eps;
    set_uniform_strain(&mut body, shear);
    let w = strain_energy_density(&body, i);
    let continuum = 0.5 * MATERIAL.c12() * eps * eps;
    println!("simple shear: W/W_continuum = {:.5}", w / continuum);
    assert!(
        (w / continuum / (3.0 * m.c44) - 1.0).abs() < 1e-5,
        "{} {}",
        w / continuum,
        3.0 * m.c44
    );
    assert!((w / continuum - 1.0).abs() < 0.03);
}

#[test]
fn the_interior_stress_gives_e_and_nu_one_quarter() {
    // Uniaxial strain ε along x: the interior virial stress is σxx = C11·ε, σyy = σzz = C12·ε,
    // the shears nil. From them E = (C11 − C12)(C11 + 2C12)/(C11 + C12) and
    // ν = C12/(C11 + C12): the input E and 1/4 to the quadrature error (C11/(3·C12) = 0.995 on
    // this family: ν 0.4% above 1/4; E 1.5% above the input).
    let mut body = cube([10, 10, 10], [false; 3]);
    let i = central_node(&body);
    let eps = 1e-6;
    set_uniform_strain(&mut body, DMat3::from_diagonal(DVec3::new(eps, 0.0, 0.0)));
    let s = virial_stress(&body, i);
    let (c11, c12) = (s.x_axis.x / eps, s.y_axis.y / eps);
    assert!(
        (s.z_axis.z / eps / c12 - 1.0).abs() < 1e-9,
        "cubic symmetry"
    );
    assert!(s.y_axis.x.abs() < 1e-9 * s.x_axis.x && s.z_axis.x.abs() < 1e-9 * s.x_axis.x);
    let e = (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12);
    let nu = c12 / (c11 + c12);
    println!(
        "interior: C11/C11∞ = {:.5}, C12/C12∞ = {:.5}, E/E = {:.5}, ν = {nu:.5}",
        c11 / MATERIAL.c11(),
        c12 / MATERIAL.c12(),
        e / MATERIAL.youngs_modulus
    );
    assert!((nu - POISSON_RATIO).abs() < 0.01 * POISSON_RATIO);
    assert!((e / MATERIAL.youngs_modulus - 1.0).abs() < 0.03);

    // Uniaxial stress along x with that ν: the lateral stresses vanish and σxx/εxx is E.
    let strain = DMat3::from_diagonal(DVec3::new(eps, -nu * eps, -nu * eps));
    set_uniform_strain(&mut body, strain);
    let s = virial_stress(&body, i);
    assert!(s.y_axis.y.abs() < 1e-5 * s.x_axis.x);
    assert!((s.x_axis.x / eps / e - 1.0).abs() < 1e-5);
}

#[test]
fn pulling_a_box_apart_breaks_the_bonds_across_the_plane_and_releases_g() {
    // A slab periodic in x and y (8 × 8 cubes, 10.1 spacings), 8 cubes thick; its upper half
    // (above a plane between two layers of nodes) is pulled rigidly away in steps. Bonds within a
    // half never stretch, so exactly the bonds across the plane break, each at s0, releasing
    // ½·k·s0²·|ξ|. Per unit area that is the family's crack energy across (001), which the
    // periodic slab counts exactly: ½·c·s0²·V·Σ' w|ξ||ξ·n| over half the family. It is the
    // input G times the family's quadrature error for that plane (docs/LATTICE.md: the mean over
    // planes 1.050, spread 2.6%), so within 6%.
    let mut body = cube([8, 8, 8], [true, true, false]);
    let a = CubicLattice::BodyCentred.cube_edge() * DX;
    let plane = 4.0 * a - 0.25 * a;
    let s0 = body.critical_stretch;
    let upper: Vec<bool> = body.nodes.reference.iter().map(|x| x.z > plane).collect();
    let crosses = |body: &Body, i: usize, b: usize| {
        let z = body.nodes.reference[i].z;
        let zj = z + body.bonds.reference_vector(b).z;
        (z < plane) != (zj < plane)
    };
    let d_max = 0.02 * DX;
    let steps = 400;
    for k in 1..=steps {
        let d = d_max * f64::from(k) / f64::from(steps);
        for (u, up) in body.nodes.displacement.iter_mut().zip(&upper) {
            *u = if *up { DVec3::Z * d } else { DVec3::ZERO };
        }
        body.update_forces();
        break_bonds(&body.nodes, &mut body.bonds, s0);
    }
    let mut released = 0.0;
    let mut cut = 0;
    for i in 0..body.nodes.len() {
        for b in body.bonds.row(i) {
            assert_eq!(
                body.bonds.broken[b],
                crosses(&body, i, b),
                "node {i}, bond {b}: broken exactly when across the plane"
            );
            if body.bonds.broken[b] {
                cut += 1;
                // Each bond has two halves: half of ½·k·s0²·|ξ| each.
                released +=
                    0.25 * body.bonds.stiffness[b] * s0 * s0 * body.bonds.reference_length(b);
            }
        }
    }
    let size = BoxSpec {
        cubes: [8, 8, 8],
        spacing: DX,
        horizon_factor: H,
        lattice: CubicLattice::BodyCentred,
        periodic: [true, true, false],
        material: MATERIAL,
    }
    .size();
    let g = released / (size.x * size.y);
    let family = cubic_family(CubicLattice::BodyCentred, H, VolumeWeights::PartialVolume);
    let family_g: f64 = 0.25
        * body.micromodulus
        * s0
        * s0
        * DX.powi(3)
        * family
            .iter()
            .map(|(v, w)| w * v.length() * v.z.abs() * DX * DX)
            .sum::<f64>();
    println!(
        "cut {} bonds: G/G_input = {:.5}, the family's (001) crack energy {:.5}",
        cut / 2,
        g / MATERIAL.fracture_energy,
        family_g / MATERIAL.fracture_energy
    );
    assert!((g / family_g - 1.0).abs() < 1e-9);
    assert!((g / MATERIAL.fracture_energy - 1.0).abs() < 0.06);
}

/// A bar periodic across (6 × 6 cubes) and 220 cubes long holding a rightward plane pulse
/// `u_x = A·exp(−((x − x0)/w)²)`, `v_x = −c·∂u/∂x` (`c` the continuum's P-wave speed), 60
/// spacings from its left end.
fn pulse_bar(w: f64) -> Body {
    let mut body = cube([220, 6, 6], [false, true, true]);
    let c = MATERIAL.p_wave_speed();
    let (x0, amp) = (60.0 * DX, 1e-6 * DX);
    let n = &mut body.nodes;
    for i in 0..n.len() {
        let z = (n.reference[i].x - x0) / w;
        let g = amp * (-z * z).exp();
        n.displacement[i] = DVec3::X * g;
        n.velocity[i] = DVec3::X * (c * 2.0 * z / w * g);
    }
    body.update_forces();
    body
}

#[test]
fn damping_takes_the_energy_at_its_rate() {
    // A damping force −γ·m·v takes the power 2γ times the kinetic energy, which in a travelling
    // wave is half the energy (to the lattice's dispersion, a per cent here): the pulse's energy
    // decays as exp(−γ·t). With γ·T = 0.1 over the run the ratio to it is within 3e-3 (the
    // dispersion's share, 1e-3, the integrator's, 6e-5, and the damping's explicit kicks,
    // O(γ·dt) = 1e-3 of the decay).
    let mut body = pulse_bar(12.0 * DX);
    let stable = Integrator::stable(&body, 0.8);
    let steps = 90;
    let t = f64::from(steps) * stable.dt;
    let integrator = Integrator {
        damping: 0.1 / t,
        ..stable
    };
    let e0 = strain_energy(&body) + kinetic_energy(&body);
    for _ in 0..steps {
        integrator.step(&mut body);
    }
    let ratio = (strain_energy(&body) + kinetic_energy(&body)) / e0;
    println!(
        "damped pulse: E/E0 = {ratio:.6}, exp(−γT) = {:.6}",
        (-0.1f64).exp()
    );
    assert!((ratio / (-0.1f64).exp() - 1.0).abs() < 3e-3);
}

#[test]
fn a_pulse_runs_down_a_bar_at_the_p_wave_speed() {
    // A bar periodic across (6 × 6 cubes, 7.6 spacings) and 220 cubes (277 spacings) long is in
    // uniaxial strain: a plane pulse u_x = A·exp(−((x − x0)/w)²), launched rightward
    // (v_x = −c·∂u/∂x), runs at the long-wave speed sqrt(C11/ρ) of the family, 0.86% above the
    // continuum's (C11 1.017 times), less the lattice's dispersion at the pulse's wavelengths
    // (w = 12 spacings, 4 horizons) and plus the integrator's (leapfrog makes short waves
    // faster). Its energy centroid, timed between a third of the run and its end (150
    // spacings), moves within 3% of the continuum's P-wave speed, and within 0.1% of the group
    // velocity that the family's and the integrator's dispersion relations give the pulse (to
    // the centroid's timing; 2e-5 measured). The run keeps its energy to the integrator's
    // oscillation, at most (Ω·dt)²/8 ≈ 4e-3 for the pulse's shortest waves (Ω·dt ≈ 0.18) and
    // far less over its spectrum: within 1e-3.
    let w = 12.0 * DX;
    let mut body = pulse_bar(w);
    let c = MATERIAL.p_wave_speed();
    let integrator = Integrator::stable(&body, 0.8);
    let e0 = strain_energy(&body) + kinetic_energy(&body);
    let travel = 150.0 * DX;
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
    let mut marks = Vec::new();
    for k in 1..=total {
        integrator.step(&mut body);
        if k == total / 3 || k == total {
            marks.push((f64::from(k) * integrator.dt, centroid(&body)));
        }
    }
    let speed = (marks[1].1 - marks[0].1) / (marks[1].0 - marks[0].0);
    let predicted = pulse_group_velocity(&body, w, integrator.dt);
    let energy = (strain_energy(&body) + kinetic_energy(&body)) / e0;
    let m = family_measures();
    println!(
        "{total} steps of {:.3e} s: pulse speed / sqrt(C11/ρ) = {:.5}, the dispersion relations' \
         {:.5}, the family's long-wave speed {:.5}; E/E0 = {energy:.6}",
        integrator.dt,
        speed / c,
        predicted / c,
        m.c11.sqrt()
    );
    assert!((speed / c - 1.0).abs() < 0.03);
    assert!((speed / predicted - 1.0).abs() < 1e-3);
    assert!((energy - 1.0).abs() < 1e-3);
    assert!(body.bonds.broken.iter().all(|b| !b));
}

/// A box of 8 cubes a side set vibrating by a field of every wavelength (a hash of the node's
/// index), so that the lattice's fastest modes are in it.
fn rough_box() -> Body {
    let mut body = cube([8, 8, 8], [false; 3]);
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

/// The largest `|E/E0 − 1|` in each third of `steps` undamped steps.
fn energy_error(mut body: Body, integrator: Integrator, steps: usize) -> [f64; 3] {
    let e0 = strain_energy(&body) + kinetic_energy(&body);
    let mut worst = [0.0f64; 3];
    for k in 0..steps {
        integrator.step(&mut body);
        let e = strain_energy(&body) + kinetic_energy(&body);
        let third = &mut worst[k * 3 / steps];
        *third = third.max((e / e0 - 1.0).abs());
    }
    worst
}

#[test]
fn the_lattice_limit_is_the_stable_step_and_the_silling_askari_bound_is_below_it() {
    // Leapfrog is stable while ω_max·dt < 2. Below the lattice's limit (0.95 of it) a free body
    // shaken at every wavelength keeps its energy: the error oscillates (of order (ω·dt)² for
    // its fastest modes) and does not grow, the last third of 1 500 steps within 1.2 times the
    // first (at ω·dt near 2 leapfrog's energy error is of order 1). Above it (1.1 times) the
    // fastest modes grow: the energy passes 100 times its start within 300 steps (until the
    // bonds break). The Silling–Askari bound is below the limit, as its derivation says.
    let body = rough_box();
    let limit = lattice_time_step(&body);
    let bound = silling_askari_time_step(&body.nodes, &body.bonds);
    let stable = energy_error(
        body.clone(),
        Integrator {
            dt: 0.95 * limit,
            damping: 0.0,
        },
        1500,
    );
    let unstable = energy_error(
        body,
        Integrator {
            dt: 1.1 * limit,
            damping: 0.0,
        },
        300,
    );
    println!(
        "lattice limit {limit:.4e} s, {:.3} times the Silling–Askari bound; energy error by \
         thirds at 0.95 of it {stable:?}, at 1.1 of it {unstable:?}",
        limit / bound
    );
    assert!(limit > bound);
    assert!(stable[2] < 1.2 * stable[0] && stable.iter().all(|w| *w < 1.0));
    assert!(unstable.iter().any(|w| *w > 100.0));
}

fn run_deterministic(threads: usize) -> Body {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let mut body = sphere(16, odd_rotation());
        let law = LengthLaw::Normal {
            mean: 0.3,
            std: 0.05,
        };
        let ratio = Normal {
            mean: 0.2,
            std: 0.05,
        };
        let pennies = sample_pennies(1.0, 20.0, &law, &ratio, 16.0 * DX, 7);
        assert!(body.weaken(&pennies) > 0);
        // A radial burst fast enough to break bonds within the run.
        let v0 = 20.0 * body.critical_stretch * MATERIAL.p_wave_speed();
        let n = &mut body.nodes;
        for i in 0..n.len() {
            n.velocity[i] = n.reference[i] / (8.0 * DX) * v0;
        }
        let integrator = Integrator {
            damping: 1e4,
            ..Integrator::stable(&body, 0.8)
        };
        for _ in 0..60 {
            integrator.step(&mut body);
        }
        body
    })
}

#[test]
fn a_run_is_the_same_bits_on_one_and_two_threads() {
    let one = run_deterministic(1);
    let two = run_deterministic(2);
    let broken = one.bonds.broken.iter().filter(|b| **b).count() / 2;
    println!("{broken} bonds broken in 60 steps");
    assert!(broken > 1000, "the run breaks bonds");
    assert_eq!(one.bonds.broken, two.bonds.broken);
    let bits = |v: &[DVec3]| -> Vec<[u64; 3]> {
        v.iter().map(|x| x.to_array().map(f64::to_bits)).collect()
    };
    assert_eq!(bits(&one.nodes.displacement), bits(&two.nodes.displacement));
    assert_eq!(bits(&one.nodes.velocity), bits(&two.nodes.velocity));
    assert_eq!(bits(&one.nodes.force), bits(&two.nodes.force));
}

#[test]
fn a_penny_weakens_exactly_the_bonds_across_it() {
    // Against a brute-force pass over every pair of nodes within the family's reach: a bond is
    // weakened iff the segment between its nodes crosses a penny, by the smallest ratio of those
    // it crosses. Two pennies overlap, so some bonds cross both.
    let mut body = sphere(20, odd_rotation());
    let pennies = [
        Penny {
            centre: DVec3::new(0.4, -0.3, 0.2) * DX,
            normal: DVec3::new(0.2, 0.3, 1.0),
            radius: 5.0 * DX,
            modulus_ratio: 0.3,
        },
        Penny {
            centre: DVec3::new(1.0, 0.5, -0.7) * DX,
            normal: DVec3::new(1.0, -0.4, 0.1),
            radius: 4.0 * DX,
            modulus_ratio: 0.0,
        },
    ];
    let before = body.bonds.stiffness.clone();
    let weakened = body.weaken(&pennies);
    let n = &body.nodes;
    let reach = body.bonds.length.iter().cloned().fold(0.0, f64::max);
    let (mut pairs, mut crossing, mut both) = (0usize, 0usize, 0usize);
    for i in 0..n.len() {
        let mut row: Vec<usize> = body.bonds.row(i).collect();
        row.sort_by_key(|&b| body.bonds.neighbour[b]);
        for j in i + 1..n.len() {
            let (p, q) = (n.reference[i], n.reference[j]);
            if (q - p).length() > reach * (1.0 + 1e-12) {
                continue;
            }
            let Some(&b) = row.iter().find(|&&b| body.bonds.neighbour[b] as usize == j) else {
                continue;
            };
            pairs += 1;
            let ratios: Vec<f64> = pennies
                .iter()
                .filter(|d| segment_crosses_penny(p, q, d))
                .map(|d| d.modulus_ratio)
                .collect();
            let want = ratios.iter().cloned().fold(1.0, f64::min);
            crossing += usize::from(!ratios.is_empty());
            both += usize::from(ratios.len() == 2);
            assert_eq!(body.bonds.stiffness[b], before[b] * want, "bond {i}–{j}");
            let t = body.bonds.twin(i, b);
            assert_eq!(body.bonds.stiffness[t], body.bonds.stiffness[b]);
        }
    }
    println!("{pairs} bonds, {crossing} across a penny ({both} across both), {weakened} weakened");
    assert_eq!(pairs * 2, body.bonds.halves());
    assert_eq!(weakened, crossing);
    assert!(both > 0);
}
