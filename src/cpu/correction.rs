//! Kernel-gradient correction matrices `B_i = M_i⁻¹`,
//! `M_i = Σ_j V_j (x_j - x_i) ⊗ ∇_i W_ij` (MODEL.md 3a), with the guard: a particle
//! whose `M_i` has its smallest eigenvalue below the threshold, or `det M_i ≤ 0`,
//! falls back to the plain gradient (`B_i = I`).

use super::neighbours::{gradient_sum, Neighbours};
use crate::physics::tensor::{det, det2, inverse, min_eigenvalue_sym, rows, Mat3};
use crate::state::ParticleState;
use glam::DMat3;
use rayon::prelude::*;

/// `M_i = Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij` of one particle.
pub fn moment_matrix(i: usize, s: &ParticleState, nb: &Neighbours) -> DMat3 {
    gradient_sum(i, s, nb, &s.x)
}

/// `B_i = M_i⁻¹`, or the identity when `M_i` is ill-conditioned (the guard).
pub fn guarded_inverse(m: &DMat3, dims: usize, min_eigenvalue: f64) -> DMat3 {
    let d = if dims == 2 { det2(m) } else { det(m) };
    if d <= 0.0 || min_eigenvalue_sym(m, dims) < min_eigenvalue {
        return DMat3::IDENTITY;
    }
    inverse(m, dims).unwrap_or(DMat3::IDENTITY)
}

/// The correction pass: `B_i` for every particle (stored rows first).
pub fn correction(
    s: &ParticleState,
    nb: &Neighbours,
    dims: usize,
    min_eigenvalue: f64,
    out: &mut [Mat3],
) {
    out.par_iter_mut().enumerate().for_each(|(i, b)| {
        *b = rows(guarded_inverse(
            &moment_matrix(i, s, nb),
            dims,
            min_eigenvalue,
        ));
    });
}
