//! The GPU side of `rocksph bench`: [`GpuStepper`] as a [`Benchable`] (work
//! counts counted on the GPU, pass times from GPU timestamp queries where the
//! adapter has them, dispatches and bytes per step from the bind groups).

use super::Benchable;
use crate::gpu::GpuStepper;
use crate::state::StepControl;

impl Benchable for GpuStepper {
    fn pair_counts(&self) -> Option<(u64, u64)> {
        self.count_pairs().ok()
    }
    fn passes_per_step(&self) -> Option<u32> {
        Some(self.stats.dispatches_per_step)
    }
    fn bytes_per_particle_step(&self) -> Option<f64> {
        self.bytes_per_particle_step().ok()
    }
    fn profile(&mut self, controls: &[StepControl]) -> Option<Vec<(String, f64)>> {
        let ctl = controls.first()?;
        match self.profile_passes(ctl, controls.len()) {
            Ok(Some(p)) => Some(p),
            _ => None,
        }
    }
    fn work_search(&self) -> Option<super::model::Search> {
        Some(super::model::Search::CellWalk)
    }
    fn pass_timer(&self) -> &'static str {
        if self.has_timestamps() {
            "gpu timestamps"
        } else {
            "none"
        }
    }
}
