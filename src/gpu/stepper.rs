//! The GPU stepper: the stepping. It runs the scene's pass list
//! (`src/passes.rs`, each pass mapped to its dispatches in `gpu::dispatch`), one
//! compute pass per batch of steps and one submission per batch (`advance`);
//! diagnostics are reduced on the GPU (per-workgroup partials, added in f64 on
//! the host) and read back only when the driver asks. The buffers are those of
//! the buffer table (`gpu::buffers`), the pipelines those of the scene's shader
//! variant (`gpu::pipelines`), the host ↔ GPU conversions in `gpu::pack`.

use super::buffers::{
    self, check_sizes, hash_strides, Buffers, Sizes, CLOCK, GUARD, MAX_BATCH, PARTIALS,
};
use super::context::{read_buffers, GpuContext};
use super::dispatch::{mark_lists_stale, Grid};
use super::layout::{ClockHeader, StepParams, CLOCK_CURSOR, STEP_STRIDE};
use super::pack::{self, HostCopy};
use super::pipelines::Pipelines;
use super::readback::{Pending, StagingRing};
use super::shaders::{Variant, LIST_OVERFLOW, STOP_DT, STOP_END};
use crate::driver::schedule::follow_on;
use crate::passes::PassList;
use crate::state::{
    BackendInfo, ClockStart, ClockStop, Clocked, ClockedRow, ClockedRows, DeviceCounts,
    Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper,
};
use std::collections::{HashMap, VecDeque};
use std::time::Instant;

pub use super::buffers::check_limits;
#[cfg(any(test, feature = "testing"))]
pub use super::debug::BinDump;
pub use super::profile::{GpuStats, IoCounts, ListStats};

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
    /// Submissions and blocking read-backs (`Stepper::device_counts`).
    pub io: IoCounts,
    /// The staging buffers of the stepping's read-backs.
    pub(super) ring: StagingRing,
    /// The diagnostics of the current state, where known (the last `advance`
    /// reduced them, or `diagnostics` did, and nothing has stepped since).
    pub(super) diag_cache: Option<Diagnostics>,
    /// Batches of rows submitted and not yet read back, oldest first
    /// (`Stepper::submit_rows`).
    flight: VecDeque<InFlight>,
    /// The host's clock at the end of the last batch read, where another is
    /// in flight behind it (that one's start).
    next_from: Option<ClockStart>,
}

/// A batch of rows submitted and not yet read back.
struct InFlight {
    /// The host's clock start where it wrote the clock (`host_start`), else
    /// that of the batch it was queued behind (its rules: Δt updates, ramps).
    clock: ClockStart,
    host_start: bool,
    /// The rows' ends, in steps from the batch's start.
    ends: Vec<usize>,
    /// Its first read-back slot (one per submission).
    base: usize,
    /// Steps of each submission, and its rows' ends within it.
    chunks: Vec<usize>,
    chunk_rows: Vec<Vec<usize>>,
    pending: Pending,
    /// The last submission's index (what the read-back waits for).
    index: Option<wgpu::SubmissionIndex>,
}

