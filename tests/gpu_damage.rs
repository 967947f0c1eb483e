//! material.model = "utss-damage" on the GPU path (issue 4): whole runs through
//! the same driver as the CPU reference, compared on the history curve. The
//! acceptance figures: peak stress within 2 % and the pre-peak stress_avg(strain)
//! curve within 1 % RMS (of the CPU peak |stress_avg|).
//!
//! Plane strain, 3-D and plane stress (the WGSL twin has the CPU's bracketed
//! plane-stress ε̇_zz solve; its stress-point parity: tests/gpu_strength.rs).
//!
//! Measured on lavapipe (llvmpipe, Mesa 22.3.6): the 2-D plane-strain block runs
//! to the post-peak stop at the same step on both paths (4420), peak +8.5e-7,
//! pre-peak RMS 6.6e-8, damaged/failed 51/28 at the peak on both and 512 (CPU) /
//! 513 (GPU) / 363 at the end; the 3-D prism at 100 /s (640 steps on both, to
//! the post-peak stop) peak +3.5e-7, pre-peak RMS 8.1e-8, damaged/failed 47/18
//! at the peak on both (at 10 /s, capped at 4000 steps before the peak: within
//! 1e-7, RMS 5.7e-8).

mod gpu_common;

use gpu_common::runs::parity;
use gpu_common::{case, gpu};
use rocksph::driver::RunResult;
use rocksph::gpu::GpuStepper;
use rocksph::state::Scene;

/// 2-D plane-strain granite block between platens, 30 x 50 particles at
/// dx = 0.8 mm (1500 specimen particles plus platens), Weibull m = 10, 10 /s
/// (ε̇ = 2 v0 / L = 2 · 0.2 / 0.04).
const UCS_2D: &str = r#"{
  "name": "gpu-ucs-2d-plane-strain",
  "dimension": "2d-plane-strain",
  "geometry": { "shape": "box", "size": [0.024, 0.04] },
  "particles": { "spacing": 8.0e-4, "h_over_dx": 1.0 },
  "material": { "preset": "granite", "model": "utss-damage" },
  "loading": { "kind": "platens", "v0": 0.2, "ramp_time": 2.0e-5, "lateral": "free" },
  "run": { "end_time": 0.01, "stop_after_peak_fraction": 0.7 },
  "output": { "history_every": 20, "vtk_every": 0 },
  "heterogeneity": { "kind": "weibull", "shape": 10, "seed": 1 }
}"#;

/// 3-D granite prism between platens, 9 x 9 x 13 particles, Weibull m = 10,
/// 10 /s (ε̇ = 2 · 0.0325 / 0.0065).
const UCS_3D: &str = r#"{
  "name": "gpu-ucs-3d",
  "dimension": "3d",
  "geometry": { "shape": "box", "size": [0.0045, 0.0045, 0.0065] },
  "particles": { "spacing": 5.0e-4, "h_over_dx": 1.2 },
  "material": { "preset": "granite", "model": "utss-damage" },
  "loading": { "kind": "platens", "v0": 0.0325, "ramp_time": 1.0e-5, "lateral": "free" },
  "run": { "end_time": 0.01, "stop_after_peak_fraction": 0.7 },
  "output": { "history_every": 20, "vtk_every": 0 },
  "heterogeneity": { "kind": "weibull", "shape": 10, "seed": 1 }
}"#;

/// GPU against CPU through the same driver (`gpu_common::runs::parity`); the two
/// runs, or `None` without an adapter.
fn check(
    json: &str,
    sets: &[&str],
    post_peak: bool,
    peak_damage: bool,
) -> Option<(RunResult, RunResult)> {
    let ctx = gpu()?;
    Some(parity(&ctx, &case(json, sets), post_peak, peak_damage))
}

