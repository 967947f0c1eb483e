//! The rate effect of the calibrated N1-2 Brazilian disc at CI size (CPU
//! reference, f64): `cases/brazilian-2d-n1-2-calibrated.json` coarsened to
//! dx = 2 mm (489 particles, the D = 50 mm disc), at 1 and 120 /s (v0 = ε̇ D / 2,
//! end time t0 + 0.02 / ε̇ as `rocksph sweep` sets it; every run below stops on
//! the case's post-peak criterion first, asserted). σt = 2 P_max / (π D t)
//! (`summary.tensile_strength`). The long runs (dx = 1 and 0.4 mm) are in
//! VALIDATION.md, "Causes of the rate effect" and "Damage laws".

mod common;

use common::{case, case_file, run_cpu};
use rocksph::driver::RunResult;

/// Disc diameter (m).
const DIAMETER: f64 = 0.05;

/// The calibrated disc at dx = 2 mm at `rate` (1/s), with `extra` sets; CPU.
fn disc(rate: f64, extra: &[&str]) -> RunResult {
    let json = case_file("brazilian-2d-n1-2-calibrated.json");
    let mut sets = vec![
        "particles.spacing=2e-3".to_string(),
        format!("loading.v0={}", rate * DIAMETER / 2.0),
        format!("run.end_time={}", 5e-5 + 0.02 / rate),
        "output.vtk_every=0".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let r = run_cpu(&case(&json, &refs));
    let s = &r.summary;
    eprintln!(
        "{rate} /s {extra:?}: σt {:.4} MPa, damaged/failed at the peak {}/{}, first failure at {:?} of the peak, {} steps ({}), {:.1} s",
        s.tensile_strength.unwrap_or(f64::NAN) / 1e6,
        s.damaged_at_peak,
        s.failed_at_peak,
        s.first_failure_fraction,
        s.steps,
        s.stop_reason,
        s.wall_seconds
    );
    assert!(
        s.stop_reason.contains("of the peak"),
        "{rate} /s: the run stopped on '{}', not after its peak",
        s.stop_reason
    );
    r
}

fn sigma_t(r: &RunResult) -> f64 {
    r.summary.tensile_strength.expect("a Brazilian summary")
}

/// DIF(120) = σt(120 /s) / σt(1 /s) of the calibrated disc (seed 1, default
/// law) above 1.4.
///
/// Measured at this size (CPU, `rocksph sweep
/// cases/brazilian-2d-n1-2-calibrated.json --rates 1,120 --backend cpu --set
/// particles.spacing=2e-3 --set output.vtk_every=0 [--set
/// heterogeneity.seed=2|3]`, the two-target 0.4 mm calibration shipped on
/// 2026-12-25): DIF(120) = 1.551, 1.526, 1.519 over seeds 1, 2, 3 (mean 1.532,
/// sample standard deviation 0.017; σt(1 /s) 13.06, 12.78, 13.36 MPa). With
/// the one-target calibration shipped before (σc/σt = 9.75 for every mineral,
/// against 13.9 now) the same seeds gave 1.350, 1.262, 1.486, and the floor was
/// 1.2. The model's strength surface is rate-independent, so a quasi-static
/// answer would be DIF = 1: the whole 0.5 is the disc's inertia (at 120 /s it
/// peaks after a few wave transits) with the artificial viscosity
/// (VALIDATION.md: the largest single contributor). The floor 1.4 fails a
/// rate-independent (quasi-static) result and the loss of a quarter of that
/// dynamic part; it sits 0.12 below the lowest of the three seeds (the runs are
/// deterministic f64, so only a change of the model, the scheme or the case
/// can cross it). Both runs must reach the post-peak stop and damage particles
/// by the peak, so the σt compared are peaks of failing discs. About 20 s
/// (1 /s, 10 040 steps) and 1 s (120 /s) on one core beside two other runs.
#[test]
fn calibrated_disc_dif_120_above_floor() {
    let slow = disc(1.0, &[]);
    let fast = disc(120.0, &[]);
    let dif = sigma_t(&fast) / sigma_t(&slow);
    eprintln!("DIF(120) = {dif:.4}");
    assert!(slow.summary.damaged_at_peak > 0 && fast.summary.damaged_at_peak > 0);
    assert!(dif > 1.4, "DIF(120) = {dif:.4} (floor 1.4)");
}

/// Damaged > failed at the disc's peak, at 1 and at 120 /s, with the
/// damage-rate limit τc = 5 µs (`material.regularisation = {"kind":
/// "damage-rate", "time": 5e-6}`, README "Damage-law options"; seed 1).
///
/// With the default law (implicit, local) the calibrated disc has damaged ==
/// failed at every peak: the feldspar's softening modulus is several times 3G,
/// so a particle that yields jumps to D = 1 in one step (measured at this size,
/// seed 1, with the 0.4 mm two-target calibration shipped on 2026-12-25:
/// damaged/failed at the peak 3/3 at 1 /s and 55/55 at 120 /s); it is not
/// asserted there. The rate limit caps ΔD at Δt/τc per step (~50 steps of
/// ~1e-7 s to fail), so particles that yield shortly before the peak are still
/// softening at it. Measured at this size (`rocksph sweep` as in
/// `calibrated_disc_dif_120_above_floor` plus that `--set`), damaged/failed at
/// the peak, seeds 1, 2, 3: 6/5, 6/5, 3/1 at 1 /s and 58/23, 66/42, 59/29 at
/// 120 /s (σt 13.17 / 24.87 MPa for seed 1; DIF 1.89, 1.94, 1.88). So the
/// property holds on every seed, at 1 /s by one or two particles (the first of
/// the splitting crack), at 120 /s by 24 to 35. The test asserts seed 1 (margin
/// one particle at 1 /s; the runs are deterministic f64, so it fails only if
/// the law stops leaving a partially damaged particle at the peak). It shows
/// the law can hold damage below failure at the peak; it does not show the
/// "3 × as many damaged as failed" target, which the tension softening with a
/// crack band meets (the next test). (With the one-target calibration shipped
/// before: 3/2, 4/4, 15/9 and 40/11, 43/14, 54/22; with the earlier
/// hand-written draw: 3/2, 5/4, 7/4 and 54/14, 32/9, 44/14.) The crack band
/// l_c = 20 mm (εpf × 10) gave 3/3 at 1 /s for seed 1 (hand-written draw), so
/// it is not the law asserted. About 20 s (1 /s) and 1 s (120 /s).
#[test]
fn damage_rate_disc_has_more_damaged_than_failed_at_the_peak() {
    for rate in [1.0, 120.0] {
        let r = disc(
            rate,
            &[r#"material.regularisation={"kind": "damage-rate", "time": 5e-6}"#],
        );
        let s = &r.summary;
        assert!(
            s.failed_at_peak > 0,
            "{rate} /s: a particle failed by the peak"
        );
        assert!(
            s.damaged_at_peak > s.failed_at_peak,
            "{rate} /s: damaged {} against failed {} at the peak",
            s.damaged_at_peak,
            s.failed_at_peak
        );
    }
}

/// Damage before the peak: with the crack band and the tension softening
/// (`material.regularisation = {"kind": "crack-band", "length": 0.02}`,
/// `material.tensile_failure = "softening"`), the two-target calibrated disc
/// (cases/brazilian-2d-n1-2-calibrated-dx1mm.json) coarsened to dx = 2 mm
/// (489 particles), 1 /s, seed 1, has at least three times as many damaged
/// (D > 0) as failed (D = 1) particles at the peak force: the target of the
/// damage-law work (VALIDATION.md "Damage laws", "Damage before the peak"),
/// (the thesis' disc shows its first cracks at 58-61 % of the peak force at 50
/// and 120 /s, its section 8.3.1, and a nonlinear stage before the peak). The
/// band length keeps l_c/dx = 10 as in the dx = 1 mm runs (l_c = 10 mm there),
/// so every particle's softening modulus is below 0.3 × 3G at both sizes.
/// Against: the default law on the same disc, where every damaged particle
/// has failed (measured 5/5: a softening modulus up to 2.8 × 3G makes a
/// yielding particle jump to D = 1 in one step), asserted below 3 × so that the
/// test tells the laws apart. Measured at this size (CPU, f64; `cargo run
/// --release --example failure_mechanism -- cases/brazilian-2d-n1-2-calibrated-dx1mm.json
/// particles.spacing=2e-3 loading.v0=0.025 run.end_time=0.02005 [the two sets]
/// heterogeneity.seed=S`): 14/2, 15/3, 20/4 damaged/failed at the peak for
/// seeds 1-3 (σt 10.54, 11.38, 10.50 MPa; default seed 1: 7.43 MPa). The runs
/// are deterministic, so the bound 3 × (14 against 6 for seed 1) fails only if
/// the law again fails particles outright before they soften. About 8 s and
/// 6 s alone on one core.
#[test]
fn tension_softening_disc_has_three_times_as_many_damaged_as_failed_at_the_peak() {
    let run = |extra: &[&str]| {
        let json = case_file("brazilian-2d-n1-2-calibrated-dx1mm.json");
        let mut sets = vec![
            "particles.spacing=2e-3",
            "loading.v0=0.025",
            "run.end_time=0.02005",
            "output.vtk_every=0",
        ];
        sets.extend_from_slice(extra);
        let r = run_cpu(&case(&json, &sets));
        let s = r.summary;
        eprintln!(
            "{extra:?}: σt {:.4} MPa, damaged/failed at the peak {}/{}, {} steps ({}), {:.1} s",
            s.tensile_strength.unwrap_or(f64::NAN) / 1e6,
            s.damaged_at_peak,
            s.failed_at_peak,
            s.steps,
            s.stop_reason,
            s.wall_seconds
        );
        assert!(s.stop_reason.contains("of the peak"), "{}", s.stop_reason);
        (s.damaged_at_peak, s.failed_at_peak)
    };
    let (damaged, failed) = run(&[
        r#"material.regularisation={"kind": "crack-band", "length": 0.02}"#,
        "material.tensile_failure=softening",
    ]);
    assert!(failed > 0, "no particle failed by the peak");
    assert!(
        damaged >= 3 * failed,
        "damaged {damaged} against failed {failed} at the peak"
    );
    let (d0, f0) = run(&[]);
    assert!(f0 > 0 && d0 < 3 * f0, "default law: {d0}/{f0}");
}
