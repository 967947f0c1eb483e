//! Input hardening and safe outputs (issue 7 items 3 and 5, in part): malformed
//! and random case files never panic and never ask for unbounded memory; a run
//! does not overwrite an earlier run's results without --force.

use rand::{RngExt, SeedableRng};
use rocksph::case::Case;
use serde_json::{json, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};

const GOOD: &str = include_str!("../cases/brazilian-2d-elastic.json");

/// Junk values of every JSON type, including magnitudes in the wrong unit.
fn junk(rng: &mut rand_chacha::ChaCha8Rng, depth: u32) -> Value {
    match rng.random_range(0..14u32) {
        0 => Value::Null,
        1 => json!(true),
        2 => json!(-1.0),
        3 => json!(0.0),
        4 => json!(1e308),
        5 => json!(1e-308),
        6 => json!(5.0),
        7 => json!("nan"),
        8 => json!("inf"),
        9 => json!(u64::MAX),
        10 => json!([]),
        11 => json!({}),
        12 if depth < 40 => json!([junk(rng, depth + 1), junk(rng, depth + 1)]),
        _ if depth < 40 => json!({ "kind": "x", "a": junk(rng, depth + 1) }),
        _ => json!("deep"),
    }
}

/// Replace one randomly chosen leaf or object member of `v` by junk.
fn mutate(v: &mut Value, rng: &mut rand_chacha::ChaCha8Rng) {
    match v {
        Value::Object(map) if !map.is_empty() => {
            let keys: Vec<String> = map.keys().cloned().collect();
            let k = &keys[rng.random_range(0..keys.len())];
            match rng.random_range(0..4u32) {
                0 => {
                    map.remove(k);
                }
                1 => {
                    map.insert(format!("{k}_unknown"), junk(rng, 0));
                }
                2 => mutate(map.get_mut(k).expect("key"), rng),
                _ => {
                    map.insert(k.clone(), junk(rng, 0));
                }
            }
        }
        Value::Array(items) if !items.is_empty() => {
            let i = rng.random_range(0..items.len());
            mutate(&mut items[i], rng);
        }
        other => *other = junk(rng, 0),
    }
}

/// 3000 mutated cases (1-3 mutations each, deterministic seed) and 200 random byte
/// strings: parsing + validation + particle setup of every accepted case never
/// panics, and no accepted case asks for more than the particle limit.
#[test]
fn malformed_cases_never_panic() {
    let base: Value = serde_json::from_str(GOOD).expect("default case");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..3000 {
        let mut v = base.clone();
        for _ in 0..rng.random_range(1..4u32) {
            mutate(&mut v, &mut rng);
        }
        let text = v.to_string();
        let outcome = catch_unwind(AssertUnwindSafe(|| match Case::from_json(&text, &[]) {
            Ok(c) => {
                let est = rocksph::setup::try_build(&c).expect("build").len();
                assert!(
                    est as f64 <= 1.2 * 50.0e6,
                    "accepted case with {est} particles"
                );
                true
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    !msg.is_empty() && !msg.contains('\n'),
                    "multi-line error: {msg}"
                );
                false
            }
        }));
        match outcome {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(_) => panic!("panic on case: {text}"),
        }
    }
    for _ in 0..200 {
        let len = rng.random_range(0..200usize);
        let bytes: Vec<u8> = (0..len).map(|_| rng.random::<u8>()).collect();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        assert!(
            catch_unwind(|| Case::from_json(&text, &[])).is_ok(),
            "panic on bytes {bytes:?}"
        );
    }
    // Deeply nested junk is refused by the JSON parser's depth limit, not a stack overflow.
    let deep = "[".repeat(100_000) + &"]".repeat(100_000);
    assert!(Case::from_json(&deep, &[]).is_err());
    println!("mutated cases: {accepted} accepted, {rejected} rejected with a one-line error");
    assert!(
        rejected > accepted,
        "the mutations should mostly produce bad cases"
    );
}

