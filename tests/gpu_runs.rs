//! Whole runs on the GPU path (lavapipe in CI) against the CPU reference, through
//! the same driver: the history curve stress_avg(strain) of the GPU run, linearly
//! interpolated at the CPU run's strains, agrees within 0.5 % RMS of the CPU
//! curve's peak magnitude (the acceptance figure of issue 3); each run takes its
//! own Δt from its own diagnostics, as in production.
//!
//! The 0.1 /s run is the precision check of MODEL.md 13: there a step moves a
//! particle ~1e-11 m and adds ~0.1 Pa, far below one f32 ulp of a coordinate
//! (~4e-9 m) or of a MPa stress; the GPU keeps positions as x0 + u and
//! accumulates displacement and stress with compensation.

mod gpu_common;

use gpu_common::{case, gpu, BLOCK_2D, DISC_2D};
use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::{GpuContext, GpuStepper};
use rocksph::state::Scene;

fn run_both(ctx: &GpuContext, c: &Case) -> (RunResult, RunResult) {
    let scene = Scene::new(c);
    let state = rocksph::setup::try_build(c).expect("build");
    let mut cpu = CpuStepper::new(&scene);
    let rc = run_from(&scene, state.clone(), &mut cpu, &RunOptions::default()).expect("CPU run");
    let mut g = GpuStepper::new(ctx, &scene).expect("GPU stepper");
    let rg = run_from(&scene, state, &mut g, &RunOptions::default()).expect("GPU run");
    (rc, rg)
}

/// RMS over all the CPU samples of (GPU − CPU) stress_avg at equal strain,
/// relative to the CPU curve's largest |stress_avg| (`gpu_common::runs`), and
/// that largest |stress_avg|; the GPU curve must cover 90 % of the samples.
fn curve_rms(cpu: &RunResult, gpu: &RunResult) -> (f64, f64) {
    let (rms, count) = gpu_common::runs::curve_rms(cpu, gpu, true);
    assert!(
        count * 10 >= cpu.history.len() * 9,
        "GPU curve covers too few CPU samples ({count})"
    );
    let scale = cpu
        .history
        .iter()
        .map(|r| r.stress_avg.abs())
        .fold(0.0, f64::max);
    (rms, scale)
}

fn check(json: &str, sets: &[&str]) {
    let Some(ctx) = gpu() else { return };
    let c = case(json, sets);
    let (rc, rg) = run_both(&ctx, &c);
    let (rms, scale) = curve_rms(&rc, &rg);
    let peak_c = rc.summary.peak_stress;
    let peak_g = rg.summary.peak_stress;
    eprintln!(
        "{} ({} particles, {} steps, strain {:.3e}): stress_avg RMS difference {:.3e} of {:.4e} Pa; peak CPU {:.6e} GPU {:.6e} ({:+.2e}); CPU {:.2} s, GPU {:.2} s",
        c.name,
        rc.summary.particles,
        rc.summary.steps,
        rc.history.last().map(|r| r.strain).unwrap_or(0.0),
        rms,
        scale,
        peak_c,
        peak_g,
        (peak_g - peak_c) / peak_c,
        rc.summary.wall_seconds,
        rg.summary.wall_seconds
    );
    assert_eq!(
        rc.summary.steps, rg.summary.steps,
        "both runs reach the same step count"
    );
    assert!(scale > 0.0);
    assert!(
        rms < 5e-3,
        "{}: GPU/CPU stress_avg RMS difference {rms:.3e} > 0.5 %",
        c.name
    );
}

#[test]
fn platen_compression_2d_10_per_s() {
    // ε̇ = 2 v0 / L = 2 · 0.094 / 0.0188 = 10 /s.
    check(BLOCK_2D, &["run.max_steps=1600", "run.end_time=1.0"]);
}

#[test]
fn platen_compression_2d_0p1_per_s() {
    // ε̇ = 0.1 /s: v0 = 9.4e-4 m/s.
    check(
        BLOCK_2D,
        &[
            "loading.v0=0.00094",
            "run.max_steps=1600",
            "run.end_time=1.0",
        ],
    );
}

#[test]
fn brazilian_disc_2d_10_per_s() {
    // ε̇ = 2 v0 / D = 2 · 0.1 / 0.02 = 10 /s.
    check(DISC_2D, &["run.max_steps=1600", "run.end_time=1.0"]);
}