impl InFlight {
    fn steps(&self) -> usize {
        self.chunks.iter().sum()
    }
}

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
            io: IoCounts::default(),
            ring: StagingRing::default(),
            diag_cache: None,
            flight: VecDeque::new(),
            next_from: None,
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
        self.read_many(&[(src, size)]).map(|mut v| v.remove(0))
    }

    /// Copy several buffers to the host (one submission and a wait).
    pub(super) fn read_many(
        &self,
        srcs: &[(&wgpu::Buffer, u64)],
    ) -> Result<Vec<Vec<u8>>, SolverError> {
        self.io.submitted();
        self.io.waited();
        read_buffers(&self.ctx, srcs)
    }

    /// Submit the commands of `enc` (counted).
    pub(super) fn submit(&self, enc: wgpu::CommandEncoder) -> wgpu::SubmissionIndex {
        self.io.submitted();
        self.ctx.queue.submit([enc.finish()])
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

    /// The lengths of the submissions of `steps` steps: at most
    /// [`MAX_BATCH`] each (the step slots).
    fn chunk_lengths(&self, steps: usize) -> Vec<usize> {
        let mut out = vec![MAX_BATCH; steps / MAX_BATCH];
        if steps % MAX_BATCH > 0 {
            out.push(steps % MAX_BATCH);
        }
        out
    }

    /// Encode and submit one submission of `len` steps from step `done` (the
    /// step slots written by the host, or `clock`: (dt_every, adaptive) of the
    /// device clock, which writes them): the guard on the starting state, the
    /// reordering at each step that is a multiple of `reorder_every`, the
    /// steps (clocked: the clock at the start and at each Δt update, after the
    /// diagnostics where adaptive), and the diagnostics after each step of
    /// `row_ends` (counted from 1 within the submission, ascending: the ends of
    /// the history rows it holds), each copied out before the next; then the
    /// copy of the guard's record, the clock's state and those partials into
    /// read-back slot `slot`, mapped. Returns the submission's index.
    fn submit_chunk(
        &mut self,
        slot: usize,
        done: u64,
        len: usize,
        row_ends: &[usize],
        clock: Option<(u64, bool)>,
        pending: &mut Pending,
    ) -> Result<wgpu::SubmissionIndex, SolverError> {
        let b = self.bufs.as_ref().ok_or_else(no_state)?;
        let partials = b.sizes.bytes(&PARTIALS);
        let clock_bytes = b.sizes.bytes(&CLOCK);
        let bytes = RECORD + clock_bytes + row_ends.len() as u64 * partials;
        let staging = self.ring.slot(&self.ctx, slot, bytes);
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("advance"),
            });
        let reorder_at =
            |k: usize| self.reorder_every > 0 && (done + k as u64) % self.reorder_every == 0;
        if reorder_at(0) {
            self.encode_reorder(&mut enc, b)?;
        }
        let mut per_step = 0;
        let g = Grid::Direct(b.n());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("guard"),
                timestamp_writes: None,
            });
            // The guard on the state the submission starts from (step index 0:
            // the diagnostics slot; the steps are 1..=len).
            self.dispatch_with(&mut pass, b, "guard", "main", g, 0, &b.diag_group)?;
        }
        let mut rows = row_ends.iter().copied().enumerate().peekable();
        // The partials hold the diagnostics of the current state (a row just
        // ended): an adaptive Δt update needs no reduction of its own.
        let mut fresh = false;
        let mut k = 0;
        while k < len {
            // The steps up to the next Δt update (clock) or row end, or all.
            let mut run = len - k;
            if let Some(&(_, end)) = rows.peek() {
                run = run.min(end - k);
            }
            if self.reorder_every > 0 {
                let to_reorder = self.reorder_every - (done + k as u64) % self.reorder_every;
                run = run.min(to_reorder as usize);
                if k > 0 && reorder_at(k) {
                    self.encode_reorder(&mut enc, b)?;
                }
            }
            if let Some((every, _)) = clock {
                let step = done + k as u64;
                run = run.min((every - step % every) as usize);
            }
            // The clock at the start and at each Δt update (not at a row end
            // between them: it fills the step slots up to the next update).
            let clock_due = clock.filter(|&(every, _)| k == 0 || (done + k as u64) % every == 0);
            if let Some((every, adaptive)) = clock_due {
                let step = done + k as u64;
                // The clock in a compute pass of its own (it writes the step
                // slots the steps' passes read as their uniform), after the
                // diagnostics of the state reached at an adaptive Δt update.
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("clock"),
                    timestamp_writes: None,
                });
                if adaptive && step % every == 0 && !fresh {
                    self.dispatch_with(&mut pass, b, "diagnostics", "main", g, 0, &b.diag_group)?;
                }
                self.dispatch_with(
                    &mut pass,
                    b,
                    "clock",
                    "main",
                    Grid::Direct(1),
                    0,
                    &b.diag_group,
                )?;
            }
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                for j in k..k + run {
                    let offset = (j as u64 * STEP_STRIDE) as u32;
                    per_step = self.encode_step(&mut pass, b, offset, done + j as u64 + 1)?;
                }
                fresh = false;
                if let Some(&(r, end)) = rows.peek() {
                    if end == k + run {
                        // The diagnostics of the state at the row's end, with
                        // its last step's boundary speed and confinement (its
                        // slot), kept in the row's place of the read-back.
                        let offset = ((end - 1) as u64 * STEP_STRIDE) as u32;
                        self.dispatch_with(
                            &mut pass,
                            b,
                            "diagnostics",
                            "main",
                            g,
                            offset,
                            &b.step_group,
                        )?;
                        drop(pass);
                        let at = RECORD + clock_bytes + r as u64 * partials;
                        enc.copy_buffer_to_buffer(b.get(&PARTIALS)?, 0, &staging, at, partials);
                        rows.next();
                        fresh = true;
                    }
                }
            }
            k += run;
        }
        enc.copy_buffer_to_buffer(b.get(&GUARD)?, 0, &staging, 0, 16);
        if clock.is_some() {
            enc.copy_buffer_to_buffer(b.get(&CLOCK)?, 0, &staging, RECORD, clock_bytes);
        }
        self.stats.dispatches_per_step = per_step;
        let index = self.submit(enc);
        self.ring.map(pending, slot, bytes)?;
        Ok(index)
    }

    /// The driver's state after `taken` steps ran.
    fn follow(&mut self, taken: &[StepControl]) {
        self.steps_done += taken.len() as u64;
        self.stats.steps += taken.len() as u64;
        if let Some(c) = taken.last() {
            self.last_confinement = c.confinement;
            self.last_speed = c.boundary_speed;
        }
    }

    /// The diagnostics slot (step index 0): the boundary speed and confinement
    /// of `last` (the last step taken), for the diagnostics' boundary power.
    fn write_diag_params(&self, last: Option<&StepControl>) -> Result<(), SolverError> {
        let b = self.bufs()?;
        let p = StepParams {
            dt: 0.0,
            boundary_speed: last.map_or(self.last_speed, |c| c.boundary_speed) as f32,
            confinement: last.map_or(self.last_confinement, |c| c.confinement) as f32,
            step: 0,
        };
        self.ctx
            .queue
            .write_buffer(&b.diag_uniform, 0, bytemuck::bytes_of(&p));
        Ok(())
    }
}

