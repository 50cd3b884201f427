//! `perigrain check SCENE`.

use std::path::Path;

use crate::sim::Sim;

/// Prints what the scene implies: counts, bond constants, time steps and time scales.
pub fn check(path: &Path) -> anyhow::Result<i32> {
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
        println!(
            "test length      about {} steps = {:.6e} s, peak near step {:.0} at about {:.3e} N/m (the plates' speed program on a model of the force and the breaking; README § Scenes)",
            e.steps,
            e.end_time,
            e.peak_time / d.dt,
            e.peak_force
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
    for w in crate::scene::warnings(&scene, d) {
        println!("warning: {w}");
    }
    Ok(0)
}
