//! Work counts and timings for `rocksph bench`: host time per batch
//! ([`GpuStats`]), the neighbour lists' pair counts and builds ([`ListStats`]),
//! the bytes each step binds, and per-pass GPU times with timestamp queries.

use super::buffers::{COUNTERS, LIST_STATE, MATERIALS, PARAMS};
use super::dispatch::{grouped, Dispatch, Over};
use super::stepper::GpuStepper;
use crate::passes::Pass;
use crate::state::{SolverError, StepControl};
use std::time::Duration;

/// Work counts and timings for `rocksph bench`.
#[derive(Debug, Clone, Default)]
pub struct GpuStats {
    /// Host wall time of `advance` (including the wait at the end of a batch when
    /// `sync_each_batch`), summed.
    pub advance_time: Duration,
    pub steps: u64,
    /// Compute dispatches per step.
    pub dispatches_per_step: u32,
    /// Times the neighbour lists grew after an overflow.
    pub list_grows: u32,
}

/// The stepper's traffic with its device: queue submissions and blocking
/// read-backs (waits of the host on the device), counted as they happen (in
/// `Cell`s: the read-backs of `&self` methods count too); reported by
/// `Stepper::device_counts`.
#[derive(Debug, Clone, Default)]
pub struct IoCounts {
    pub submissions: std::cell::Cell<u64>,
    pub blocking_readbacks: std::cell::Cell<u64>,
}

impl IoCounts {
    pub fn submitted(&self) {
        self.submissions.set(self.submissions.get() + 1);
    }
    pub fn waited(&self) {
        self.blocking_readbacks
            .set(self.blocking_readbacks.get() + 1);
    }
    pub fn get(&self) -> crate::state::DeviceCounts {
        crate::state::DeviceCounts {
            submissions: self.submissions.get(),
            blocking_readbacks: self.blocking_readbacks.get(),
        }
    }
}

/// The neighbour lists' counters, read back from the GPU ([`GpuStepper::list_stats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ListStats {
    /// Builds since the upload (the first step's, each after a reordering, and
    /// each when a particle had moved more than half the skin).
    pub builds: u32,
    /// The longest list built (pairs within the support plus the skin).
    pub longest: u32,
    /// Slots per particle.
    pub slots: u32,
}

impl GpuStepper {
    /// The dispatches of a step without Shepard and the guard (those profiled
    /// and counted), in step order, fused as a step fuses them.
    fn profiled_dispatches(&self) -> Vec<Dispatch> {
        let passes: Vec<Pass> = self
            .passes
            .passes()
            .iter()
            .copied()
            .filter(|p| !matches!(p, Pass::Shepard | Pass::Guard))
            .collect();
        grouped(&passes)
            .into_iter()
            .flat_map(|(_, ds)| ds.iter().copied())
            .collect()
    }

