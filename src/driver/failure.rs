//! What a run leaves behind when it fails numerically (failure detection): a
//! non-finite or runaway particle caught by the per-step guard, or a collapsed Δt.
//! A last snapshot and `failure_report.json` naming the step, the first bad
//! particle, its fields and its neighbours, so a blow-up can be traced to where it
//! started.

use super::error::{DriverError, OutputContext};
use crate::guard;
use crate::output::{write_atomic, VtkSeries};
use crate::state::{ParticleState, Scene};
use serde::Serialize;
use std::path::Path;

/// One particle's fields in the report.
#[derive(Debug, Clone, Serialize)]
pub struct ParticleFields {
    pub index: usize,
    pub group: String,
    pub x0: [f64; 3],
    pub x: [f64; 3],
    pub v: [f64; 3],
    pub density: f64,
    pub mean_stress: f64,
    pub dev_stress: [f64; 6],
    pub damage: f64,
    pub plastic_strain: f64,
    /// |v|, m/s.
    pub speed: f64,
    /// ρ/ρ0.
    pub density_ratio: f64,
    /// The guard limit it breaks, if any ([`crate::guard`]).
    pub violation: Option<String>,
    /// Distance to the bad particle, m (reference positions).
    pub distance: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FailureReport {
    pub step: u64,
    pub time: f64,
    /// The Δt in force, s.
    pub dt: f64,
    pub reason: String,
    /// Particles that break a guard limit (non-finite, speed, density ratio).
    pub bad_particles: usize,
    pub first_bad: Option<ParticleFields>,
    /// Its neighbours within the kernel support of its reference position.
    /// The particle the failure is traced to: the one the guard named, else the
    /// first that breaks a limit, else the fastest.
    pub neighbours: Vec<ParticleFields>,
}

fn fields(scene: &Scene, s: &ParticleState, i: usize, from: [f64; 3]) -> ParticleFields {
    let d = [
        s.x0[i][0] - from[0],
        s.x0[i][1] - from[1],
        s.x0[i][2] - from[2],
    ];
    let v = s.v[i];
    ParticleFields {
        index: i,
        group: format!("{:?}", s.group[i]),
        x0: s.x0[i],
        x: s.x[i],
        v,
        density: s.rho[i],
        mean_stress: s.mean_stress[i],
        dev_stress: s.dev_stress[i],
        damage: s.damage[i],
        plastic_strain: s.plastic_strain[i],
        speed: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        density_ratio: s.rho[i] / scene.materials[s.material[i] as usize].density,
        violation: guard::violation(scene, s, i).map(|v| v.describe(&scene.guard)),
        distance: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
    }
}

/// Build the report of a failed state.
pub fn report(
    scene: &Scene,
    s: &ParticleState,
    step: u64,
    time: f64,
    dt: f64,
    reason: &str,
    particle: Option<usize>,
) -> FailureReport {
    let bad: Vec<usize> = (0..s.len())
        .filter(|&i| guard::violation(scene, s, i).is_some())
        .collect();
    let speed2 = |i: usize| s.v[i].iter().map(|c| c * c).sum::<f64>();
    let fastest = (0..s.len()).max_by(|&a, &b| speed2(a).total_cmp(&speed2(b)));
    let first = particle
        .filter(|&p| p < s.len())
        .or(bad.first().copied())
        .or(fastest);
    let neighbours = match first {
        None => Vec::new(),
        Some(b) => {
            let from = s.x0[b];
            let r2 = scene.kernel.support().powi(2);
            (0..s.len())
                .filter(|&j| j != b)
                .map(|j| fields(scene, s, j, from))
                .filter(|f| f.distance * f.distance < r2)
                .collect()
        }
    };
    FailureReport {
        step,
        time,
        dt,
        reason: reason.to_string(),
        bad_particles: bad.len(),
        first_bad: first.map(|b| fields(scene, s, b, s.x0[b])),
        neighbours,
    }
}

/// Write the last snapshot and `failure_report.json` into `dir`.
pub fn write(
    dir: &Path,
    scene: &Scene,
    vtk: Option<&mut VtkSeries>,
    s: &ParticleState,
    r: &FailureReport,
) -> Result<(), DriverError> {
    if let Some(v) = vtk {
        v.write(scene, s, r.step, r.time)
            .output(|| "writing the last snapshot".into())?;
        v.finish(&scene.case.name)
            .output(|| "writing the snapshot series".into())?;
    }
    let json = serde_json::to_vec_pretty(r)?;
    write_atomic(&dir.join("failure_report.json"), &json).map_err(|error| DriverError::Write {
        what: "writing failure_report.json".into(),
        error,
    })
}
