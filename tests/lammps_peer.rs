//! Peer check against LAMMPS's peridynamics package (`pair_style peri/pmb`): the same
//! elastic wave in the same one-layer slab, run by both codes, must give the same displacement and
//! velocity of every node. Not part of the default test run (it needs `lmp` on the PATH):
//!
//! ```sh
//! cargo test --release --test lammps_peer -- --ignored --nocapture
//! ```
//!
//! See `tests/peers/README.md`. LAMMPS's PMB bond force is `c·s·V_j` times a partial-volume
//! weight for the bonds within half a spacing of the horizon, with per-atom mass density; the
//! engine solves the same discrete equations with `edge_weights: Linear`, `c_LAMMPS = c/dx` (its
//! atoms have the volume `dx³`, the engine's nodes `dx²` per unit thickness) and the same time
//! step. With the engine's `f64` force loop (`precision: F64`, the default here) what remains is the
//! order of floating-point sums and the `f32` storage of the bond stiffness (relative 6e-8): the
//! displacements and velocities must agree to 1e-6 of their largest value (measured after 500
//! steps: 1.5e-8 and 1.1e-7). `PERIGRAIN_PEER_PRECISION=F32` runs the engine's default `f32` loop,
//! judged at 1e-5 and 1e-4 (measured: 3.3e-7 and 2.9e-5: `f32` sums of bond forces that nearly
//! cancel).

use std::path::Path;
use std::process::Command;

use perigrain::prelude::*;

/// Relative agreement required of the displacement and velocity fields, `f64` engine loop.
const TOLERANCE_F64: (f64, f64) = (1e-6, 1e-6);
/// The same with the engine's `f32` loop.
const TOLERANCE_F32: (f64, f64) = (1e-5, 1e-4);

fn scene(nx: u32, ny: u32, dx: f64, w: f64, dt: f64, steps: u64, precision: &str) -> Scene {
    let text = format!(
        "Scene(version: 1, name: \"lammps_peer\",
            body: Rect(width: {}, height: {}, spacing: {dx:e}, horizon_factor: 3.015),
            material: (youngs_modulus: 70e9, density: 2500.0, fracture: CriticalStretch(0.5),
                       edge_weights: Linear),
            loading: Pulse(velocity: 1.0, width: {w:e}, centre: 0.0),
            contact: (stiffness: 0.0), damping: (ratio: 0.0), time_step: Fixed({dt:e}),
            stop: (force_below_peak_fraction: None, max_steps: {steps}), precision: {precision})",
        f64::from(nx) * dx,
        f64::from(ny) * dx,
    );
    perigrain::scene::from_str(&text).unwrap()
}

#[test]
#[ignore = "needs LAMMPS (lmp) on the PATH"]
fn elastic_wave_in_a_one_layer_slab_matches_lammps_peri_pmb() {
    if Command::new("lmp").arg("-h").output().is_err() {
        eprintln!("lmp not found: skipped (install with `apt-get install -y lammps`)");
        return;
    }
    let steps: u64 = std::env::var("PERIGRAIN_PEER_STEPS").map_or(500, |s| s.parse().unwrap());
    let (nx, ny, dx, w, dt) = (201, 21, 1e-4, 2e-3, 1e-8);
    // `PERIGRAIN_PEER_PRECISION=F32` runs the engine's default f32 force loop instead.
    let precision = std::env::var("PERIGRAIN_PEER_PRECISION").unwrap_or_else(|_| "F64".into());
    let s = scene(nx, ny, dx, w, dt, steps, &precision);
    let mut sim = Sim::from_scene(&s).unwrap();
    let c = sim.derived().micromodulus;
    sim.run_steps(steps);
    assert_eq!(sim.clock().step, steps);

    let dir = std::env::temp_dir().join(format!("perigrain-lammps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peers/in.lammps_wave");
    let dump = dir.join("dump.wave");
    let vars = [
        ("nx", nx.to_string()),
        ("ny", ny.to_string()),
        ("dx", format!("{dx:e}")),
        ("c", format!("{:.17e}", c / dx)),
        ("rho", "2500.0".into()),
        ("v0", "1.0".into()),
        ("w", format!("{w:e}")),
        ("x0", "0.0".into()),
        ("dt", format!("{dt:e}")),
        ("steps", steps.to_string()),
        ("dump", dump.display().to_string()),
    ];
    let mut cmd = Command::new("lmp");
    cmd.current_dir(&dir)
        .arg("-in")
        .arg(&input)
        .args(["-log", "none", "-nocite", "-screen", "none"]);
    for (k, v) in &vars {
        cmd.args(["-var", k, v]);
    }
    let out = cmd.output().expect("lmp runs");
    assert!(
        out.status.success(),
        "lmp failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The last snapshot of the dump: id x y dx dy vx vy.
    let text = std::fs::read_to_string(&dump).unwrap();
    let last = text.rfind("ITEM: TIMESTEP").unwrap();
    let rows: Vec<[f64; 6]> = text[last..]
        .lines()
        .skip(9)
        .map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect();
    let mut q = sim.world.try_query::<&Lattice>().unwrap();
    let lattice = q.iter(&sim.world).next().unwrap();
    let (nodes, _) = sim.body();
    assert_eq!(rows.len(), nodes.len(), "both codes have the same nodes");
    let (mut du, mut umax, mut dv, mut vmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for r in &rows {
        let (x0, y0) = (r[0] - r[2], r[1] - r[3]);
        let i = lattice
            .node_at((x0 / dx).round() as i32, (y0 / dx).round() as i32)
            .expect("a LAMMPS atom on the engine's grid") as usize;
        let u = nodes.pos[i] - nodes.ref_pos[i];
        let v = nodes.vel[i];
        du = du.max((u - Vector::new(r[2], r[3])).length());
        dv = dv.max((v - Vector::new(r[4], r[5])).length());
        umax = umax.max(u.length());
        vmax = vmax.max(v.length());
    }
    eprintln!(
        "{precision} force loop, after {steps} steps: max |u| = {umax:.4e} m, max |Δu| = {du:.3e} m ({:.2e} relative); \
         max |v| = {vmax:.4e} m/s, max |Δv| = {dv:.3e} m/s ({:.2e} relative)",
        du / umax,
        dv / vmax
    );
    let (tu, tv) = if precision == "F32" {
        TOLERANCE_F32
    } else {
        TOLERANCE_F64
    };
    assert!(du / umax < tu && dv / vmax < tv);
    let _ = std::fs::remove_dir_all(&dir);
}
