//! The host loop, common to every stepper (DESIGN.md `src/driver/`): the
//! schedule (time → step controls, the Δt rule: [`schedule`]), boundary motion and
//! work, reaction forces, stress and strain measures, stop criteria, history rows,
//! snapshots, checkpoints and the summary, in the stages of a [`Run`].
//!
//! The driver depends on `state` (the scene, the state, the [`Stepper`] trait),
//! `case`, `guard` and `output` only: it is handed the initial state (or a
//! checkpoint) and the summary's set-up entries ([`RunOptions::extras`]) by its
//! caller (`tools::run::run_case` builds both from a case).

pub mod checkpoint;
mod error;
pub mod eta;
pub mod failure;
mod progress;
mod run;
pub mod schedule;
pub mod strength_reached;

pub use error::DriverError;
pub use progress::Progress;
pub use run::{Run, BATCH_ROWS, BATCH_STEPS};
pub use schedule::{controls, time_step, DtRule};

use crate::case::{Case, Geometry, Loading};
use crate::output::{HistoryRow, Summary, SummaryExtras};
use crate::state::{Diagnostics, ParticleState, Scene, Stepper};
use std::path::PathBuf;

/// Where and whether to write outputs, whether to print progress, the Δt rule and
/// the summary's set-up entries.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder; `None` runs without writing files (tests, benchmarks).
    pub out_dir: Option<PathBuf>,
    /// Print a progress line on a terminal.
    pub progress: bool,
    /// Adaptive Δt (the default), or one Δt for the whole run.
    pub dt: DtRule,
    /// The summary's entries only the set-up knows (none by default).
    pub extras: SummaryExtras,
    /// Step a stepper with its own clock (the GPU: `Stepper::has_clock`) from
    /// the host's controls all the same, a chunk per Δt update, as the CPU
    /// path (for comparing the two; off by default).
    pub host_controls: bool,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub history: Vec<HistoryRow>,
    pub summary: Summary,
    pub final_state: ParticleState,
    pub final_diagnostics: Diagnostics,
}

/// How a run starts: from an initial state, or from a checkpoint.
pub enum Start {
    Fresh(ParticleState),
    Resume(Box<checkpoint::Header>, ParticleState),
}

/// Refuse to write into a folder that already holds a run's results
/// (`history.csv` or `summary.json`) unless `force` (safe outputs, `output`).
pub fn check_output_dir(dir: &std::path::Path, force: bool) -> Result<(), DriverError> {
    let existing: Vec<&str> = ["history.csv", "summary.json"]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !existing.is_empty() && !force {
        return Err(DriverError::OutputExists {
            dir: dir.to_path_buf(),
            files: existing.join(", "),
        });
    }
    Ok(())
}

/// Run from an initial state to the stop criterion on `stepper`, writing outputs
/// per `opts`.
pub fn run_from(
    scene: &Scene,
    state: ParticleState,
    stepper: &mut dyn Stepper,
    opts: &RunOptions,
) -> Result<RunResult, DriverError> {
    Run::start(scene, stepper, opts, Start::Fresh(state))?.to_end()
}

/// Continue the run in `opts.out_dir` from its checkpoint (`header`, `state`, as
/// [`checkpoint::read`] gives them): the history continues after the checkpoint's
/// row without gaps or duplicates. `case`, when given, must equal the
/// checkpoint's case (after its --set overrides).
pub fn resume_from(
    case: Option<&Case>,
    header: checkpoint::Header,
    state: ParticleState,
    stepper: &mut dyn Stepper,
    opts: &RunOptions,
) -> Result<RunResult, DriverError> {
    let Some(dir) = &opts.out_dir else {
        return Err(DriverError::NoOutputDir);
    };
    if let Some(c) = case {
        if *c != header.case {
            return Err(DriverError::CaseDiffers {
                checkpoint: checkpoint::path(dir),
                name: header.case.name.clone(),
            });
        }
    }
    let scene = Scene::new(&header.case);
    Run::start(
        &scene,
        stepper,
        opts,
        Start::Resume(Box::new(header), state),
    )?
    .to_end()
}

/// Brazilian tensile strength `2 P_max / (π D t)` (thesis 4.3) for diametral or
/// platen-loaded discs.
pub fn brazilian_strength(case: &Case, peak_force: f64) -> Option<f64> {
    match (&case.geometry, &case.loading) {
        (Geometry::Disc { diameter }, Loading::Diametral { .. } | Loading::Platens { .. }) => {
            Some(2.0 * peak_force / (std::f64::consts::PI * diameter * case.thickness))
        }
        _ => None,
    }
}
