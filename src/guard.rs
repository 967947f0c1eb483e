//! The per-step guard (failure detection): after every step, the first
//! particle (lowest index) with a non-finite field, a speed over
//! `run.limits.max_speed`, or a density ratio `ρ/ρ0` outside
//! `run.limits.density_ratio`. A failed particle (D = 1) is held only to the
//! upper density bound: it carries no tension (MODEL.md 5.5), so when failed
//! particles separate (fragments, spall, an opening crack) their continuity
//! density falls with the growing distance between them; that is kinematics,
//! not a numerical fault, and it stops once they are out of each other's reach
//! (2h).
//!
//! The rule is shared: the CPU stepper applies [`check`] after every step, its GPU
//! twin is `shaders/guard.wgsl` (same tests, same order; it reports the lowest
//! original index), and the driver's failure report ([`crate::driver::failure`])
//! uses [`violation`] to describe the particles of a downloaded state, whichever
//! backend produced it, so both name the fault in the same words. It sits beside
//! `state` (it needs only the scene and the state) so that neither the driver nor
//! the GPU path depends on the CPU stepper for it.

use crate::state::{GuardLimits, ParticleState, Scene};
use rayon::prelude::*;

/// What is wrong with a particle, in the order the guard tests it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// A position, velocity, density, stress, energy or damage field is NaN or ±inf.
    NonFinite(&'static str),
    /// Speed |v|, m/s, over the limit.
    Speed(f64),
    /// Density ratio ρ/ρ0 outside the range.
    Density(f64),
}

impl Violation {
    /// One line naming the value and the limit it broke.
    pub fn describe(&self, l: &GuardLimits) -> String {
        match self {
            Violation::NonFinite(f) => format!("non-finite {f}"),
            Violation::Speed(v) => format!(
                "speed {v:.4e} m/s over run.limits.max_speed = {:.4e} m/s",
                l.max_speed
            ),
            Violation::Density(r) => format!(
                "density ratio ρ/ρ0 = {r:.6} outside run.limits.density_ratio [{}, {}]",
                l.density_ratio[0], l.density_ratio[1]
            ),
        }
    }
}

/// The first thing wrong with particle `i`, if any.
pub fn violation(scene: &Scene, s: &ParticleState, i: usize) -> Option<Violation> {
    let fin = |v: &[f64]| v.iter().all(|c| c.is_finite());
    let checks: [(&'static str, bool); 7] = [
        ("position", fin(&s.x[i])),
        ("velocity", fin(&s.v[i])),
        ("density", s.rho[i].is_finite()),
        ("mean stress", s.mean_stress[i].is_finite()),
        ("deviatoric stress", fin(&s.dev_stress[i])),
        ("energy", s.energy[i].is_finite()),
        (
            "damage or plastic strain",
            s.damage[i].is_finite() && s.plastic_strain[i].is_finite(),
        ),
    ];
    if let Some((name, _)) = checks.iter().find(|c| !c.1) {
        return Some(Violation::NonFinite(name));
    }
    let l = &scene.guard;
    let v = s.v[i];
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if speed > l.max_speed {
        return Some(Violation::Speed(speed));
    }
    let ratio = s.rho[i] / scene.materials[s.material[i] as usize].density;
    let failed = s.damage[i] >= 1.0;
    if (ratio < l.density_ratio[0] && !failed) || ratio > l.density_ratio[1] {
        return Some(Violation::Density(ratio));
    }
    None
}

/// The lowest-index particle that breaks a limit, with what it broke.
pub fn check(scene: &Scene, s: &ParticleState) -> Option<(usize, Violation)> {
    (0..s.len())
        .into_par_iter()
        .find_map_first(|i| violation(scene, s, i).map(|v| (i, v)))
}
