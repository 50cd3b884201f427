//! `summary.json`: the figures of one test.

use std::path::Path;

use serde::Serialize;

use crate::analysis::TestResults;
use crate::sim::Sim;

/// The figures of one test, as written to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// `"ok"`, or `"failed"` after a numerical failure.
    pub status: String,
    /// Details of a failure.
    pub failure: Option<String>,
    /// Nodes.
    pub node_count: usize,
    /// Bonds, each counted once.
    pub bond_count: usize,
    /// Time step (s).
    pub dt: f64,
    /// Stability limit (s).
    pub dt_critical: f64,
    /// Steps run.
    pub steps: u64,
    /// Peak plate force (N per m of thickness).
    pub peak_force: f64,
    /// Plate travel at the peak (m).
    pub peak_displacement: f64,
    /// `E·s0` (Pa), the bond-level strength scale.
    pub e_s0: f64,
    /// Critical stretch.
    pub critical_stretch: f64,
    /// Fracture energy (J/m²).
    pub fracture_energy: f64,
    /// Fragments at the damage threshold.
    pub fragment_count: usize,
    /// Damage threshold of the flood fill.
    pub damage_threshold: f64,
    /// Mean fragment area over the particle area.
    pub mean_fragment_area_ratio: f64,
    /// Fragment areas over the particle area, largest first.
    pub fragment_area_ratios: Vec<f64>,
    /// The smallest set of intact nodes counted as a fragment (`output.min_fragment_nodes`).
    pub min_fragment_nodes: usize,
    /// The fines: the part of the particle's area in no fragment (crack nodes, and sets smaller
    /// than `min_fragment_nodes`).
    pub fines_fraction: f64,
    /// `t_n` for n = 2, 4, 10, 25, 50, 75: the mass fraction finer than `D/n` (the fines and the
    /// fragments of equivalent diameter below `D/n`), keyed `t2`, `t4`, …
    pub t_n: std::collections::BTreeMap<String, f64>,
    /// Mass of the particle (kg per unit thickness: `ρ` times its area).
    pub mass: f64,
    /// Energy given to the particle up to the peak force (J per unit thickness): the plates'
    /// work `∫F·du` in a Brazilian test, the impact energy of an impact; null where the loading
    /// does not measure it.
    pub energy_to_peak: Option<f64>,
    /// The same up to the end of the test.
    pub energy_total: Option<f64>,
    /// `energy_to_peak / mass` (J/kg).
    pub specific_energy_to_peak: Option<f64>,
    /// `energy_total / mass` (J/kg).
    pub specific_energy_total: Option<f64>,
    /// Crack length the broken bonds stand for, over `D` (docs/MODEL.md §4).
    pub crack_length_over_d: f64,
    /// The crack's shape in a disk (docs/MODEL.md §4): the main crack's path, its deviation
    /// from the loading axis, its branches; null without a crack or for other bodies.
    pub crack_pattern: Option<crate::analysis::CrackPattern>,
    /// Bonds broken.
    pub broken_bonds: u64,
    /// Step of the first bond failure.
    pub first_break_step: Option<u64>,
    /// Where the first bonds broke, over the radius (`[x/R, y/R]`): near `[0, 0]` for a crack that
    /// starts in the centre, near `[0, ±1]` for crushing at a plate.
    pub first_break_over_radius: Option<[f64; 2]>,
    /// Step of the peak force.
    pub peak_step: u64,
    /// Defects drawn.
    pub defects_total: usize,
    /// Defects with some part in the particle.
    pub defects_in_disk: usize,
    /// Why the test ended.
    pub end_reason: String,
    /// [`Sim::state_hash`] of the final state, in hex: equal hashes mean bit-identical final
    /// positions, velocities and bond states (how a resumed run is checked against a straight one).
    pub state_hash: String,
    /// Wall time of the stepping loop (s).
    pub wall_seconds: f64,
    /// Bonds × steps / wall time of the stepping loop, each bond counted once.
    pub bond_updates_per_second: f64,
    /// Threads of the run.
    pub threads: usize,
    /// The loading's kind (`brazilian`, `tension`, `pulse`, `impact`, `shear`).
    pub loading: String,
    /// The loading's own figures (`Sim::loading_results`): the energy budget of an impact, the peak
    /// shear force of a shear test; empty for the others.
    pub loading_results: std::collections::BTreeMap<String, f64>,
}

impl Summary {
    /// The summary of `sim`'s results, with the measured stepping wall time.
    pub fn new(
        sim: &Sim,
        r: &TestResults,
        wall_seconds: f64,
        steps_timed: u64,
        threads: usize,
    ) -> Summary {
        let d = sim.derived();
        let mut ratios = r.fragments.area_ratios();
        ratios.sort_by(|a, b| b.total_cmp(a));
        Summary {
            scene: sim.scene().name.clone(),
            seed: sim.scene().seed,
            status: if r.failure.is_some() {
                "failed".into()
            } else {
                "ok".into()
            },
            failure: r.failure.clone(),
            node_count: r.node_count,
            bond_count: r.bond_count,
            dt: r.dt,
            dt_critical: d.dt_critical,
            steps: r.steps,
            peak_force: r.peak_force,
            peak_displacement: r.peak_displacement,
            e_s0: sim.scene().material.youngs_modulus * d.critical_stretch,
            critical_stretch: d.critical_stretch,
            fracture_energy: d.fracture_energy,
            fragment_count: r.fragments.count(),
            damage_threshold: sim.scene().output.damage_threshold,
            mean_fragment_area_ratio: r.mean_fragment_area_ratio(),
            fragment_area_ratios: ratios,
            min_fragment_nodes: sim.scene().output.min_fragment_nodes,
            fines_fraction: r.fragments.fines_fraction(),
            t_n: crate::analysis::T_N
                .iter()
                .zip(r.t_n())
                .map(|(n, t)| (format!("t{n}"), t))
                .collect(),
            mass: r.mass,
            energy_to_peak: r.energy_to_peak,
            energy_total: r.energy_total,
            specific_energy_to_peak: r.specific_energy_to_peak(),
            specific_energy_total: r.specific_energy_total(),
            crack_length_over_d: r.crack_length / sim.scene().body.size(),
            crack_pattern: r.crack_pattern.clone(),
            broken_bonds: r.broken_bonds,
            first_break_step: r.first_break.map(|f| f.0),
            first_break_over_radius: r
                .first_break
                .map(|f| f.1.map(|v| 2.0 * v / sim.scene().body.size())),
            peak_step: r.peak_step,
            defects_total: r.defects_total,
            defects_in_disk: r.defects_in_disk,
            end_reason: r.end_reason.map_or("running", |e| e.as_str()).into(),
            state_hash: format!("{:016x}", sim.state_hash()),
            wall_seconds,
            bond_updates_per_second: if wall_seconds > 0.0 {
                r.bond_count as f64 * steps_timed as f64 / wall_seconds
            } else {
                0.0
            },
            threads,
            loading: sim.scene().loading.kind().into(),
            loading_results: sim
                .loading_results()
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        }
    }

    /// Writes it as pretty JSON.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        super::write_atomic(path, |w| {
            serde_json::to_writer_pretty(&mut *w, self)?;
            writeln!(w)
        })
    }
}
