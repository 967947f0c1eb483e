//! [`Run`]: one run of a stepper, in named stages. [`Run::to_end`] is the loop
//! `rocksph run` uses; the benchmarks (`rocksph bench`, the elastic studies) call
//! [`Run::start`] and [`Run::advance`] themselves and sample the stepper in
//! between.

use super::checkpoint::{self, DriverState as Tracker};
use super::error::{DriverError, OutputContext};
use super::eta::{self, PeakState, StopCriteria};
use super::schedule::{self, DtRule};
use super::{
    brazilian_strength, failure, strength_reached, Progress, RunOptions, RunResult, Start,
};
use crate::case::LoadDirection;
use crate::output::{HistoryRow, HistoryWriter, Summary, VtkSeries};
use crate::state::{
    BackendInfo, ClockStart, ClockStop, DeviceCounts, Diagnostics, Group, Scene, SolverError,
    StepControl, Stepper,
};
use std::collections::VecDeque;
use std::time::Instant;

/// Steps a clocked run asks the stepper for in one batch of rows, before the
/// peak (at least: the batch ends at the first row end at or past it).
pub const BATCH_STEPS: u64 = 128;
/// Rows in one batch at most (each row's diagnostics partials come back in
/// the batch's read-back).
pub const BATCH_ROWS: usize = 16;

/// One row of a batch that the stepper took ahead of the host: its steps'
/// controls, the Δt in force after it, its end state's diagnostics, and the
/// clock's stop, where the batch ended in it.
struct AheadRow {
    controls: Vec<StepControl>,
    dt: f64,
    diagnostics: Option<Diagnostics>,
    stop: Option<ClockStop>,
}

/// A run in progress: the stepper, the driver's state (time, step, Δt, boundary
/// motion and work, peaks: the [`Tracker`] a checkpoint saves), the outputs open
/// and the history so far.
pub struct Run<'a, S: Stepper + ?Sized> {
    scene: &'a Scene,
    stepper: &'a mut S,
    opts: &'a RunOptions,
    info: BackendInfo,
    particles: usize,
    specimen_particles: usize,
    /// Wall clock of this session of the run (from before the upload).
    wall: Instant,
    /// The stepper's device counts before the upload (a device stepper).
    counts0: Option<DeviceCounts>,
    tr: Tracker,
    /// The Δt in force, s.
    dt: f64,
    /// The diagnostics of the last sample.
    diag: Diagnostics,
    history: Vec<HistoryRow>,
    history_file: Option<HistoryWriter>,
    vtk: Option<VtkSeries>,
    /// Step and wall clock of the last checkpoint (or of the start).
    last_checkpoint: (u64, Instant),
    /// The step of the checkpoint on disk, if any (named when a run fails).
    last_saved: Option<u64>,
    last_vtk_step: u64,
    /// Simulated time of the last chunk, s (the boundary work's first interval).
    chunk_time: f64,
    stop_reason: String,
    /// The case's stop criteria as the progress estimate takes them.
    criteria: StopCriteria,
    /// The stepper's clock reached the end time (a clocked run).
    clock_end: bool,
    /// The stepper's clock stopped at a Δt update below the floor: that Δt.
    clock_collapse: Option<f64>,
    /// The peak so far and the last row's stress, in the loading sense (from
    /// the history on a resumed run).
    peak: PeakState,
    progress: Progress,
    /// A clocked run's rows that the stepper has taken beyond the host's
    /// current step (one batch of [`Stepper::advance_rows`]), in order.
    ahead: VecDeque<AheadRow>,
    /// The diagnostics of the state at the end of the row just followed,
    /// reduced with it on the device (a clocked run's batched rows).
    row_diag: Option<Diagnostics>,
    /// A stop criterion was met while rows taken on the device were still
    /// ahead: they are recorded before the run stops.
    draining: bool,
    /// Rows recorded after the stop criterion's row (`Summary::rows_after_stop`).
    rows_after_stop: u64,
    /// The rows of the batch the stepper has in flight behind those ahead.
    queued: Option<Vec<u64>>,
}

