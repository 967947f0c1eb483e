//! Test hooks of the GPU stepper: run the binning or chosen passes alone, read
//! any particle buffer of the buffer table, the cell hash, and lose the device
//! on purpose (tests/gpu_*.rs hold them against the CPU twins).

use super::buffers::{self, Size, CELLC, COUNTS, SORTED};
use super::dispatch::{Dispatch, Over};
use super::layout::{ClockHeader, StepParams, STEP_STRIDE};
use super::stepper::GpuStepper;
use crate::passes::Pass;
use crate::state::{SolverError, StepControl};

/// (slot starts, particle indices in slot order, cell key and slot per particle)
/// of [`GpuStepper::debug_bin`].
pub type BinDump = (Vec<u32>, Vec<u32>, Vec<[u32; 2]>);

impl GpuStepper {
    /// Run only the binning passes (tests; the neighbour lists are left as they
    /// are): returns (cell starts, sorted indices,
    /// cell key with slot).
    pub fn debug_bin(&mut self) -> Result<BinDump, SolverError> {
        let b = self.bufs()?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bin") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_binning(&mut pass, b)?;
        }
        self.submit(enc);
        let n = b.n() as u64;
        let out = self.read_many(&[
            (b.get(&COUNTS)?, 4 * b.sizes.counts_len as u64),
            (b.get(&SORTED)?, SORTED.bytes_per_particle() * n),
            (b.get(&CELLC)?, CELLC.bytes_per_particle() * n),
        ])?;
        Ok((
            bytemuck::cast_slice(&out[0]).to_vec(),
            bytemuck::cast_slice(&out[1]).to_vec(),
            bytemuck::cast_slice(&out[2]).to_vec(),
        ))
    }

    /// Run the listed passes once (after the neighbour lists' skin test and
    /// rebuild, if stale) with `ctl`, for the pass-by-pass
    /// tests; `passes` are (file, entry) names, e.g. ("momentum", "main").
    pub fn debug_run(
        &mut self,
        passes: &[(&'static str, &'static str)],
        ctl: &StepControl,
    ) -> Result<(), SolverError> {
        self.write_steps(std::slice::from_ref(ctl))?;
        self.diag_cache = None;
        let b = self.bufs()?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("debug"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_pass(&mut pass, b, Pass::Neighbours, 0)?;
            for &(file, entry) in passes {
                let d = Dispatch {
                    file,
                    entry,
                    over: Over::Particles,
                    rebuild: false,
                };
                self.encode_dispatch(&mut pass, b, &d, 0, &b.step_group)?;
            }
        }
        self.submit(enc);
        Ok(())
    }

    /// Raw f32 contents of a particle buffer of the buffer table (tests):
    /// "acc", "bmat", "lgrad", ...; the damage state in utss-damage scenes only.
    pub fn debug_read(&self, name: &str) -> Result<Vec<f32>, SolverError> {
        let b = self.bufs()?;
        let spec = buffers::by_name(name)
            .filter(|s| matches!(s.size, Size::Particles(_)) && s.bound.applies(&self.variant))
            .ok_or_else(|| SolverError::Gpu(format!("no debug buffer {name}")))?;
        let len = spec.bytes_per_particle() * b.n() as u64;
        let bytes = self.read_back(b.get(spec)?, len)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    /// The step slots 0..len of the last submission (tests: what the passes
    /// read, from the host or the device clock).
    pub fn debug_step_slots(&self, len: usize) -> Result<Vec<StepParams>, SolverError> {
        let b = self.bufs()?;
        let bytes = self.read_back(b.get(&buffers::STEPS)?, len as u64 * STEP_STRIDE)?;
        Ok(bytes
            .chunks_exact(STEP_STRIDE as usize)
            .map(|c| bytemuck::pod_read_unaligned(&c[..std::mem::size_of::<StepParams>()]))
            .collect())
    }

    /// Staging buffers the stepping's read-back ring has made so far (tests:
    /// they are made once and reused).
    pub fn staging_buffers_made(&self) -> u64 {
        self.ring.made
    }

    /// The device clock's state (tests).
    pub fn debug_clock(&self) -> Result<ClockHeader, SolverError> {
        let b = self.bufs()?;
        let n = std::mem::size_of::<ClockHeader>();
        let bytes = self.read_back(b.get(&buffers::CLOCK)?, n as u64)?;
        Ok(bytemuck::pod_read_unaligned(&bytes[..n]))
    }

    /// The cell hash of the uploaded state: (slot mask, ky, kz) of
    /// `shaders/shared/cells.wgsl::hash_cell` (for tests).
    pub fn hash_params(&self) -> Result<(u32, u32, u32), SolverError> {
        let b = self.bufs()?;
        Ok((
            (b.sizes.table - 1) as u32,
            b.hash_strides.0,
            b.hash_strides.1,
        ))
    }

    /// Fault injection for tests: destroy the device under this stepper (as a
    /// driver reset would lose it); its next call fails with
    /// [`SolverError::DeviceLost`]. Every stepper on the same context is lost too.
    pub fn destroy_device_for_test(&self) {
        self.ctx.destroy_device_for_test();
    }
}
