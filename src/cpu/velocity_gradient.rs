//! Velocity gradient, corrected (MODEL.md 3a), and the density rate:
//! `L_i = (Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij) · B_i` (3.22 with the correction) and
//! `dρ_i/dt = −ρ_i tr L_i`, which for `B = I` is the Gray form (3.37)
//! `ρ_i Σ_j V_j v_ij·∇_i W_ij`.

use super::neighbours::{gradient_sum, Neighbours};
use crate::physics::tensor::{m3, rows, Mat3};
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
            // L_i = (Σ_j V_j (v_j − v_i) ⊗ ∇_iW_ij) B_i.
            let li = gradient_sum(i, s, nb, &s.v) * m3(&b[i]);
            *l = rows(li);
            *dr = -s.rho[i] * (li.x_axis.x + li.y_axis.y + li.z_axis.z);
        });
}