impl<'a, S: Stepper + ?Sized> Run<'a, S> {
    /// Set-up: upload the state, then either open the outputs, take the first Δt
    /// and write the first history row and snapshot (a fresh run), or continue
    /// the outputs and the driver's state of a checkpoint (a resumed run).
    pub fn start(
        scene: &'a Scene,
        stepper: &'a mut S,
        opts: &'a RunOptions,
        start: Start,
    ) -> Result<Self, DriverError> {
        let state = match &start {
            Start::Fresh(s) | Start::Resume(_, s) => s,
        };
        let particles = state.len();
        let specimen_particles = state
            .group
            .iter()
            .filter(|g| **g == Group::Specimen)
            .count();
        let wall = Instant::now();
        let counts0 = stepper.device_counts();
        stepper.upload(state).map_err(DriverError::Upload)?;
        let info = stepper.info();
        let diag = stepper.diagnostics()?;
        let mut run = Run {
            scene,
            stepper,
            opts,
            info,
            particles,
            specimen_particles,
            wall,
            counts0,
            tr: Tracker::default(),
            dt: 0.0,
            diag,
            history: Vec::new(),
            history_file: None,
            vtk: None,
            last_checkpoint: (0, wall),
            last_saved: None,
            last_vtk_step: 0,
            chunk_time: 0.0,
            stop_reason: String::from("end time"),
            criteria: StopCriteria::of(&scene.case),
            clock_end: false,
            clock_collapse: None,
            peak: PeakState::default(),
            progress: Progress::new(false, particles, 0),
            ahead: VecDeque::new(),
            row_diag: None,
            draining: false,
            rows_after_stop: 0,
            queued: None,
        };
        match start {
            Start::Fresh(state) => run.open_outputs(&state)?,
            Start::Resume(header, _) => run.continue_outputs(*header)?,
        }
        run.last_checkpoint = (run.tr.step, Instant::now());
        run.last_vtk_step = run.tr.step;
        run.peak = PeakState::of_rows(&run.history, scene.case.loading.direction().sign());
        run.progress = Progress::new(opts.progress, particles, run.tr.step);
        Ok(run)
    }

    /// A fresh run: the first Δt, the output folder, history.csv and the vtk
    /// series, the history row and the snapshot of step 0.
    fn open_outputs(&mut self, state: &crate::state::ParticleState) -> Result<(), DriverError> {
        self.dt = match self.opts.dt {
            DtRule::Adaptive => schedule::time_step(self.scene, &self.diag),
            DtRule::Fixed(dt) => dt,
        };
        if let Some(dir) = &self.opts.out_dir {
            std::fs::create_dir_all(dir)
                .output(|| format!("creating output folder {}", dir.display()))?;
            let path = dir.join("history.csv");
            self.history_file = Some(
                HistoryWriter::create(&path).output(|| format!("creating {}", path.display()))?,
            );
            self.vtk =
                Some(VtkSeries::new(&dir.join("vtk")).output(|| "creating the vtk folder".into())?);
        }
        let row0 = self.row();
        if let Some(w) = self.history_file.as_mut() {
            w.write(&row0)?;
        }
        self.history = vec![row0];
        if let Some(v) = self.vtk.as_mut() {
            v.write(self.scene, state, 0, 0.0)?;
        }
        Ok(())
    }

    /// A resumed run: the checkpoint's driver state and Δt, the stepper told the
    /// steps done, history.csv and the vtk series continued after the
    /// checkpoint's step.
    fn continue_outputs(&mut self, header: checkpoint::Header) -> Result<(), DriverError> {
        self.tr = header.driver;
        self.dt = self.tr.dt;
        self.stepper.set_steps_done(self.tr.step);
        let dir = self.opts.out_dir.as_ref().ok_or(DriverError::NoOutputDir)?;
        let path = dir.join("history.csv");
        let (w, rows) = HistoryWriter::resume(&path, self.tr.step)
            .output(|| format!("continuing {}", path.display()))?;
        self.history_file = Some(w);
        self.history = rows;
        self.vtk = Some(
            VtkSeries::resume(&dir.join("vtk"), header.snapshots)
                .output(|| "the vtk folder".into())?,
        );
        self.last_saved = Some(self.tr.step);
        Ok(())
    }

    /// Whether the stepper's own clock steps the run (`Stepper::has_clock`,
    /// unless `RunOptions::host_controls`): then the Δt updates happen on it,
    /// between the driver's events.
    pub fn clocked(&self) -> bool {
        !self.opts.host_controls && self.stepper.has_clock()
    }

    /// Steps until the next event: a history row, a Δt update (unless
    /// [`Run::clocked`]), a snapshot, or `run.max_steps`.
    fn steps_to_next_event(&self) -> u64 {
        self.steps_to_event_from(self.tr.step)
    }

