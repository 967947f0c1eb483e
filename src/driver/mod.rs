//! The host loop, common to every stepper (DESIGN.md `src/driver/`): time-step
//! control, boundary velocity ramps, reaction forces, stress and strain measures,
//! energies and boundary work, stop criteria and the output schedule.

pub mod checkpoint;
pub mod failure;
mod progress;

pub use progress::Progress;

use crate::case::{Case, Geometry, LoadDirection, Loading};
use crate::output::{HistoryRow, HistoryWriter, Summary, VtkSeries};
use crate::state::{Diagnostics, Group, ParticleState, Scene, SolverError, StepControl, Stepper};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::time::Instant;

/// Where and whether to write outputs, and whether to print progress.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder; `None` runs without writing files (tests, benchmarks).
    pub out_dir: Option<PathBuf>,
    /// Print a progress line on a terminal.
    pub progress: bool,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub history: Vec<HistoryRow>,
    pub summary: Summary,
    pub final_state: ParticleState,
    pub final_diagnostics: Diagnostics,
}

/// Driver state that integrates the boundary motion and work (saved in checkpoints).
type Tracker = checkpoint::DriverState;

/// Refuse to write into a folder that already holds a run's results
/// (`history.csv` or `summary.json`) unless `force` (safe outputs, `output`).
pub fn check_output_dir(dir: &std::path::Path, force: bool) -> Result<()> {
    let existing: Vec<&str> = ["history.csv", "summary.json"]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !existing.is_empty() && !force {
        anyhow::bail!(
            "output folder {} already holds a run's results ({}); choose another --out or pass --force to overwrite",
            dir.display(),
            existing.join(", ")
        );
    }
    Ok(())
}

/// Run a case to its stop criterion on `stepper`, writing outputs per `opts`.
pub fn run(case: &Case, stepper: &mut dyn Stepper, opts: &RunOptions) -> Result<RunResult> {
    let scene = Scene::new(case);
    let state = crate::setup::try_build(case).map_err(anyhow::Error::msg)?;
    run_from(&scene, state, stepper, opts)
}

/// How a run starts: from an initial state, or from a checkpoint.
enum Start {
    Fresh(ParticleState),
    Resume(Box<checkpoint::Header>, ParticleState),
}

/// Run from a given initial state (the driver part of [`run`]).
pub fn run_from(
    scene: &Scene,
    state: ParticleState,
    stepper: &mut dyn Stepper,
    opts: &RunOptions,
) -> Result<RunResult> {
    drive(scene, stepper, opts, Start::Fresh(state))
}

/// Continue the run in `opts.out_dir` from its checkpoint (`checkpoint`): the history
/// continues after the checkpoint's row without gaps or duplicates. `case`, when
/// given, must equal the checkpoint's case (after its --set overrides).
pub fn resume(
    case: Option<&Case>,
    stepper: &mut dyn Stepper,
    opts: &RunOptions,
) -> Result<RunResult> {
    let Some(dir) = &opts.out_dir else {
        anyhow::bail!("resume needs the output folder of the run");
    };
    let (header, state) = checkpoint::read(dir)?;
    if let Some(c) = case {
        if *c != header.case {
            anyhow::bail!(
                "the case given differs from the one in {} (case '{}'); resume with the same case and --set values",
                checkpoint::path(dir).display(),
                header.case.name
            );
        }
    }
    let scene = Scene::new(&header.case);
    drive(
        &scene,
        stepper,
        opts,
        Start::Resume(Box::new(header), state),
    )
}

