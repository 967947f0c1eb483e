//! Kernel-gradient correction matrices `B_i = M_i⁻¹`,
//! `M_i = Σ_j V_j (x_j - x_i) ⊗ ∇_i W_ij` (MODEL.md 3a), with the guard: a particle
//! whose `M_i` has its smallest eigenvalue below the threshold, or `det M_i ≤ 0`,
//! falls back to the plain gradient (`B_i = I`).

use super::neighbours::{gradient_sum, Neighbours};
use crate::physics::tensor::{det, inverse, min_eigenvalue_sym, rows, Mat3, IDENTITY};
use crate::state::ParticleState;
use rayon::prelude::*;

/// `M_i` of one particle.
pub fn moment_matrix(i: usize, s: &ParticleState, nb: &Neighbours) -> Mat3 {
    // M_i = Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij.
    rows(gradient_sum(i, s, nb, &s.x))
}

/// `B_i`, or the identity when `M_i` is ill-conditioned (the guard).
pub fn guarded_inverse(m: &Mat3, dims: usize, min_eigenvalue: f64) -> Mat3 {
    let d = if dims == 2 {
        m[0][0] * m[1][1] - m[0][1] * m[1][0]
    } else {
        det(m)
    };
    if d <= 0.0 || min_eigenvalue_sym(m, dims) < min_eigenvalue {
        return IDENTITY;
    }
    inverse(m, dims).unwrap_or(IDENTITY)
}

/// The correction pass: `B_i` for every particle.
pub fn correction(
    s: &ParticleState,
    nb: &Neighbours,
    dims: usize,
    min_eigenvalue: f64,
    out: &mut [Mat3],
) {
    out.par_iter_mut().enumerate().for_each(|(i, b)| {
        *b = guarded_inverse(&moment_matrix(i, s, nb), dims, min_eigenvalue);
    });
}
