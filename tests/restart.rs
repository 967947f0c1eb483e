//! Checkpoints and restart (issue 7 item 1): a run killed with SIGKILL mid-way and
//! resumed from its last checkpoint gives the same history as an uninterrupted
//! run: identical on the CPU path (the checkpoint holds the complete f64 state and
//! the driver state), and within f32 round-off when the CPU checkpoint is resumed
//! on the GPU path.

use rocksph::output::history;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rocksph");
/// The small elastic disc (the embedded default before it became the disc that
/// splits): the runs stay the same length, and the GPU resume stays a
/// comparison of smooth elastic histories.
const ELASTIC_DISC: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/cases/brazilian-2d-elastic.json"
);
const SETS: [&str; 6] = [
    "--set",
    "output.checkpoint_every=800",
    "--set",
    "output.vtk_every=1500",
    "--set",
    "run.end_time=8e-5",
];

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("restart")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().expect("parent")).expect("scratch");
    d
}

fn run_to_end(out: &Path, backend: &str) {
    let o = Command::new(BIN)
        .args(["run", ELASTIC_DISC, "--backend", backend, "--out"])
        .arg(out)
        .args(SETS)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Start a run, SIGKILL it once its first checkpoint exists, and return the
/// checkpoint's step.
fn run_and_kill(out: &Path) -> u64 {
    let mut child = Command::new(BIN)
        .args(["run", ELASTIC_DISC, "--backend", "cpu", "--out"])
        .arg(out)
        .args(SETS)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    let ck = rocksph::driver::checkpoint::path(out);
    let t0 = Instant::now();
    while !ck.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no checkpoint appeared"
        );
        assert!(
            child.try_wait().expect("wait").is_none(),
            "the run ended before its first checkpoint"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    rocksph::driver::checkpoint::read_header(out)
        .expect("checkpoint header")
        .driver
        .step
}

fn resume(out: &Path, backend: &str) {
    let o = Command::new(BIN)
        .args(["run", "--backend", backend, "--resume"])
        .arg(out)
        .output()
        .expect("resume");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Whether a GPU adapter is there (`NODEVICE_SELECT` set); none fails where
/// `ROCKSPH_REQUIRE_GPU=1`, else the caller skips.
fn gpu_adapter() -> bool {
    std::env::set_var("NODEVICE_SELECT", "1");
    let required = std::env::var("ROCKSPH_REQUIRE_GPU").is_ok_and(|v| v == "1");
    match rocksph::gpu::GpuContext::new() {
        Ok(Some(_)) => true,
        _ => {
            assert!(!required, "ROCKSPH_REQUIRE_GPU=1 but no GPU adapter");
            eprintln!("\n*** SKIPPED: no GPU adapter ***\n");
            false
        }
    }
}

/// The largest |Δ stress_avg| between the rows of `a` and `b` after step `at`,
/// over the peak |stress_avg| of `a` (the rows must name the same steps).
fn worst_after(a: &[history::HistoryRow], b: &[history::HistoryRow], at: u64) -> f64 {
    let peak = a.iter().map(|r| r.stress_avg.abs()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .filter(|(r, _)| r.step > at)
        .map(|(r, s)| {
            assert_eq!(r.step, s.step);
            (r.stress_avg - s.stress_avg).abs() / peak
        })
        .fold(0.0, f64::max)
}

#[test]
fn killed_run_resumes_identically_on_the_cpu() {
    let full = scratch("full");
    run_to_end(&full, "cpu");
    let cut = scratch("cut");
    let at = run_and_kill(&cut);
    assert!(at > 0);
    resume(&cut, "cpu");
    let a = std::fs::read_to_string(full.join("history.csv")).expect("history");
    let b = std::fs::read_to_string(cut.join("history.csv")).expect("history");
    let rows = history::read(&cut.join("history.csv")).expect("rows");
    let steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
    let mut sorted = steps.clone();
    sorted.dedup();
    assert_eq!(sorted, steps, "duplicated or unordered rows");
    assert_eq!(
        a, b,
        "resumed history differs from the uninterrupted one (checkpoint at step {at})"
    );
    // The snapshot series names every snapshot once.
    let pvd = std::fs::read_dir(cut.join("vtk"))
        .expect("vtk")
        .filter_map(|e| e.ok())
        .find(|e| e.path().extension().is_some_and(|x| x == "pvd"))
        .expect("pvd");
    let text = std::fs::read_to_string(pvd.path()).expect("pvd text");
    let vtus = std::fs::read_dir(cut.join("vtk"))
        .expect("vtk")
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "vtu"))
        });
    assert_eq!(text.matches("<DataSet").count(), vtus.count());
}

