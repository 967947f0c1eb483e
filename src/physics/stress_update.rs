//! The constitutive update of one stress point (MODEL.md 4-5), shared by the CPU
//! stepper's `constitutive` pass and the GPU stress-point tests' reference: the
//! strain rate of the spatial model, the elastic trial step (rate-form EOS +
//! Jaumann), then, with a strength, the pressure cutoff and the radial return with
//! damage. In plane stress with plastic flow, `ε̇_zz` is solved (bracketed regula
//! falsi) until `|σ_zz| < 1e-6 σc` (MODEL.md 4). (An earlier secant iteration
//! could stop on a trial beyond the tensile cutoff, whose σ_zz is zero
//! trivially, and fail a compressed particle; found by the GPU-twin tests.)

use super::elastic::{elastic_step, strain_rate, Elastic};
use super::strength::{Returned, Strength};
use super::tensor::Sym6;
use crate::case::Dimension;
use glam::DMat3;

/// Bisection iterations of the return (f64: the bracket shrinks to 2^-50 of εpf).
pub const RETURN_ITERATIONS: u32 = 50;
/// Bracket expansions of the plane-stress `ε̇_zz` solve (the regula falsi takes at
/// most four times as many steps).
pub const PLANE_STRESS_ITERATIONS: u32 = 8;

/// Update one particle's `(σm, S, D)` over `dt`; returns the state and Δεp.
#[allow(clippy::too_many_arguments)]
pub fn update_particle(
    dim: Dimension,
    mat: Elastic,
    strength: Option<&Strength>,
    mean: f64,
    dev: &Sym6,
    damage: f64,
    l: &DMat3,
    dt: f64,
    rotation: bool,
) -> Returned {
    let stepped = strength.map(|s| s.for_step(dt));
    let strength = stepped.as_ref();
    let d0 = strain_rate(dim, l, mat, mean + dev[2], dt);
    // The state after the step for a given ε̇_zz, and the σ_zz that the plane-stress
    // solve drives to zero: the returned σ_zz, or for a trial state beyond the
    // tensile cutoff the trial's σ_zz (so that a failed state, whose σ_zz is zero
    // trivially, is never taken for a root).
    let eval = |dzz: f64| {
        let mut d = d0;
        d[2] = dzz;
        let (m, s) = elastic_step(mean, dev, &d, l, mat, dt, rotation);
        match strength {
            Some(st) => {
                let r = st.return_map(mat.bulk, mat.shear, m, &s, damage, RETURN_ITERATIONS);
                (
                    r,
                    if r.failed {
                        m + s[2]
                    } else {
                        r.mean + r.dev[2]
                    },
                )
            }
            None => (
                Returned {
                    mean: m,
                    dev: s,
                    damage,
                    plastic_increment: 0.0,
                    failed: false,
                },
                m + s[2],
            ),
        }
    };
    let (mut r, g0) = eval(d0[2]);
    // Plastic flow, or tension softening (the state left the elastic trial
    // without failing): solve for σ_zz = 0.
    let inelastic = r.plastic_increment > 0.0 || (r.damage > damage && !r.failed);
    if dim == Dimension::PlaneStress && inelastic {
        if let Some(st) = strength {
            r = plane_stress_solve(
                &eval,
                d0[2],
                g0,
                (mat.lambda() + 2.0 * mat.shear) * dt,
                1e-6 * st.sigma_c,
            )
            .unwrap_or(r);
        }
    }
    r
}

/// Solve σ_zz(ε̇_zz) = 0 for plane stress with plastic flow (MODEL.md 4): bracket
/// the root by steps of the elastic slope `(λ + 2G) Δt` (doubling), then
/// Illinois regula falsi to `|σ_zz| < tol`. `None` when no sign change is found
/// (σ_zz(ε̇_zz) can peak below zero at the elastic-plastic kink); the caller then
/// keeps the elastic-predictor state.
fn plane_stress_solve(
    eval: &dyn Fn(f64) -> (Returned, f64),
    x0: f64,
    g0: f64,
    slope: f64,
    tol: f64,
) -> Option<Returned> {
    if g0.abs() < tol {
        return None;
    }
    let (mut a, mut ga) = (x0, g0);
    let mut step = -g0 / slope;
    let (mut b, mut gb, mut rb);
    let mut k = 0;
    loop {
        b = a + step;
        (rb, gb) = eval(b);
        if gb.abs() < tol {
            return Some(rb);
        }
        if gb.signum() != ga.signum() {
            break;
        }
        // Same side: move the bracket's start and look further.
        (a, ga) = (b, gb);
        step *= 2.0;
        k += 1;
        if k >= PLANE_STRESS_ITERATIONS {
            return None;
        }
    }
    let (mut side, mut best) = (0i8, rb);
    for _ in 0..4 * PLANE_STRESS_ITERATIONS {
        let x = (a * gb - b * ga) / (gb - ga);
        let (rx, gx) = eval(x);
        best = rx;
        if gx.abs() < tol {
            break;
        }
        if gx.signum() == gb.signum() {
            (b, gb) = (x, gx);
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            (a, ga) = (x, gx);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    Some(best)
}
