//! Velocity gradient, corrected (MODEL.md 3a), and the density rate:
//! `L_i = (Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij) · B_i` (3.22 with the correction) and
//! `dρ_i/dt = −ρ_i tr L_i`, which for `B = I` is the Gray form (3.37)
//! `ρ_i Σ_j V_j v_ij·∇_i W_ij`.

use super::neighbours::Neighbours;
use crate::physics::tensor::{mat_mul, Mat3};
use crate::state::ParticleState;
use rayon::prelude::*;

pub fn velocity_gradient(
    s: &ParticleState,
    nb: &Neighbours,
    b: &[Mat3],
    l_out: &mut [Mat3],
    drho: &mut [f64],
) {
    l_out
        .par_iter_mut()
        .zip(drho.par_iter_mut())
        .enumerate()
        .for_each(|(i, (l, dr))| {
            let vi = s.v[i];
            let mut a = [[0.0; 3]; 3];
            for p in nb.of(i) {
                let j = p.j as usize;
                let vol = s.mass[j] / s.rho[j];
                let vj = s.v[j];
                for r in 0..3 {
                    let dv = vol * (vj[r] - vi[r]);
                    for c in 0..3 {
                        a[r][c] += dv * p.grad[c];
                    }
                }
            }
            *l = mat_mul(&a, &b[i]);
            *dr = -s.rho[i] * (l[0][0] + l[1][1] + l[2][2]);
        });
}
