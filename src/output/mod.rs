//! Outputs (DESIGN.md "Output folder"): `history.csv`, `summary.json`, and VTK
//! snapshots with a `.pvd` series; `plot` draws the pictures from them.

pub mod history;
pub mod plot;
pub mod summary;
pub mod vtk;

pub use history::{HistoryRow, HistoryWriter};
pub use summary::Summary;
pub use vtk::VtkSeries;

use std::io::Write;
use std::path::Path;

/// Write a file atomically: to a temporary name beside it, sync, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
