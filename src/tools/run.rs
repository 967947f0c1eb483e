//! `rocksph run`: one case from start to end (or from its last checkpoint) on the
//! chosen backend, with the outputs in one folder and a one-line summary.

use super::backend::{resolve_output_defaults, resume_output_defaults, sized_stepper, Backend};
use super::load_case;
use crate::driver::{self, checkpoint, RunOptions};
use crate::state::{BackendInfo, Scene};
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    case: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Output folder (default out/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite the results of an earlier run in the output folder.
    #[arg(long)]
    force: bool,
    /// Continue the run in this output folder from its last checkpoint.
    #[arg(long, value_name = "OUT_DIR", conflicts_with_all = ["out", "force"])]
    resume: Option<PathBuf>,
    /// Override a case field by its JSON path, e.g. --set loading.v0=0.15.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
}

/// The backend line printed before a run: name, adapter, driver and API.
pub fn backend_line(info: &BackendInfo) -> String {
    format!(
        "backend {}: {}{}{}",
        info.backend,
        info.adapter,
        if info.driver.is_empty() {
            String::new()
        } else {
            format!(", driver {}", info.driver)
        },
        if info.api.is_empty() {
            String::new()
        } else {
            format!(", {}", info.api)
        }
    )
}

/// Run (or resume) the case, print the summary line.
pub fn execute(args: Args) -> Result<()> {
    let Args {
        case,
        backend,
        out,
        force,
        resume,
        sets,
    } = args;
    let mut given = match (&resume, &case) {
        (Some(_), None) => None,
        _ => Some(load_case(&case, &sets)?),
    };
    let header = match &resume {
        Some(dir) => Some(checkpoint::read_header(dir)?),
        None => None,
    };
    if let (Some(g), Some(h)) = (given.as_mut(), &header) {
        resume_output_defaults(g, &h.case);
    }
    let case = match (&header, &given) {
        (Some(h), _) => h.case.clone(),
        (None, Some(c)) => c.clone(),
        (None, None) => unreachable!("a case is loaded unless resuming"),
    };
    let out = match &resume {
        Some(dir) => dir.clone(),
        None => out.unwrap_or_else(|| PathBuf::from("out").join(&case.name)),
    };
    if resume.is_none() {
        driver::check_output_dir(&out, force)?;
    }
    let mut scene = Scene::new(&case);
    // Size the scene before anything scene-sized is allocated.
    let particles = match &header {
        Some(h) => h.particles as u64,
        None => crate::setup::particle_count(&case),
    };
    let mut stepper = sized_stepper(backend, &scene, particles)?;
    resolve_output_defaults(&mut scene.case, &stepper.info());
    let state = match &resume {
        Some(_) => None,
        None => Some(crate::setup::try_build(&case).map_err(anyhow::Error::msg)?),
    };
    eprintln!("{}", backend_line(&stepper.info()));
    let opts = RunOptions {
        out_dir: Some(out.clone()),
        progress: true,
    };
    let r = match state {
        None => driver::resume(given.as_ref(), stepper.as_mut(), &opts),
        Some(state) => driver::run_from(&scene, state, stepper.as_mut(), &opts),
    }
    .with_context(|| format!("running case '{}'", case.name))?;
    let s = &r.summary;
    println!(
        "{}: {} particles, {} steps to t = {:.4e} s ({}) in {:.1} s on {} ({:.3e} particle-steps/s){}",
        s.case,
        s.particles,
        s.steps,
        s.end_time,
        s.stop_reason,
        s.wall_seconds,
        s.adapter,
        s.particle_steps_per_second,
        // A free or clamped scene has no boundary stress to report.
        if !case.loading.loads_specimen() {
            String::new()
        } else {
            format!(
                "; peak stress {:.4e} Pa at strain {:.4e}{}",
                s.peak_stress,
                s.strain_at_peak,
                s.tensile_strength
                    .or(s.peak_tensile_stress)
                    .map(|t| format!("; tensile strength {t:.4e} Pa"))
                    .unwrap_or_default()
            )
        }
    );
    println!("outputs in {}", out.display());
    Ok(())
}