/// A CPU checkpoint resumed on the GPU: the stress history after the checkpoint
/// agrees with the uninterrupted CPU run within 1e-3 of its peak (f32 state and
/// sums; the same bound as a whole-run GPU/CPU comparison of this length).
#[test]
fn cpu_checkpoint_resumes_on_the_gpu() {
    if !gpu_adapter() {
        return;
    }
    let full = scratch("full-for-gpu");
    run_to_end(&full, "cpu");
    let cut = scratch("cut-gpu");
    let at = run_and_kill(&cut);
    resume(&cut, "gpu");
    let a = history::read(&full.join("history.csv")).expect("rows");
    let b = history::read(&cut.join("history.csv")).expect("rows");
    assert_eq!(a.len(), b.len());
    let worst = worst_after(&a, &b, at);
    println!("GPU resume from step {at}: max |Δ stress_avg| / peak = {worst:.2e}");
    assert!(worst < 1e-3, "{worst}");
}

/// Wall-clock checkpoints on the GPU (`output.checkpoint_minutes`), where the
/// driver queues a batch of rows behind the one it reads: a checkpoint waits
/// for a batch with nothing queued behind it (`Run::plan_rows`), so the state
/// it saves is that of its step. A GPU run with a checkpoint due at every
/// batch (6 ms) ends with its last checkpoint at a history row before the end;
/// resumed on the CPU from it, the history after it agrees with the GPU run's
/// within 1e-3 of the peak (f32 against f64: the bound of the GPU resume
/// above). A checkpoint whose state were a batch ahead of its step (140
/// steps, about 5 % of this run's loading) would be off by some 5e-2.
#[test]
fn gpu_wall_clock_checkpoint_holds_its_step() {
    if !gpu_adapter() {
        return;
    }
    let sets = [
        "--set",
        "output.checkpoint_every=0",
        "--set",
        "output.checkpoint_minutes=0.0001",
        "--set",
        "output.vtk_every=0",
        "--set",
        "run.end_time=8e-5",
    ];
    let full = scratch("gpu-minutes");
    let o = Command::new(BIN)
        .args(["run", ELASTIC_DISC, "--backend", "gpu", "--out"])
        .arg(&full)
        .args(sets)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = history::read(&full.join("history.csv")).expect("rows");
    let at = rocksph::driver::checkpoint::read_header(&full)
        .expect("a checkpoint")
        .driver
        .step;
    let last = a.last().expect("rows").step;
    let every = a[1].step - a[0].step;
    println!(
        "GPU run of {last} steps, rows every {every}: last wall-clock checkpoint at step {at}"
    );
    assert!(at > 0 && at < last, "checkpoint at {at} of {last}");
    assert_eq!(at % every, 0, "a checkpoint at a history row");
    let cut = scratch("gpu-minutes-resumed");
    std::fs::create_dir_all(&cut).expect("dir");
    for f in ["history.csv", "summary.json"] {
        std::fs::copy(full.join(f), cut.join(f)).expect("copy");
    }
    let ck = rocksph::driver::checkpoint::path(&full);
    std::fs::copy(&ck, rocksph::driver::checkpoint::path(&cut)).expect("copy checkpoint");
    resume(&cut, "cpu");
    let b = history::read(&cut.join("history.csv")).expect("rows");
    assert_eq!(a.len(), b.len());
    let worst = worst_after(&a, &b, at);
    println!("CPU resume from the GPU's step {at}: max |Δ stress_avg| / peak = {worst:.2e}");
    assert!(worst < 1e-3, "{worst}");
}
