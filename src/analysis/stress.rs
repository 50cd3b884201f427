//! Node stress by the virial (docs/MODEL.md §1).

use rayon::prelude::*;

use crate::components::Bonds;
use crate::math::Vector;

/// `σ_i = 1/(2V) Σ_j F_ij ⊗ r_ij` over the intact bonds of `i`, with `F_ij = k·s·r/|r|` the bond
/// force and `r_ij = x_j − x_i` the current bond vector; returns `[σxx, σyy, σxy]` per node
/// (tension positive). `volume` is the node area `dx²` (unit thickness).
pub fn virial_stress(pos: &[Vector], bonds: &Bonds, volume: f64) -> Vec<[f64; 3]> {
    (0..pos.len())
        .into_par_iter()
        .map(|i| {
            let mut s = [0.0; 3];
            for b in bonds.row(i) {
                if !bonds.intact[b] {
                    continue;
                }
                let r = pos[bonds.neighbor[b] as usize] - pos[i];
                let len = r.length();
                let f = bonds.stiffness[b] * (len / bonds.rest_len[b] - 1.0) / len;
                s[0] += f * r.x * r.x;
                s[1] += f * r.y * r.y;
                s[2] += f * r.x * r.y;
            }
            s.map(|v| v / (2.0 * volume))
        })
        .collect()
}
