//! The GPU stepper: the stepping. It runs the scene's pass list
//! (`src/passes.rs`, each pass mapped to its dispatches in `gpu::dispatch`), one
//! compute pass per batch of steps and one submission per batch (`advance`);
//! diagnostics are reduced on the GPU (per-workgroup partials, added in f64 on
//! the host) and read back only when the driver asks. The buffers are those of
//! the buffer table (`gpu::buffers`), the pipelines those of the scene's shader
//! variant (`gpu::pipelines`), the host ↔ GPU conversions in `gpu::pack`.

use super::buffers::{self, check_sizes, hash_strides, Buffers, Sizes, GUARD, MAX_BATCH, PARTIALS};
use super::context::{read_buffers, GpuContext};
use super::dispatch::{mark_lists_stale, Grid};
use super::layout::{StepParams, STEP_STRIDE};
use super::pack::{self, HostCopy};
use super::pipelines::Pipelines;
use super::shaders::Variant;
use crate::passes::PassList;
use crate::state::{
    BackendInfo, Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper,
};
use std::collections::HashMap;
use std::time::Instant;

pub use super::buffers::check_limits;
#[cfg(any(test, feature = "testing"))]
pub use super::debug::BinDump;
pub use super::profile::{GpuStats, ListStats};

/// The guard's record before any trip (`GUARD`).
const GUARD_CLEAR: [u32; 4] = [u32::MAX, u32::MAX, 0, 0];

/// The GPU solver.
pub struct GpuStepper {
    pub(super) ctx: GpuContext,
    scene: Scene,
    pub(super) variant: Variant,
    pub(super) passes: PassList,
    pub(super) pipes: Pipelines,
    bufs: Option<Buffers>,
    host: Option<HostCopy>,
    pub(super) steps_done: u64,
    pub(super) last_confinement: f64,
    pub(super) last_speed: f64,
    /// Reorder the particle arrays into cell order every this many steps (0: never).
    pub reorder_every: u64,
    /// Slots per particle the neighbour lists of the next upload start with
    /// (the scene's `buffers::list_slots`); they grow when a list overflows.
    pub list_slots: usize,
    pub stats: GpuStats,
}

/// Guard kind bit of a neighbour-list overflow (`shaders/neighbours.wgsl::build`).
const LIST_OVERFLOW: u32 = 8;

impl GpuStepper {
    /// Build the pipelines of `scene` on `ctx` (no particles yet: see `upload`).
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<GpuStepper, SolverError> {
        let variant = Variant::of(scene);
        let pipes = Pipelines::build(ctx, &variant)?;
        Ok(GpuStepper {
            ctx: ctx.clone(),
            scene: scene.clone(),
            variant,
            passes: PassList::of(scene),
            pipes,
            bufs: None,
            host: None,
            steps_done: 0,
            last_confinement: 0.0,
            last_speed: 0.0,
            reorder_every: 100,
            list_slots: buffers::list_slots(scene),
            stats: GpuStats::default(),
        })
    }

    /// Refuse a particle count that exceeds the adapter's limits, naming the limit
    /// and by how much (SolverError::Limits).
    pub fn check_limits(&self, n: usize) -> Result<(), SolverError> {
        let l = &self.ctx.limits;
        let sizes = Sizes::new(
            n,
            self.scene.materials.len(),
            l.max_compute_workgroups_per_dimension,
        )
        .with_list_slots(self.list_slots);
        check_sizes(l, &sizes)
    }

    /// The scene this stepper was built for.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The variant its pipelines are specialised to.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// The pass list it steps (`PassList::of` its scene).
    pub fn passes(&self) -> &PassList {
        &self.passes
    }

    pub(super) fn bufs(&self) -> Result<&Buffers, SolverError> {
        self.bufs
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no state uploaded".into()))
    }