/// The thesis' chapter-8 plane-stress UCS specimen (cases/ucs-2d.json, 50 x 30 mm),
/// coarsened to dx = 1 mm (1500 specimen particles, 1700 with platens), 10 /s.
const UCS_2D_PLANE_STRESS: &str = include_str!("../cases/ucs-2d.json");
/// The same with Weibull model I strength factors, m = 5 (cases/ucs-2d-weibull-m5.json).
const UCS_2D_PLANE_STRESS_M5: &str = include_str!("../cases/ucs-2d-weibull-m5.json");
/// Weibull m = 3 (cases/ucs-2d-weibull-m3.json).
const UCS_2D_PLANE_STRESS_M3: &str = include_str!("../cases/ucs-2d-weibull-m3.json");
/// Coarse, no VTK, and a step cap well above the post-peak stop.
const COARSE: [&str; 3] = [
    "particles.spacing=1e-3",
    "output.vtk_every=0",
    "run.max_steps=10000",
];

/// The GPU stepper no longer refuses utss-damage, and builds its damage pipelines.
#[test]
fn utss_damage_is_accepted() {
    let Some(ctx) = gpu() else { return };
    let c = case(UCS_2D, &[]);
    let scene = Scene::new(&c);
    let g = GpuStepper::new(&ctx, &scene).expect("utss-damage on the GPU");
    assert!(g.variant().damage);
}

#[test]
fn ucs_2d_plane_strain_weibull_m10_10_per_s() {
    check(UCS_2D, &["run.max_steps=16000"], true, true);
}

/// The 3-D prism at 100 /s (v0 = 0.325 m/s: ε̇ = 2 · 0.325 / 0.0065), to 70 %
/// after the peak: about 640 steps, where the same prism at 10 /s needs 4200
/// to pass its peak (4000 capped, before the peak, took most of this file's
/// 800 s on lavapipe). At 100 /s the prism is damaged well before its peak
/// (CPU, this seed: 47/18 damaged/failed at the peak against 9/2 at 10 /s), so
/// the softening branch is in the compared pre-peak curve; the bounds are the
/// damage path's acceptance figures (peak 2 %, pre-peak RMS 1 % of the peak,
/// `gpu_common::runs::parity`), with the post-peak stop and damage at the peak
/// asserted on both paths.
#[test]
fn ucs_3d_weibull_m10_100_per_s() {
    check(
        UCS_3D,
        &["loading.v0=0.325", "run.max_steps=4000"],
        true,
        true,
    );
}

/// Plane-stress UCS, homogeneous, 10 /s, to 70 % after the peak: the GPU against
/// the CPU reference (f64) run through the same driver, peak stress within 2 % and
/// the pre-peak stress_avg(strain) curve within 1 % RMS of the peak (the issue's
/// acceptance figures, the scientific bar for the GPU path, not a measure of
/// rounding: the two paths differ by f32 rounding only, stress points within 1e-5
/// (tests/gpu_strength.rs), and the measured differences are ~1e-7, VALIDATION.md).
/// Almost no particle is damaged before the peak (4, at the platen corners); then
/// the whole specimen fails within a
/// few hundred steps (the Table 3-2 softening modulus exceeds 3G at low
/// confinement, MODEL.md 5.6), so the damage counts are checked at the end only.
#[test]
fn ucs_2d_plane_stress_homogeneous_10_per_s() {
    check(UCS_2D_PLANE_STRESS, &COARSE, true, false);
}

/// Plane-stress UCS, Weibull m = 5 (seed 1), 10 /s, to 70 % after the peak: as the
/// homogeneous test (peak within 2 %, pre-peak RMS within 1 % of the peak, the
/// issue's figures). With strength factors the weak particles damage well before
/// the peak, so the plastic plane-stress solve runs in some lanes next to elastic
/// ones: the mixed-lane case on the real constitutive pass.
#[test]
fn ucs_2d_plane_stress_weibull_m5_10_per_s() {
    check(UCS_2D_PLANE_STRESS_M5, &COARSE, true, true);
}

/// Plane-stress UCS, Weibull m = 3 (seed 1, the widest strength scatter of the
/// thesis' m = 3, 5, 10), 10 /s, to 70 % after the peak; as the m = 5 test.
#[test]
fn ucs_2d_plane_stress_weibull_m3_10_per_s() {
    check(UCS_2D_PLANE_STRESS_M3, &COARSE, true, true);
}