    /// [`Run::steps_to_next_event`] from step `step`.
    fn steps_to_event_from(&self, step: u64) -> u64 {
        let o = &self.scene.case.output;
        let (h_every, dt_every) = (
            o.history_every as u64,
            self.scene.case.numerics.dt_every as u64,
        );
        let mut n = h_every - step % h_every;
        if !self.clocked() {
            n = n.min(dt_every - step % dt_every);
        }
        let vtk_every = o.vtk_every as u64;
        if vtk_every > 0 {
            n = n.min(vtk_every - step % vtk_every);
        }
        n.min(self.max_steps() - step)
    }

    fn max_steps(&self) -> u64 {
        self.scene.case.run.max_steps.unwrap_or(u64::MAX)
    }

    /// The controls of the next `n` steps from where the run stands (the
    /// schedule, [`schedule::controls`]; fewer at the end time).
    pub fn controls(&self, n: u64) -> Vec<StepControl> {
        schedule::controls(&self.scene.case, self.tr.time, self.dt, n)
    }

    /// Advance a chunk: up to `n` steps of the schedule; the driver's time, step
    /// and boundary displacements follow. Returns the steps taken (0 at the end
    /// time). A guard trip stops the run at the failing step with its failure
    /// report (the error); any other stepper error names the last checkpoint.
    /// A [`Run::clocked`] run takes the steps' controls from the stepper's
    /// clock (`Stepper::advance_clocked`; their Δt in force made into the
    /// schedule's controls by [`schedule::follow`]), the Δt updates included.
    pub fn advance(&mut self, n: u64) -> Result<u64, DriverError> {
        if self.clocked() {
            return self.advance_clocked(n);
        }
        let controls = self.controls(n);
        self.step(controls)
    }

    /// The next chunk of [`Run::to_end`]: up to the next event. A clocked run
    /// takes it from the rows the stepper ran ahead, reading the batch in
    /// flight or asking for the next ([`Run::plan_rows`]) when there are none;
    /// its end state's diagnostics come with it (`row_diag`).
    fn next_chunk(&mut self) -> Result<u64, DriverError> {
        if !self.clocked() {
            return self.advance(self.steps_to_next_event());
        }
        if self.ahead.is_empty() {
            if let Some(lens) = self.queued.take() {
                self.take_rows(&lens, true)?;
            } else if !self.draining {
                let (lens, _) = self.plan_rows(self.tr.step);
                if lens.is_empty() {
                    return Ok(0);
                }
                self.take_rows(&lens, false)?;
            }
        }
        let Some(row) = self.ahead.pop_front() else {
            return Ok(0);
        };
        self.dt = row.dt;
        self.row_diag = row.diagnostics;
        let fault = self.clock_stop(row.stop);
        self.follow_steps(row.controls, fault)
    }

    /// The rows of a batch of a clocked run from step `from`: each up to the
    /// next event, until [`BATCH_STEPS`] or [`BATCH_ROWS`] or an event that
    /// needs the state on the host (a snapshot, a step-counted checkpoint, the
    /// step cap). One row where a stop criterion may come next (a post-peak
    /// stop with the last row's stress below the peak; the end strain near),
    /// so that the stop is not overrun. The flag: whether another batch may
    /// be queued behind this one (it ends at no such event, is not near a
    /// stop, and no wall-clock checkpoint is due).
    fn plan_rows(&self, from: u64) -> (Vec<u64>, bool) {
        let case = &self.scene.case;
        let o = &case.output;
        let sense = case.loading.direction().sign();
        let falling = case.run.stop_after_peak_fraction.is_some()
            && self
                .history
                .last()
                .is_some_and(|r| sense * r.stress_avg < self.tr.peak_stress);
        // The end strain within three batches at the Δt in force (an end time
        // the device clock stops at itself).
        let strain_near = case
            .run
            .end_strain
            .and_then(|e| case.time_to_strain(e))
            .is_some_and(|t| t - self.tr.time < 3.0 * BATCH_STEPS as f64 * self.dt);
        let single = falling || strain_near;
        let mut lens = Vec::new();
        let (mut step, mut total) = (from, 0);
        let mut state_needed = false;
        loop {
            let n = self.steps_to_event_from(step);
            if n == 0 {
                break;
            }
            lens.push(n);
            step += n;
            total += n;
            state_needed = (o.vtk_every > 0 && step % o.vtk_every as u64 == 0)
                || (o.checkpoint_every > 0 && step - self.last_checkpoint.0 >= o.checkpoint_every)
                || step >= self.max_steps();
            if single || state_needed || total >= BATCH_STEPS || lens.len() >= BATCH_ROWS {
                break;
            }
        }
        // A wall-clock checkpoint due: none behind, so that it finds the
        // device idle at this batch's end.
        let queue_behind = !single && !state_needed && !lens.is_empty() && !self.checkpoint_due();
        (lens, queue_behind)
    }