    /// Candidate pairs tested and pairs kept by the gathers at the current
    /// positions: the entries of the neighbour lists and those within the
    /// support (after the lists' skin test and rebuild, if stale; counted on the
    /// GPU; for `rocksph bench`).
    pub fn count_pairs(&self) -> Result<(u64, u64), SolverError> {
        let b = self.bufs()?;
        let counters = b.get(&COUNTERS)?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pair counts"),
            });
        enc.clear_buffer(counters, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_pass(&mut pass, b, Pass::Neighbours, 0)?;
            let d = Dispatch {
                file: "pair_counts",
                entry: "main",
                over: Over::Particles,
                rebuild: false,
            };
            self.encode_dispatch(&mut pass, b, &d, 0, &b.step_group)?;
        }
        self.submit(enc);
        let raw = self.read_back(counters, 8)?;
        let c: &[u32] = bytemuck::cast_slice(&raw);
        Ok((c[0] as u64, c[1] as u64))
    }

    /// The neighbour lists' builds, longest list and slots (one read-back).
    pub fn list_stats(&self) -> Result<ListStats, SolverError> {
        let b = self.bufs()?;
        let raw = self.read_back(b.get(&LIST_STATE)?, 16)?;
        let w: &[u32] = bytemuck::cast_slice(&raw);
        Ok(ListStats {
            builds: w[1],
            longest: w[2],
            slots: b.sizes.list_slots as u32,
        })
    }

    /// Time per pass with GPU timestamps (one compute pass per dispatch) over
    /// `steps`, when the adapter has TIMESTAMP_QUERY; else `None`. The state
    /// advances by these steps.
    pub fn profile_passes(
        &mut self,
        ctl: &StepControl,
        steps: usize,
    ) -> Result<Option<Vec<(String, f64)>>, SolverError> {
        if !self.has_timestamps() {
            return Ok(None);
        }
        self.write_steps(std::slice::from_ref(ctl))?;
        let b = self.bufs()?;
        let list = self.profiled_dispatches();
        let q = list.len() as u32 * 2;
        let qs = self.ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass times"),
            ty: wgpu::QueryType::Timestamp,
            count: q,
        });
        let resolve = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 8 * q as u64,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let period = self.ctx.queue.get_timestamp_period() as f64 * 1e-9;
        let mut totals = vec![0.0f64; list.len()];
        for _ in 0..steps {
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("profile"),
                });
            for (k, d) in list.iter().enumerate() {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(d.file),
                    timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                        query_set: &qs,
                        beginning_of_pass_write_index: Some(2 * k as u32),
                        end_of_pass_write_index: Some(2 * k as u32 + 1),
                    }),
                });
                self.encode_dispatch(&mut pass, b, d, 0, &b.step_group)?;
            }
            enc.resolve_query_set(&qs, 0..q, &resolve, 0);
            self.submit(enc);
            let raw = self.read_back(&resolve, 8 * q as u64)?;
            let t: &[u64] = bytemuck::cast_slice(&raw);
            for k in 0..list.len() {
                totals[k] += t[2 * k + 1].saturating_sub(t[2 * k]) as f64 * period;
            }
        }
        self.steps_done += steps as u64;
        self.diag_cache = None;
        self.last_confinement = ctl.confinement;
        self.last_speed = ctl.boundary_speed;
        Ok(Some(
            list.iter()
                .zip(totals)
                .map(|(d, t)| {
                    // Named as the CPU passes where there is a twin.
                    let name = match (d.file, d.entry) {
                        (n, "main") | (n @ "scan", _) => n.to_string(),
                        ("boundary", e) => e.to_string(),
                        (n, e) => format!("{n}::{e}"),
                    };
                    (name, t / steps.max(1) as f64)
                })
                .collect(),
        ))
    }

    /// Whether the adapter has timestamp queries (per-pass GPU times).
    pub fn has_timestamps(&self) -> bool {
        self.ctx.features.contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Bytes bound by each dispatch of one step that keeps its neighbour lists
    /// (an estimate of the memory traffic: every bound buffer's particle-sized
    /// range read or written once; neighbour reads that hit caches are not
    /// counted; the lists' rebuild, binning and prefix sum included, runs only
    /// when they are stale and is left out), per particle.
    pub fn bytes_per_particle_step(&self) -> Result<f64, SolverError> {
        let b = self.bufs()?;
        let mut total = 0u64;
        for d in self
            .profiled_dispatches()
            .iter()
            .filter(|d| d.over == Over::Particles && !d.rebuild)
        {
            let p = self.pipes.get(d.file, d.entry)?;
            for u in p.uses.iter().filter(|u| u.group == 0) {
                if let Some(buf) = b.by_slot.get(&u.binding) {
                    if u.binding != PARAMS.binding && u.binding != MATERIALS.binding {
                        total += buf.size();
                    }
                }
            }
        }
        Ok(total as f64 / b.n().max(1) as f64)
    }
}
