//! Momentum (3.38) with the corrected, pairwise antisymmetric form of MODEL.md 3a,
//! the artificial viscosity (3.30-3.32) and the confining traction:
//!
//! `dv_i/dt = Σ_j m_j F_ij`, `F_ij = σ_i/ρ_i² B_iᵀ∇_iW_ij + σ_j/ρ_j² B_jᵀ∇_iW_ij − Π_ij ∇_iW_ij`
//!
//! (with `B = I` exactly the thesis' form), plus, where `numerics.artificial_stress`
//! is on, Monaghan's artificial stress `(R_i B_iᵀ + R_j B_jᵀ)∇_iW_ij f_ijⁿ`. `F_ij = −F_ji`, so linear momentum is
//! conserved to round-off. The energy pass (`cpu::energy`) uses the same `F_ij`.

use super::neighbours::{Neighbours, Pair};
use crate::physics::artificial_stress;
use crate::physics::tensor::{m3, sym, v3, Mat3};
use crate::physics::viscosity::{eta2, pi_ij};
use crate::state::{ParticleState, Scene, Vec3};
use glam::DVec3;
use rayon::prelude::*;

/// The pair force per unit mass product `F_ij` of particle `i` and neighbour
/// `p.j`, with the viscosity evaluated from velocities `v` (at the start of the
/// step, `v^{n-½}`).
pub fn pair_force(
    scene: &Scene,
    s: &ParticleState,
    b: &[Mat3],
    i: usize,
    p: &Pair,
    v: impl Fn(usize) -> Vec3,
) -> DVec3 {
    let n = &scene.numerics;
    let h = scene.h;
    let j = p.j as usize;
    let (rho_i, rho_j) = (s.rho[i], s.rho[j]);
    let grad = v3(p.grad);
    // The corrected gradients B_iᵀ ∇_iW_ij, B_jᵀ ∇_iW_ij.
    let (gi, gj) = (m3(&b[i]).transpose() * grad, m3(&b[j]).transpose() * grad);
    let vij = v3(v(i)) - v3(v(j));
    let xij = v3(s.x[i]) - v3(s.x[j]);
    let ci = scene.sound_speed(s, i);
    let cj = scene.sound_speed(s, j);
    let pi = pi_ij(
        vij.dot(xij),
        xij.dot(xij),
        h,
        eta2(n.av_eta, h),
        0.5 * (ci + cj),
        0.5 * (rho_i + rho_j),
        n.av_alpha,
        n.av_beta,
    );
    let mut f = sym(&s.stress(i)) * gi / (rho_i * rho_i) + sym(&s.stress(j)) * gj / (rho_j * rho_j)
        - pi * grad;
    if let Some((eps, inv_w_dx)) = scene.artificial_stress {
        // (R_i B_iᵀ + R_j B_jᵀ) ∇_iW_ij f_ijⁿ (Gray, Monaghan & Swift 2001, 4.11).
        let fn_ij = artificial_stress::pair_factor(p.w, inv_w_dx);
        let ri = sym(&artificial_stress::artificial_stress(
            &s.stress(i),
            rho_i,
            eps,
        )) * gi;
        let rj = sym(&artificial_stress::artificial_stress(
            &s.stress(j),
            rho_j,
            eps,
        )) * gj;
        f += fn_ij * (ri + rj);
    }
    f
}

/// Accelerations of every particle (the confining traction acts on the marked
/// side-surface particles as `−σ_conf A_out / m`).
pub fn momentum(
    scene: &Scene,
    s: &ParticleState,
    nb: &Neighbours,
    b: &[Mat3],
    confinement: f64,
    acc: &mut [Vec3],
) {
    acc.par_iter_mut().enumerate().for_each(|(i, a_out)| {
        let mut a = DVec3::ZERO;
        for p in nb.of(i) {
            a += s.mass[p.j as usize] * pair_force(scene, s, b, i, p, |k| s.v[k]);
        }
        if scene.confined {
            a -= confinement * v3(s.surface[i]) / s.mass[i];
        }
        *a_out = a.to_array();
    });
}
