//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod elastic;

use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{RunOptions, RunResult};
use rocksph::state::Scene;
use rocksph::tools::run::run_case as run;

/// Parse a case (panics with the error: a test case must be valid).
pub fn case(json: &str, sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Case::from_json(json, &sets).unwrap_or_else(|e| panic!("invalid test case: {e}"))
}

/// Run a case on the CPU reference path without writing files.
pub fn run_cpu(case: &Case) -> RunResult {
    let scene = Scene::new(case);
    let mut stepper = CpuStepper::new(&scene);
    run(case, &mut stepper, &RunOptions::default()).unwrap_or_else(|e| panic!("run failed: {e:#}"))
}

/// Least-squares slope of y against x.
#[allow(unused_imports)]
pub use rocksph::tools::study::benchmarks::slope;

/// A case file from cases/ by name.
pub fn case_file(name: &str) -> String {
    let path = format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A fresh, empty folder `group/name` under Cargo's per-test scratch space.
pub fn scratch_dir(group: &str, name: &str) -> std::path::PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}
