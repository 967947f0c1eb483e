//! The hard cases of issue 6 item 2 (c), (d), (e), each a case file run at a
//! coarse size, with its pass criterion asserted:
//!
//! - (c) cases/ucs-2d-1000-per-s.json, the 2-D UCS at 1000 /s: finite fields and
//!   the damage invariants in every step (CPU and GPU), the run guard does not trip
//!   (`run_from` returns Ok), the energy bounded (boundary work ≥ kinetic + strain
//!   energy at every history row), GPU/CPU peak within 2 %, and the rate effect
//!   over 1 /s at the same dx;
//! - (d) cases/ucs-2d-long-0.01-per-s.json, a long run at 0.01 /s: no drift of the
//!   GPU (f32) stress and displacements against the CPU reference (f64);
//! - (e) cases/ucs-2d-weibull-m1.5.json, Weibull m = 1.5: finite, invariants,
//!   GPU/CPU peak within 2 % and pre-peak RMS within 1 %, weaker than m = 3, and a
//!   strength factor of exactly 0 stays finite on both paths.

mod gpu_common;

use gpu_common::runs::{curve_rms, Invariants};
use gpu_common::{case, gpu};
use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::GpuStepper;
use rocksph::output::history::HistoryRow;
use rocksph::physics::strength::particle_strength;
use rocksph::state::{Group, ParticleState, Scene, Stepper};

const UCS_1000: &str = include_str!("../cases/ucs-2d-1000-per-s.json");
const UCS_LONG: &str = include_str!("../cases/ucs-2d-long-0.01-per-s.json");
const UCS_M1_5: &str = include_str!("../cases/ucs-2d-weibull-m1.5.json");

/// Run `c` from `state` on the CPU and, where an adapter exists, the GPU, through
/// the same driver, with the damage invariants checked every `every` steps.
fn run_backends(c: &Case, state: &ParticleState, every: u64) -> Vec<(String, RunResult)> {
    let scene = Scene::new(c);
    let mut backends: Vec<Box<dyn Stepper>> = vec![Box::new(CpuStepper::new(&scene))];
    if let Some(ctx) = gpu() {
        backends.push(Box::new(
            GpuStepper::new(&ctx, &scene).expect("GPU stepper"),
        ));
    }
    backends
        .iter_mut()
        .map(|inner| {
            let name = inner.info().backend;
            let mut st = Invariants::new(inner.as_mut(), every);
            let r = run_from(&scene, state.clone(), &mut st, &RunOptions::default())
                .unwrap_or_else(|e| panic!("{}: {name}: the run failed: {e:#}", c.name));
            assert_eq!(
                st.checks as u64,
                r.summary.steps / every,
                "{name}: invariants checked"
            );
            eprintln!(
                "{}: {name}: {} steps, stop '{}', peak {:.4} MPa at strain {:.4e}, up to {} damaged, {:.1} s",
                c.name,
                r.summary.steps,
                r.summary.stop_reason,
                r.summary.peak_stress / 1e6,
                r.summary.strain_at_peak,
                st.max_damaged,
                r.summary.wall_seconds
            );
            (name, r)
        })
        .collect()
}

fn run_cpu(json: &str, sets: &[&str]) -> RunResult {
    gpu_common::runs::run_cpu(&case(json, sets))
}

