//! Whole runs of the UTSS damage model on the chapter 8 scenes (issue 4), coarse
//! for CI (dx = 2 mm: the 50 x 30 mm UCS specimen 25 x 15 particles, the
//! D = 50 mm disc 489), CPU reference:
//!
//! - invariants in every step of a damage run, on both backends: D in [0, 1] and
//!   never decreasing per particle, the plastic strain never decreasing, every
//!   field finite (MODEL.md 5.4: damage is irreversible, Δεp ≥ 0);
//! - trend tests against the thesis' findings (Table 8-4, chapter 8): the UCS
//!   and the Brazilian strength increase from 1 /s to 120 /s, and a more
//!   homogeneous specimen (Weibull m = 10) is stronger than a less homogeneous one
//!   (m = 3) at the same rate and seed.
//!
//! The trend tests use Weibull specimens (m = 5, the thesis' middle modulus), as
//! the thesis' own specimens are heterogeneous: a homogeneous UCS specimen has
//! almost no rate effect in this model (VALIDATION.md, strain-rate series: a few
//! per cent between 1 and 120 /s, not always upward), so it is not asserted.
//! The margins (10 % for the rate effect, 20 % for m) sit well below the effects
//! measured here (UCS x1.28, Brazilian x1.61, m = 10 over m = 3 x2.49), and the
//! runs are deterministic (f64, fixed seed): the tests fail only if the trend
//! itself goes.

mod gpu_common;

use gpu_common::runs::Invariants;
use gpu_common::{case, gpu};
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::GpuStepper;
use rocksph::state::{Scene, Stepper};

const UCS: &str = include_str!("../cases/ucs-2d.json");
const BRAZILIAN: &str = include_str!("../cases/brazilian-2d.json");

/// The strength-relevant sets for a coarse scene at `rate` (1/s); `length` is the
/// loaded length (m), v0 = rate L / 2.
fn coarse(rate: f64, length: f64, weibull: Option<u32>) -> Vec<String> {
    let mut s = vec![
        "particles.spacing=2e-3".to_string(),
        format!("loading.v0={}", rate * length / 2.0),
        format!("run.end_time={}", 0.02 / rate + 1e-4),
        "output.history_every=10".into(),
        "output.vtk_every=0".into(),
    ];
    if let Some(m) = weibull {
        s.push(format!(
            r#"heterogeneity={{"kind":"weibull","shape":{m},"seed":1}}"#
        ));
    }
    s
}

fn run(json: &str, sets: &[String]) -> RunResult {
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    gpu_common::runs::run_cpu(&case(json, &refs))
}

/// The invariants through a whole Weibull m = 5 UCS run at 10 /s, to 70 % of the
/// peak after it: every step on the CPU; on the GPU (lavapipe) too, where D and
/// εp are f32 (εp compensated).
#[test]
fn damage_invariants_hold_in_every_step() {
    let sets = coarse(10.0, 0.03, Some(5));
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let c = case(UCS, &refs);
    let scene = Scene::new(&c);
    let mut backends: Vec<Box<dyn Stepper>> = vec![Box::new(CpuStepper::new(&scene))];
    if let Some(ctx) = gpu() {
        backends.push(Box::new(
            GpuStepper::new(&ctx, &scene).expect("GPU stepper"),
        ));
    }
    for mut inner in backends {
        let name = inner.info().backend;
        let mut st = Invariants::new(inner.as_mut(), 1);
        let r = run_from(
            &scene,
            rocksph::setup::try_build(&c).expect("build"),
            &mut st,
            &RunOptions::default(),
        )
        .expect("damage run");
        eprintln!(
            "{name}: {} steps checked, peak {:.2} MPa, up to {} damaged particles, stop: {}",
            st.checks,
            r.summary.peak_stress / 1e6,
            st.max_damaged,
            r.summary.stop_reason
        );
        assert!(
            r.summary.stop_reason.contains("peak"),
            "{}",
            r.summary.stop_reason
        );
        assert!(st.max_damaged > 50, "the run must damage the specimen");
        assert_eq!(st.checks as u64, r.summary.steps);
    }
}

/// UCS (peak average platen stress), Weibull m = 5: 120 /s at least 10 % above
/// 1 /s (thesis Table 8-4: 243.94 / 165.75 = 1.47; VALIDATION.md has this
/// model's figures at the thesis resolution).
#[test]
fn ucs_increases_with_strain_rate() {
    let slow = run(UCS, &coarse(1.0, 0.03, Some(5))).summary.peak_stress;
    let fast = run(UCS, &coarse(120.0, 0.03, Some(5))).summary.peak_stress;
    eprintln!(
        "UCS m = 5, dx = 2 mm: {:.2} MPa at 1 /s, {:.2} MPa at 120 /s ({:.3})",
        slow / 1e6,
        fast / 1e6,
        fast / slow
    );
    assert!(fast > 1.1 * slow, "{fast} vs {slow}");
}