#[test]
fn brazilian_disc_2d_0p1_per_s() {
    check(
        DISC_2D,
        &["loading.v0=0.001", "run.max_steps=1600", "run.end_time=1.0"],
    );
}

/// Particle fields after 200 whole steps with identical controls (platens,
/// reordering at step 0 and 100): every particle's displacement, velocity,
/// density change and stress within 1e-4 of the field's largest CPU magnitude.
/// Measured: 7e-7 to 8e-6 (one pass: ≤ 3e-6, tests/gpu_passes.rs); 1e-4 leaves
/// room for that to grow over the steps but not for a particle subset computed
/// differently (the outer platen layer's extrapolated stress once differed by
/// 1e-1 here while every history column agreed to 1e-7).
#[test]
fn fields_after_200_steps_platens_2d_and_3d() {
    let Some(ctx) = gpu() else { return };
    for json in [BLOCK_2D, gpu_common::BLOCK_3D] {
        let c = case(json, &[]);
        let scene = Scene::new(&c);
        let state = rocksph::setup::try_build(&c).expect("build");
        let r =
            rocksph::tools::compare::compare_from(&scene, &state, &ctx, 200, 50).expect("compare");
        for d in &r.fields {
            eprintln!(
                "{} {:<16} max rel {:.2e} rms rel {:.2e}",
                c.name, d.name, d.max_rel, d.rms_rel
            );
            assert!(d.max_rel < 1e-4, "{} {}: {:.3e}", c.name, d.name, d.max_rel);
        }
    }
}

/// The device counts of a GPU run (`summary.json`'s `gpu_submissions` and
/// `gpu_blocking_readbacks`): present on the GPU, absent on the CPU, and what
/// the driver's batching promises. Before a peak a clocked run takes its
/// history rows in batches of at least `BATCH_STEPS` steps (128, ending at the
/// first row end at or past it: 7 rows of 20 steps), one submission and one
/// blocking read-back each, the Δt updates every 10 steps and the
/// reorderings every 100 inside them. So 400 steps are 3 batches (7, 7 and 6
/// rows), and the run's read-backs are those 3 plus the first row's
/// diagnostics and the final download; its submissions the same 5 (the
/// upload writes through the queue). An elastic block has no peak to stop
/// at, so no row is recorded after a stop.
#[test]
fn device_counts_in_the_summary() {
    let Some(ctx) = gpu() else { return };
    let c = case(
        BLOCK_2D,
        &[
            "run.max_steps=400",
            "output.history_every=20",
            "numerics.dt_every=10",
        ],
    );
    let (rc, rg) = run_both(&ctx, &c);
    assert_eq!(
        rc.summary.gpu_submissions, None,
        "the CPU path has no device"
    );
    assert_eq!(rc.summary.gpu_blocking_readbacks, None);
    let json = String::from_utf8(rg.summary.to_json().expect("json")).expect("utf-8");
    assert!(json.contains("\"gpu_submissions\""), "{json}");
    assert!(json.contains("\"gpu_blocking_readbacks\""), "{json}");
    let subs = rg.summary.gpu_submissions.expect("GPU submissions");
    let waits = rg.summary.gpu_blocking_readbacks.expect("GPU read-backs");
    let rows = rg.history.len() as u64;
    eprintln!(
        "{} steps, {rows} history rows: {subs} submissions, {waits} blocking read-backs",
        rg.summary.steps
    );
    assert_eq!(rg.summary.steps, 400);
    assert_eq!(rows, 21, "a row every 20 steps and the first");
    let per_batch = rocksph::driver::BATCH_STEPS.div_ceil(20);
    let batches = (rows - 1).div_ceil(per_batch);
    assert_eq!(batches, 3);
    assert_eq!(
        waits,
        batches + 2,
        "{waits} read-backs for {batches} batches"
    );
    assert_eq!(
        subs,
        batches + 2,
        "{subs} submissions for {batches} batches"
    );
    assert!(
        rg.summary.steps / batches >= 100,
        "at least 100 steps per stepping submission"
    );
    assert_eq!(rg.summary.rows_after_stop, None);
    assert_eq!(rc.summary.rows_after_stop, None);
    // The same rows as the CPU path, row for row (the batching changes when
    // the host reads them, not what they are).
    assert_eq!(rg.history.len(), rc.history.len());
    for (g, r) in rg.history.iter().zip(&rc.history) {
        assert_eq!(g.step, r.step);
    }
}