/// A spacing in the wrong unit (dx = 5 for a 0.03 m disc, or 1e-7 m) is refused
/// before any allocation, naming the field and the limit.
#[test]
fn wrong_magnitudes_are_refused() {
    for (dx, needle) in [
        ("5", "fewer than 4 particles"),
        ("1e-7", "more than the limit"),
    ] {
        let e = Case::from_json(GOOD, &[format!("particles.spacing={dx}")])
            .expect_err("must be refused");
        let msg = e.to_string();
        assert!(
            msg.contains("particles.spacing") && msg.contains(needle),
            "{msg}"
        );
    }
}

/// `rocksph run` refuses to overwrite an earlier run's results unless --force.
#[test]
fn run_does_not_overwrite_results_without_force() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("robustness-overwrite");
    let _ = std::fs::remove_dir_all(&dir);
    let bin = env!("CARGO_BIN_EXE_rocksph");
    let args = [
        "run",
        "--backend",
        "cpu",
        "--set",
        "run.end_time=2e-6",
        "--out",
    ];
    let run = |extra: &[&str]| {
        std::process::Command::new(bin)
            .args(args)
            .arg(&dir)
            .args(extra)
            .output()
            .expect("run rocksph")
    };
    assert!(run(&[]).status.success());
    let again = run(&[]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        !again.status.success() && stderr.contains("--force"),
        "{stderr}"
    );
    assert!(run(&["--force"]).status.success());
}

/// A NaN in the initial state stops the run before the first step (the guard on
/// the start state, issue 7 item 2), with a one-line error, a last snapshot and
/// `failure_report.json` naming exactly that particle, its fields and its
/// neighbours. (NaNs injected mid-run: tests/guard.rs.)
#[test]
fn injected_nan_is_reported() {
    let c = Case::from_json(GOOD, &["output.history_every=5".to_string()]).expect("case");
    let scene = rocksph::state::Scene::new(&c);
    let mut state = rocksph::setup::try_build(&c).expect("build");
    let bad = state.len() / 2;
    state.v[bad][0] = f64::NAN;
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("robustness-nan");
    let _ = std::fs::remove_dir_all(&dir);
    let mut st = rocksph::cpu::CpuStepper::new(&scene);
    let opts = rocksph::driver::RunOptions {
        out_dir: Some(dir.clone()),
        progress: false,
        ..Default::default()
    };
    let err = rocksph::driver::run_from(&scene, state, &mut st, &opts).expect_err("must fail");
    let msg = format!("{err:#}");
    assert!(
        msg.contains("failed at step 0 ")
            && msg.contains(&format!("particle {bad} "))
            && msg.contains("non-finite velocity")
            && !msg.contains('\n'),
        "{msg}"
    );
    let rep: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("failure_report.json")).expect("report"),
    )
    .expect("json");
    assert_eq!(rep["step"], 0);
    assert_eq!(rep["first_bad"]["index"], bad);
    assert!(rep["bad_particles"].as_u64().expect("count") >= 1);
    assert!(!rep["neighbours"].as_array().expect("neighbours").is_empty());
    assert!(std::fs::read_dir(dir.join("vtk")).expect("vtk").count() >= 1);
}

/// A malformed value inside an internally tagged part of the case (`loading`
/// by `kind`, `geometry` by `shape`, `heterogeneity` by `kind`), where serde
/// alone names only the parent, is reported at its own path (into arrays too)
/// with the type serde expected; a value already reported at its leaf keeps
/// that path.
#[test]
fn errors_inside_tagged_parts_name_the_field() {
    let ucs = include_str!("../cases/ucs-2d.json");
    for (set, path, expected) in [
        (
            "loading.v0=[1]",
            "loading.v0:",
            "invalid type: sequence, expected f64",
        ),
        (
            r#"geometry.size=[0.05,"wide"]"#,
            "geometry.size[1]:",
            "invalid type: string \"wide\", expected f64",
        ),
        (
            r#"heterogeneity={"kind":"weibull","shape":5,"seed":"one"}"#,
            "heterogeneity.seed:",
            "expected u64",
        ),
        (
            r#"particles.spacing="1mm""#,
            "particles.spacing:",
            "expected f64",
        ),
    ] {
        let e = Case::from_json(ucs, &[set.to_string()])
            .expect_err(set)
            .to_string();
        assert!(
            e.starts_with(path) && e.contains(expected),
            "--set {set}: {e}"
        );
    }
}