impl GpuStepper {
    /// The device clock's state at `from` (time, time left, Δt in force, the
    /// phase of the Δt updates, the rules), in f32 (times as hi + lo pairs).
    fn write_clock(&self, from: &ClockStart) -> Result<(), SolverError> {
        let b = self.bufs()?;
        let pair = |x: f64| {
            let hi = x as f32;
            (hi, (x - hi as f64) as f32)
        };
        // No end time (or one beyond any run): a time left the clock never
        // reaches (finite: the shaders may assume finite floats).
        let left = (from.end_time - from.time).min(1e30);
        let (t_hi, t_lo) = pair(from.time);
        let (left_hi, left_lo) = pair(left);
        let every = from.dt_every.max(1);
        let l = &from.loading;
        let h = ClockHeader {
            t_hi,
            t_lo,
            left_hi,
            left_lo,
            dt: from.dt as f32,
            phase: (from.step % every) as u32,
            dt_every: every as u32,
            adaptive: from.adaptive as u32,
            cfl: from.cfl as f32,
            at_rest_dt: from.at_rest_dt as f32,
            min_dt: from.min_dt as f32,
            // The ramps at their end (t ≥ t0): the final values.
            v0: l.speed_at(l.ramp_time()) as f32,
            ramp_time: l.ramp_time() as f32,
            confinement: l.confinement_at(l.ramp_time()) as f32,
            cursor: 0,
            len: 0,
            one: 1.0,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        };
        self.ctx
            .queue
            .write_buffer(b.get(&CLOCK)?, 0, bytemuck::bytes_of(&h));
        Ok(())
    }

    /// Clear the guard's record and restore the dispatch arguments after a
    /// stop of the clock (not a fault: the state stands and may go on).
    fn clear_guard(&self) -> Result<(), SolverError> {
        let b = self.bufs()?;
        let q = &self.ctx.queue;
        q.write_buffer(b.get(&GUARD)?, 0, bytemuck::cast_slice(&GUARD_CLEAR));
        q.write_buffer(
            b.get(&buffers::ARGS)?,
            0,
            bytemuck::cast_slice(&b.args_init),
        );
        Ok(())
    }