    /// Read the rows `lens` from the stepper and queue them in `ahead`: the
    /// batch in flight (`in_flight`), else submitted now from where the run
    /// stands. Before the wait, the next batch is queued behind it where the
    /// plan allows, so that the device runs it while the host reads these.
    fn take_rows(&mut self, lens: &[u64], in_flight: bool) -> Result<(), DriverError> {
        let start = self.clock_start();
        if !in_flight
            && !self
                .stepper
                .submit_rows(Some(&start), lens)
                .map_err(|error| self.step_error(error))?
        {
            return Err(
                self.step_error(SolverError::Gpu("the stepper took no batch of rows".into()))
            );
        }
        let (next, queue_ok) = self.plan_rows(self.tr.step + lens.iter().sum::<u64>());
        if queue_ok
            && !self.draining
            && self
                .stepper
                .submit_rows(None, &next)
                .map_err(|error| self.step_error(error))?
        {
            self.queued = Some(next);
        }
        let rows = self
            .stepper
            .collect_rows()
            .map_err(|error| self.step_error(error))?;
        if self.stepper.rows_in_flight() == 0 {
            // Dropped after a stop in this batch.
            self.queued = None;
        }
        let last = rows.rows.len();
        let mut from = start;
        for (k, row) in rows.rows.into_iter().enumerate() {
            let (controls, next) = schedule::follow_on(&from, &row.dts);
            let dt = next.dt;
            from = next;
            self.ahead.push_back(AheadRow {
                controls,
                dt,
                diagnostics: row.diagnostics,
                stop: if k + 1 == last {
                    rows.stop.clone()
                } else {
                    None
                },
            });
        }
        if last == 0 {
            // A stop before the first step (the end time, a trip on the
            // starting state).
            self.ahead.push_back(AheadRow {
                controls: Vec::new(),
                dt: self.dt,
                diagnostics: None,
                stop: rows.stop,
            });
        }
        Ok(())
    }

    /// The stepper clock's start where the run stands.
    fn clock_start(&self) -> ClockStart {
        ClockStart::of(
            self.scene,
            self.opts.dt,
            self.tr.time,
            self.dt,
            self.tr.step,
        )
    }

    /// What a stop of the stepper's clock means for the driver: the end time
    /// or a Δt collapse noted, a guard trip returned as the fault.
    fn clock_stop(&mut self, stop: Option<ClockStop>) -> Option<(usize, String)> {
        match stop {
            Some(ClockStop::Guard { particle, reason }) => Some((particle, reason)),
            Some(ClockStop::EndTime) => {
                self.clock_end = true;
                None
            }
            Some(ClockStop::DtCollapse(dt)) => {
                self.clock_collapse = Some(dt);
                None
            }
            None => None,
        }
    }

    /// Up to `n` steps on the stepper's clock (see [`Run::advance`]).
    fn advance_clocked(&mut self, n: u64) -> Result<u64, DriverError> {
        if n == 0 {
            return Ok(0);
        }
        let start = self.clock_start();
        let clocked = self
            .stepper
            .advance_clocked(&start, n)
            .map_err(|error| self.step_error(error))?;
        let (controls, dt) = schedule::follow(&start, &clocked.dts);
        self.dt = dt;
        let fault = self.clock_stop(clocked.stop);
        self.follow_steps(controls, fault)
    }

    /// A stepper error other than a guard trip, naming the last checkpoint.
    fn step_error(&self, error: SolverError) -> DriverError {
        DriverError::Step {
            step: self.tr.step,
            hint: self.checkpoint_hint(),
            error,
        }
    }