/// Plane-stress UCS, Weibull m = 5 strengths and the optional moduli scatter
/// (m = 5, unit mean: `heterogeneity.moduli`, MODEL.md 10.1), 10 /s, to 70 %
/// after the peak: as the m = 5 test (peak within 2 %, pre-peak RMS within 1 %
/// of the peak). The GPU reads each particle's K, G and wave speed through
/// `material_at` (shaders/shared/moduli.wgsl) in the constitutive, force and
/// diagnostics passes; the time step follows the stiffest particle on both.
#[test]
fn ucs_2d_plane_stress_weibull_m5_moduli_m5_10_per_s() {
    let mut sets = COARSE.to_vec();
    sets.push(
        r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1, "moduli": {"shape": 5}}"#,
    );
    check(UCS_2D_PLANE_STRESS, &sets, true, true);
}

/// Direct tension (cases/tension-2d.json: the homogeneous plane-stress block,
/// 10 x 20 mm, bonded laterally free platens pulled apart at 1 /s, to 70 %
/// after the peak), coarsened to dx = 1 mm (10 x 20 specimen particles, 240 with
/// the platens, about 2300 steps: CI size; the case's dx = 0.5 mm takes ten
/// minutes on lavapipe), with the mean pressure over the central half-size box
/// (`output.pressure_region`, 50 particles): the GPU against the CPU reference
/// through the same driver, with the acceptance figures of the damage model
/// (peak tensile stress within 2 %, pre-peak RMS within 1 % of the peak: the
/// scientific bar for the GPU path, not a measure of rounding), and the central
/// mean pressure, a reduction over the particles the host flags for the GPU,
/// within 1e-4 of the CPU's peak pressure at every pre-peak history row (f32
/// rounding of a sum over 50 particles is ~1e-7; the measured difference is
/// below 1e-5 (VALIDATION.md), and 1e-4 would still catch a wrong region, which
/// moves the mean by percents after the first damage and by the row-to-row
/// spread of σ before it). At this size the block is damaged well before its
/// peak (about 200 particles with 0 < D < 1, none failed, at the peak), so the
/// softening branch runs in the compared pre-peak curve: asserted, with the
/// post-peak stop and at least 20 compared pre-peak pressure rows, so the check
/// cannot become vacuous.
#[test]
fn direct_tension_homogeneous_1_per_s() {
    let json = include_str!("../cases/tension-2d.json");
    let sets = [
        "particles.spacing=1e-3",
        r#"output.pressure_region={"kind": "central", "fraction": 0.5}"#,
    ];
    let Some((rc, rg)) = check(json, &sets, true, true) else {
        return;
    };
    let (tc, tg) = (
        rc.summary
            .peak_tensile_stress
            .expect("CPU peak tensile stress"),
        rg.summary
            .peak_tensile_stress
            .expect("GPU peak tensile stress"),
    );
    let scale = rc.summary.pressure_at_peak.abs();
    let pre_peak: Vec<f64> = rc
        .history
        .iter()
        .zip(&rg.history)
        .take_while(|(c, _)| c.strain >= rc.summary.strain_at_peak)
        .map(|(c, g)| (g.mean_pressure - c.mean_pressure).abs() / scale)
        .collect();
    let worst = pre_peak.iter().copied().fold(0.0, f64::max);
    eprintln!(
        "direct tension: peak tensile stress CPU {tc:.6e} GPU {tg:.6e} Pa ({:+.3e}); central mean pressure, largest pre-peak GPU-CPU difference {worst:.3e} of the peak pressure {scale:.4e} Pa over {} rows; damaged/failed at the peak CPU {}/{} GPU {}/{}",
        tg / tc - 1.0,
        pre_peak.len(),
        rc.summary.damaged_at_peak,
        rc.summary.failed_at_peak,
        rg.summary.damaged_at_peak,
        rg.summary.failed_at_peak
    );
    assert!(pre_peak.len() >= 20, "{} pre-peak rows", pre_peak.len());
    assert!(
        rc.summary.damaged_at_peak > rc.summary.failed_at_peak,
        "the pre-peak curve exercises softening (0 < D < 1)"
    );
    assert!(tc > 0.0 && (tg / tc - 1.0).abs() < 0.02);
    assert!(worst < 1e-4, "central mean pressure differs by {worst:.3e}");
}
