//! The per-step guard (issue 7 item 2) on both backends, through the driver: a
//! NaN or a runaway velocity injected into a running state is caught before the
//! next step runs (each `advance` checks the state it starts from, then every
//! step's result), with the run stopped there, a last snapshot and history row,
//! and `failure_report.json` naming the step, exactly the injected particle, its
//! fields and its neighbours; a density ratio leaving `run.limits.density_ratio` stops a GPU run
//! at the step the CPU reference stops (the GPU freezes its state inside a
//! 10-step submission); a collapsing Δt is reported the same way.
//!
//! Injection: a wrapper stepper downloads the state after `at` steps, changes one
//! particle and uploads it again, so the fault enters mid-run, between two steps.

mod gpu_common;

use gpu_common::{case, gpu, BLOCK_2D};
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions};
use rocksph::gpu::GpuStepper;
use rocksph::state::{
    BackendInfo, Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper,
};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A change made to one particle of a running state.
type Injection = fn(&mut ParticleState, usize);

/// Injects `what` into the state after `at` steps.
struct Inject<'a> {
    inner: &'a mut dyn Stepper,
    at: u64,
    done: u64,
    what: Injection,
    particle: usize,
}

impl Stepper for Inject<'_> {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }
    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.inner.upload(s)
    }
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        if self.done == self.at {
            let mut s = self.inner.download()?;
            (self.what)(&mut s, self.particle);
            self.inner.upload(&s)?;
        }
        self.done += steps.len() as u64;
        self.inner.advance(steps)
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        self.inner.diagnostics()
    }
    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.inner.download()
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Run `stepper` on the scene, expecting a failure; returns the one-line error
/// and the parsed report.
fn failing_run(scene: &Scene, stepper: &mut dyn Stepper, dir: &Path) -> (String, Value) {
    let state = rocksph::setup::try_build(&scene.case).expect("build");
    let opts = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        progress: false,
        ..Default::default()
    };
    let Err(err) = run_from(scene, state, stepper, &opts) else {
        panic!("the run must fail");
    };
    let msg = format!("{err:#}");
    eprintln!("{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    let rep: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("failure_report.json")).expect("failure_report.json"),
    )
    .expect("report is JSON");
    (msg, rep)
}

fn block_scene(sets: &[&str]) -> Scene {
    let mut all = vec![
        "output.history_every=10",
        "numerics.dt_every=10",
        "run.max_steps=3000",
    ];
    all.extend_from_slice(sets);
    Scene::new(&case(BLOCK_2D, &all))
}

/// A specimen particle in the middle of the block.
fn middle(scene: &Scene) -> usize {
    let s = rocksph::setup::try_build(&scene.case).expect("build");
    let d = |i: usize| s.x0[i][0].powi(2) + s.x0[i][1].powi(2);
    let i = (0..s.len())
        .min_by(|&a, &b| d(a).total_cmp(&d(b)))
        .expect("particles");
    assert_eq!(s.group[i], rocksph::state::Group::Specimen);
    i
}

fn nan_velocity(s: &mut ParticleState, i: usize) {
    s.v[i][1] = f64::NAN;
}

fn runaway_velocity(s: &mut ParticleState, i: usize) {
    s.v[i][0] = 1.0e5;
}

/// Inject after 30 steps; check the failure is reported at step 30 (the state
/// step 31 would start from), naming exactly the injected particle with the
/// limit it breaks, with a last snapshot and a history row of step 30. Returns
/// the message.
fn injected(scene: &Scene, inner: &mut dyn Stepper, what: Injection, dir: &Path) -> String {
    let bad = middle(scene);
    let mut st = Inject {
        inner,
        at: 30,
        done: 0,
        what,
        particle: bad,
    };
    let (msg, rep) = failing_run(scene, &mut st, dir);
    assert!(msg.contains("failed at step 30 "), "{msg}");
    assert!(msg.contains(&format!("particle {bad} ")), "{msg}");
    assert!(msg.contains("last checkpoint: none"), "{msg}");
    assert_eq!(rep["step"], 30, "{rep}");
    assert_eq!(rep["bad_particles"], 1, "{rep}");
    let first = &rep["first_bad"];
    assert_eq!(first["index"].as_u64(), Some(bad as u64), "{rep}");
    assert!(first["violation"].is_string(), "{first}");
    assert!(!rep["neighbours"].as_array().expect("neighbours").is_empty());
    assert!(dir.join("vtk/snapshot_00000030.vtu").exists());
    let rows = rocksph::output::history::read(&dir.join("history.csv")).expect("history");
    assert_eq!(rows.last().map(|r| r.step), Some(30));
    msg
}

