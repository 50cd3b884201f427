//! The constants of a 3D bond-based (PMB) material: micromodulus and critical stretch from
//! Young's modulus and the fracture energy, and the elastic constants they give.
//!
//! A bond of reference vector `ξ` and stretch `s` stores the energy `½·c·s²·|ξ|` per unit volume
//! squared (Silling & Askari 2005, "A meshfree method based on the peridynamic model of solid
//! mechanics", Comput. Struct. 83: the 3D forms below are theirs). Integrating half of it over
//! the ball of radius `h` under a uniform strain gives `C11 = π·c·h⁴/10` and `C12 = C44 = C11/3`:
//! an isotropic solid of Poisson's ratio 1/4, the only one a bond-based model can be. Its bulk
//! modulus is `K = π·c·h⁴/18`, so `c = 18K/(π·h⁴) = 12E/(π·h⁴)`. Breaking every bond across a
//! plane costs `G = π·c·s0²·h⁵/10` per unit area, so `s0 = sqrt(5G/(9K·h))`. The unit tests check
//! both against a quadrature of the integrals over the ball.

use std::f64::consts::PI;

/// Poisson's ratio of every isotropic bond-based material in 3D.
pub const POISSON_RATIO: f64 = 0.25;

/// A 3D PMB material, in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Density `ρ` (kg/m³).
    pub density: f64,
    /// Fracture energy `G` (J/m²).
    pub fracture_energy: f64,
}

impl Material {
    /// Bulk modulus `K = E/(3(1 − 2ν))` (Pa), `2E/3` at ν = 1/4.
    pub fn bulk_modulus(&self) -> f64 {
        self.youngs_modulus / (3.0 * (1.0 - 2.0 * POISSON_RATIO))
    }

    /// Micromodulus `c = 18K/(π·h⁴)` (N/m⁶) for the horizon `h` (m).
    pub fn micromodulus(&self, horizon: f64) -> f64 {
        18.0 * self.bulk_modulus() / (PI * horizon.powi(4))
    }

    /// Critical stretch `s0 = sqrt(5G/(9K·h))` for the horizon `h` (m).
    pub fn critical_stretch(&self, horizon: f64) -> f64 {
        (5.0 * self.fracture_energy / (9.0 * self.bulk_modulus() * horizon)).sqrt()
    }

    /// The continuum's `C11 = λ + 2μ = 6E/5` (Pa).
    pub fn c11(&self) -> f64 {
        1.2 * self.youngs_modulus
    }

    /// The continuum's `C12 = λ = 2E/5` (Pa); `C44 = μ` equals it (the Cauchy relation).
    pub fn c12(&self) -> f64 {
        0.4 * self.youngs_modulus
    }

    /// The P-wave speed `sqrt(C11/ρ)` (m/s): a plane wave's, in uniaxial strain.
    pub fn p_wave_speed(&self) -> f64 {
        (self.c11() / self.density).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MATERIAL: Material = Material {
        youngs_modulus: 70e9,
        density: 2500.0,
        fracture_energy: 20.0,
    };

    /// `∫ f(r, n) dξ` over the ball of radius `h` by the midpoint rule in `r`, `cos θ` and `φ`.
    fn over_ball(h: f64, n: u32, f: impl Fn(f64, [f64; 3]) -> f64) -> f64 {
        let (dr, du, dp) = (
            h / f64::from(n),
            2.0 / f64::from(n),
            2.0 * PI / f64::from(n),
        );
        let mut sum = 0.0;
        for a in 0..n {
            let r = (f64::from(a) + 0.5) * dr;
            for b in 0..n {
                let u = -1.0 + (f64::from(b) + 0.5) * du;
                let s = (1.0 - u * u).sqrt();
                for c in 0..n {
                    let p = (f64::from(c) + 0.5) * dp;
                    sum += f(r, [s * p.cos(), s * p.sin(), u]) * r * r;
                }
            }
        }
        sum * dr * du * dp
    }

    #[test]
    fn the_micromodulus_gives_the_moduli_of_nu_one_quarter() {
        // The energy density of a uniform strain is half the bond energy ½·c·s²·|ξ| integrated
        // over the ball; uniaxial strain ε gives ½·C11·ε², equal biaxial strain (ε, ε) gives
        // (C11 + C12)·ε², simple shear γ gives ½·C44·γ². The midpoint rule with 160 points a
        // coordinate is exact to about 1e-4 on these smooth integrands.
        let h = 3e-3;
        let c = MATERIAL.micromodulus(h);
        let energy = |stretch: &dyn Fn([f64; 3]) -> f64| {
            over_ball(h, 160, |r, n| 0.25 * c * stretch(n).powi(2) * r)
        };
        let eps = 1.0;
        let c11 = 2.0 * energy(&|n| eps * n[0] * n[0]) / (eps * eps);
        let c12 = energy(&|n| eps * (n[0] * n[0] + n[1] * n[1])) / (eps * eps) - c11;
        let c44 = 2.0 * energy(&|n| eps * n[0] * n[1]) / (eps * eps);
        for (got, want) in [
            (c11, MATERIAL.c11()),
            (c12, MATERIAL.c12()),
            (c44, MATERIAL.c12()),
        ] {
            assert!((got / want - 1.0).abs() < 2e-4, "{got:e} against {want:e}");
        }
        // K = C11 − 4/3·C44, E = C44·(3C11 − 4C44)/(C11 − C44), ν = C12/(2(C12 + C44)).
        let k = c11 - 4.0 / 3.0 * c44;
        let e = c44 * (3.0 * c11 - 4.0 * c44) / (c11 - c44);
        assert!((k / MATERIAL.bulk_modulus() - 1.0).abs() < 5e-4);
        assert!((e / MATERIAL.youngs_modulus - 1.0).abs() < 5e-4);
        assert!((c12 / (2.0 * (c12 + c44)) - POISSON_RATIO).abs() < 1e-4);
    }

    #[test]
    fn the_critical_stretch_gives_the_fracture_energy() {
        // G = ∫₀ʰ dz ∫ ½·c·s0²·|ξ| dξ over the bonds from a point at depth z below the plane to
        // the far side (ξ·n > z): the energy of every bond across a unit area of the plane. A bond
        // ξ crosses the plane from every depth z below ξ·n, so the z integral is ξ·n, over the
        // half ball ξ·n > 0 (its edge, cos θ = 0, falls between the midpoints: no jump inside a
        // cell).
        let h = 3e-3;
        let c = MATERIAL.micromodulus(h);
        let s0 = MATERIAL.critical_stretch(h);
        let g = over_ball(h, 160, |r, n| {
            if n[2] > 0.0 {
                0.5 * c * s0 * s0 * r * (r * n[2])
            } else {
                0.0
            }
        });
        let want = MATERIAL.fracture_energy;
        assert!((g / want - 1.0).abs() < 2e-4, "{g} against {want}");
        assert!((PI * c * s0 * s0 * h.powi(5) / 10.0 / want - 1.0).abs() < 1e-12);
    }
}
