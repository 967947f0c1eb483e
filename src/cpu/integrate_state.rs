//! Leap-frog drift (thesis 3.40-3.43; MODEL.md 7): after the rates are evaluated
//! with `v^{n+½}`, `x^{n+1} = x^n + Δt v^{n+½}`, `ρ^{n+1} = ρ^n + Δt ρ̇`,
//! `e^{n+1} = e^n + Δt ė`. The kick is `integrate_velocity`.

use super::boundary::platen_velocity;
use crate::physics::tensor::v3;
use crate::state::{ParticleState, Scene, StepControl};
use rayon::prelude::*;

/// Drift: positions, density and energy. Platen particles move rigidly with the
/// prescribed speed along the load axis (their `v` there is the ghost velocity)
/// and keep their density.
pub fn integrate_state(
    scene: &Scene,
    s: &mut ParticleState,
    drho: &[f64],
    de: &[f64],
    ctl: &StepControl,
) {
    let dt = ctl.dt;
    let axis = scene.load_axis;
    let platens = scene.platens;
    let v = &s.v;
    let group = &s.group;
    s.x.par_iter_mut().enumerate().for_each(|(i, x)| {
        let mut vi = v3(v[i]);
        if platens && group[i].is_prescribed() {
            vi[axis] = platen_velocity(group[i], ctl.boundary_speed, axis)[axis];
        }
        *x = (v3(*x) + dt * vi).to_array();
    });
    s.rho
        .par_iter_mut()
        .zip(drho)
        .enumerate()
        .for_each(|(i, (r, dr))| {
            if !(platens && group[i].is_prescribed()) {
                *r += dt * dr;
            }
        });
    if scene.numerics.energy {
        s.energy
            .par_iter_mut()
            .zip(de)
            .for_each(|(e, d)| *e += dt * d);
    }
}
