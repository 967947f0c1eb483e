//! Energy rate (3.39) with the pair forces of `momentum`, evaluated with the
//! time-centred velocity so that the discrete work of the pair forces over a step
//! goes exactly into `e` (switched on by `numerics.energy`):
//!
//! `de_i/dt = −½ Σ_j m_j F_ij · v̄_ij`, `v̄ = (v^{n-½} + v^{n+½})/2`.
//!
//! Run after `integrate_velocity`; `v^{n-½} = v^{n+½} − Δt a^n` is reconstructed
//! for free particles (prescribed particles use their current velocity), so no
//! copy of the old velocities is kept. With the start-of-step velocity instead,
//! an elastic free body gained 3.4 % of its energy in 600 steps (measured).

use super::momentum::pair_force;
use super::neighbours::Neighbours;
use crate::physics::tensor::{v3, Mat3};
use crate::state::{ParticleState, Scene, Vec3};
use rayon::prelude::*;

pub fn energy(
    scene: &Scene,
    s: &ParticleState,
    nb: &Neighbours,
    b: &[Mat3],
    acc: &[Vec3],
    dt: f64,
    de: &mut [f64],
) {
    let old = |k: usize| -> Vec3 {
        if s.group[k].is_prescribed() {
            s.v[k]
        } else {
            (v3(s.v[k]) - dt * v3(acc[k])).to_array()
        }
    };
    de.par_iter_mut().enumerate().for_each(|(i, e)| {
        let mut sum = 0.0;
        let (vi_old, vi) = (v3(old(i)), v3(s.v[i]));
        for p in nb.of(i) {
            let j = p.j as usize;
            let f = pair_force(scene, s, b, i, p, old);
            // v̄_ij = (v_i^{n-½} + v_i^{n+½} − v_j^{n-½} − v_j^{n+½}) / 2.
            let vbar = 0.5 * (vi_old + vi - v3(old(j)) - v3(s.v[j]));
            sum -= 0.5 * s.mass[j] * f.dot(vbar);
        }
        *e = sum;
    });
}
