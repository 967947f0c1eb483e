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
use crate::physics::tensor::{dot, mat_t_vec, sub, sym_vec, Mat3};
use crate::physics::viscosity::{eta2, pi_ij};
use crate::state::{ParticleState, Scene, Vec3};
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
) -> Vec3 {
    let n = &scene.numerics;
    let h = scene.h;
    let j = p.j as usize;
    let (rho_i, rho_j) = (s.rho[i], s.rho[j]);
    let ti = sym_vec(&s.stress(i), mat_t_vec(&b[i], p.grad));
    let tj = sym_vec(&s.stress(j), mat_t_vec(&b[j], p.grad));
    let vij = sub(v(i), v(j));
    let xij = sub(s.x[i], s.x[j]);
    let ci = scene.sound_speed(s, i);
    let cj = scene.sound_speed(s, j);
    let pi = pi_ij(
        dot(vij, xij),
        dot(xij, xij),
        h,
        eta2(n.av_eta, h),
        0.5 * (ci + cj),
        0.5 * (rho_i + rho_j),
        n.av_alpha,
        n.av_beta,
    );
    let mut f = [0.0; 3];
    for d in 0..3 {
        f[d] = ti[d] / (rho_i * rho_i) + tj[d] / (rho_j * rho_j) - pi * p.grad[d];
    }
    if let Some((eps, inv_w_dx)) = scene.artificial_stress {
        // (R_i B_iᵀ + R_j B_jᵀ) ∇_iW_ij f_ijⁿ (Gray, Monaghan & Swift 2001, 4.11).
        let fn_ij = artificial_stress::pair_factor(p.w, inv_w_dx);
        let ri = sym_vec(
            &artificial_stress::artificial_stress(&s.stress(i), rho_i, eps),
            mat_t_vec(&b[i], p.grad),
        );
        let rj = sym_vec(
            &artificial_stress::artificial_stress(&s.stress(j), rho_j, eps),
            mat_t_vec(&b[j], p.grad),
        );
        for d in 0..3 {
            f[d] += fn_ij * (ri[d] + rj[d]);
        }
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
        let mut a = [0.0; 3];
        for p in nb.of(i) {
            let f = pair_force(scene, s, b, i, p, |k| s.v[k]);
            let mj = s.mass[p.j as usize];
            for d in 0..3 {
                a[d] += mj * f[d];
            }
        }
        if scene.confined {
            let area = s.surface[i];
            for d in 0..3 {
                a[d] -= confinement * area[d] / s.mass[i];
            }
        }
        *a_out = a;
    });
}