fn drive(
    scene: &Scene,
    stepper: &mut dyn Stepper,
    opts: &RunOptions,
    start: Start,
) -> Result<RunResult> {
    let case = &scene.case;
    let state = match &start {
        Start::Fresh(s) | Start::Resume(_, s) => s,
    };
    let n = state.len();
    let specimen_particles = state
        .group
        .iter()
        .filter(|g| **g == Group::Specimen)
        .count();
    let wall = Instant::now();
    stepper
        .upload(state)
        .context("uploading the particle state")?;
    let info = stepper.info();

    let mut history_file = None;
    let mut vtk = None;
    let mut tr;
    let mut history;
    let mut diag = stepper.diagnostics()?;
    let mut dt;
    match &start {
        Start::Fresh(state) => {
            tr = Tracker::default();
            dt = time_step(scene, &diag);
            if let Some(dir) = &opts.out_dir {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating output folder {}", dir.display()))?;
                history_file = Some(
                    HistoryWriter::create(&dir.join("history.csv")).with_context(|| {
                        format!("creating {}", dir.join("history.csv").display())
                    })?,
                );
                vtk = Some(VtkSeries::new(&dir.join("vtk")).context("creating the vtk folder")?);
            }
            let row0 = make_row(scene, &tr, &diag, dt);
            if let Some(w) = history_file.as_mut() {
                w.write(&row0)?;
            }
            history = vec![row0];
            if let Some(v) = vtk.as_mut() {
                v.write(scene, state, 0, 0.0)?;
            }
        }
        Start::Resume(header, _) => {
            tr = header.driver.clone();
            dt = tr.dt;
            stepper.set_steps_done(tr.step);
            let dir = opts
                .out_dir
                .as_ref()
                .context("resume needs the output folder")?;
            let (w, rows) = HistoryWriter::resume(&dir.join("history.csv"), tr.step)
                .with_context(|| format!("continuing {}", dir.join("history.csv").display()))?;
            history_file = Some(w);
            history = rows;
            vtk = Some(
                VtkSeries::resume(&dir.join("vtk"), header.snapshots.clone())
                    .context("the vtk folder")?,
            );
        }
    }
    let mut last_checkpoint = (tr.step, Instant::now());
    // The step of the checkpoint on disk, if any (named when a run fails).
    let mut last_saved = match &start {
        Start::Resume(..) => Some(tr.step),
        Start::Fresh(_) => None,
    };

    let h_every = case.output.history_every as u64;
    let dt_every = case.numerics.dt_every as u64;
    let vtk_every = case.output.vtk_every as u64;
    let max_steps = case.run.max_steps.unwrap_or(u64::MAX);
    let mut progress = Progress::new(opts.progress, n);
    let mut stop_reason = String::from("end time");
    let mut last_vtk_step = tr.step;
    // +1 in compression, −1 in direct tension: the tracker's peak stress and force
    // are in the loading sense (positive), the history columns compression positive.
    let sense = case.loading.direction().sign();

    loop {
        // Steps until the next event: history row, Δt update, snapshot.
        let mut batch = (h_every - tr.step % h_every).min(dt_every - tr.step % dt_every);
        if vtk_every > 0 {
            batch = batch.min(vtk_every - tr.step % vtk_every);
        }
        batch = batch.min(max_steps - tr.step);
        let mut controls = Vec::with_capacity(batch as usize);
        let mut t = tr.time;
        for _ in 0..batch {
            let step_dt = dt.min(case.run.end_time - t);
            if step_dt <= 0.0 {
                break;
            }
            let speed = case.loading.speed_at(t + 0.5 * step_dt);
            controls.push(StepControl {
                dt: step_dt,
                time: t,
                boundary_speed: speed,
                confinement: case.loading.confinement_at(t),
            });
            t += step_dt;
        }
        if controls.is_empty() {
            break;
        }
        let fault = match stepper.advance(&controls) {
            Ok(()) => None,
            Err(SolverError::Guard {
                taken,
                particle,
                reason,
            }) => {
                controls.truncate(taken);
                Some((particle, reason))
            }
            Err(e) => {
                return Err(anyhow::Error::new(e).context(format!(
                    "stepping on from step {} ({})",
                    tr.step,
                    checkpoint_hint(&last_saved, opts)
                )))
            }
        };
        for c in &controls {
            tr.disp_top -= c.boundary_speed * c.dt;
            tr.disp_bottom += c.boundary_speed * c.dt;
            tr.time = c.time + c.dt;
        }
        let elapsed: f64 = controls.iter().map(|c| c.dt).sum();
        tr.step += controls.len() as u64;
        if let Some((particle, reason)) = fault {
            let ctx = FaultContext::new(scene, opts, &tr, dt, &last_saved);
            return Err(ctx.stop(
                stepper,
                history_file.as_mut(),
                vtk.as_mut(),
                Some(particle),
                &reason,
            ));
        }

        let need_history = tr.step % h_every == 0;
        let need_dt = tr.step % dt_every == 0;
        let at_end = tr.time >= case.run.end_time * (1.0 - 1e-12) || tr.step >= max_steps;
        if need_history || need_dt || at_end {
            diag = stepper.diagnostics()?;
            // Boundary work: trapezoid of the boundary power between samples.
            let p = diag.boundary_power;
            tr.boundary_work += match tr.last_power {
                Some((t0, p0)) => 0.5 * (p0 + p) * (tr.time - t0),
                None => p * elapsed,
            };
            tr.last_power = Some((tr.time, p));
        }
        let mut stop = at_end;
        let mut checkpoint_due = false;
        if need_history || at_end {
            let row = make_row(scene, &tr, &diag, dt);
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
            if let Some(w) = history_file.as_mut() {
                w.write(&row)?;
            }
            if !row.stress_avg.is_finite() || !row.kinetic_energy.is_finite() {
                // A backstop: the per-step guard normally stops the run first.
                history.push(row);
                let ctx = FaultContext::new(scene, opts, &tr, dt, &last_saved);
                return Err(ctx.stop(
                    stepper,
                    history_file.as_mut(),
                    vtk.as_mut(),
                    None,
                    "non-finite stress or kinetic energy in the diagnostics",
                ));
            }
            if let Some(es) = case.run.end_strain {
                if row.strain >= es {
                    stop = true;
                    stop_reason = "end strain".into();
                }
            }
            if let Some(f) = case.run.stop_after_peak_fraction {
                if tr.peak_stress > 0.0
                    && sense * row.stress_avg < f * tr.peak_stress
                    && sense * row.strain > sense * tr.strain_at_peak
                {
                    stop = true;
                    stop_reason = format!("stress fell below {f} of the peak");
                }
            }
            history.push(row);
            let ck = &case.output;
            checkpoint_due = (ck.checkpoint_every > 0
                && tr.step - last_checkpoint.0 >= ck.checkpoint_every)
                || (ck.checkpoint_minutes > 0.0
                    && last_checkpoint.1.elapsed().as_secs_f64() >= 60.0 * ck.checkpoint_minutes);
        }
        if tr.step >= max_steps {
            stop_reason = "max steps".into();
        }
        if let Some(v) = vtk.as_mut() {
            if (vtk_every > 0 && tr.step % vtk_every == 0) || stop {
                let s = stepper.download()?;
                v.write(scene, &s, tr.step, tr.time)?;
                last_vtk_step = tr.step;
            }
        }
        if need_dt {
            dt = time_step(scene, &diag);
            if dt < scene.guard.min_dt {
                let ctx = FaultContext::new(scene, opts, &tr, dt, &last_saved);
                let reason = format!(
                    "time step collapse: Δt = {dt:.6e} s, below run.limits.min_dt_fraction of the at-rest Δt ({:.6e} s)",
                    scene.guard.min_dt
                );
                return Err(ctx.stop(stepper, history_file.as_mut(), vtk.as_mut(), None, &reason));
            }
        }
        // After the Δt update, so that a resumed run takes the same next step.
        if let (true, false, Some(dir), Some(w)) =
            (checkpoint_due, stop, &opts.out_dir, history_file.as_mut())
        {
            w.flush()?;
            tr.dt = dt;
            let header = checkpoint::Header {
                case: case.clone(),
                driver: Tracker {
                    wall_seconds_before: tr.wall_seconds_before + wall.elapsed().as_secs_f64(),
                    ..tr.clone()
                },
                snapshots: vtk
                    .as_ref()
                    .map(|v| v.entries().to_vec())
                    .unwrap_or_default(),
                backend: info.backend.clone(),
                particles: n,
            };
            let s = stepper.download()?;
            checkpoint::write(dir, &header, &s)
                .context("writing a checkpoint (the previous one is intact)")?;
            last_checkpoint = (tr.step, Instant::now());
            last_saved = Some(tr.step);
        }
        progress.update(tr.step, tr.time, case.run.end_time);
        if stop {
            break;
        }
    }
    progress.finish();

    let final_state = stepper.download()?;
    let wall_seconds = tr.wall_seconds_before + wall.elapsed().as_secs_f64();
    if let Some(v) = vtk.as_mut() {
        if last_vtk_step != tr.step {
            v.write(scene, &final_state, tr.step, tr.time)?;
        }
        v.finish(&case.name)?;
    }
    if let Some(w) = history_file.as_mut() {
        w.flush()?;
    }
    let mut summary = Summary {
        case: case.name.clone(),
        description: case.description.clone(),
        dimension: case.dimension.label().into(),
        particles: n,
        specimen_particles,
        steps: tr.step,
        end_time: tr.time,
        stop_reason,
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
        tensile_strength: brazilian_strength(case, tr.peak_force),
        spacing: scene.dx,
        smoothing_length: scene.h,
        sound_speed: scene.max_sound_speed(),
        mineral_fractions: crate::setup::microstructure::mineral_fractions(case, &final_state),
        materials: crate::output::summary::materials(case),
        parent_mineral_fractions: crate::setup::cut::parent_report(case)
            .and_then(|r| r.ok())
            .map(|r| r.fractions),
        ..Default::default()
    };
    summary.backend_info(&info);
    if let Some(dir) = &opts.out_dir {
        let json = serde_json::to_vec_pretty(&summary)?;
        crate::output::write_atomic(&dir.join("summary.json"), &json)
            .with_context(|| format!("writing {}", dir.join("summary.json").display()))?;
    }
    Ok(RunResult {
        history,
        summary,
        final_state,
        final_diagnostics: diag,
    })
}