/// Brazilian tensile strength 2 P_max / (π D t), Weibull m = 5: 120 /s at least
/// 10 % above 1 /s (thesis Table 8-4: 28.51 / 8.26 = 3.45).
#[test]
fn brazilian_strength_increases_with_strain_rate() {
    let st = |rate: f64| {
        run(BRAZILIAN, &coarse(rate, 0.05, Some(5)))
            .summary
            .tensile_strength
            .expect("a disc has a Brazilian strength")
    };
    let (slow, fast) = (st(1.0), st(120.0));
    eprintln!(
        "Brazilian m = 5, dx = 2 mm: {:.3} MPa at 1 /s, {:.3} MPa at 120 /s ({:.3})",
        slow / 1e6,
        fast / 1e6,
        fast / slow
    );
    assert!(fast > 1.1 * slow, "{fast} vs {slow}");
}

/// At 10 /s and seed 1, the m = 10 UCS specimen at least 20 % stronger than the
/// m = 3 one (a narrower strength scatter leaves fewer weak particles to start the
/// failure; thesis chapter 8).
#[test]
fn more_homogeneous_specimen_is_stronger() {
    let m3 = run(UCS, &coarse(10.0, 0.03, Some(3))).summary.peak_stress;
    let m10 = run(UCS, &coarse(10.0, 0.03, Some(10))).summary.peak_stress;
    eprintln!(
        "UCS 10 /s, dx = 2 mm: m = 3 {:.2} MPa, m = 10 {:.2} MPa",
        m3 / 1e6,
        m10 / 1e6
    );
    assert!(m10 > 1.2 * m3, "{m10} vs {m3}");
}

/// The UTSS weighting b (thesis §4.5.5, the b = 0 / 0.6 / 1 series; MODEL.md 5.2):
/// the surface of a larger b encloses that of a smaller one (b = 0 is the
/// inner, single-shear-like bound, b = 1 the outer twin-shear one, and r(θ) is
/// linear in b with both bounds meeting on the meridians), so at the same seed
/// and rate the specimen with b = 1 is at least as strong as with 0.6, and
/// that one at least as strong as with b = 0, in the UCS and the Brazilian test.
/// Measured at dx = 2 mm, 10 /s, m = 5, seed 1: UCS 46.19 / 54.20 / 59.19 MPa,
/// Brazilian σt 4.41 / 4.78 / 5.10 MPa for b = 0 / 0.6 / 1; the test asserts the
/// order only (the thesis states no amount).
#[test]
fn larger_twin_shear_weight_is_at_least_as_strong() {
    for (name, json, length) in [("UCS", UCS, 0.03), ("Brazilian", BRAZILIAN, 0.05)] {
        let strengths: Vec<f64> = [0.0, 0.6, 1.0]
            .iter()
            .map(|b| {
                let mut sets = coarse(10.0, length, Some(5));
                sets.push(format!("material.b={b}"));
                let s = run(json, &sets).summary;
                s.tensile_strength.unwrap_or(s.peak_stress)
            })
            .collect();
        eprintln!(
            "{name} 10 /s, dx = 2 mm, m = 5: b = 0 / 0.6 / 1: {:.2} / {:.2} / {:.2} MPa",
            strengths[0] / 1e6,
            strengths[1] / 1e6,
            strengths[2] / 1e6
        );
        assert!(
            strengths[0] <= strengths[1] && strengths[1] <= strengths[2],
            "{name}: {strengths:?}"
        );
    }
}

/// Plane strain against plane stress (thesis §6.3.1-6.3.2, m = 3, 5 and 10):
/// the UCS block at dx = 2 mm, 10 /s, seed 1. In plane strain ε_zz = 0 puts a
/// compressive σ2 = σ_zz on the specimen, which the UTSS surface (b = 0.6 weighs
/// the intermediate stress) rewards: one undamaged stress point fails at 235.3
/// MPa in plane strain (`study::envelope::stress_point_plane_strain_peak`)
/// against 166.35 MPa in uniaxial stress, a ratio of 1.41. Measured here 75.73 /
/// 37.87 (m = 3, 2.00), 91.05 / 54.20 (m = 5, 1.68), 125.44 / 84.54 (m = 10,
/// 1.48) MPa; at the thesis' dx = 0.4 mm 2.09 / 1.88 / 1.51 (VALIDATION.md
/// "Plane strain against plane stress"). Asserted: plane strain at least 1.2
/// times as strong for every m (below every measured ratio and the single
/// point's, well above 1), and the gain largest for the most heterogeneous
/// specimen (m = 3), as at both spacings.
#[test]
fn plane_strain_is_stronger_than_plane_stress() {
    let mut ratios = Vec::new();
    for m in [3, 5, 10] {
        let peak = |dimension: &str| {
            let mut sets = coarse(10.0, 0.03, Some(m));
            sets.push(format!("dimension={dimension}"));
            run(UCS, &sets).summary.peak_stress
        };
        let (strain, stress) = (peak("2d-plane-strain"), peak("2d-plane-stress"));
        eprintln!(
            "UCS 10 /s, dx = 2 mm, m = {m}: plane strain {:.2} MPa, plane stress {:.2} MPa, ratio {:.3}",
            strain / 1e6,
            stress / 1e6,
            strain / stress
        );
        assert!(strain > 1.2 * stress, "m = {m}: {strain} against {stress}");
        ratios.push(strain / stress);
    }
    assert!(ratios[0] > ratios[1] && ratios[0] > ratios[2], "{ratios:?}");
}
