//! The driver's errors. Each is one self-contained line: where a cause is wrapped
//! (an OS error, a stepper's error), its text is part of the message, so that
//! `{}` and `{:#}` print the whole story and a chain printer does not repeat it.

use super::checkpoint::CheckpointError;
use crate::output::WriteError;
use crate::state::SolverError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a run stopped with an error.
#[derive(Debug, Error)]
pub enum DriverError {
    /// The run stopped on a numerical failure (failure detection): the step, the
    /// particle, the limit it broke, where the report is, the last checkpoint.
    #[error("{message}")]
    Failed { step: u64, message: String },
    /// The run failed numerically and the failure report could not be written.
    #[error("the run failed at step {step} ({reason}) and its failure report could not be written; {hint}: {error}")]
    ReportNotWritten {
        step: u64,
        reason: String,
        hint: String,
        error: Box<DriverError>,
    },
    /// The stepper failed to step on (not a guard trip: a lost device, a GPU error).
    #[error("stepping on from step {step} ({hint}): {error}")]
    Step {
        step: u64,
        hint: String,
        error: SolverError,
    },
    #[error("uploading the particle state: {0}")]
    Upload(SolverError),
    /// A stepper's diagnostics or download failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// An output file or folder could not be created, continued or written.
    #[error("{what}: {error}")]
    Output { what: String, error: std::io::Error },
    /// A history row or snapshot could not be written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A whole file (summary, failure report) could not be written atomically.
    #[error("{what}: {error}")]
    Write { what: String, error: WriteError },
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A checkpoint could not be read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("writing a checkpoint (the previous one is intact): {0}")]
    CheckpointWrite(CheckpointError),
    #[error("output folder {} already holds a run's results ({files}); choose another --out or pass --force to overwrite", dir.display())]
    OutputExists { dir: PathBuf, files: String },
    #[error("resume needs the output folder of the run")]
    NoOutputDir,
    #[error("the case given differs from the one in {} (case '{name}'); resume with the same case and --set values", checkpoint.display())]
    CaseDiffers { checkpoint: PathBuf, name: String },
}

/// `.output(what)`: an I/O error with what was being done.
pub(crate) trait OutputContext<T> {
    fn output(self, what: impl FnOnce() -> String) -> Result<T, DriverError>;
}

impl<T> OutputContext<T> for std::io::Result<T> {
    fn output(self, what: impl FnOnce() -> String) -> Result<T, DriverError> {
        self.map_err(|error| DriverError::Output {
            what: what(),
            error,
        })
    }
}