    /// Step `controls` (none: nothing to do) and follow them in the driver's state.
    fn step(&mut self, mut controls: Vec<StepControl>) -> Result<u64, DriverError> {
        if controls.is_empty() {
            return Ok(0);
        }
        let fault = match self.stepper.advance(&controls) {
            Ok(()) => None,
            Err(SolverError::Guard {
                taken,
                particle,
                reason,
            }) => {
                controls.truncate(taken);
                Some((particle, reason))
            }
            Err(error) => return Err(self.step_error(error)),
        };
        self.follow_steps(controls, fault)
    }

    /// Follow the steps taken (`controls`) in the driver's state: time, step,
    /// boundary displacements; a guard trip (`fault`) stops the run at the
    /// failing step with its failure report (the error).
    fn follow_steps(
        &mut self,
        controls: Vec<StepControl>,
        fault: Option<(usize, String)>,
    ) -> Result<u64, DriverError> {
        for c in &controls {
            self.tr.disp_top -= c.boundary_speed * c.dt;
            self.tr.disp_bottom += c.boundary_speed * c.dt;
            self.tr.time = c.time + c.dt;
        }
        self.chunk_time = controls.iter().map(|c| c.dt).sum();
        self.tr.step += controls.len() as u64;
        if let Some((particle, reason)) = fault {
            return Err(self.fail(Some(particle), &reason));
        }
        Ok(controls.len() as u64)
    }

    /// Sample the diagnostics after a chunk and integrate the boundary work (the
    /// trapezoid of the boundary power between samples).
    fn sample(&mut self) -> Result<(), DriverError> {
        self.diag = match self.row_diag.take() {
            Some(d) => d,
            None => self.stepper.diagnostics()?,
        };
        let p = self.diag.boundary_power;
        self.tr.boundary_work += match self.tr.last_power {
            Some((t0, p0)) => 0.5 * (p0 + p) * (self.tr.time - t0),
            None => p * self.chunk_time,
        };
        self.tr.last_power = Some((self.tr.time, p));
        Ok(())
    }

    /// A history row from the last sample: the peaks in the loading sense, the
    /// row written and kept, a non-finite row stopped as a failure. Returns the
    /// stop criterion met (end strain, fall after the peak), if any.
    fn record(&mut self) -> Result<Option<String>, DriverError> {
        let scene: &'a Scene = self.scene;
        let case = &scene.case;
        // +1 in compression, −1 in direct tension: the tracker's peak stress and
        // force are in the loading sense (positive), the history columns
        // compression positive.
        let sense = case.loading.direction().sign();
        let row = self.row();
        let tr = &mut self.tr;
        // The peak in the loading sense: of stress_avg in compression, of
        // −stress_avg in direct tension (the columns stay compression positive).
        if sense * row.stress_avg > tr.peak_stress {
            tr.peak_stress = sense * row.stress_avg;
            tr.strain_at_peak = row.strain;
            tr.pressure_at_peak = row.mean_pressure;
        }
        let force = sense * 0.5 * (row.force_top + row.force_bottom);
        if force > tr.peak_force {
            tr.damaged_at_peak = row.damaged;
            tr.failed_at_peak = row.failed;
        }
        tr.peak_force = tr.peak_force.max(force);
        if row.failed > 0 && tr.first_failure_force.is_none() {
            tr.first_failure_force = Some(force);
        }
        self.peak.follow(row.step, sense * row.stress_avg);
        if let Some(w) = self.history_file.as_mut() {
            w.write(&row)?;
        }
        if !row.stress_avg.is_finite() || !row.kinetic_energy.is_finite() {
            // A backstop: the per-step guard normally stops the run first.
            self.history.push(row);
            return Err(self.fail(
                None,
                "non-finite stress or kinetic energy in the diagnostics",
            ));
        }
        let mut stop = None;
        if let Some(es) = case.run.end_strain {
            // In the loading sense (an extension in direct tension); the
            // rounding allowance lets a run whose time cap is the time to reach
            // the end strain (no run.end_time) stop by it at its last step.
            if sense * row.strain >= es * (1.0 - 1e-9) {
                stop = Some("end strain".into());
            }
        }
        if let Some(f) = case.run.stop_after_peak_fraction {
            if tr.peak_stress > 0.0
                && sense * row.stress_avg < f * tr.peak_stress
                && sense * row.strain > sense * tr.strain_at_peak
            {
                stop = Some(format!("stress fell below {f} of the peak"));
            }
        }
        self.history.push(row);
        Ok(stop)
    }

