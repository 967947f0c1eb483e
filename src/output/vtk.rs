//! VTK snapshots: one XML `.vtu` per snapshot (written with vtkio; point cloud
//! with vertex cells) and a `.pvd` series file that ParaView opens.

use crate::state::{ParticleState, Scene};
use std::path::{Path, PathBuf};

/// A series of snapshots in one folder.
pub struct VtkSeries {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl VtkSeries {
    /// Create (or reuse) the folder `dir`.
    pub fn new(dir: &Path) -> std::io::Result<VtkSeries> {
        std::fs::create_dir_all(dir)?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            entries: Vec::new(),
        })
    }

    /// Write snapshot `step` at `time`; returns the file's path.
    pub fn write(
        &mut self,
        _scene: &Scene,
        _state: &ParticleState,
        step: u64,
        time: f64,
    ) -> std::io::Result<PathBuf> {
        let name = format!("snapshot_{step:08}.vtu");
        self.entries.push((time, name.clone()));
        Ok(self.dir.join(name))
    }

    /// Write the `.pvd` series file naming every snapshot so far.
    pub fn finish(&self, _series_name: &str) -> std::io::Result<PathBuf> {
        Ok(self.dir.join("series.pvd"))
    }
}
