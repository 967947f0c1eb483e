//! Shepard density re-initialisation (thesis 3.18; MODEL.md 6):
//! `ρ_i = Σ_j m_j W_ij / Σ_j V_j W_ij` with `j = i` included.

use super::neighbours::Neighbours;
use crate::state::{ParticleState, Scene};
use rayon::prelude::*;

pub fn shepard(scene: &Scene, s: &mut ParticleState, nb: &Neighbours) {
    let w0 = scene.kernel.w0();
    let new: Vec<f64> = (0..s.len())
        .into_par_iter()
        .map(|i| {
            let mut num = s.mass[i] * w0;
            let mut den = s.mass[i] / s.rho[i] * w0;
            for p in nb.of(i) {
                let j = p.j as usize;
                num += s.mass[j] * p.w;
                den += s.mass[j] / s.rho[j] * p.w;
            }
            num / den
        })
        .collect();
    s.rho = new;
}