/// "last checkpoint: PATH (step N); continue with `rocksph run --resume DIR`", or
/// "last checkpoint: none".
fn checkpoint_hint(last_saved: &Option<u64>, opts: &RunOptions) -> String {
    match (last_saved, &opts.out_dir) {
        (Some(step), Some(dir)) => format!(
            "last checkpoint: {} (step {step}); continue with `rocksph run --resume {}`",
            checkpoint::path(dir).display(),
            dir.display()
        ),
        _ => "last checkpoint: none".into(),
    }
}

/// What a numerical failure report needs from the drive loop.
struct FaultContext<'a> {
    scene: &'a Scene,
    opts: &'a RunOptions,
    tr: &'a Tracker,
    dt: f64,
    last_saved: &'a Option<u64>,
}

impl<'a> FaultContext<'a> {
    fn new(
        scene: &'a Scene,
        opts: &'a RunOptions,
        tr: &'a Tracker,
        dt: f64,
        last_saved: &'a Option<u64>,
    ) -> Self {
        FaultContext {
            scene,
            opts,
            tr,
            dt,
            last_saved,
        }
    }

    /// Stop the run on a numerical failure (failure detection): a last history row and
    /// snapshot at the failing step, `failure_report.json` naming the particle
    /// (`particle`, else the first that breaks a guard limit, else the fastest),
    /// and a one-line error.
    fn stop(
        &self,
        stepper: &mut dyn Stepper,
        history: Option<&mut HistoryWriter>,
        vtk: Option<&mut VtkSeries>,
        particle: Option<usize>,
        reason: &str,
    ) -> anyhow::Error {
        match self.try_stop(stepper, history, vtk, particle, reason) {
            Ok(e) => e,
            Err(e) => e.context(format!(
                "the run failed at step {} ({reason}) and its failure report could not be written; {}",
                self.tr.step,
                checkpoint_hint(self.last_saved, self.opts)
            )),
        }
    }

