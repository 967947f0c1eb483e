//! Reductions for the history (MODEL.md 9) and the time step (MODEL.md 7).
//!
//! "Material" particles are the specimen's, loaded arcs included; platen particles
//! are boundary only (their `v` is a ghost velocity, `cpu::boundary`). Energies,
//! momentum, pressure and counts are over material particles, the mean pressure
//! over those in `output.pressure_region` (the whole specimen by default; the
//! thesis' DIFp averages a central region). Boundary power is
//! the axial constraint force times the prescribed axial speed,
//! `−Σ_{Top,Bottom} m a_axis v_axis`, plus the confining traction's power: a
//! laterally free platen is frictionless and does no lateral work.

use super::boundary::platen_velocity;
use crate::physics::tensor::{sym_ddot, v3};
use crate::state::{Diagnostics, Group, ParticleState, Scene, Vec3};

/// `speed` is the boundary speed of the last step.
pub fn reduce(
    scene: &Scene,
    s: &ParticleState,
    acc: &[Vec3],
    confinement: f64,
    speed: f64,
) -> Diagnostics {
    let mut d = Diagnostics::default();
    let ax = scene.load_axis;
    let (mut vol, mut pv) = (0.0, 0.0);
    // The particles the mean pressure is averaged over (`output.pressure_region`).
    let region = scene.case.output.pressure_region;
    for i in 0..s.len() {
        let m = s.mass[i];
        let v = v3(s.v[i]);
        let g = s.group[i];
        let mat = &scene.materials[s.material[i] as usize];
        d.max_signal = d
            .max_signal
            .max((scene.sound_speed(s, i) + v.length()) / scene.h);
        if g.is_prescribed() {
            let f = if g == Group::Top {
                &mut d.force_top
            } else {
                &mut d.force_bottom
            };
            *f = (v3(*f) + m * v3(acc[i])).to_array();
            d.boundary_power -= m * acc[i][ax] * platen_velocity(g, speed, ax)[ax];
            if scene.platens {
                continue;
            }
        }
        d.momentum = (v3(d.momentum) + m * v).to_array();
        let vi = m / s.rho[i];
        d.kinetic_energy += 0.5 * m * v.length_squared();
        d.thermal_energy += m * s.energy[i];
        let dev = &s.dev_stress[i];
        d.strain_energy += vi
            * (s.mean_stress[i] * s.mean_stress[i] / (2.0 * mat.bulk_modulus)
                + sym_ddot(dev, dev) / (4.0 * mat.shear_modulus))
            / scene.modulus_factor(&s.modulus_factor, i);
        if region.contains(&scene.case.geometry, &s.x0[i]) {
            vol += vi;
            pv -= vi * s.mean_stress[i];
        }
        if s.damage[i] > 0.0 {
            d.damaged += 1;
        }
        if s.damage[i] >= 1.0 {
            d.failed += 1;
        }
        if scene.confined {
            d.boundary_power -= confinement * v3(s.surface[i]).dot(v);
        }
    }
    d.mean_pressure = if vol > 0.0 { pv / vol } else { 0.0 };
    d
}
