//! The GPU side of `rocksph bench`: [`GpuStepper`] as a [`Benchable`] (work
//! counts counted on the GPU, pass times from GPU timestamp queries where the
//! adapter has them, dispatches and bytes per step from the bind groups), and the
//! GPU/CPU comparison of a ladder measured in one run.

use super::stepper::GpuStepper;
use crate::bench::{BenchRow, Benchable};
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
    fn pass_timer(&self) -> &'static str {
        if self.has_timestamps() {
            "gpu timestamps"
        } else {
            "none"
        }
    }
}

/// GPU/CPU throughput ratio per scene measured in the same run.
pub fn ratios(rows: &[BenchRow]) -> Vec<(String, usize, f64)> {
    let mut out = Vec::new();
    for g in rows.iter().filter(|r| r.backend == "gpu") {
        if let Some(c) = rows
            .iter()
            .find(|r| r.backend == "cpu" && r.scene == g.scene)
        {
            out.push((
                g.scene.clone(),
                g.particles,
                g.particle_steps_per_second / c.particle_steps_per_second,
            ));
        }
    }
    out
}

/// Print the work counts and the GPU/CPU ratios.
pub fn print_work(rows: &[BenchRow]) {
    println!();
    println!("work counts per particle and step (pairs counted on each backend's own search):");
    println!(
        "  {:<7} {:<16} {:>10} {:>10} {:>14} {:>16} {:<16}",
        "backend", "scene", "cand/p", "kept/p", "passes/step", "bytes/p-step", "pass timer"
    );
    for r in rows {
        let o = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.1}"));
        println!(
            "  {:<7} {:<16} {:>10} {:>10} {:>14} {:>16} {:<16}",
            r.backend,
            r.scene,
            o(r.candidates_per_particle),
            o(r.mean_neighbours),
            r.passes_per_step.map_or("-".into(), |p| p.to_string()),
            r.bytes_per_particle_step
                .map_or("-".into(), |b| format!("{b:.0}")),
            r.pass_timer
        );
    }
    let rt = ratios(rows);
    if !rt.is_empty() {
        println!();
        println!("GPU/CPU throughput ratio (particle-steps/s, same run):");
        for (scene, n, r) in rt {
            println!("  {scene:<16} {n:>9} particles  x{r:.3}");
        }
    }
}