    /// Wait for every batch in flight and drop what it read (after a stop
    /// of the clock, a trip or an overflow in the batch before it, which left
    /// it nothing to do).
    fn drop_flight(&mut self) -> Result<(), SolverError> {
        self.next_from = None;
        while let Some(f) = self.flight.pop_front() {
            self.ring.wait(&self.ctx, f.pending, f.index)?;
            self.io.waited();
        }
        Ok(())
    }

    /// An error where a batch of rows is in flight (the state on the device
    /// is ahead of what the host has read).
    fn idle(&self) -> Result<(), SolverError> {
        if self.flight.is_empty() {
            Ok(())
        } else {
            Err(SolverError::Gpu(
                "a batch of rows is in flight: collect it before using the state".into(),
            ))
        }
    }

    /// Keep the diagnostics partials at the end of a call's last read-back.
    fn keep_diagnostics(&mut self, raw: Option<&Vec<u8>>) -> Result<(), SolverError> {
        let at = (RECORD + self.bufs()?.sizes.bytes(&CLOCK)) as usize;
        if let Some(raw) = raw {
            let partials: Vec<f32> = bytemuck::pod_collect_to_vec(&raw[at..]);
            self.diag_cache = Some(pack::diagnostics(&partials));
        }
        Ok(())
    }
}

/// Bytes of the guard's record at the start of each read-back slot (then
/// the clock's state, then the diagnostics partials).
const RECORD: u64 = 16;
/// Bytes of the clock's header in its buffer (then the Δt of each step).
const CLOCK_HEADER: usize = std::mem::size_of::<ClockHeader>();

fn no_state() -> SolverError {
    SolverError::Gpu("no state uploaded".into())
}

/// The guard's kinds (`shaders/guard.wgsl`) in words.
fn guard_reasons(kinds: u32) -> String {
    let found: Vec<&str> = [
        (1, "a non-finite field"),
        (2, "speed over run.limits.max_speed"),
        (4, "density ratio outside run.limits.density_ratio"),
    ]
    .into_iter()
    .filter(|(bit, _)| kinds & bit != 0)
    .map(|(_, what)| what)
    .collect();
    found.join(", ")
}

