//! What a run leaves behind when its solution becomes non-finite (issue 7, in
//! part): a last snapshot and `failure_report.json` naming the step, the first bad
//! particle, its fields and its neighbours, so a blow-up can be traced to where it
//! started.

use crate::output::{write_atomic, VtkSeries};
use crate::state::{ParticleState, Scene};
use anyhow::{Context, Result};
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
    /// Distance to the bad particle, m (reference positions).
    pub distance: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FailureReport {
    pub step: u64,
    pub time: f64,
    pub reason: String,
    /// Particles with a non-finite field.
    pub bad_particles: usize,
    pub first_bad: Option<ParticleFields>,
    /// The first bad particle's neighbours within 2h of its reference position.
    pub neighbours: Vec<ParticleFields>,
}

fn finite(s: &ParticleState, i: usize) -> bool {
    s.x[i]
        .iter()
        .chain(&s.v[i])
        .chain(&s.dev_stress[i])
        .all(|c| c.is_finite())
        && s.rho[i].is_finite()
        && s.mean_stress[i].is_finite()
}

fn fields(s: &ParticleState, i: usize, from: [f64; 3]) -> ParticleFields {
    let d = [
        s.x0[i][0] - from[0],
        s.x0[i][1] - from[1],
        s.x0[i][2] - from[2],
    ];
    ParticleFields {
        index: i,
        group: format!("{:?}", s.group[i]),
        x0: s.x0[i],
        x: s.x[i],
        v: s.v[i],
        density: s.rho[i],
        mean_stress: s.mean_stress[i],
        dev_stress: s.dev_stress[i],
        damage: s.damage[i],
        distance: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
    }
}

/// Build the report of a failed state.
pub fn report(
    scene: &Scene,
    s: &ParticleState,
    step: u64,
    time: f64,
    reason: &str,
) -> FailureReport {
    let bad: Vec<usize> = (0..s.len()).filter(|&i| !finite(s, i)).collect();
    let first = bad.first().copied();
    let neighbours = match first {
        None => Vec::new(),
        Some(b) => {
            let from = s.x0[b];
            let r2 = scene.kernel.support().powi(2);
            (0..s.len())
                .filter(|&j| j != b)
                .map(|j| fields(s, j, from))
                .filter(|f| f.distance * f.distance < r2)
                .collect()
        }
    };
    FailureReport {
        step,
        time,
        reason: reason.to_string(),
        bad_particles: bad.len(),
        first_bad: first.map(|b| fields(s, b, s.x0[b])),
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
) -> Result<()> {
    if let Some(v) = vtk {
        v.write(scene, s, r.step, r.time)
            .context("writing the last snapshot")?;
        v.finish(&scene.case.name)
            .context("writing the snapshot series")?;
    }
    let json = serde_json::to_vec_pretty(r)?;
    write_atomic(&dir.join("failure_report.json"), &json).context("writing failure_report.json")
}