/// Largest energy deficit `(KE + E_strain) − W` over the history rows, relative
/// to the largest boundary work W (internal_energy is the elastic strain energy
/// with the energy equation off, history.rs).
fn energy_deficit(h: &[HistoryRow]) -> f64 {
    let w_max = h.iter().fold(0.0f64, |a, r| a.max(r.boundary_work));
    assert!(w_max > 0.0, "the boundaries did work");
    h.iter()
        .map(|r| (r.kinetic_energy + r.internal_energy - r.boundary_work) / w_max)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The 2-D UCS at 1000 /s (cases/ucs-2d-1000-per-s.json, Weibull m = 5) at
/// dx = 2 mm (475 particles, ~20 steps to 70 % after the peak: the loaded faces
/// fail on the incoming front, see the case's description).
///
/// - Invariants every step, fields finite, the guard (|v| ≤ c0, ρ/ρ0 in [0.5, 2])
///   does not trip: the platens move at 15 m/s, particles behind the front at
///   about v0, 3e-3 of c0; the densities change by ~ε ≈ 1e-3.
/// - Energy: W ≥ KE + E_strain at every row within 1e-3 of the largest W (plastic
///   work and artificial viscosity dissipate the rest). The boundary work is the
///   platen power integrated once per step, one step behind the state: measured
///   deficit 5.6e-5 of W_max (the second step, at the start of the ramp), negative
///   after the fourth.
/// - GPU/CPU peak within 2 % (the damage acceptance figure, tests/gpu_damage.rs).
/// - Rate effect: the peak at 1000 /s at least 1.5 x the peak at 1 /s at the same
///   dx and seed (measured 163.8 / 63.8 MPa = 2.57; the thesis' trend, Table 8-4,
///   is upward with rate and this model's 120 /s over 1 /s at this dx is 1.28,
///   tests/damage_runs.rs, so 1.5 asserts that the wave-loaded peak is well above
///   the 120 /s trend, not a number from the thesis, which stops at 120 /s).
#[test]
fn ucs_1000_per_s_coarse() {
    let coarse = [
        "particles.spacing=2e-3",
        "output.history_every=1",
        "output.vtk_every=0",
    ];
    let c = case(UCS_1000, &coarse);
    let runs = run_backends(&c, &rocksph::setup::try_build(&c).expect("build"), 1);
    let cpu = &runs[0].1;
    for (name, r) in &runs {
        assert!(
            r.summary.stop_reason.contains("of the peak"),
            "{name}: stopped on '{}', not after the peak",
            r.summary.stop_reason
        );
        let deficit = energy_deficit(&r.history);
        let vmax = r
            .final_state
            .v
            .iter()
            .map(|v| v.iter().map(|c| c * c).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        let peak_rel = (r.summary.peak_stress - cpu.summary.peak_stress) / cpu.summary.peak_stress;
        eprintln!(
            "{name}: energy deficit {deficit:.3e} of W_max, max |v| {vmax:.2} m/s at the end, peak vs CPU {peak_rel:+.3e}"
        );
        assert!(
            deficit < 1e-3,
            "{name}: KE + E_strain exceeds W by {deficit:.3e} of W_max"
        );
        assert!(
            peak_rel.abs() < 0.02,
            "{name}: peak {peak_rel:+.3e} from the CPU's"
        );
    }
    let mut slow = coarse.to_vec();
    slow.extend([
        "loading.v0=0.015",
        "loading.ramp_time=5e-5",
        "run.end_time=0.01",
        "output.history_every=10",
    ]);
    let p1 = run_cpu(UCS_1000, &slow).summary.peak_stress;
    let dif = cpu.summary.peak_stress / p1;
    eprintln!(
        "peak at 1000 /s {:.4} MPa, at 1 /s {:.4} MPa (dx = 2 mm, m = 5, seed 1): DIF {dif:.3}",
        cpu.summary.peak_stress / 1e6,
        p1 / 1e6
    );
    assert!(dif > 1.5, "DIF 1000 /s over 1 /s = {dif:.3}");
}

/// GPU-vs-CPU differences of a long run.
struct Drift {
    /// RMS and max over the history of |Δ stress_avg|, of the final CPU |stress_avg|.
    stress_rms: f64,
    stress_max: f64,
    /// The specimen's mean displacement difference (a rigid translation), of the
    /// largest CPU displacement.
    translation: f64,
    /// The largest particle displacement difference with that translation
    /// removed (the deformation), of the largest CPU displacement.
    deformation: f64,
}

fn drift(cpu: &RunResult, gpu: &RunResult) -> Drift {
    assert_eq!(cpu.history.len(), gpu.history.len(), "same samples");
    let scale = cpu.history.last().unwrap().stress_avg.abs();
    let d: Vec<f64> = cpu
        .history
        .iter()
        .zip(&gpu.history)
        .map(|(a, b)| {
            assert_eq!(a.step, b.step);
            (b.stress_avg - a.stress_avg).abs() / scale
        })
        .collect();
    let (cs, gs) = (&cpu.final_state, &gpu.final_state);
    let u = |s: &ParticleState, i: usize| -> [f64; 3] {
        std::array::from_fn(|k| s.x[i][k] - s.x0[i][k])
    };
    let specimen: Vec<usize> = (0..cs.len())
        .filter(|&i| cs.group[i] == Group::Specimen)
        .collect();
    let du = |i: usize| -> [f64; 3] { std::array::from_fn(|k| u(gs, i)[k] - u(cs, i)[k]) };
    let mean: [f64; 3] = std::array::from_fn(|k| {
        specimen.iter().map(|&i| du(i)[k]).sum::<f64>() / specimen.len() as f64
    });
    let norm = |v: [f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
    let umax = (0..cs.len()).map(|i| norm(u(cs, i))).fold(0.0, f64::max);
    let deformation = specimen
        .iter()
        .map(|&i| norm(std::array::from_fn(|k| du(i)[k] - mean[k])))
        .fold(0.0, f64::max);
    Drift {
        stress_rms: (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt(),
        stress_max: d.iter().cloned().fold(0.0, f64::max),
        translation: norm(mean) / umax,
        deformation: deformation / umax,
    }
}

/// The long 0.01 /s run (cases/ucs-2d-long-0.01-per-s.json, 240 particles plus
/// platens, elastic range) on CPU and GPU through the same driver, to `steps`;
/// asserts the GPU stress_avg within `bound` (RMS and max over the history, of
/// the final CPU stress) and the final deformation (the displacement difference
/// less the specimen's mean, a rigid translation, which is printed) within
/// `bound` of the largest CPU displacement.
fn long_run(steps: u64, every: u64, bound: f64) {
    let sets = [
        format!("run.max_steps={steps}"),
        format!("output.history_every={every}"),
    ];
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let c = case(UCS_LONG, &refs);
    let runs = run_backends(&c, &rocksph::setup::try_build(&c).expect("build"), every);
    let [(_, cpu), (_, gpu)] = &runs[..] else {
        return; // no adapter: gpu() said so
    };
    assert_eq!(cpu.summary.steps, steps);
    assert_eq!(gpu.summary.steps, steps);
    let d = drift(cpu, gpu);
    eprintln!(
        "{steps} steps (strain {:.3e}, final CPU stress {:.4e} Pa): GPU-CPU stress_avg RMS {:.3e}, max {:.3e} (of the final CPU stress); final displacements: specimen translation {:.3e}, deformation max {:.3e} (of the largest CPU displacement)",
        cpu.history.last().unwrap().strain,
        cpu.history.last().unwrap().stress_avg,
        d.stress_rms,
        d.stress_max,
        d.translation,
        d.deformation
    );
    for (what, x) in [
        ("stress RMS", d.stress_rms),
        ("stress max", d.stress_max),
        ("displacement", d.deformation),
    ] {
        assert!(x < bound, "{what}: GPU-CPU {x:.3e} ≥ {bound:.0e}");
    }
}

/// The no-drift bound. The GPU keeps its state relative (reference position plus
/// displacement, ρ0 + δρ, compensated sums: MODEL.md 13), so each step's f32
/// error is a few ulp (6e-8) of the increments, not of the state; uncorrelated,
/// such errors grow like √n: 2.2e5 steps, √n ≈ 470, a few ulp each, ~1e-4 at
/// worst. Measured on lavapipe (llvmpipe, Mesa 22.3.6), stress RMS / max,
/// deformation: 6000 steps 5.3e-8 / 1.3e-7, 1.9e-5 (translation included);
/// 40 000 steps 5.7e-8 / 1.4e-7, 6.2e-5; 223 765 steps 1.1e-7 / 2.4e-7, 2.2e-5:
/// no growth with the run's length. The specimen's rigid translation does grow
/// (1.1e-5 at 40 000 steps, 3.4e-4 at 223 765, i.e. 1.6e-9 m against the
/// platens' 4.7e-6 m; lateral platens free), most likely (not traced) because
/// the GPU's f32 per-particle force sums are not exactly antisymmetric, so its
/// total momentum random-walks where the CPU's (f64) barely moves; it carries no
/// stress and is printed, not asserted. A
/// systematic drift (an f32
/// state swallowing its increments, MODEL.md 13: at 0.01 /s a boundary particle
/// moves ~2e-11 m per step against an f32 coordinate spacing of 4e-9 m) would
/// leave the GPU curve flat: a difference of order 1.
const DRIFT_BOUND: f64 = 1e-4;

/// CI length: 6000 steps at 0.01 /s (strain 7.8e-6, the ramp and its start-up
/// wave included), ~25 s on lavapipe (~200-260 steps/s at 320 particles,
/// dispatch bound) and ~5 s on the CPU. Measured: stress RMS 5.3e-8, max 1.3e-7,
/// displacements 1.9e-5 (8000 steps: 5.0e-8, 1.2e-7, 2.4e-5).
#[test]
fn long_run_0_01_per_s_no_drift_ci() {
    long_run(6000, 500, DRIFT_BOUND);
}

/// Full length, 223 765 steps to the strain 3e-4 (~25 min on lavapipe; the same
/// comparison in lock-step: `rocksph compare cases/ucs-2d-long-0.01-per-s.json
/// --steps 223765 --every 5000`).
#[test]
#[ignore = "~25 min on lavapipe; run with --ignored"]
fn long_run_0_01_per_s_no_drift_full() {
    long_run(223_765, 5000, DRIFT_BOUND);
}

/// Coarse for the m = 1.5 runs: dx = 2 mm (475 particles), a step cap well above
/// the post-peak stop.
const M1_5_COARSE: [&str; 4] = [
    "particles.spacing=2e-3",
    "output.history_every=10",
    "output.vtk_every=0",
    "run.max_steps=20000",
];

/// Weibull m = 1.5 (cases/ucs-2d-weibull-m1.5.json) at dx = 2 mm, 10 /s, to 70 %
/// after the peak on both paths: invariants every 10 steps, finite, GPU/CPU peak
/// within 2 % and pre-peak stress_avg RMS within 1 % of the CPU peak (the damage
/// acceptance figures, tests/gpu_damage.rs), and weaker than m = 3 at the same
/// seed (CPU): with unit scale the mean factors are nearly equal (Γ(1 + 1/m):
/// 0.903 at m = 1.5, 0.893 at m = 3), so the difference is the scatter's, many
/// more weak particles to start the failure (thesis ch. 8; m = 10 over m = 3 is
/// x2.49 here, tests/damage_runs.rs). Margin 10 %, measured 21.20 / 42.10 MPa =
/// 0.504 (deterministic: f64, fixed seed); on lavapipe the GPU peak +1.5e-7..2.2e-7,
/// the pre-peak RMS 3.9e-8..6.0e-8 (two runs), both 660 steps to the stop.
#[test]
fn ucs_weibull_m1_5_coarse() {
    let c = case(UCS_M1_5, &M1_5_COARSE);
    let state = rocksph::setup::try_build(&c).expect("build");
    let wmin = state
        .strength_factor
        .iter()
        .zip(&state.group)
        .filter(|(_, g)| **g == Group::Specimen)
        .map(|(w, _)| *w)
        .fold(f64::INFINITY, f64::min);
    let runs = run_backends(&c, &state, 10);
    let cpu = &runs[0].1;
    assert!(
        cpu.summary.stop_reason.contains("of the peak"),
        "stopped on '{}'",
        cpu.summary.stop_reason
    );
    if let Some((_, gpu)) = runs.get(1) {
        let (rms, samples) = curve_rms(cpu, gpu, false);
        let peak_rel =
            (gpu.summary.peak_stress - cpu.summary.peak_stress) / cpu.summary.peak_stress;
        eprintln!("GPU/CPU peak {peak_rel:+.3e}, pre-peak RMS {rms:.3e} over {samples} samples");
        assert!(peak_rel.abs() < 0.02, "peak {peak_rel:+.3e}");
        assert!(rms < 0.01, "pre-peak RMS {rms:.3e}");
    }
    let mut m3 = M1_5_COARSE.to_vec();
    m3.push(r#"heterogeneity={"kind":"weibull","shape":3,"seed":1}"#);
    let p3 = run_cpu(UCS_M1_5, &m3).summary.peak_stress;
    let p15 = cpu.summary.peak_stress;
    eprintln!(
        "smallest w {wmin:.3e}; peak m = 1.5 {:.4} MPa, m = 3 {:.4} MPa ({:.3})",
        p15 / 1e6,
        p3 / 1e6,
        p15 / p3
    );
    assert!(p15 < 0.9 * p3, "m = 1.5 {p15} vs m = 3 {p3}");
}

/// Strength factors of exactly 0 (a Weibull draw at u = 0) on ten specimen
/// particles of the m = 1.5 specimen: the run stays finite on both paths (the
/// floor STRENGTH_FACTOR_MIN, src/physics/strength.rs; without it pT = 0 and the
/// return gives Δεp = ∞, zero_strength_factor_stress_point), and those particles
/// damage as zero-strength ones: all of them D > 0 by the post-peak stop (620
/// steps, measured; the cap of 2000 is not reached).
#[test]
fn zero_strength_factor_stays_finite() {
    let mut sets = M1_5_COARSE.to_vec();
    sets.push("run.max_steps=2000");
    let c = case(UCS_M1_5, &sets);
    let mut state = rocksph::setup::try_build(&c).expect("build");
    let zeroed: Vec<usize> = (0..state.len())
        .filter(|&i| state.group[i] == Group::Specimen)
        .step_by(47)
        .take(10)
        .collect();
    for &i in &zeroed {
        state.strength_factor[i] = 0.0;
    }
    for (name, r) in run_backends(&c, &state, 100) {
        let undamaged: Vec<usize> = zeroed
            .iter()
            .copied()
            .filter(|&i| r.final_state.damage[i] <= 0.0)
            .collect();
        assert!(
            undamaged.is_empty(),
            "{name}: w = 0 particles {undamaged:?} undamaged"
        );
    }
}

/// The strength model at w = 0, one stress point (MODEL.md 5.2-5.5): a
/// compressive trial state (σm = −50 MPa, a 100 MPa deviator) of granite with
/// `particle_strength(m, 0)` (w floored at 1e-6) is outside the surface and
/// returns finite, with Δεp > 0, D > 0 and a smaller deviator; the unfloored
/// constants (σc = σt = 0, pT = 0) give p* = −∞, a NaN surface radius and
/// εpf = ∞, so the bisection returns Δεp = ∞ (measured; εp would then be
/// infinite), the failure the floor exists for.
#[test]
fn zero_strength_factor_stress_point() {
    let c = case(UCS_M1_5, &[]);
    let scene = Scene::new(&c);
    let m = &scene.materials[0];
    let floored = particle_strength(m, 0.0);
    let raw = rocksph::physics::strength::Strength {
        sigma_c: 0.0,
        sigma_t: 0.0,
        ..particle_strength(m, 1.0)
    };
    let dev = [-2.0e8 / 3.0, 1.0e8 / 3.0, 1.0e8 / 3.0, 0.0, 0.0, 0.0];
    let (bulk, shear) = (41.8e9, 31.33e9);
    let ok = floored.return_map(bulk, shear, -5.0e7, &dev, 0.0, 50);
    assert!(
        ok.mean.is_finite() && ok.dev.iter().all(|c| c.is_finite()) && ok.damage.is_finite(),
        "floored: {ok:?}"
    );
    let norm = |d: &[f64; 6]| d.iter().map(|c| c * c).sum::<f64>().sqrt();
    assert!(
        ok.plastic_increment > 0.0 && ok.damage > 0.0 && norm(&ok.dev) < norm(&dev),
        "a zero-strength particle yields: {ok:?}"
    );
    let bad = raw.return_map(bulk, shear, -5.0e7, &dev, 0.0, 50);
    assert!(!bad.plastic_increment.is_finite(), "unfloored: {bad:?}");
}
