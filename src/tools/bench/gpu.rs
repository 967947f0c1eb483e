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
    /// The GPU's Verlet lists (`gpu::buffers::LIST_SKIN` of the support), which
    /// every reordering rebuilds (`reorder_every` steps); the skin criterion can
    /// rebuild them sooner, which the model does not count.
    fn work_search(&self) -> Option<super::model::Search> {
        Some(super::model::Search::Verlet {
            skin: self.scene().kernel.support() * crate::gpu::buffers::LIST_SKIN,
            rebuild_every: u32::try_from(self.reorder_every.max(1)).unwrap_or(u32::MAX),
        })
    }
    fn pass_timer(&self) -> &'static str {
        if self.has_timestamps() {
            "gpu timestamps"
        } else {
            "none"
        }
    }
}
