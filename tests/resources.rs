//! Resource limits (issue 7, item 4): a scene is sized from its particle count
//! before anything scene-sized is allocated, and refused with the estimate, the
//! limit and what to change when it does not fit the host or the adapter.

use rocksph::case::Case;
use rocksph::state::Scene;
use rocksph::tools::memory::{self as resources, Available, GpuMemory, MemoryEstimate};
use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rocksph");

/// A fresh, empty folder under Cargo's per-test scratch space.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("resources")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

/// A 3-D granite cube of 300 mm at 1 mm spacing between platens: 27.5 million
/// particles, about 100 GiB on the CPU path and 50 GiB on the GPU path.
const HUGE_3D: &str = r#"{
  "name": "huge-3d",
  "dimension": "3d",
  "geometry": { "shape": "box", "size": [0.3, 0.3, 0.3] },
  "particles": { "spacing": 1.0e-3, "h_over_dx": 1.2 },
  "material": { "preset": "granite", "model": "utss-damage" },
  "loading": { "kind": "platens", "v0": 0.1 },
  "run": { "end_time": 1.0e-6 }
}"#;

fn case(json: &str, sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Case::from_json(json, &sets).expect("valid case")
}

/// Run the binary; `envs` are set, `ROCKSPH_HOST_MEMORY_GIB` removed unless given.
fn rocksph(args: &[&str], envs: &[(&str, &str)]) -> (Output, Duration) {
    let mut c = Command::new(BIN);
    c.args(args)
        .env("RUST_BACKTRACE", "1")
        .env("NODEVICE_SELECT", "1")
        .env_remove(resources::HOST_MEMORY_ENV)
        .env_remove(resources::GPU_MEMORY_ENV);
    for (k, v) in envs {
        c.env(k, v);
    }
    let t = Instant::now();
    let out = c.output().expect("start the rocksph binary");
    (out, t.elapsed())
}

/// A refusal: non-zero exit, quickly, one line, no panic, each needle present,
/// and no output folder written.
/// `rocksph run` of [`HUGE_3D`] (written to a scratch folder `name`) on
/// `backend` with `extra` arguments and `envs`; also the output folder it was
/// given.
fn run_huge(
    name: &str,
    backend: &str,
    extra: &[&str],
    envs: &[(&str, &str)],
) -> (Output, Duration, PathBuf) {
    let dir = scratch(name);
    let case_path = dir.join("case.json");
    std::fs::write(&case_path, HUGE_3D).unwrap();
    let out_dir = dir.join("out");
    let (p, o) = (case_path.to_string_lossy(), out_dir.to_string_lossy());
    let mut args = vec!["run", &p, "--backend", backend, "--out", &o];
    args.extend_from_slice(extra);
    let (out, took) = rocksph(&args, envs);
    (out, took, out_dir)
}

fn expect_refusal(out: &Output, took: Duration, out_dir: &std::path::Path, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "expected a refusal; stderr: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        took < Duration::from_secs(3),
        "refused after {took:?}: something was built first; {stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks '{n}': {stderr}");
    }
    assert!(
        !out_dir.exists(),
        "the refused run created {}",
        out_dir.display()
    );
}

/// The cheap count agrees exactly with the built scene, for every case in
/// `cases/`, the embedded default, and a few odd spacings of each shape.
#[test]
fn particle_count_matches_build() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/cases");
    let mut cases: Vec<Case> = std::fs::read_dir(dir)
        .expect("cases folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| Case::from_file(&p, &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect();
    assert!(cases.len() >= 10, "found {} cases", cases.len());
    cases.push(Case::from_json(rocksph::case::DEFAULT_CASE, &[]).expect("default case"));
    for (shape, dim) in [
        (r#"{"shape":"disc","diameter":0.0213}"#, "2d-plane-strain"),
        (
            r#"{"shape":"box","size":[0.0101,0.0077]}"#,
            "2d-plane-stress",
        ),
        (
            r#"{"shape":"cylinder","diameter":0.0087,"height":0.0123}"#,
            "3d",
        ),
        (r#"{"shape":"box","size":[0.0041,0.0033,0.0071]}"#, "3d"),
    ] {
        for dx in ["3.3e-4", "4.0e-4", "7.1e-4"] {
            for loading in [
                r#"{"kind":"platens","v0":0.1}"#,
                r#"{"kind":"platens","v0":0.1,"layers":1}"#,
                r#"{"kind":"none"}"#,
            ] {
                cases.push(case(
                    &format!(
                        r#"{{"name":"count","dimension":"{dim}","geometry":{shape},
                        "particles":{{"spacing":{dx},"h_over_dx":1.3}},
                        "material":{{"preset":"granite","model":"elastic"}},
                        "loading":{loading},"run":{{"end_time":1e-6}}}}"#
                    ),
                    &[],
                ));
            }
        }
    }
    for c in &cases {
        let built = rocksph::setup::try_build(c).expect("build").len() as u64;
        assert_eq!(rocksph::setup::particle_count(c), built, "case {}", c.name);
    }
}

/// Tens of millions of particles in 3-D against a stated 4 GiB of host memory:
/// refused at once, naming the estimate, the limit and where it comes from,
/// and what to change; nothing is written.
#[test]
fn huge_scene_is_refused_before_allocation() {
    let dir = scratch("huge-stated");
    let case_path = dir.join("case.json");
    std::fs::write(&case_path, HUGE_3D).unwrap();
    let p = case_path.to_string_lossy().into_owned();
    for backend in ["cpu", "auto"] {
        let out_dir = dir.join(format!("out-{backend}"));
        let o = out_dir.to_string_lossy().into_owned();
        let (out, took) = rocksph(
            &["run", &p, "--backend", backend, "--out", &o],
            &[(resources::HOST_MEMORY_ENV, "4")],
        );
        expect_refusal(
            &out,
            took,
            &out_dir,
            &[
                "does not fit in host memory",
                "27540000 particles",
                "4.00 GiB available (stated by ROCKSPH_HOST_MEMORY_GIB)",
                "nothing was allocated",
                "particles.spacing",
            ],
        );
    }
}