    /// Whether a checkpoint is due (`output.checkpoint_every` steps or
    /// `output.checkpoint_minutes` since the last one).
    fn checkpoint_due(&self) -> bool {
        let ck = &self.scene.case.output;
        (ck.checkpoint_every > 0 && self.tr.step - self.last_checkpoint.0 >= ck.checkpoint_every)
            || (ck.checkpoint_minutes > 0.0
                && self.last_checkpoint.1.elapsed().as_secs_f64() >= 60.0 * ck.checkpoint_minutes)
    }

    /// A snapshot of the current state (when there is a vtk series).
    fn snapshot(&mut self) -> Result<(), DriverError> {
        if let Some(v) = self.vtk.as_mut() {
            let s = self.stepper.download()?;
            v.write(self.scene, &s, self.tr.step, self.tr.time)?;
            self.last_vtk_step = self.tr.step;
        }
        Ok(())
    }

    /// The Δt update: the adaptive rule from the last sample (a fixed Δt stays);
    /// a Δt below the guard's floor stops the run as a time step collapse.
    fn update_dt(&mut self) -> Result<(), DriverError> {
        if self.opts.dt == DtRule::Adaptive {
            self.dt = schedule::time_step(self.scene, &self.diag);
        }
        self.check_dt()
    }

    /// A Δt below the guard's floor stops the run as a time step collapse.
    fn check_dt(&mut self) -> Result<(), DriverError> {
        if self.dt < self.scene.guard.min_dt {
            let reason = format!(
                "time step collapse: Δt = {:.6e} s, below run.limits.min_dt_fraction of the at-rest Δt ({:.6e} s)",
                self.dt, self.scene.guard.min_dt
            );
            return Err(self.fail(None, &reason));
        }
        Ok(())
    }

    /// Write a checkpoint (after the Δt update, so that a resumed run takes the
    /// same next step): history.csv flushed, the driver's state, the snapshot
    /// list and the downloaded state, atomically.
    fn checkpoint(&mut self) -> Result<(), DriverError> {
        let (Some(dir), Some(w)) = (&self.opts.out_dir, self.history_file.as_mut()) else {
            return Ok(());
        };
        w.flush()?;
        self.tr.dt = self.dt;
        let header = checkpoint::Header {
            case: self.scene.case.clone(),
            driver: Tracker {
                wall_seconds_before: self.tr.wall_seconds_before
                    + self.wall.elapsed().as_secs_f64(),
                ..self.tr.clone()
            },
            snapshots: self
                .vtk
                .as_ref()
                .map(|v| v.entries().to_vec())
                .unwrap_or_default(),
            backend: self.info.backend.clone(),
            particles: self.particles,
        };
        let s = self.stepper.download()?;
        checkpoint::write(dir, &header, &s).map_err(DriverError::CheckpointWrite)?;
        self.last_checkpoint = (self.tr.step, Instant::now());
        self.last_saved = Some(self.tr.step);
        Ok(())
    }

    /// Run the stages to the stop: chunks up to the next event; after each, the
    /// sample (at a history row, a Δt update or the end), the history row and
    /// stop criteria, the snapshot, the Δt update, the checkpoint and the
    /// progress line. Then [`Run::finish`].
    pub fn to_end(mut self) -> Result<RunResult, DriverError> {
        let scene: &'a Scene = self.scene;
        let case = &scene.case;
        let h_every = case.output.history_every as u64;
        let dt_every = case.numerics.dt_every as u64;
        let vtk_every = case.output.vtk_every as u64;
        let max_steps = self.max_steps();
        let end_time = case.end_time();
        loop {
            if self.next_chunk()? == 0 {
                break;
            }
            let step = self.tr.step;
            let need_history = step % h_every == 0;
            // On the stepper's clock the Δt updates happened on it.
            let need_dt = !self.clocked() && step % dt_every == 0;
            let at_end =
                self.tr.time >= end_time * (1.0 - 1e-12) || step >= max_steps || self.clock_end;
            if need_history || need_dt || at_end {
                self.sample()?;
            }
            if self.draining && need_history {
                self.rows_after_stop += 1;
            }
            let mut stop = at_end || self.draining;
            let mut checkpoint_due = false;
            if need_history || at_end {
                if let Some(reason) = self.record()? {
                    if !self.draining {
                        self.stop_reason = reason;
                    }
                    stop = true;
                }
                // A wall-clock checkpoint waits for the rows ahead (the state
                // on the device is theirs).
                checkpoint_due =
                    self.checkpoint_due() && self.ahead.is_empty() && self.queued.is_none();
            }
            if step >= max_steps && !self.draining {
                self.stop_reason = "max steps".into();
            }
            if stop && !(self.ahead.is_empty() && self.queued.is_none()) {
                // The device ran past the stop: its rows are recorded too,
                // then the run stops (the snapshot is of the last of them).
                self.draining = true;
                continue;
            }
            if (vtk_every > 0 && step % vtk_every == 0) || stop {
                self.snapshot()?;
            }
            if need_dt {
                self.update_dt()?;
            }
            if let Some(dt) = self.clock_collapse.take() {
                // The clock's Δt update at this step, below the floor.
                self.dt = dt;
                self.check_dt()?;
            }
            if checkpoint_due && !stop {
                self.checkpoint()?;
            }
            let predicted = eta::predict(step, self.tr.time, self.dt, &self.criteria, &self.peak);
            self.progress.update(step, self.tr.time, &predicted);
            if stop {
                break;
            }
        }
        self.finish()
    }