    /// Copy `size` bytes of `src` to the host (one submission and a wait).
    pub(super) fn read_back(&self, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, SolverError> {
        read_buffers(&self.ctx, &[(src, size)]).map(|mut v| v.remove(0))
    }

    /// The buffers of `s`: the table's for this variant, the constants and the
    /// bind groups.
    fn create_buffers(&self, s: &ParticleState) -> Result<Buffers, SolverError> {
        let sc = &self.scene;
        let max_wg = self.ctx.limits.max_compute_workgroups_per_dimension;
        let sizes =
            Sizes::new(s.len(), sc.materials.len(), max_wg).with_list_slots(self.list_slots);
        let hash = hash_strides(&s.x, sc.kernel.support());
        let params = pack::params(sc, &sizes, hash);
        let b = Buffers::create(&self.ctx, &self.pipes, &self.variant, sizes, hash)?;
        let q = &self.ctx.queue;
        q.write_buffer(b.get(&buffers::PARAMS)?, 0, bytemuck::bytes_of(&params));
        let mats = pack::materials(sc);
        q.write_buffer(b.get(&buffers::MATERIALS)?, 0, bytemuck::cast_slice(&mats));
        if self.variant.damage {
            let st = pack::strengths(sc);
            q.write_buffer(b.get(&buffers::STRENGTHS)?, 0, bytemuck::cast_slice(&st));
        }
        Ok(b)
    }

    /// Grow the neighbour lists after an overflow to a quarter more than the
    /// longest list built (`ListState::max_len`), rewrite the constants, the
    /// dispatch arguments and the guard record the overflow set, and mark the
    /// lists stale: the state is that before the step that overflowed.
    fn grow_lists(&mut self) -> Result<(), SolverError> {
        let longest = self.list_stats()?.longest as usize;
        let b = self
            .bufs
            .as_mut()
            .ok_or_else(|| SolverError::Gpu("no state uploaded".into()))?;
        let slots = (longest + longest.div_ceil(4)).next_multiple_of(4);
        if slots <= b.sizes.list_slots {
            return Err(SolverError::Gpu(format!(
                "a neighbour list overflowed its {} slots, but the longest list built has {longest} entries",
                b.sizes.list_slots
            )));
        }
        let l = &self.ctx.limits;
        check_sizes(l, &b.sizes.clone().with_list_slots(slots))?;
        b.grow_lists(&self.ctx, &self.pipes, slots)?;
        let params = pack::params(&self.scene, &b.sizes, b.hash_strides);
        let q = &self.ctx.queue;
        q.write_buffer(b.get(&buffers::PARAMS)?, 0, bytemuck::bytes_of(&params));
        q.write_buffer(
            b.get(&buffers::ARGS)?,
            0,
            bytemuck::cast_slice(&b.args_init),
        );
        q.write_buffer(b.get(&GUARD)?, 0, bytemuck::cast_slice(&GUARD_CLEAR));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("grow lists"),
            });
        mark_lists_stale(&mut enc, b)?;
        q.submit([enc.finish()]);
        self.stats.list_grows += 1;
        self.ctx.check()
    }

    /// One step: the scene's passes of step number `step`, from the neighbour
    /// lists (rebuilt when stale) to the guard. Returns the dispatch count.
    fn encode_step(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        offset: u32,
        step: u64,
    ) -> Result<u32, SolverError> {
        self.encode_passes(pass, b, self.passes.at_step(step), offset)
    }

    pub(super) fn write_steps(&self, steps: &[StepControl]) -> Result<(), SolverError> {
        let b = self.bufs()?;
        let mut bytes = vec![0u8; STEP_STRIDE as usize * steps.len()];
        for (k, c) in steps.iter().enumerate() {
            let p = StepParams {
                dt: c.dt as f32,
                boundary_speed: c.boundary_speed as f32,
                confinement: c.confinement as f32,
                step: k as u32 + 1,
            };
            let o = k * STEP_STRIDE as usize;
            bytes[o..o + std::mem::size_of::<StepParams>()].copy_from_slice(bytemuck::bytes_of(&p));
        }
        self.ctx.queue.write_buffer(&b.step_uniform, 0, &bytes);
        Ok(())
    }
}

