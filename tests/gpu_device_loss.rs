//! GPU device loss (issue 7, item 4): a device lost mid-run (fault-injected with
//! `GpuStepper::destroy_device_for_test`, i.e. `wgpu::Device::destroy`) becomes
//! an error from the stepper — no panic, no hang — and the driver's error names
//! the last checkpoint, which stays readable. Skipped, loudly, without an
//! adapter unless ROCKSPH_REQUIRE_GPU=1.

use rocksph::case::Case;
use rocksph::driver::{checkpoint, RunOptions};
use rocksph::gpu::{GpuContext, GpuStepper};
use rocksph::state::{
    BackendInfo, Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper,
};
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// A context of its own (the device is destroyed: no other test may share it),
/// or `None` after a loud message when there is no adapter.
fn fresh_gpu() -> Option<GpuContext> {
    std::env::set_var("NODEVICE_SELECT", "1");
    std::env::set_var(
        "MESA_SHADER_CACHE_DIR",
        concat!(env!("CARGO_MANIFEST_DIR"), "/target/mesa_shader_cache"),
    );
    let required = std::env::var("ROCKSPH_REQUIRE_GPU").is_ok_and(|v| v == "1");
    match GpuContext::new() {
        Ok(Some(c)) => Some(c),
        Ok(None) => {
            assert!(
                !required,
                "ROCKSPH_REQUIRE_GPU=1 but no GPU adapter was found"
            );
            eprintln!(
                "\n*** SKIPPED: no GPU adapter (set ROCKSPH_REQUIRE_GPU=1 to fail instead) ***\n"
            );
            None
        }
        Err(e) => {
            assert!(!required, "ROCKSPH_REQUIRE_GPU=1 but the GPU failed: {e}");
            eprintln!("\n*** SKIPPED: no usable GPU adapter ({e}) ***\n");
            None
        }
    }
}

/// A small 2-D block that checkpoints every 20 steps and would run far longer
/// than the test lets it.
const BLOCK: &str = r#"{
  "name": "device-loss",
  "dimension": "2d-plane-strain",
  "geometry": { "shape": "box", "size": [0.0092, 0.0188] },
  "particles": { "spacing": 4.0e-4 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.1, "ramp_time": 1.0e-5 },
  "run": { "end_time": 1.0, "max_steps": 100000, "stop_after_peak_fraction": null },
  "output": { "history_every": 10, "vtk_every": 0, "checkpoint_every": 20 }
}"#;

/// Delegates to a GPU stepper and destroys its device at the `lose_at`-th call
/// of `advance` (before running it).
struct LoseDevice {
    inner: GpuStepper,
    advances: usize,
    lose_at: usize,
}

impl Stepper for LoseDevice {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }
    fn upload(&mut self, state: &ParticleState) -> Result<(), SolverError> {
        self.inner.upload(state)
    }
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        self.advances += 1;
        if self.advances == self.lose_at {
            self.inner.destroy_device_for_test();
        }
        self.inner.advance(steps)
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        self.inner.diagnostics()
    }
    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.inner.download()
    }
    fn set_steps_done(&mut self, steps: u64) {
        self.inner.set_steps_done(steps)
    }
}

/// Run `f` on a thread; its result, or a failure if it panics or takes longer
/// than `limit` (a hang).
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(limit) {
        Ok(v) => v,
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("no answer after {limit:?}: a hang"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("the run panicked"),
    }
}

/// Every stepper call after the loss is an error saying the device was lost.
#[test]
fn stepper_calls_after_loss_are_errors() {
    let Some(ctx) = fresh_gpu() else { return };
    let msgs = within(Duration::from_secs(120), move || {
        let case = Case::from_json(BLOCK, &[]).expect("case");
        let scene = Scene::new(&case);
        let mut s = GpuStepper::new(&ctx, &scene).expect("stepper");
        s.upload(&rocksph::setup::try_build(&case).expect("build"))
            .expect("upload");
        let ctl = StepControl {
            dt: 1e-8,
            time: 0.0,
            boundary_speed: 0.0,
            confinement: 0.0,
        };
        s.advance(&[ctl; 3]).expect("steps before the loss");
        s.diagnostics().expect("diagnostics before the loss");
        s.destroy_device_for_test();
        let advance = s.advance(&[ctl; 3]).map(|_| ());
        let diag = s.diagnostics().map(|_| ());
        let down = s.download().map(|_| ());
        [advance, diag, down].map(|r| match r {
            Ok(()) => "Ok".to_string(),
            Err(e) => format!("{}: {e}", matches!(e, SolverError::DeviceLost(_))),
        })
    });
    for m in &msgs {
        assert!(
            m.starts_with("true: ") && m.contains("device was lost"),
            "expected DeviceLost, got {msgs:?}"
        );
    }
}

/// A run whose device is lost after two checkpoints returns an error (no panic,
/// no hang) that says the device was lost and names the last checkpoint, which
/// still reads.
#[test]
fn device_loss_mid_run_names_the_last_checkpoint() {
    let Some(ctx) = fresh_gpu() else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gpu_device_loss");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.clone();
    let text = within(Duration::from_secs(300), move || {
        let case = Case::from_json(BLOCK, &[]).expect("case");
        let scene = Scene::new(&case);
        let mut s = LoseDevice {
            inner: GpuStepper::new(&ctx, &scene).expect("stepper"),
            advances: 0,
            // Batches of 10 steps (history_every): checkpoints at 20 and 40, the
            // device lost in the batch from step 50.
            lose_at: 6,
        };
        let opts = RunOptions {
            out_dir: Some(out),
            progress: false,
            ..Default::default()
        };
        match rocksph::tools::run::run_case(&case, &mut s, &opts) {
            Ok(r) => panic!("the run went on after the loss: {} steps", r.summary.steps),
            Err(e) => format!("{e:#}"),
        }
    });
    eprintln!("error: {text}");
    assert!(text.contains("device was lost"), "{text}");
    assert!(!text.contains('\n'), "one line: {text}");
    let (h, _) = checkpoint::read(&dir).expect("the last checkpoint reads");
    assert_eq!(h.driver.step, 40, "last checkpoint at step 40");
    assert!(text.contains("last checkpoint:"), "{text}");
    assert!(text.contains("checkpoint.bin"), "{text}");
}

/// A validation error that nothing captured (here: a write past the end of a
/// buffer) is recorded by the context's handler instead of panicking, and the
/// stepper's next call returns it as an error.
#[test]
fn uncaptured_validation_error_is_an_error() {
    let Some(ctx) = fresh_gpu() else { return };
    let msg = within(Duration::from_secs(120), move || {
        let case = Case::from_json(BLOCK, &[]).expect("case");
        let scene = Scene::new(&case);
        let mut s = GpuStepper::new(&ctx, &scene).expect("stepper");
        s.upload(&rocksph::setup::try_build(&case).expect("build"))
            .expect("upload");
        let small = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("small"),
            size: 16,
            usage: wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue.write_buffer(&small, 1024, &[0u8; 16]);
        let r = s.diagnostics().map(|_| ());
        let after = s.diagnostics().map(|_| ());
        (
            r.map_err(|e| (matches!(e, SolverError::Gpu(_)), e.to_string())),
            after.is_ok(),
        )
    });
    match msg {
        (Err((true, text)), true) => {
            assert!(text.contains("the GPU reported an error"), "{text}");
            assert!(!text.contains('\n'), "one line: {text}");
        }
        other => panic!("expected one SolverError::Gpu, then a working stepper: {other:?}"),
    }
}
