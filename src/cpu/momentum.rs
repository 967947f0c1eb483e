//! Momentum (3.38) with the corrected, pairwise antisymmetric form of MODEL.md 3a,
//! the artificial viscosity (3.30-3.32), the confining traction, and, fused into
//! the same pair loop, the energy rate (3.39).
//!
//! `dv_i/dt = Σ_j m_j (σ_i/ρ_i² B_iᵀ∇_iW_ij + σ_j/ρ_j² B_jᵀ∇_iW_ij − Π_ij ∇_iW_ij)`
//! `de_i/dt = −½ Σ_j m_j (σ_i/ρ_i² B_iᵀ∇_iW_ij + σ_j/ρ_j² B_jᵀ∇_iW_ij − Π_ij ∇_iW_ij)·v_ij`
//! (with `B = I` these are exactly the thesis' forms; the split conserves
//! Σ m (v²/2 + e) for the pair forces).

use super::neighbours::Neighbours;
use crate::physics::tensor::{dot, mat_t_vec, sub, sym_vec, Mat3};
use crate::physics::viscosity::pi_ij;
use crate::state::{ParticleState, Scene, Vec3};
use rayon::prelude::*;

/// Accelerations (and energy rates when `energy`) of every particle.
pub fn momentum(
    scene: &Scene,
    s: &ParticleState,
    nb: &Neighbours,
    b: &[Mat3],
    confinement: f64,
    acc: &mut [Vec3],
    de: &mut [f64],
) {
    let n = &scene.numerics;
    let h = scene.h;
    let eta2 = (n.av_eta * h).powi(2);
    let energy = n.energy;
    acc.par_iter_mut()
        .zip(de.par_iter_mut())
        .enumerate()
        .for_each(|(i, (a_out, de_out))| {
            let sig_i = s.stress(i);
            let rho_i = s.rho[i];
            let ci = scene.materials[s.material[i] as usize].sound_speed;
            let mut a = [0.0; 3];
            let mut e = 0.0;
            for p in nb.of(i) {
                let j = p.j as usize;
                let sig_j = s.stress(j);
                let rho_j = s.rho[j];
                let gi = mat_t_vec(&b[i], p.grad);
                let gj = mat_t_vec(&b[j], p.grad);
                let ti = sym_vec(&sig_i, gi);
                let tj = sym_vec(&sig_j, gj);
                let vij = sub(s.v[i], s.v[j]);
                let xij = sub(s.x[i], s.x[j]);
                let cj = scene.materials[s.material[j] as usize].sound_speed;
                let pi = pi_ij(
                    dot(vij, xij),
                    dot(xij, xij),
                    h,
                    eta2,
                    0.5 * (ci + cj),
                    0.5 * (rho_i + rho_j),
                    n.av_alpha,
                    n.av_beta,
                );
                let mj = s.mass[j];
                let mut f = [0.0; 3];
                for d in 0..3 {
                    f[d] = ti[d] / (rho_i * rho_i) + tj[d] / (rho_j * rho_j) - pi * p.grad[d];
                    a[d] += mj * f[d];
                }
                if energy {
                    e -= 0.5 * mj * dot(f, vij);
                }
            }
            if scene.confined {
                let area = s.surface[i];
                for d in 0..3 {
                    a[d] -= confinement * area[d] / s.mass[i];
                }
            }
            *a_out = a;
            *de_out = e;
        });
}