    /// Finish: the last snapshot (unless the current step has one), the series
    /// file, history.csv flushed, and the summary (written as summary.json).
    pub fn finish(mut self) -> Result<RunResult, DriverError> {
        self.progress.finish();
        let final_state = self.stepper.download()?;
        let wall_seconds = self.tr.wall_seconds_before + self.wall.elapsed().as_secs_f64();
        let scene: &'a Scene = self.scene;
        let case = &scene.case;
        if let Some(v) = self.vtk.as_mut() {
            if self.last_vtk_step != self.tr.step {
                v.write(self.scene, &final_state, self.tr.step, self.tr.time)?;
            }
            v.finish(&case.name)?;
        }
        if let Some(w) = self.history_file.as_mut() {
            w.flush()?;
        }
        let summary = self.summary(wall_seconds);
        if let Some(dir) = &self.opts.out_dir {
            let json = summary.to_json()?;
            let path = dir.join("summary.json");
            crate::output::write_atomic(&path, &json).map_err(|error| DriverError::Write {
                what: format!("writing {}", path.display()),
                error,
            })?;
        }
        Ok(RunResult {
            history: self.history,
            summary,
            final_state,
            final_diagnostics: self.diag,
        })
    }

    /// The summary of the run so far (peaks back in the history's sign).
    fn summary(&self, wall_seconds: f64) -> Summary {
        let (case, scene, tr) = (&self.scene.case, self.scene, &self.tr);
        let sense = case.loading.direction().sign();
        let n = self.particles;
        let mut summary = Summary {
            case: case.name.clone(),
            description: case.description.clone(),
            dimension: case.dimension.label().into(),
            particles: n,
            specimen_particles: self.specimen_particles,
            steps: tr.step,
            end_time: tr.time,
            stop_reason: self.stop_reason.clone(),
            wall_seconds,
            particle_steps_per_second: n as f64 * tr.step as f64 / wall_seconds.max(1e-9),
            peak_stress: sense * tr.peak_stress,
            strain_at_peak: tr.strain_at_peak,
            peak_force: sense * tr.peak_force,
            peak_tensile_stress: (case.loading.direction() == LoadDirection::Tension)
                .then_some(tr.peak_stress),
            pressure_at_peak: tr.pressure_at_peak,
            damaged_at_peak: tr.damaged_at_peak,
            failed_at_peak: tr.failed_at_peak,
            first_failure_fraction: tr
                .first_failure_force
                .filter(|_| tr.peak_force > 0.0)
                .map(|f| f / tr.peak_force),
            tensile_strength: brazilian_strength(case, tr.peak_force)
                .filter(|_| case.material.model.can_fail()),
            peak_nominal_stress: brazilian_strength(case, tr.peak_force),
            spacing: scene.dx,
            smoothing_length: scene.h,
            sound_speed: scene.max_sound_speed(),
            ..Default::default()
        };
        summary.extras(&self.opts.extras);
        summary.backend_info(&self.info);
        summary.device_counts(self.device_counts());
        summary.rows_after_stop = (self.rows_after_stop > 0).then_some(self.rows_after_stop);
        summary.strength_reached = strength_reached::strength_reached(scene, &self.history);
        summary.withhold_unreached_strength();
        summary
    }

