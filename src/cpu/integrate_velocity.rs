//! Leap-frog kick (thesis 3.40-3.43; MODEL.md 7), velocities at half steps:
//! `v^{n+½} = v^{n-½} + Δt a^n` (prescribed components set from the boundary
//! speed). The drift is `integrate_state`.

use super::boundary::platen_velocity;
use crate::state::{ParticleState, Scene, StepControl, Vec3};
use rayon::prelude::*;

/// Kick: update velocities, with the boundary groups' axial speed prescribed
/// (top `-v`, bottom `+v`) and their lateral components held at zero when
/// `lateral_fixed` (a clamp: all components held at their initial zero).
pub fn integrate_velocity(scene: &Scene, s: &mut ParticleState, acc: &[Vec3], ctl: &StepControl) {
    let axis = scene.load_axis;
    let dims = scene.dims;
    let platens = scene.platens;
    let group = &s.group;
    s.v.par_iter_mut().enumerate().for_each(|(i, v)| {
        let g = group[i];
        if g.is_prescribed() && platens {
            // Platen particles: set by `boundary_velocity`.
            return;
        }
        for d in 0..dims {
            // Free: specimen particles, and the lateral components of loaded
            // ones unless held (a clamp).
            if !g.is_prescribed() || (d != axis && !scene.lateral_fixed) {
                v[d] += ctl.dt * acc[i][d];
            }
        }
        if g.is_prescribed() {
            // Loaded specimen particles (diametral arcs, clamps): axial speed
            // prescribed, lateral motion free unless `lateral_fixed`.
            v[axis] = platen_velocity(g, ctl.boundary_speed, axis)[axis];
        }
    });
}