#[test]
fn injected_nan_caught_within_one_step_on_the_cpu() {
    let scene = block_scene(&[]);
    let mut cpu = CpuStepper::new(&scene);
    let msg = injected(&scene, &mut cpu, nan_velocity, &out_dir("guard-nan-cpu"));
    assert!(msg.contains("non-finite velocity"), "{msg}");
}

#[test]
fn injected_runaway_velocity_caught_within_one_step_on_the_cpu() {
    let scene = block_scene(&[]);
    let mut cpu = CpuStepper::new(&scene);
    let msg = injected(&scene, &mut cpu, runaway_velocity, &out_dir("guard-v-cpu"));
    assert!(
        msg.contains("speed 1.0000e5 m/s over run.limits.max_speed"),
        "{msg}"
    );
}

/// The same injections on the GPU: caught at the same step, naming the same
/// particle (its original index, the GPU having reordered the arrays).
#[test]
fn injected_faults_caught_within_one_step_on_the_gpu() {
    let Some(ctx) = gpu() else { return };
    let scene = block_scene(&[]);
    let mut g = GpuStepper::new(&ctx, &scene).expect("GPU stepper");
    let msg = injected(&scene, &mut g, nan_velocity, &out_dir("guard-nan-gpu"));
    assert!(msg.contains("non-finite"), "{msg}");
    let mut g = GpuStepper::new(&ctx, &scene).expect("GPU stepper");
    let msg = injected(&scene, &mut g, runaway_velocity, &out_dir("guard-v-gpu"));
    assert!(msg.contains("speed"), "{msg}");
}

/// A density ratio bound of 1.0002 is crossed under platen compression after
/// some hundreds of steps: the GPU (f32) must stop within one step of the CPU
/// (f64) — the crossing step can differ by one where ρ/ρ0 passes the bound
/// within f32 round-off of it (~1e-7); measured: CPU 1396, GPU 1397. The GPU
/// stops inside a 10-step submission, and its state must be that of the step it
/// reports: the top platen's displacement in the downloaded state equals the
/// driver's integral of the platen speed up to that step (`disp_top` of the last
/// history row) within 2e-4 relative, well under the 7e-4 one more step adds.
#[test]
fn density_bound_stops_the_gpu_at_the_cpu_step() {
    let Some(ctx) = gpu() else { return };
    let scene = block_scene(&["run.limits.density_ratio=[0.5, 1.0002]"]);
    let mut cpu = CpuStepper::new(&scene);
    let (cm, cr) = failing_run(&scene, &mut cpu, &out_dir("guard-rho-c"));
    let mut g = GpuStepper::new(&ctx, &scene).expect("GPU stepper");
    let gdir = out_dir("guard-rho-g");
    let (gm, gr) = failing_run(&scene, &mut g, &gdir);
    assert!(cm.contains("density ratio"), "{cm}");
    assert!(gm.contains("density ratio"), "{gm}");
    let (cs, gs) = (
        cr["step"].as_i64().expect("step"),
        gr["step"].as_i64().expect("step"),
    );
    eprintln!(
        "density bound: CPU step {cs}, GPU step {gs}; bad particles {} / {}",
        cr["bad_particles"], gr["bad_particles"]
    );
    assert!(cs > 100, "the bound is crossed mid-run: {cs}");
    assert!((gs - cs).abs() <= 1, "GPU step {gs}, CPU step {cs}");
    assert!(gr["bad_particles"].as_u64().expect("count") >= 1);
    let rows = rocksph::output::history::read(&gdir.join("history.csv")).expect("history");
    let last = rows.last().expect("rows");
    assert_eq!(last.step as i64, gs);
    let s = g.download().expect("download");
    let top = (0..s.len())
        .find(|&i| s.group[i] == rocksph::state::Group::Top)
        .expect("a top platen particle");
    let u = s.x[top][1] - s.x0[top][1];
    let rel = (u - last.disp_top).abs() / last.disp_top.abs();
    eprintln!(
        "GPU platen displacement {u:e} m, driver {:e} m, rel {rel:e}",
        last.disp_top
    );
    assert!(
        rel < 2e-4,
        "the GPU state is not that of step {gs}: {rel:e}"
    );
}

