//! Conservative smoothing (thesis 3.33; MODEL.md 6):
//! `Ū_i = Σ_{j≠i} V_j U_j W_ij / Σ_{j≠i} V_j W_ij`, `U_i ← U_i + α (Ū_i − U_i)` for
//! density, velocity (not of prescribed particles) and energy.

use super::neighbours::Neighbours;
use crate::physics::tensor::v3;
use crate::state::{ParticleState, Scene, Vec3};
use glam::DVec3;
use rayon::prelude::*;

pub fn smoothing(scene: &Scene, s: &mut ParticleState, nb: &Neighbours, alpha: f64) {
    let energy = scene.numerics.energy;
    let dims = scene.dims;
    let new: Vec<(f64, Vec3, f64)> = (0..s.len())
        .into_par_iter()
        .map(|i| {
            let (mut wsum, mut rho, mut v, mut e) = (0.0, 0.0, DVec3::ZERO, 0.0);
            for p in nb.of(i) {
                let j = p.j as usize;
                let vw = s.mass[j] / s.rho[j] * p.w;
                wsum += vw;
                rho += vw * s.rho[j];
                v += vw * v3(s.v[j]);
                e += vw * s.energy[j];
            }
            if wsum <= 0.0 {
                return (s.rho[i], s.v[i], s.energy[i]);
            }
            let mut vi = v3(s.v[i]);
            if !s.group[i].is_prescribed() {
                // In-plane components only (z stays exactly zero in 2-D).
                let vbar = v / wsum;
                for d in 0..dims {
                    vi[d] += alpha * (vbar[d] - vi[d]);
                }
            }
            let ei = if energy {
                s.energy[i] + alpha * (e / wsum - s.energy[i])
            } else {
                s.energy[i]
            };
            (
                s.rho[i] + alpha * (rho / wsum - s.rho[i]),
                vi.to_array(),
                ei,
            )
        })
        .collect();
    for (i, (r, v, e)) in new.into_iter().enumerate() {
        s.rho[i] = r;
        s.v[i] = v;
        s.energy[i] = e;
    }
}
