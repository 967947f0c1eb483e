//! The GPU side of the command line: `run --backend gpu` writes the adapter into
//! summary.json (a software one such as llvmpipe included); `run --backend auto`
//! takes only a hardware adapter, else the CPU reference with the reason; `compare` prints the per-field table and its exit status follows
//! the tolerance; scenes over the adapter's limits are refused with the limit's
//! name and the shortfall (no GPU needed for that one).

mod gpu_common;

use gpu_common::gpu;
use rocksph::gpu::stepper::check_limits;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rocksph"));
    c.env("NODEVICE_SELECT", "1").env(
        "MESA_SHADER_CACHE_DIR",
        concat!(env!("CARGO_MANIFEST_DIR"), "/target/mesa_shader_cache"),
    );
    c
}

const SMALL: [&str; 4] = [
    "--set",
    "particles.spacing=1e-3",
    "--set",
    "run.max_steps=40",
];

/// `run --backend BACKEND` on the small scene in a fresh folder, which must
/// succeed: the folder, the process output and summary.json.
fn run_small(backend: &str) -> (std::path::PathBuf, std::process::Output, serde_json::Value) {
    let dir =
        std::env::temp_dir().join(format!("rocksph-gpu-cli-{backend}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args(["run", "--backend", backend, "--out"])
        .arg(&dir)
        .args(SMALL)
        .output()
        .expect("run rocksph");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
            .expect("JSON");
    (dir, out, summary)
}

#[test]
fn run_backend_gpu_records_the_adapter() {
    let Some(ctx) = gpu() else { return };
    let (dir, out, summary) = run_small("gpu");
    assert_eq!(summary["backend"], "gpu");
    let name = ctx.adapter_info.name.clone();
    assert!(
        summary["adapter"]
            .as_str()
            .is_some_and(|a| a.contains(&name)),
        "adapter {:?} does not name {name}",
        summary["adapter"]
    );
    assert!(summary["adapter_api"]
        .as_str()
        .is_some_and(|a| !a.is_empty()));
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains(&name), "the log names the adapter: {log}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--backend auto` runs on the CPU reference where the only adapter is a
/// CPU-type one (llvmpipe on CI), saying why in one line and in `check`; on a
/// hardware adapter it runs on that adapter.
#[test]
fn run_backend_auto_skips_software_adapters() {
    let Some(ctx) = gpu() else { return };
    let (dir, out, summary) = run_small("auto");
    let log = String::from_utf8_lossy(&out.stderr);
    let check = bin()
        .args(["check"])
        .args(SMALL)
        .output()
        .expect("run rocksph");
    let check = String::from_utf8_lossy(&check.stdout);
    let auto_line = check
        .lines()
        .find(|l| l.trim_start().starts_with("backend auto"))
        .unwrap_or_else(|| panic!("check names the auto choice: {check}"));
    if ctx.is_software() {
        assert_eq!(summary["backend"], "cpu", "{summary}");
        let reason = log
            .lines()
            .find(|l| l.starts_with("backend auto: cpu"))
            .unwrap_or_else(|| panic!("the log says why: {log}"));
        assert!(
            reason.contains(&ctx.adapter_info.name) && reason.contains("software"),
            "{reason}"
        );
        assert!(
            auto_line.contains("cpu") && auto_line.contains("software"),
            "{auto_line}"
        );
    } else {
        assert_eq!(summary["backend"], "gpu", "{summary}");
        assert!(auto_line.contains("gpu"), "{auto_line}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_exit_status_follows_the_tolerance() {
    if gpu().is_none() {
        return;
    }
    let ok = bin()
        .args(["compare", "--steps", "30"])
        .args(SMALL)
        .output()
        .expect("run rocksph");
    let text = String::from_utf8_lossy(&ok.stdout);
    assert!(
        ok.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    for field in [
        "displacement",
        "velocity",
        "density change",
        "stress",
        "stress_avg",
    ] {
        assert!(text.contains(field), "compare prints {field}: {text}");
    }
    // f32 against f64 differs by ~1e-7: a tolerance of 1e-12 must fail.
    let bad = bin()
        .args(["compare", "--steps", "30", "--tolerance", "1e-12"])
        .args(SMALL)
        .output()
        .expect("run rocksph");
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("exceeds the tolerance"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one-line error: {err}");
}

/// A scene whose largest binding exceeds `max_storage_buffer_binding_size` is
/// refused with the limit's name and by how much; one that fits passes.
#[test]
fn limits_are_checked_up_front() {
    let l = wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 20, // 1 MiB
        ..Default::default()
    };
    assert!(check_limits(&l, 1000).is_ok());
    // 100 000 particles: B and L take 48 bytes each per particle = 4.8 MB.
    let e = check_limits(&l, 100_000)
        .expect_err("too large")
        .to_string();
    assert!(e.contains("max_storage_buffer_binding_size"), "{e}");
    assert!(
        e.contains(&format!("by {} bytes", 4_800_000 - (1 << 20))),
        "{e}"
    );
    let l = wgpu::Limits {
        max_compute_workgroups_per_dimension: 10,
        ..Default::default()
    };
    let e = check_limits(&l, 100_000)
        .expect_err("too many workgroups")
        .to_string();
    assert!(e.contains("max_compute_workgroups_per_dimension"), "{e}");
}