/// Δt collapse: Δt = ξ h / max(c + |v|) falls below the at-rest value as the
/// platens speed up (v0 = 0.094 m/s, Δt ratio 1 − 2e-5 at full speed); with
/// `min_dt_fraction` = 0.99999 the run must stop, as a time-step collapse, at the
/// first Δt update below the bound, with every earlier Δt above it.
#[test]
fn time_step_collapse_is_reported() {
    let scene = block_scene(&["run.limits.min_dt_fraction=0.99999"]);
    let dir = out_dir("guard-dt");
    let mut cpu = CpuStepper::new(&scene);
    let (msg, rep) = failing_run(&scene, &mut cpu, &dir);
    assert!(msg.contains("time step collapse"), "{msg}");
    let step = rep["step"].as_u64().expect("step");
    assert!(step > 0 && step % 10 == 0, "at a Δt update: {step}");
    let rows = rocksph::output::history::read(&dir.join("history.csv")).expect("history");
    let min_dt = scene.guard.min_dt;
    assert_eq!(rows.last().map(|r| r.step), Some(step));
    let dt = rep["dt"].as_f64().expect("dt");
    assert!(dt < min_dt, "{dt} vs {min_dt}");
    // The rows carry the Δt they were stepped with: all above the bound.
    assert!(rows.iter().all(|r| r.dt >= min_dt));
    // The particle named is the fastest (it sets Δt).
    let v = rep["first_bad"]["speed"].as_f64().expect("speed");
    assert!(rep["neighbours"]
        .as_array()
        .expect("neighbours")
        .iter()
        .all(|n| n["speed"].as_f64().expect("speed") <= v));
}

/// A failed particle (D = 1) is held only to the upper density bound: it carries
/// no tension (MODEL.md 5.5), so separating fragments thin out without any fault
/// (the 300 m/s impact's spall at dx = 0.25 mm fell to 0.1 ρ0 while flying apart
/// at constant velocity). On a damage-model block (bounds [0.5, 2]), each backend:
/// - a failed particle thinned to 0.3 ρ0 at step 30 lets the run go on to its
///   60 steps;
/// - the same thinning of a damaged but unfailed particle (D = 0.9) stops the run
///   at step 30, naming it;
/// - a failed particle compressed to 2.5 ρ0 stops the run at step 30.
#[test]
fn failed_particles_are_held_only_to_the_upper_density_bound() {
    let scene = block_scene(&["material.model=utss-damage", "run.max_steps=60"]);
    let mut backends: Vec<Box<dyn Stepper>> = vec![Box::new(CpuStepper::new(&scene))];
    let ctx = gpu();
    if let Some(ctx) = &ctx {
        backends.push(Box::new(GpuStepper::new(ctx, &scene).expect("GPU stepper")));
    }
    for stepper in &mut backends {
        let name = stepper.info().backend;
        let mut st = Inject {
            inner: stepper.as_mut(),
            at: 30,
            done: 0,
            what: thin_failed,
            particle: middle(&scene),
        };
        let state = rocksph::setup::try_build(&scene.case).expect("build");
        let opts = RunOptions {
            out_dir: Some(out_dir(&format!("guard-thin-failed-{name}"))),
            progress: false,
            ..Default::default()
        };
        let r = run_from(&scene, state, &mut st, &opts)
            .unwrap_or_else(|e| panic!("{name}: a thinned failed particle stopped the run: {e:#}"));
        assert_eq!(r.summary.steps, 60, "{name}");
        let s = stepper.download().expect("download");
        let ratio = s.rho[middle(&scene)] / 2670.0;
        eprintln!("{name}: failed particle at rho/rho0 = {ratio:.3} after 60 steps");
        assert!(
            ratio < 0.5,
            "{name}: the test must leave it below the bound"
        );
    }
    let mut cpu = CpuStepper::new(&scene);
    let msg = injected(
        &scene,
        &mut cpu,
        thin_unfailed,
        &out_dir("guard-thin-d09-cpu"),
    );
    assert!(msg.contains("density ratio ρ/ρ0 = 0.3"), "{msg}");
    let mut cpu = CpuStepper::new(&scene);
    let msg = injected(&scene, &mut cpu, dense_failed, &out_dir("guard-dense-cpu"));
    assert!(msg.contains("density ratio ρ/ρ0 = 2.5"), "{msg}");
    if let Some(ctx) = &ctx {
        let cases: [(Injection, &str); 2] = [
            (thin_unfailed, "guard-thin-d09-gpu"),
            (dense_failed, "guard-dense-gpu"),
        ];
        for (what, dir) in cases {
            let mut g = GpuStepper::new(ctx, &scene).expect("GPU stepper");
            let msg = injected(&scene, &mut g, what, &out_dir(dir));
            assert!(msg.contains("density ratio"), "{msg}");
        }
    }
}

fn thin_failed(s: &mut ParticleState, i: usize) {
    s.damage[i] = 1.0;
    s.rho[i] *= 0.3;
}

fn thin_unfailed(s: &mut ParticleState, i: usize) {
    s.damage[i] = 0.9;
    s.rho[i] *= 0.3;
}

fn dense_failed(s: &mut ParticleState, i: usize) {
    s.damage[i] = 1.0;
    s.rho[i] *= 2.5;
}