    fn try_stop(
        &self,
        stepper: &mut dyn Stepper,
        history: Option<&mut HistoryWriter>,
        vtk: Option<&mut VtkSeries>,
        particle: Option<usize>,
        reason: &str,
    ) -> Result<anyhow::Error> {
        let (tr, scene) = (self.tr, self.scene);
        let s = stepper.download()?;
        if let Some(w) = history {
            let d = stepper.diagnostics()?;
            if w.last_step() != Some(tr.step) {
                w.write(&make_row(scene, tr, &d, self.dt))?;
            }
            w.flush()?;
        }
        let rep = failure::report(scene, &s, tr.step, tr.time, self.dt, reason, particle);
        let mut written = String::new();
        if let Some(dir) = &self.opts.out_dir {
            failure::write(dir, scene, vtk, &s, &rep)?;
            written = format!("; see {}", dir.join("failure_report.json").display());
        }
        let who = match &rep.first_bad {
            Some(f) => format!("particle {} ({})", f.index, f.group),
            None => "no particle".into(),
        };
        Ok(anyhow::anyhow!(
            "the run failed at step {} (t = {:.6e} s): {who}: {reason}; {} particles break a run.limits bound{written}; {}",
            tr.step,
            tr.time,
            rep.bad_particles,
            checkpoint_hint(self.last_saved, self.opts)
        ))
    }
}

/// `Δt = ξ / max_i ((c_i + |v_i|)/h)` (MODEL.md 7).
pub fn time_step(scene: &Scene, d: &Diagnostics) -> f64 {
    let signal = if d.max_signal > 0.0 {
        d.max_signal
    } else {
        scene.max_sound_speed() / scene.h
    };
    scene.numerics.cfl / signal
}

/// Brazilian tensile strength `2 P_max / (π D t)` (thesis 4.3) for diametral or
/// platen-loaded discs.
pub fn brazilian_strength(case: &Case, peak_force: f64) -> Option<f64> {
    match (&case.geometry, &case.loading) {
        (Geometry::Disc { diameter }, Loading::Diametral { .. } | Loading::Platens { .. }) => {
            Some(2.0 * peak_force / (std::f64::consts::PI * diameter * case.thickness))
        }
        _ => None,
    }
}

fn make_row(scene: &Scene, tr: &Tracker, d: &Diagnostics, dt: f64) -> HistoryRow {
    let ax = scene.load_axis;
    let force_top = d.force_top[ax];
    let force_bottom = -d.force_bottom[ax];
    let a = scene.cross_section;
    let stress_top = force_top / a;
    let stress_bottom = force_bottom / a;
    HistoryRow {
        step: tr.step,
        time: tr.time,
        dt,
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
