//! The elastic validation figures (issue 2) measured on any stepper, so the CPU
//! tests and the GPU tests assert the same figures with the same tolerances. The
//! measurements are the library's (`rocksph::tools::study::benchmarks`, shared with
//! `rocksph study convergence`); these wrappers take case JSON and `--set`
//! values and panic on a failed run.
#![allow(dead_code)]

use super::case;
use rocksph::state::{Scene, SolverError, Stepper};
use rocksph::tools::study::benchmarks;

pub use rocksph::tools::study::benchmarks::Wave;

/// Makes the stepper under test for a scene.
pub type Make<'a> = &'a dyn Fn(&Scene) -> Box<dyn Stepper>;

fn lib(make: Make<'_>) -> impl Fn(&Scene) -> Result<Box<dyn Stepper>, SolverError> + '_ {
    move |s| Ok(make(s))
}

/// Wave speed and first platen stress (`benchmarks::wave`).
pub fn wave(make: Make, json: &str) -> Wave {
    benchmarks::wave(&lib(make), &case(json, &[])).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Apparent modulus and lateral-to-axial strain ratio (`benchmarks::modulus`).
pub fn modulus(make: Make, json: &str, sets: &[&str]) -> (f64, f64) {
    let m = benchmarks::modulus(&lib(make), &case(json, sets)).unwrap_or_else(|e| panic!("{e:#}"));
    (m.modulus, m.strain_ratio)
}

/// Centre stress of the elastic Brazilian disc and `P`, the mean platen force
/// (`benchmarks::disc_centre`): `(P, σ_xx, σ_yy)`.
pub fn disc_centre(make: Make, json: &str, sets: &[&str]) -> (f64, f64, f64) {
    let d =
        benchmarks::disc_centre(&lib(make), &case(json, sets)).unwrap_or_else(|e| panic!("{e:#}"));
    (d.force, d.sxx, d.syy)
}
