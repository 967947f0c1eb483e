//! Monaghan's artificial stress against the tensile instability (Monaghan 2000,
//! J. Comput. Phys. 159, 290-311; Gray, Monaghan & Swift 2001, Comput. Methods
//! Appl. Mech. Engrg. 190, 6641-6662, eqs. 4.8-4.11).
//!
//! Each particle carries `R = −ε Σ_k max(σ_k, 0)/ρ² e_k e_kᵀ` over the principal
//! stresses σ_k (tension positive) and directions e_k of its stress; the pair
//! term `(R_i + R_j) f_ijⁿ`, `f_ij = W(r_ij)/W(Δp)` with Δp the initial spacing,
//! adds a short-range repulsion between particles in tension only.
//! Gray et al. use ε = 0.3 and n = 4 (this module's fixed exponent).
//!
//! 2-D only: the in-plane principal frame of `σ_xx, σ_yy, σ_xy` (the out-of-
//! plane `σ_zz` pairs with a zero kernel-gradient component and is not needed).

use super::tensor::Sym6;

/// Exponent n of `f_ijⁿ` (Gray, Monaghan & Swift 2001: n = 4).
pub const EXPONENT: i32 = 4;

/// The in-plane artificial stress `R` of a stress `sigma` (Voigt order xx, yy,
/// zz, xy, yz, zx) at density `rho`, in the units of σ/ρ²: with principal
/// stresses σ₁ ≥ σ₂ and `r_k = −ε max(σ_k, 0)/ρ²`,
/// `R = r₂ I + (r₁ − r₂)(σ − σ₂ I)/(σ₁ − σ₂)` (the spectral form without the
/// angle; `R = r₁ I` where σ₁ = σ₂).
pub fn artificial_stress(sigma: &Sym6, rho: f64, eps: f64) -> Sym6 {
    let (sxx, syy, sxy) = (sigma[0], sigma[1], sigma[3]);
    let mean = 0.5 * (sxx + syy);
    let half = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let (s1, s2) = (mean + half, mean - half);
    let scale = -eps / (rho * rho);
    let (r1, r2) = (scale * s1.max(0.0), scale * s2.max(0.0));
    let d = s1 - s2;
    if d <= 1e-12 * (s1.abs() + s2.abs()) || d == 0.0 {
        return [r1, r1, 0.0, 0.0, 0.0, 0.0];
    }
    let k = (r1 - r2) / d;
    [
        r2 + k * (sxx - s2),
        r2 + k * (syy - s2),
        0.0,
        k * sxy,
        0.0,
        0.0,
    ]
}

/// `f_ijⁿ = (W(r_ij)/W(Δp))ⁿ` from the pair's kernel value and `1/W(Δp)`.
#[inline]
pub fn pair_factor(w: f64, inv_w_dx: f64) -> f64 {
    (w * inv_w_dx).powi(EXPONENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniaxial tension σ_xx = s: R_xx = −ε s/ρ², everything else 0; a rotated
    /// uniaxial tension gives the rotated R; compression gives R = 0.
    #[test]
    fn principal_frame() {
        let r = artificial_stress(&[2.0, 0.0, 0.0, 0.0, 0.0, 0.0], 2.0, 0.3);
        assert!((r[0] + 0.3 * 2.0 / 4.0).abs() < 1e-15 && r[1].abs() < 1e-15 && r[3].abs() < 1e-15);
        // Tension s along (1, 1)/√2: σ = s/2 [[1, 1], [1, 1]], R = −ε s/2 [[1, 1], [1, 1]].
        let r = artificial_stress(&[0.5, 0.5, 0.0, 0.5, 0.0, 0.0], 1.0, 0.3);
        for (got, want) in [(r[0], -0.15), (r[1], -0.15), (r[3], -0.15)] {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
        let r = artificial_stress(&[-1.0, -2.0, 0.0, 0.3, 0.0, 0.0], 1.0, 0.3);
        assert!(r.iter().all(|c| c.abs() < 1e-15));
        // Equal biaxial tension: isotropic R.
        let r = artificial_stress(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0], 1.0, 0.3);
        assert_eq!(r, [-0.3, -0.3, 0.0, 0.0, 0.0, 0.0]);
    }
}