    /// The history row of the current step from the last sample.
    fn row(&self) -> HistoryRow {
        let (scene, tr, d) = (self.scene, &self.tr, &self.diag);
        let ax = scene.load_axis;
        let force_top = d.force_top[ax];
        let force_bottom = -d.force_bottom[ax];
        let a = scene.cross_section;
        let stress_top = force_top / a;
        let stress_bottom = force_bottom / a;
        HistoryRow {
            step: tr.step,
            time: tr.time,
            dt: self.dt,
            disp_top: tr.disp_top,
            disp_bottom: tr.disp_bottom,
            force_top,
            force_bottom,
            stress_top,
            stress_bottom,
            stress_avg: 0.5 * (stress_top + stress_bottom),
            strain: (tr.disp_bottom - tr.disp_top) / scene.specimen_length,
            mean_pressure: d.mean_pressure,
            damaged: d.damaged,
            failed: d.failed,
            kinetic_energy: d.kinetic_energy,
            internal_energy: if scene.numerics.energy {
                d.thermal_energy
            } else {
                d.strain_energy
            },
            boundary_work: tr.boundary_work,
            strain_energy: d.strain_energy,
            momentum_axial: d.momentum[ax],
        }
    }

    /// "last checkpoint: PATH (step N); continue with `rocksph run --resume DIR`",
    /// or "last checkpoint: none".
    fn checkpoint_hint(&self) -> String {
        match (self.last_saved, &self.opts.out_dir) {
            (Some(step), Some(dir)) => format!(
                "last checkpoint: {} (step {step}); continue with `rocksph run --resume {}`",
                checkpoint::path(dir).display(),
                dir.display()
            ),
            _ => "last checkpoint: none".into(),
        }
    }

    /// Stop the run on a numerical failure (failure detection): a last history row
    /// and snapshot at the failing step, `failure_report.json` naming the particle
    /// (`particle`, else the first that breaks a guard limit, else the fastest),
    /// and a one-line error.
    fn fail(&mut self, particle: Option<usize>, reason: &str) -> DriverError {
        match self.try_fail(particle, reason) {
            Ok(e) => e,
            Err(error) => DriverError::ReportNotWritten {
                step: self.tr.step,
                reason: reason.to_string(),
                hint: self.checkpoint_hint(),
                error: Box::new(error),
            },
        }
    }

    fn try_fail(
        &mut self,
        particle: Option<usize>,
        reason: &str,
    ) -> Result<DriverError, DriverError> {
        if self.queued.take().is_some() {
            // A batch queued behind the failing row (a failure the host found
            // in a row, not the device's guard, which drops it): read it so
            // that the device is idle. The state is then that batch's end.
            self.stepper.collect_rows()?;
            self.ahead.clear();
        }
        let (step, time) = (self.tr.step, self.tr.time);
        let s = self.stepper.download()?;
        // The last history row: of the failing step, unless it has one.
        let row = match self.history_file {
            Some(_) => {
                self.diag = self.stepper.diagnostics()?;
                Some(self.row())
            }
            None => None,
        };
        if let (Some(w), Some(row)) = (self.history_file.as_mut(), row) {
            if w.last_step() != Some(step) {
                w.write(&row)?;
            }
            w.flush()?;
        }
        let rep = failure::report(self.scene, &s, step, time, self.dt, reason, particle);
        let mut written = String::new();
        if let Some(dir) = &self.opts.out_dir {
            failure::write(dir, self.scene, self.vtk.as_mut(), &s, &rep)?;
            written = format!("; see {}", dir.join("failure_report.json").display());
        }
        let who = match &rep.first_bad {
            Some(f) => format!("particle {} ({})", f.index, f.group),
            None => "no particle".into(),
        };
        Ok(DriverError::Failed {
            step,
            message: format!(
                "the run failed at step {step} (t = {time:.6e} s): {who}: {reason}; {} particles break a run.limits bound{written}; {}",
                rep.bad_particles,
                self.checkpoint_hint()
            ),
        })
    }

    /// The stepper's submissions and blocking read-backs in this session of the
    /// run (from before the upload; `None` on the CPU).
    pub fn device_counts(&self) -> Option<DeviceCounts> {
        let now = self.stepper.device_counts()?;
        Some(self.counts0.map_or(now, |c0| now.since(c0)))
    }

    /// The stepper (for a benchmark that samples it between chunks).
    pub fn stepper(&mut self) -> &mut S {
        self.stepper
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.tr.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.tr.step
    }

    /// The Δt in force, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
}
