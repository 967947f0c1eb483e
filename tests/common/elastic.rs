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

/// σ_xx and σ_yy along the loaded diameter of the elastic Brazilian disc with
/// Hondros' values (`benchmarks::diameter_profile`).
pub fn disc_profile(make: Make, json: &str, sets: &[&str]) -> benchmarks::DiameterProfile {
    benchmarks::diameter_profile(&lib(make), &case(json, sets)).unwrap_or_else(|e| panic!("{e:#}"))
}

/// The bounds on the loaded-diameter profile at the case's dx = 0.5 mm, as RMS
/// differences from Hondros over |y| ≤ R/2, in units of 2P/(πDt): σ_xx 0.06 and
/// σ_yy 0.25. Measured on the CPU path 0.043 and 0.179 (GPU the same to four
/// digits); they fall to 0.021 and 0.044 at dx = 0.354 mm and rise to 0.091 and
/// 0.376 at 1 mm (VALIDATION.md "Elastic Brazilian disc (Hondros)"), so they are
/// the discretisation's, and the bounds leave 40 % over today's figures. A
/// wrong sign, a lost kernel correction or a wrong Hondros formula gives
/// differences of order 1.
pub const PROFILE_RMS_BOUNDS: (f64, f64) = (0.06, 0.25);

/// Assert the profile's RMS differences over |ρ| ≤ 1/2 against
/// [`PROFILE_RMS_BOUNDS`]; returns them.
pub fn assert_profile_bounds(p: &benchmarks::DiameterProfile, what: &str) -> (f64, f64) {
    let (rx, ry, n) = p.rms_over_nominal(0.5);
    println!("{what}: P {:.4e} N, RMS over 2P/(πDt) for |ρ| ≤ 0.5 ({n} particles): σxx {rx:.4}, σyy {ry:.4}", p.force);
    assert!(
        n >= 20,
        "{what}: only {n} particles on the centre half of the diameter"
    );
    assert!(rx < PROFILE_RMS_BOUNDS.0, "{what}: σxx RMS {rx}");
    assert!(ry < PROFILE_RMS_BOUNDS.1, "{what}: σyy RMS {ry}");
    (rx, ry)
}
