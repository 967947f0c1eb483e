//! Elastic stress update (thesis 3.69-3.71; MODEL.md 4).
//!
//! The mean stress is its own state, integrated in rate form
//! `dσm/dt = K tr ε̇` (the linear EOS), and the deviator follows the Jaumann rate
//! `dS/dt = 2G (ε̇ - tr(ε̇)/3 I) + S Ωᵀ + Ω S`.

use super::tensor::{sym, sym_part, Sym6};
use crate::case::{Dimension, MaterialProperties};
use glam::DMat3;

/// Elastic constants of one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    pub bulk: f64,
    pub shear: f64,
}

impl Elastic {
    /// The moduli of material `m` (before any per-particle modulus factor).
    pub fn of(m: &MaterialProperties) -> Elastic {
        Elastic {
            bulk: m.bulk_modulus,
            shear: m.shear_modulus,
        }
    }

    /// The moduli times the particle's modulus factor `f` (heterogeneity model
    /// I's moduli scatter; `f = 1` otherwise).
    pub fn scaled(self, f: f64) -> Elastic {
        Elastic {
            bulk: f * self.bulk,
            shear: f * self.shear,
        }
    }

    /// Lamé's first constant λ = K - 2G/3, Pa (the one definition: the CPU
    /// plane-stress solve reads it, the GPU uploads it per material).
    pub fn lambda(&self) -> f64 {
        self.bulk - 2.0 * self.shear / 3.0
    }
}

/// Strain rate ε̇ = sym L with its out-of-plane component set by the spatial model:
/// plane strain `ε̇_zz = 0`; plane stress the value that keeps `σ_zz = 0` after the
/// step, `ε̇_zz = -(λ (ε̇_xx + ε̇_yy) + σ_zz/Δt) / (λ + 2G)` (the elastic predictor
/// of MODEL.md 4 plus the removal of any residual σ_zz).
pub fn strain_rate(dim: Dimension, l: &DMat3, mat: Elastic, sigma_zz: f64, dt: f64) -> Sym6 {
    let mut d = sym_part(l);
    match dim {
        Dimension::PlaneStrain => d[2] = 0.0,
        Dimension::PlaneStress => {
            let lam = mat.lambda();
            d[2] = -(lam * (d[0] + d[1]) + sigma_zz / dt) / (lam + 2.0 * mat.shear);
        }
        Dimension::Three => {}
    }
    d
}

/// One explicit elastic step: returns `(σm, S)` after `dt` under strain rate `d` and
/// velocity gradient `l` (for the spin `Ω = (L - Lᵀ)/2`), with the Jaumann rotation
/// terms when `rotation`.
pub fn elastic_step(
    mean: f64,
    s: &Sym6,
    d: &Sym6,
    l: &DMat3,
    mat: Elastic,
    dt: f64,
    rotation: bool,
) -> (f64, Sym6) {
    let tr = d[0] + d[1] + d[2];
    let mean_new = mean + dt * mat.bulk * tr;
    let g2 = 2.0 * mat.shear;
    let third = tr / 3.0;
    let mut rate = [
        g2 * (d[0] - third),
        g2 * (d[1] - third),
        g2 * (d[2] - third),
        g2 * d[3],
        g2 * d[4],
        g2 * d[5],
    ];
    if rotation {
        // Ω S − S Ω with Ω = (L − Lᵀ)/2 (equal to S Ωᵀ + Ω S), each element summed
        // term by term over c: glam's `Ω * S − S * Ω` would sum the two products
        // apart and round differently.
        let omega = 0.5 * (*l - l.transpose());
        let sm = sym(s);
        let at = |m: &DMat3, a: usize, b: usize| m.col(b)[a];
        let r = |a: usize, b: usize| {
            (0..3).fold(0.0, |v, c| {
                v + (at(&omega, a, c) * at(&sm, c, b) - at(&sm, a, c) * at(&omega, c, b))
            })
        };
        rate[0] += r(0, 0);
        rate[1] += r(1, 1);
        rate[2] += r(2, 2);
        rate[3] += r(0, 1);
        rate[4] += r(1, 2);
        rate[5] += r(2, 0);
    }
    let mut s_new = *s;
    for (v, r) in s_new.iter_mut().zip(rate) {
        *v += dt * r;
    }
    (mean_new, s_new)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plane stress: a uniaxial strain-rate step keeps σ_zz = σm + S_zz at zero
    /// (to round-off) and gives σ_xx = E ε_xx (Hooke, exact for one linear step).
    #[test]
    fn plane_stress_keeps_szz_zero_and_gives_e() {
        let (e, nu) = (75.2e9, 0.2);
        let mat = Elastic {
            bulk: e / (3.0 * (1.0 - 2.0 * nu)),
            shear: e / (2.0 * (1.0 + nu)),
        };
        let dt = 1e-8;
        // Uniaxial stress along x: ε̇_yy = -ν ε̇_xx in plane stress.
        let l = DMat3::from_diagonal(glam::DVec3::new(1.0, -nu, 0.0));
        let d = strain_rate(Dimension::PlaneStress, &l, mat, 0.0, dt);
        let (m, s) = elastic_step(0.0, &[0.0; 6], &d, &l, mat, dt, true);
        assert!((m + s[2]).abs() < 1e-9 * e * dt);
        let sxx = m + s[0];
        let syy = m + s[1];
        assert!((sxx - e * dt).abs() < 1e-12 * e);
        assert!(syy.abs() < 1e-9 * e * dt);
    }

    /// A rigid rotation (L antisymmetric) leaves the stress invariants unchanged to
    /// first order: S:S changes by O(Δt²) only.
    #[test]
    fn rotation_preserves_invariant_to_first_order() {
        let mat = Elastic {
            bulk: 1.0,
            shear: 1.0,
        };
        let s0 = [1.0, -0.5, -0.5, 0.3, 0.0, 0.0];
        let w = 1.0;
        let l = crate::physics::tensor::m3(&[[0.0, -w, 0.0], [w, 0.0, 0.0], [0.0, 0.0, 0.0]]);
        let d = [0.0; 6];
        let dt = 1e-4;
        let (_, s1) = elastic_step(0.0, &s0, &d, &l, mat, dt, true);
        let j0 = crate::physics::tensor::sym_ddot(&s0, &s0);
        let j1 = crate::physics::tensor::sym_ddot(&s1, &s1);
        assert!((j1 - j0).abs() < 10.0 * dt * dt);
        assert!((s1[3] - s0[3]).abs() > 0.5 * dt); // it did rotate
    }
}
