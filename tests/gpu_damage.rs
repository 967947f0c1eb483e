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
//! 513 (GPU) / 363 at the end; the 3-D prism (step cap 4000, before the peak, 1 damaged particle) peak
//! within 1e-7, RMS 5.7e-8 (the GPU peak varied by ~4e-8 between two runs).

mod gpu_common;

use gpu_common::runs::curve_rms;
use gpu_common::{case, gpu};
use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::{GpuContext, GpuStepper};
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

fn run_both(ctx: &GpuContext, c: &Case) -> (RunResult, RunResult) {
    let scene = Scene::new(c);
    let state = rocksph::setup::try_build(c).expect("build");
    let mut cpu = CpuStepper::new(&scene);
    let rc = run_from(&scene, state.clone(), &mut cpu, &RunOptions::default()).expect("CPU run");
    let mut g = GpuStepper::new(ctx, &scene).expect("GPU stepper accepts utss-damage");
    let rg = run_from(&scene, state, &mut g, &RunOptions::default()).expect("GPU run");
    (rc, rg)
}

/// `post_peak`: the CPU run must reach the post-peak stop (else the step cap).
/// `peak_damage`: particles must be damaged at the peak (else only by the end: a
/// homogeneous plane-stress specimen damages none before its peak).
fn check(json: &str, sets: &[&str], post_peak: bool, peak_damage: bool) {
    let Some(ctx) = gpu() else { return };
    let c = case(json, sets);
    let (rc, rg) = run_both(&ctx, &c);
    let (rms, samples) = curve_rms(&rc, &rg, false);
    let (rms_whole, _) = curve_rms(&rc, &rg, true);
    let (pc, pg) = (rc.summary.peak_stress, rg.summary.peak_stress);
    let peak_rel = (pg - pc) / pc;
    let last = |r: &RunResult| r.history.last().map(|h| (h.damaged, h.failed)).unwrap();
    let at_peak = |r: &RunResult| {
        let k = r
            .history
            .iter()
            .enumerate()
            .fold((0, 0.0), |a, (k, h)| {
                if h.stress_avg.abs() > a.1 {
                    (k, h.stress_avg.abs())
                } else {
                    a
                }
            })
            .0;
        (r.history[k].damaged, r.history[k].failed)
    };
    eprintln!(
        "{} ({} particles): CPU {} steps ({}), GPU {} steps ({}); peak CPU {:.6e} at strain {:.4e}, GPU {:.6e} at {:.4e} ({:+.3e}); pre-peak RMS {:.3e} over {samples} samples (whole curve, post-peak included: {:.3e}); damaged/failed at peak CPU {:?} GPU {:?}, at the end CPU {:?} GPU {:?}; CPU {:.1} s, GPU {:.1} s",
        c.name,
        rc.summary.particles,
        rc.summary.steps,
        rc.summary.stop_reason,
        rg.summary.steps,
        rg.summary.stop_reason,
        pc,
        rc.summary.strain_at_peak,
        pg,
        rg.summary.strain_at_peak,
        peak_rel,
        rms,
        rms_whole,
        at_peak(&rc),
        at_peak(&rg),
        last(&rc),
        last(&rg),
        rc.summary.wall_seconds,
        rg.summary.wall_seconds
    );
    assert!(pc.abs() > 0.0);
    if post_peak {
        assert!(
            rc.summary.stop_reason.contains("of the peak"),
            "{}: the CPU run stopped on '{}', not after the peak",
            c.name,
            rc.summary.stop_reason
        );
    }
    assert!(
        (at_peak(&rc).0 > 0 || !peak_damage) && last(&rc).0 > 0 && last(&rg).0 > 0,
        "the runs damage particles"
    );
    assert!(
        peak_rel.abs() < 0.02,
        "{}: GPU/CPU peak stress differ by {peak_rel:+.3e} (> 2 %)",
        c.name
    );
    assert!(
        rms < 0.01,
        "{}: GPU/CPU pre-peak stress_avg RMS difference {rms:.3e} > 1 %",
        c.name
    );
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

#[test]
fn ucs_3d_weibull_m10_10_per_s() {
    // Pre-peak only (the step cap): a post-peak 3-D run costs minutes on lavapipe.
    check(UCS_3D, &["run.max_steps=4000"], false, true);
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