impl Stepper for GpuStepper {
    fn info(&self) -> BackendInfo {
        self.ctx.backend_info()
    }

    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.ctx.check()?;
        self.check_limits(s.len())?;
        let b = self.create_buffers(s)?;
        let q = &self.ctx.queue;
        for (spec, bytes) in pack::pack_state(s, &self.scene, &self.variant)? {
            q.write_buffer(b.get(spec)?, 0, &bytes);
        }
        q.write_buffer(
            b.get(&buffers::ARGS)?,
            0,
            bytemuck::cast_slice(&b.args_init),
        );
        q.write_buffer(b.get(&GUARD)?, 0, bytemuck::cast_slice(&GUARD_CLEAR));
        // acc, lgrad, tmp_* start at zero (wgpu zero-initialises buffers).
        self.host = Some(HostCopy::of(s));
        self.bufs = Some(b);
        self.steps_done = 0;
        self.last_confinement = 0.0;
        self.last_speed = 0.0;
        // An allocation or upload the device refused (out of memory, lost).
        self.ctx.check()
    }

    /// Submissions of up to [`MAX_BATCH`] steps, each ending at a reordering (so
    /// a reordering, whose copies the guard cannot stop, never follows a guard
    /// trip in the same submission); the guard's record is read after each.
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        self.ctx.check()?;
        let t0 = Instant::now();
        let mut start = 0;
        while start < steps.len() {
            let mut len = (steps.len() - start).min(MAX_BATCH);
            if self.reorder_every > 0 {
                let left = self.reorder_every - self.steps_done % self.reorder_every;
                len = len.min(left as usize);
            }
            let chunk = &steps[start..start + len];
            self.write_steps(chunk)?;
            let b = self.bufs()?;
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("advance"),
                });
            if self.reorder_every > 0 && self.steps_done % self.reorder_every == 0 {
                self.encode_reorder(&mut enc, b)?;
            }
            let mut done = self.steps_done;
            let mut per_step = 0;
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                // The guard on the state the chunk starts from (step index 0: the
                // diagnostics slot; the steps are 1..=len).
                let g = Grid::Direct(b.n());
                self.dispatch_with(&mut pass, b, "guard", "main", g, 0, &b.diag_group)?;
                for k in 0..chunk.len() {
                    done += 1;
                    let offset = (k as u64 * STEP_STRIDE) as u32;
                    per_step = self.encode_step(&mut pass, b, offset, done)?;
                }
            }
            self.ctx.queue.submit([enc.finish()]);
            let raw = self.read_back(b.get(&GUARD)?, 16)?;
            let g: &[u32] = bytemuck::cast_slice(&raw);
            if g[0] != GUARD_CLEAR[0] && g[2] == LIST_OVERFLOW {
                // A list overflowed in the build of step g[0] (from 1), before
                // any pass of that step changed the state: grow the lists and
                // go on from that step.
                let taken = g[0] as usize - 1;
                self.steps_done += taken as u64;
                self.stats.steps += taken as u64;
                if taken > 0 {
                    self.last_confinement = chunk[taken - 1].confinement;
                    self.last_speed = chunk[taken - 1].boundary_speed;
                }
                self.grow_lists()?;
                start += taken;
                continue;
            }
            if g[0] != GUARD_CLEAR[0] {
                let taken = g[0] as usize;
                self.steps_done += taken as u64;
                if taken > 0 {
                    self.last_confinement = chunk[taken - 1].confinement;
                    self.last_speed = chunk[taken - 1].boundary_speed;
                }
                self.stats.steps += taken as u64;
                self.stats.advance_time += t0.elapsed();
                let kinds: Vec<&str> = [
                    (1, "a non-finite field"),
                    (2, "speed over run.limits.max_speed"),
                    (4, "density ratio outside run.limits.density_ratio"),
                ]
                .into_iter()
                .filter(|(bit, _)| g[2] & bit != 0)
                .map(|(_, what)| what)
                .collect();
                return Err(SolverError::Guard {
                    taken: start + taken,
                    particle: g[1] as usize,
                    reason: kinds.join(", "),
                });
            }
            self.steps_done = done;
            self.stats.steps += len as u64;
            self.stats.dispatches_per_step = per_step;
            if let Some(c) = chunk.last() {
                self.last_confinement = c.confinement;
                self.last_speed = c.boundary_speed;
            }
            start += len;
        }
        self.stats.advance_time += t0.elapsed();
        self.ctx.poll_check()
    }

    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        let b = self.bufs()?;
        let p = StepParams {
            dt: 0.0,
            boundary_speed: self.last_speed as f32,
            confinement: self.last_confinement as f32,
            step: 0,
        };
        self.ctx
            .queue
            .write_buffer(&b.diag_uniform, 0, bytemuck::bytes_of(&p));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("diagnostics"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            let g = Grid::Direct(b.n());
            self.dispatch_with(&mut pass, b, "diagnostics", "main", g, 0, &b.diag_group)?;
        }
        self.ctx.queue.submit([enc.finish()]);
        let raw = self.read_back(b.get(&PARTIALS)?, b.sizes.bytes(&PARTIALS))?;
        Ok(pack::diagnostics(bytemuck::cast_slice(&raw)))
    }

    fn set_steps_done(&mut self, steps: u64) {
        self.steps_done = steps;
    }

    fn download(&mut self) -> Result<ParticleState, SolverError> {
        let b = self.bufs()?;
        let host = self
            .host
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no state uploaded".into()))?;
        let n = b.n();
        let rows: Vec<&buffers::BufferSpec> = buffers::of_variant(&self.variant)
            .filter(|r| r.downloaded)
            .collect();
        let mut srcs = Vec::new();
        for r in &rows {
            srcs.push((b.get(r)?, r.bytes_per_particle() * n as u64));
        }
        let raw: HashMap<u32, Vec<u8>> = rows
            .iter()
            .map(|r| r.binding)
            .zip(read_buffers(&self.ctx, &srcs)?)
            .collect();
        pack::unpack_state(&raw, host, n, self.variant.damage)
    }
}
