//! Outputs (DESIGN.md "Output folder"): `history.csv`, `summary.json`, and VTK
//! snapshots with a `.pvd` series; `rocksph plot` (`tools::plot`) draws the
//! pictures from them.
//!
//! Safe outputs: every whole file (snapshots, the series file,
//! `summary.json`, `failure_report.json`, the checkpoint) is written through
//! [`write_atomic_with`]: to a temporary name beside it, synced, renamed over the
//! old one, then the folder synced (unix), so a reader, a killed run or a full
//! disk never leaves a half-written file under the real name, and the previous
//! version stays intact until the new one is complete. Failures are
//! [`WriteError`]s: one line naming the file, the OS reason, and what to do.

pub mod history;
pub mod summary;
pub mod vtk;

pub use history::{HistoryRow, HistoryWriter};
pub use summary::{Summary, SummaryExtras};
pub use vtk::VtkSeries;

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// An output file that could not be written: the file, the stage that failed,
/// the OS reason, and a hint for the common causes (disk full, no permission,
/// read-only file system, a path component that is not a folder).
#[derive(Debug)]
pub struct WriteError {
    path: PathBuf,
    stage: String,
    source: io::Error,
}

impl WriteError {
    /// The error of `stage` (e.g. "writing") for the output file `path`.
    pub fn new(path: &Path, stage: impl Into<String>, source: io::Error) -> WriteError {
        WriteError {
            path: path.to_path_buf(),
            stage: stage.into(),
            source,
        }
    }

    /// The file that was being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The OS error's kind.
    pub fn kind(&self) -> io::ErrorKind {
        self.source.kind()
    }

    /// The OS error number, where there is one (28 = ENOSPC on Linux).
    pub fn raw_os_error(&self) -> Option<i32> {
        self.source.raw_os_error()
    }

    /// What to do about it, for the common causes ("" otherwise).
    fn hint(&self) -> String {
        let folder = self
            .path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let intact = if self.path.exists() {
            format!("the previous {} is intact", self.path.display())
        } else {
            format!("{} was not written", self.path.display())
        };
        // Linux numbers: EPERM 1, ENOENT 2, EACCES 13, ENOTDIR 20, ENOSPC 28,
        // EROFS 30, EDQUOT 122 (the kinds cover the other systems).
        match (self.source.raw_os_error(), self.source.kind()) {
            (Some(28 | 122), _) | (_, io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded) => {
                format!(
                    "; disk full: free space on the file system of {} or choose another --out; {intact}",
                    folder.display()
                )
            }
            (Some(30), _) | (_, io::ErrorKind::ReadOnlyFilesystem) => format!(
                "; no permission to write {}: it is on a read-only file system; choose another --out",
                folder.display()
            ),
            (Some(1 | 13), _) | (_, io::ErrorKind::PermissionDenied) => format!(
                "; no permission to write in {}: choose another --out or change the folder's permissions",
                folder.display()
            ),
            (Some(20), _) | (_, io::ErrorKind::NotADirectory) => format!(
                "; a part of {} is a file, not a folder: choose another --out",
                folder.display()
            ),
            (Some(2), _) | (_, io::ErrorKind::NotFound) => {
                format!("; the folder {} does not exist", folder.display())
            }
            _ => String::new(),
        }
    }
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // One line: the OS reason is part of the message, so there is no source
        // to repeat it in an error chain.
        write!(
            f,
            "cannot write {} ({}): {}{}",
            self.path.display(),
            self.stage,
            self.source,
            self.hint()
        )
    }
}

impl std::error::Error for WriteError {}

impl From<WriteError> for io::Error {
    fn from(e: WriteError) -> io::Error {
        io::Error::new(e.kind(), e)
    }
}

/// The temporary file [`write_atomic_with`] writes before renaming it to `path`:
/// `<name>.tmp` in the same folder (so the rename stays on one file system).
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Write `bytes` to `path` atomically (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Write a file atomically: `fill` writes the contents into a buffered writer on
/// the temporary file [`tmp_path`]; the file is then flushed, synced, renamed to
/// `path` and (unix) the folder synced, so that the rename itself is durable.
///
/// Any failure (of `fill` or of the file system) removes the temporary file and
/// leaves whatever `path` held before untouched. `fill` is generic so that large
/// files stream without a copy in memory, and so that tests can inject a failure
/// part-way (e.g. `io::Error::from_raw_os_error(28)`, ENOSPC).
pub fn write_atomic_with<F>(path: &Path, fill: F) -> Result<(), WriteError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let tmp = tmp_path(path);
    let file = std::fs::File::create(&tmp).map_err(|e| {
        WriteError::new(
            path,
            format!("creating the temporary file {}", tmp.display()),
            e,
        )
    })?;
    // From here on, the temporary file is ours to remove on any failure.
    let fail = |stage: &str, e: io::Error| {
        let _ = std::fs::remove_file(&tmp);
        WriteError::new(path, stage, e)
    };
    let mut w = BufWriter::new(file);
    fill(&mut w).map_err(|e| fail("writing", e))?;
    let file = w
        .into_inner()
        .map_err(|e| fail("writing", e.into_error()))?;
    file.sync_all().map_err(|e| fail("syncing", e))?;
    drop(file);
    std::fs::rename(&tmp, path)
        .map_err(|e| fail(&format!("renaming {} into place", tmp.display()), e))?;
    sync_folder(path).map_err(|e| WriteError::new(path, "syncing its folder", e))
}

/// Make a rename in the folder of `path` durable (unix: fsync the folder; file
/// systems that cannot sync a folder are let be).
fn sync_folder(path: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        match std::fs::File::open(folder).and_then(|d| d.sync_all()) {
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::InvalidInput | io::ErrorKind::Unsupported
                ) =>
            {
                Ok(())
            }
            r => r,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        Ok(())
    }
}
