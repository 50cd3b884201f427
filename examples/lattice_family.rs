//! The elastic and fracture measures of a node's bond family on the 2D and 3D lattices, against
//! the continuum family of the same horizon (src/dim3/family.rs): the table of docs/LATTICE.md
//! § A lattice for 3D.
//!
//!     cargo run --release --example lattice_family
//!
//! Prints one Markdown row per lattice, weighting and horizon, then per 3D lattice and weighting
//! the worst figures over horizons from 2.5 to 5 spacings.

use perigrain::components::LatticeKind;
use perigrain::dim3::{
    CubicLattice, FamilyMeasures, VolumeWeights, cubic_family, cubic_members, measure_family,
    planar_members,
};
use perigrain::scene::{EdgeWeights, family};

fn row(name: &str, weights: &str, h: f64, m: &FamilyMeasures) {
    println!(
        "| {name} | {weights} | {h} | {} | {:.3} | {:.4} | {:.2}% | {:.2}% | {:.3} | {:.2}% |",
        m.bonds,
        m.c11,
        m.isotropy_ratio,
        100.0 * m.longitudinal_spread,
        100.0 * m.young_spread,
        m.crack_energy,
        100.0 * m.crack_energy_spread
    );
}

fn measure_3d(kind: CubicLattice, h: f64, w: VolumeWeights) -> FamilyMeasures {
    measure_family(&cubic_members(&cubic_family(kind, h, w)), h)
}

fn main() {
    println!(
        "| lattice | weights | h/dx | bonds | C11/C11∞ | C11/(3·C12) | C_nnnn spread | E spread | G/G∞ | G spread |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for h in [3.015, 4.015] {
        for (kind, name) in [
            (LatticeKind::Square, "square"),
            (LatticeKind::Triangular, "triangular"),
        ] {
            for (w, wname) in [
                (EdgeWeights::Full, "full"),
                (EdgeWeights::PartialArea, "partial"),
            ] {
                let members = planar_members(kind, &family(kind, h, w));
                row(name, wname, h, &measure_family(&members, h));
            }
        }
    }
    let weights = [
        (VolumeWeights::Full, "full"),
        (VolumeWeights::Linear, "linear"),
        (VolumeWeights::PartialVolume, "partial"),
    ];
    for h in [3.015, 3.5, 4.015] {
        for kind in CubicLattice::ALL {
            for (w, wname) in weights {
                row(kind.name(), wname, h, &measure_3d(kind, h, w));
            }
        }
    }
    println!();
    println!("| lattice | weights | worst E spread | worst G spread | worst \\|C11/C11∞ − 1\\| |");
    println!("|---|---|---|---|---|");
    for kind in CubicLattice::ALL {
        for (w, wname) in weights {
            let mut worst = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..=50 {
                let h = 2.5 + 0.05 * f64::from(i);
                let m = measure_3d(kind, h, w);
                worst.0 = worst.0.max(m.young_spread);
                worst.1 = worst.1.max(m.crack_energy_spread);
                worst.2 = worst.2.max((m.c11 - 1.0).abs());
            }
            println!(
                "| {} | {wname} | {:.2}% | {:.2}% | {:.1}% |",
                kind.name(),
                100.0 * worst.0,
                100.0 * worst.1,
                100.0 * worst.2
            );
        }
    }
}