/// The same scene against the machine's own memory (MemAvailable or the cgroup
/// limit), where the estimate exceeds it (else skipped, saying so).
#[test]
fn huge_scene_is_refused_against_the_machine() {
    let c = case(HUGE_3D, &[]);
    let est = MemoryEstimate::of(&Scene::new(&c), rocksph::setup::particle_count(&c));
    let avail = match resources::host_available() {
        Ok(Some(a)) if a.bytes < est.host_bytes(resources::Path::Cpu) => a,
        other => {
            eprintln!("SKIPPED: host memory unknown or large enough ({other:?})");
            return;
        }
    };
    let (out, took, out_dir) = run_huge("huge-machine", "cpu", &[], &[]);
    let source = if avail.source.contains("cgroup") {
        "cgroup"
    } else {
        "MemAvailable"
    };
    expect_refusal(
        &out,
        took,
        &out_dir,
        &["does not fit in host memory", source],
    );
}

/// `rocksph check` prints the estimate, and for a scene that does not fit says
/// so instead of building it.
#[test]
fn check_prints_the_estimate() {
    let dir = scratch("check");
    let case_path = dir.join("case.json");
    std::fs::write(&case_path, HUGE_3D).unwrap();
    let (out, took) = rocksph(
        &["check", &case_path.to_string_lossy()],
        &[(resources::HOST_MEMORY_ENV, "4")],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(took < Duration::from_secs(3), "check took {took:?}");
    assert!(stdout.contains("memory (estimate)"), "{stdout}");
    assert!(stdout.contains("does not fit"), "{stdout}");
    assert!(stdout.contains("27540000"), "{stdout}");
}

/// The GPU refusal names the adapter limit that is exceeded, the buffer, and
/// what to change; the damage buffers are part of the estimate.
#[test]
fn gpu_limits_are_named() {
    let c = case(HUGE_3D, &["particles.spacing=4e-3"]);
    let n = rocksph::setup::particle_count(&c);
    let est = MemoryEstimate::of(&Scene::new(&c), n);
    for name in [
        "damage",
        "plastic_strain",
        "strength_factor",
        "strengths",
        "lgrad",
    ] {
        assert!(
            est.gpu_buffers.iter().any(|b| b.name == name),
            "estimate lacks '{name}'"
        );
    }
    let elastic = MemoryEstimate::of(&Scene::new(&case(HUGE_3D, &["material.model=elastic"])), n);
    assert!(!elastic.gpu_buffers.iter().any(|b| b.name == "damage"));

    let big = wgpu::Limits {
        max_storage_buffer_binding_size: u64::MAX / 4,
        max_buffer_size: u64::MAX / 4,
        ..wgpu::Limits::default()
    };
    assert!(est.check_gpu(&big, &GpuMemory::default()).is_ok());

    let small = wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 20,
        ..big.clone()
    };
    let e = est
        .check_gpu(&small, &GpuMemory::default())
        .expect_err("1 MiB bindings are too small")
        .to_string();
    assert!(
        e.contains("max_storage_buffer_binding_size = 1048576"),
        "{e}"
    );
    // The largest buffer over the limit is named: in 3-D the neighbour lists
    // (40 slots of 4 B per particle) are larger than lgrad (36 B).
    assert!(
        e.contains("'neighbour_list'") && e.contains("particles.spacing"),
        "{e}"
    );

    let small_buffers = wgpu::Limits {
        max_buffer_size: 1 << 20,
        ..big.clone()
    };
    let e = est
        .check_gpu(&small_buffers, &GpuMemory::default())
        .expect_err("1 MiB buffers are too small")
        .to_string();
    assert!(e.contains("max_buffer_size = 1048576"), "{e}");

    let stated = GpuMemory {
        stated: Some(1 << 20),
        ..Default::default()
    };
    let e = est
        .check_gpu(&big, &stated)
        .expect_err("1 MiB card")
        .to_string();
    assert!(e.contains("ROCKSPH_GPU_MEMORY_GIB"), "{e}");

    let software = GpuMemory {
        software_host: Some(Available {
            bytes: 1 << 20,
            source: "test figure".into(),
        }),
        ..Default::default()
    };
    let e = est
        .check_gpu(&big, &software)
        .expect_err("1 MiB host")
        .to_string();
    assert!(
        e.contains("software adapter") && e.contains("test figure"),
        "{e}"
    );
}

/// With a stated GPU memory too small, `--backend gpu` is refused before the
/// pipelines or any buffer are made (skipped without an adapter, unless
/// ROCKSPH_REQUIRE_GPU=1).
#[test]
fn stated_gpu_memory_is_checked() {
    let (out, took, out_dir) = run_huge(
        "gpu-stated",
        "gpu",
        &["--set", "particles.spacing=6e-3"],
        &[(resources::GPU_MEMORY_ENV, "0.01")],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("no GPU adapter") {
        assert!(
            std::env::var("ROCKSPH_REQUIRE_GPU").map_or(true, |v| v != "1"),
            "ROCKSPH_REQUIRE_GPU=1 but no adapter: {stderr}"
        );
        eprintln!("SKIPPED: no GPU adapter");
        return;
    }
    expect_refusal(
        &out,
        took,
        &out_dir,
        &[
            "--backend gpu",
            "ROCKSPH_GPU_MEMORY_GIB",
            "nothing was allocated",
        ],
    );
}
