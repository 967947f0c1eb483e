//! The per-particle constitutive update (MODEL.md 4-5): strain rate for the
//! spatial model, the elastic trial step (rate-form EOS + Jaumann), then for
//! `utss-damage` the pressure cutoff and the radial return with damage. In plane
//! stress with plastic flow, `ε̇_zz` is corrected by secant steps until
//! `|σ_zz| < 1e-6 σc` (MODEL.md 4).
//!
//! Platen particles' stress is not evolved here: `boundary_stress` sets it.
//! Loaded-arc particles of a diametral (Brazilian) scene stay elastic: they act as
//! the loading jaws. **[choice]** Measured on the 50 mm disc at dx = 0.8 mm and
//! 10 /s: with damage in the arc particles, the arcs' edges failed in tension
//! first and the force dropped at 2P/(πDt) = 5.7 MPa with no damage inside 0.8 R;
//! with elastic arcs the disc splits along the loaded diameter at 8.9 MPa.

use crate::case::{Dimension, MaterialModel, MaterialProperties};
use crate::physics::elastic::{elastic_step, strain_rate, Elastic};
use crate::physics::strength::{Returned, Strength};
use crate::physics::tensor::Mat3;
use crate::state::{ParticleState, Scene, Sym6};
use rayon::prelude::*;

/// Bisection iterations of the return (f64: the bracket shrinks to 2^-50 of εpf).
pub const RETURN_ITERATIONS: u32 = 50;
/// Secant corrections of `ε̇_zz` in plane stress.
pub const PLANE_STRESS_ITERATIONS: u32 = 6;

/// The strength of a particle of material `m` with strength factor `w` (MODEL.md
/// 10.1: σc and σt, hence pT, scale with w).
pub fn particle_strength(m: &MaterialProperties, w: f64) -> Strength {
    Strength {
        sigma_c: m.compressive_strength * w,
        sigma_t: m.tensile_strength * w,
        b: m.twin_shear_b,
        rtc: m.rtc,
        a: m.intact_a,
        n: m.intact_n,
        bf: m.fractured_b,
        m: m.fractured_m,
        d1: m.damage_d1,
        d2: m.damage_d2,
    }
}

/// Update one particle's `(σm, S, D)` over `dt`; returns the state and Δεp.
#[allow(clippy::too_many_arguments)]
pub fn update_particle(
    dim: Dimension,
    mat: Elastic,
    strength: Option<&Strength>,
    mean: f64,
    dev: &Sym6,
    damage: f64,
    l: &Mat3,
    dt: f64,
    rotation: bool,
) -> Returned {
    let d0 = strain_rate(dim, l, mat, mean + dev[2], dt);
    let eval = |dzz: f64| {
        let mut d = d0;
        d[2] = dzz;
        let (m, s) = elastic_step(mean, dev, &d, l, mat, dt, rotation);
        match strength {
            Some(st) => st.return_map(mat.shear, m, &s, damage, RETURN_ITERATIONS),
            None => Returned {
                mean: m,
                dev: s,
                damage,
                plastic_increment: 0.0,
            },
        }
    };
    let mut r = eval(d0[2]);
    if dim == Dimension::PlaneStress && r.plastic_increment > 0.0 {
        if let Some(st) = strength {
            let tol = 1e-6 * st.sigma_c;
            let szz = |r: &Returned| r.mean + r.dev[2];
            // Secant on σ_zz(ε̇_zz), started from the elastic slope (λ + 2G) Δt.
            let (mut x0, mut g0) = (d0[2], szz(&r));
            let mut x1 = x0 - g0 / ((mat.lambda() + 2.0 * mat.shear) * dt);
            for _ in 0..PLANE_STRESS_ITERATIONS {
                if g0.abs() < tol {
                    break;
                }
                r = eval(x1);
                let g1 = szz(&r);
                if g1.abs() < tol || g1 == g0 {
                    break;
                }
                let x2 = x1 - g1 * (x1 - x0) / (g1 - g0);
                (x0, g0, x1) = (x1, g1, x2);
            }
        }
    }
    r
}

pub fn constitutive(scene: &Scene, s: &mut ParticleState, l: &[Mat3], dt: f64) {
    let damage_model = scene.case.material.model == MaterialModel::UtssDamage;
    let dim = scene.dimension;
    let rotation = scene.numerics.rotation;
    let platens = scene.platens;
    let mats: Vec<Elastic> = scene
        .materials
        .iter()
        .map(|m| Elastic {
            bulk: m.bulk_modulus,
            shear: m.shear_modulus,
        })
        .collect();
    let (material, group, w) = (&s.material, &s.group, &s.strength_factor);
    s.mean_stress
        .par_iter_mut()
        .zip(s.dev_stress.par_iter_mut())
        .zip(s.damage.par_iter_mut().zip(s.plastic_strain.par_iter_mut()))
        .enumerate()
        .for_each(|(i, ((m, dev), (dmg, ep)))| {
            if platens && group[i].is_prescribed() {
                return;
            }
            let k = material[i] as usize;
            let strength = (damage_model && !group[i].is_prescribed())
                .then(|| particle_strength(&scene.materials[k], w[i]));
            let r = update_particle(
                dim,
                mats[k],
                strength.as_ref(),
                *m,
                dev,
                *dmg,
                &l[i],
                dt,
                rotation,
            );
            *m = r.mean;
            *dev = r.dev;
            *dmg = r.damage;
            *ep += r.plastic_increment;
        });
}
