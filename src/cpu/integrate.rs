//! Leap-frog integration (thesis 3.40-3.43; MODEL.md 7), velocities at half steps:
//! `v^{n+½} = v^{n-½} + Δt a^n` (prescribed components set from the boundary
//! speed), then, after the rates are evaluated with `v^{n+½}`,
//! `x^{n+1} = x^n + Δt v^{n+½}`, `ρ^{n+1} = ρ^n + Δt ρ̇`, `e^{n+1} = e^n + Δt ė`.

use crate::state::{Group, ParticleState, Scene, StepControl, Vec3};
use rayon::prelude::*;

/// Kick: update velocities, with the boundary groups' axial speed prescribed
/// (top `-v`, bottom `+v`) and their lateral components held at zero when
/// `lateral_fixed`.
pub fn integrate_velocity(scene: &Scene, s: &mut ParticleState, acc: &[Vec3], ctl: &StepControl) {
    let axis = scene.load_axis;
    let dims = scene.dims;
    let fixed = scene.lateral_fixed;
    let group = &s.group;
    s.v.par_iter_mut().enumerate().for_each(|(i, v)| {
        let g = group[i];
        for d in 0..dims {
            v[d] += ctl.dt * acc[i][d];
        }
        if g.is_prescribed() {
            if fixed {
                *v = [0.0; 3];
            }
            v[axis] = if g == Group::Top {
                -ctl.boundary_speed
            } else {
                ctl.boundary_speed
            };
        }
    });
}

/// Drift: positions, density and energy.
pub fn integrate_state(s: &mut ParticleState, drho: &[f64], de: &[f64], dt: f64, energy: bool) {
    let v = &s.v;
    s.x.par_iter_mut().enumerate().for_each(|(i, x)| {
        for d in 0..3 {
            x[d] += dt * v[i][d];
        }
    });
    s.rho
        .par_iter_mut()
        .zip(drho)
        .for_each(|(r, dr)| *r += dt * dr);
    if energy {
        s.energy
            .par_iter_mut()
            .zip(de)
            .for_each(|(e, d)| *e += dt * d);
    }
}