impl Stepper for GpuStepper {
    fn info(&self) -> BackendInfo {
        self.ctx.backend_info()
    }

    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.idle()?;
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
        self.diag_cache = None;
        self.steps_done = 0;
        self.last_confinement = 0.0;
        self.last_speed = 0.0;
        // An allocation or upload the device refused (out of memory, lost).
        self.ctx.check()
    }

    /// Submissions of up to [`MAX_BATCH`] steps (a reordering where a step is
    /// a multiple of `reorder_every`, between two of its steps), all queued
    /// before the host waits: each ends with a copy of the guard's record into
    /// its slot of the read-back ring, the last also with the diagnostics of
    /// the state it reaches (kept for [`Stepper::diagnostics`]), and the host
    /// waits once for all of them. A guard trip zeroes the dispatch arguments,
    /// so the steps after the one that tripped do nothing, in this submission
    /// and in any queued behind it (`shaders/guard.wgsl`); a reordering after
    /// it is the identity (`shaders/reorder.wgsl`): the state and the guard's
    /// record (which holds the original particle index) stand.
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        self.idle()?;
        self.ctx.check()?;
        self.diag_cache = None;
        let t0 = Instant::now();
        let mut start = 0;
        while start < steps.len() {
            let lens = self.chunk_lengths(steps.len() - start);
            let mut pending = Pending::new();
            let mut first = start;
            for (j, &len) in lens.iter().enumerate() {
                let chunk = &steps[first..first + len];
                let row_end = [len];
                let row_ends: &[usize] = if j + 1 == lens.len() { &row_end } else { &[] };
                self.write_steps(chunk)?;
                let done = self.steps_done + (first - start) as u64;
                self.submit_chunk(j, done, len, row_ends, None, &mut pending)?;
                first += len;
            }
            let raws = self.ring.wait(&self.ctx, pending, None)?;
            self.io.waited();
            let mut first = start;
            for (j, raw) in raws.iter().enumerate() {
                let chunk = &steps[first..first + lens[j]];
                let g: Vec<u32> = bytemuck::pod_collect_to_vec(&raw[..16]);
                if g[0] == GUARD_CLEAR[0] {
                    self.follow(chunk);
                    first += chunk.len();
                    continue;
                }
                if g[2] == LIST_OVERFLOW {
                    // A list overflowed in the build of step g[0] (from 1), before
                    // any pass of that step changed the state: grow the lists and
                    // go on from that step.
                    let taken = g[0] as usize - 1;
                    self.follow(&chunk[..taken]);
                    self.grow_lists()?;
                    first += taken;
                    break;
                }
                let taken = g[0] as usize;
                self.follow(&chunk[..taken]);
                self.stats.advance_time += t0.elapsed();
                return Err(SolverError::Guard {
                    taken: first - start + taken,
                    particle: g[1] as usize,
                    reason: guard_reasons(g[2]),
                });
            }
            if first == start + lens.iter().sum::<usize>() {
                self.keep_diagnostics(raws.last())?;
            }
            start = first;
        }
        self.stats.advance_time += t0.elapsed();
        self.ctx.poll_check()
    }

    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        self.idle()?;
        if let Some(d) = &self.diag_cache {
            return Ok(*d);
        }
        let ctl = StepControl {
            dt: 0.0,
            time: 0.0,
            boundary_speed: self.last_speed,
            confinement: self.last_confinement,
        };
        self.write_diag_params(Some(&ctl))?;
        let b = self.bufs()?;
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
        // Through slot 0 of the read-back ring (at its full size, so that it is
        // not remade for the stepping's read-backs).
        let partials = b.sizes.bytes(&PARTIALS);
        let full = RECORD + b.sizes.bytes(&CLOCK) + partials;
        let src = b.get(&PARTIALS)?.clone();
        let staging = self.ring.slot(&self.ctx, 0, full);
        enc.copy_buffer_to_buffer(&src, 0, &staging, 0, partials);
        self.submit(enc);
        let mut pending = Pending::new();
        self.ring.map(&mut pending, 0, partials)?;
        let raw = self.ring.wait(&self.ctx, pending, None)?.remove(0);
        self.io.waited();
        let partials: Vec<f32> = bytemuck::pod_collect_to_vec(&raw);
        let d = pack::diagnostics(&partials);
        self.diag_cache = Some(d);
        Ok(d)
    }

    fn has_clock(&self) -> bool {
        true
    }

    /// [`Stepper::advance`] with the step controls made on the GPU by the
    /// device clock: [`Stepper::advance_rows`] of one row.
    fn advance_clocked(&mut self, start: &ClockStart, n: u64) -> Result<Clocked, SolverError> {
        let rows = self.advance_rows(start, &[n])?;
        Ok(Clocked {
            dts: rows.rows.into_iter().flat_map(|r| r.dts).collect(),
            stop: rows.stop,
        })
    }

    /// Submit history rows of `lens` steps on the device clock
    /// (`shaders/clock.wgsl`) without waiting: the host writes the clock's
    /// state from `start` (`None`: the clock goes on from the batch in flight,
    /// on the device) and each submission's step count; the clock fills the
    /// step slots at each submission's start and each Δt update; the
    /// diagnostics are reduced at each row's end and copied out in the same
    /// submission. Submissions hold up to [`MAX_BATCH`] steps, so a batch of
    /// rows of up to that many steps in all is one submission and, at
    /// [`Stepper::collect_rows`], one read-back. A batch queued behind
    /// another (`None`) runs while the host reads the first one's rows.
    fn submit_rows(
        &mut self,
        start: Option<&ClockStart>,
        lens: &[u64],
    ) -> Result<bool, SolverError> {
        self.ctx.check()?;
        let Some(clock) = start.or(self.flight.back().map(|f| &f.clock)).cloned() else {
            return Err(SolverError::Gpu(
                "no batch in flight to queue behind".into(),
            ));
        };
        if start.is_some() && !self.flight.is_empty() {
            return Err(SolverError::Gpu(
                "a batch is in flight: collect it first".into(),
            ));
        }
        self.diag_cache = None;
        // The rows' ends, in steps from the batch's start.
        let ends: Vec<usize> = lens
            .iter()
            .scan(0usize, |at, &n| {
                *at += n as usize;
                Some(*at)
            })
            .collect();
        let n = ends.last().copied().unwrap_or(0);
        let (partials, clock_bytes) = {
            let b = self.bufs()?;
            (b.sizes.bytes(&PARTIALS), b.sizes.bytes(&CLOCK))
        };
        let chunks = self.chunk_lengths(n);
        let chunk_rows: Vec<Vec<usize>> = chunks
            .iter()
            .scan(0usize, |at, &len| {
                let rows = ends
                    .iter()
                    .filter(|&&e| e > *at && e <= *at + len)
                    .map(|&e| e - *at)
                    .collect();
                *at += len;
                Some(rows)
            })
            .collect();
        let most_rows = chunk_rows.iter().map(Vec::len).max().unwrap_or(0).max(1);
        let size = RECORD + clock_bytes + most_rows as u64 * partials;
        if !self.flight.is_empty() && !self.ring.fits(size) {
            // The ring would be remade under the batch in flight.
            return Ok(false);
        }
        self.ring.reserve(size);
        if start.is_some() {
            self.write_clock(&clock)?;
        }
        let every = clock.dt_every.max(1);
        // The read-back slots of this batch: from 0 where no batch in flight
        // holds any of them, else after the last of those.
        let busy = |from: usize| {
            self.flight
                .iter()
                .any(|f| f.base < from + chunks.len() && from < f.base + f.chunks.len())
        };
        let base = if busy(0) {
            self.flight
                .iter()
                .map(|f| f.base + f.chunks.len())
                .max()
                .unwrap_or(0)
        } else {
            0
        };
        let mut done = self.steps_done + self.flight.iter().map(|f| f.steps() as u64).sum::<u64>();
        let mut pending = Pending::new();
        let mut index = None;
        for (j, &len) in chunks.iter().enumerate() {
            let b = self.bufs()?;
            let words = [0u32, len as u32];
            let q = &self.ctx.queue;
            q.write_buffer(b.get(&CLOCK)?, CLOCK_CURSOR, bytemuck::cast_slice(&words));
            index = Some(self.submit_chunk(
                base + j,
                done,
                len,
                &chunk_rows[j],
                Some((every, clock.adaptive)),
                &mut pending,
            )?);
            done += len as u64;
        }
        self.flight.push_back(InFlight {
            base,
            clock,
            host_start: start.is_some(),
            ends,
            chunks,
            chunk_rows,
            pending,
            index,
        });
        Ok(true)
    }

    /// The rows of the oldest batch in flight (see [`Stepper::submit_rows`]):
    /// after one wait for its submissions, each submission's guard record,
    /// the Δt of its steps and its rows' partials. A list overflow grows the
    /// lists and takes the rest of the batch again from the host's schedule
    /// of the steps taken (`driver::schedule::follow`); the rows completed
    /// before it keep their diagnostics. A stop of the clock, a trip of the
    /// guard or an overflow leaves any batch queued behind this one with
    /// nothing done: it is waited for and dropped ([`Stepper::rows_in_flight`]
    /// tells the caller).
    fn collect_rows(&mut self) -> Result<ClockedRows, SolverError> {
        let Some(f) = self.flight.pop_front() else {
            return Err(SolverError::Gpu("no batch in flight".into()));
        };
        let t0 = Instant::now();
        let (partials, clock_bytes) = {
            let b = self.bufs()?;
            (b.sizes.bytes(&PARTIALS), b.sizes.bytes(&CLOCK))
        };
        // Where the host's schedule starts this batch: its own start, or the
        // end of the batch before it (read before this one).
        let mut from = match (f.host_start, self.next_from.take()) {
            (true, _) => f.clock.clone(),
            (false, Some(c)) => c,
            (false, None) => return Err(SolverError::Gpu("a queued batch lost its start".into())),
        };
        let ends = f.ends;
        let n = ends.last().copied().unwrap_or(0);
        let mut dts: Vec<f64> = Vec::with_capacity(n);
        let mut diags: Vec<Diagnostics> = Vec::with_capacity(ends.len());
        let mut stop = None;
        let (mut chunks, mut chunk_rows, mut pending, mut index) =
            (f.chunks, f.chunk_rows, f.pending, f.index);
        'batch: loop {
            let raws = self.ring.wait(&self.ctx, pending, index)?;
            self.io.waited();
            for (j, raw) in raws.iter().enumerate() {
                let g: Vec<u32> = bytemuck::pod_collect_to_vec(&raw[..16]);
                let rec = &raw[RECORD as usize..(RECORD + clock_bytes) as usize];
                let header: ClockHeader = bytemuck::pod_read_unaligned(&rec[..CLOCK_HEADER]);
                let chunk_dts: Vec<f32> = bytemuck::pod_collect_to_vec(&rec[CLOCK_HEADER..]);
                let clear = g[0] == GUARD_CLEAR[0];
                let taken = match g[2] {
                    _ if clear => chunks[j],
                    LIST_OVERFLOW | STOP_DT | STOP_END => g[0] as usize - 1,
                    _ => g[0] as usize,
                };
                let begin = dts.len();
                dts.extend(chunk_dts[..taken].iter().map(|&d| d as f64));
                let (controls, next) = follow_on(&from, &dts[begin..]);
                self.follow(&controls);
                from = next;
                // The rows that ended within the steps taken: their partials
                // were reduced from the state at their end.
                for (r, &end) in chunk_rows[j].iter().enumerate() {
                    if end <= taken {
                        let at = (RECORD + clock_bytes + r as u64 * partials) as usize;
                        let p: Vec<f32> =
                            bytemuck::pod_collect_to_vec(&raw[at..at + partials as usize]);
                        diags.push(pack::diagnostics(&p));
                    }
                }
                if clear {
                    continue;
                }
                // Whatever is queued behind did nothing (the dispatch
                // arguments are zeroed): drop it before the device is used again.
                self.drop_flight()?;
                stop = match g[2] {
                    LIST_OVERFLOW => {
                        self.grow_lists()?;
                        None
                    }
                    STOP_END => {
                        self.clear_guard()?;
                        Some(ClockStop::EndTime)
                    }
                    STOP_DT => {
                        self.clear_guard()?;
                        Some(ClockStop::DtCollapse(header.dt as f64))
                    }
                    kinds => Some(ClockStop::Guard {
                        particle: g[1] as usize,
                        reason: guard_reasons(kinds),
                    }),
                };
                if stop.is_some() {
                    break 'batch;
                }
                // The rest of the batch again, after the overflow.
                let first = dts.len();
                let rest: Vec<u64> = ends
                    .iter()
                    .filter(|&&e| e > first)
                    .scan(first, |at, &e| {
                        let len = (e - *at) as u64;
                        *at = e;
                        Some(len)
                    })
                    .collect();
                self.submit_rows(Some(&from), &rest)?;
                let g = self.flight.pop_back().ok_or_else(no_state)?;
                // Keep the rows' ends counted from this batch's start.
                chunks = g.chunks;
                chunk_rows = g.chunk_rows;
                pending = g.pending;
                index = g.index;
                continue 'batch;
            }
            break;
        }
        self.stats.advance_time += t0.elapsed();
        if stop.is_none() {
            self.ctx.poll_check()?;
        }
        // The rows taken: each complete one with its diagnostics, then the
        // one a stop cut short (if it took a step), without.
        let mut rows = Vec::with_capacity(ends.len());
        let mut at = 0;
        for (r, &end) in ends.iter().enumerate() {
            if at >= dts.len() {
                break;
            }
            let to = end.min(dts.len());
            rows.push(ClockedRow {
                dts: dts[at..to].to_vec(),
                diagnostics: if to == end {
                    diags.get(r).copied()
                } else {
                    None
                },
            });
            at = to;
        }
        if stop.is_none() {
            // The state the batch ends in (for `diagnostics`), or, with another
            // batch in flight, where that one starts.
            if self.flight.is_empty() {
                self.diag_cache = rows.last().and_then(|r| r.diagnostics);
            } else {
                self.next_from = Some(from);
            }
        }
        Ok(ClockedRows { rows, stop })
    }

    fn rows_in_flight(&self) -> usize {
        self.flight.len()
    }

    fn set_steps_done(&mut self, steps: u64) {
        self.steps_done = steps;
    }

    fn device_counts(&self) -> Option<DeviceCounts> {
        Some(self.io.get())
    }

    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.idle()?;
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
            .zip(self.read_many(&srcs)?)
            .collect();
        pack::unpack_state(&raw, host, n, self.variant.damage)
    }
}
