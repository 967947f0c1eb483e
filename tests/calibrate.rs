//! Calibration of the mineral strengths to a target UCS (issue 5 item 4; MODEL.md
//! 10.2, the thesis' tables 7-6/7-7 procedure): `rocksph::tools::calibrate` on a coarse
//! 2-D N1-2 specimen, and the command's input errors.

mod common;

use common::{case, case_file};
use rocksph::case::{Case, Heterogeneity};
use rocksph::cpu::CpuStepper;
use rocksph::driver::{RunOptions, RunResult};
use rocksph::state::Scene;
use rocksph::tools::calibrate::{self, Method, Options};
use rocksph::tools::run::run_case as run;
use std::path::PathBuf;
use std::process::Command;

/// cases/ucs-2d-n1-2.json coarsened for CI: dx = 1.5 mm (792 particles with the
/// platens; the 4 mm grains a few particles across), at the case's own 10 /s, to
/// 70 % of the peak after it (about 1.5k-3k steps a trial).
const COARSE: [&str; 3] = [
    "particles.spacing=1.5e-3",
    "output.history_every=10",
    "output.vtk_every=0",
];

fn trial(c: &Case) -> anyhow::Result<RunResult> {
    let scene = Scene::new(c);
    let mut st = CpuStepper::new(&scene);
    run(c, &mut st, &RunOptions::default())
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("calibrate")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The coarse N1-2 specimen calibrated to the thesis' σc = 157 MPa (MODEL.md
/// 10.2) with the thesis' ratio update and its 2 % tolerance:
/// - the uncalibrated specimen is far from the target (measured: 41.8 MPa, so the
///   first trial's error is checked to exceed the tolerance and the test cannot
///   pass on the first trial alone);
/// - it converges within 2 % in at most 5 trials (measured: 3 trials, errors
///   −73.4 %, −7.6 %, −0.53 %); the UCS is not exactly proportional to the
///   strengths (the elastic constants and D1, D2 do not scale), hence more than
///   one ratio step;
/// - every trial's per-mineral strengths keep the presets' ratios (quartz 7/6 and
///   biotite 2.75/6 of feldspar, to round-off 1e-12);
/// - the calibrated case written to disk, read back and run, reproduces the final
///   trial's UCS to round-off (relative 1e-12: the CPU path is f64 and
///   deterministic, and JSON writes f64 exactly);
/// - calibration.csv has the units line and one row per trial.
#[test]
fn coarse_n1_2_converges_to_157_mpa() {
    let c = case(&case_file("ucs-2d-n1-2.json"), &COARSE);
    let opts = Options {
        target: 157.0e6,
        tolerance: 0.02,
        max_iterations: 5,
        method: Method::Ratio,
    };
    let mut rows = Vec::new();
    let cal = calibrate::calibrate(&c, &opts, &mut trial, &mut |it| {
        let row = calibrate::table_row(it);
        println!("{row}");
        rows.push(row);
    })
    .expect("calibration runs");
    let its = &cal.iterations;
    assert_eq!(rows.len(), its.len(), "one report per trial");
    assert!(cal.converged, "not converged in 5 trials: {its:?}");
    assert!(its[0].error.abs() > opts.tolerance, "target = uncalibrated");
    let last = its.last().expect("a trial");
    assert!(last.error.abs() <= 0.02, "last error {}", last.error);
    assert_eq!(its[0].scale, 1.0, "the first trial is the case as given");
    for it in its {
        let (f, q, b) = (&it.strengths[0], &it.strengths[1], &it.strengths[2]);
        assert_eq!(
            (f.0.as_str(), q.0.as_str(), b.0.as_str()),
            ("feldspar", "quartz", "biotite")
        );
        for (m, ratio) in [(q, 7.0 / 6.0), (b, 2.75 / 6.0)] {
            assert!((m.1 / f.1 / ratio - 1.0).abs() < 1e-12, "σc ratio {m:?}");
            assert!((m.2 / f.2 / ratio - 1.0).abs() < 1e-12, "σt ratio {m:?}");
        }
    }

    let dir = scratch("coarse-n1-2");
    let written = calibrate::write(&dir, &c, &cal, &opts).expect("write");
    assert_eq!(written.len(), 2, "csv and case: {written:?}");
    let text = std::fs::read_to_string(&written[1]).expect("calibrated case");
    let again = Case::from_json(&text, &[]).expect("the calibrated case parses");
    let Heterogeneity::Voronoi { minerals, .. } = &again.heterogeneity else {
        panic!("voronoi case expected");
    };
    assert!(minerals
        .iter()
        .all(|m| m.overrides.compressive_strength.is_some()
            && m.overrides.tensile_strength.is_some()));
    let rerun = trial(&again).expect("rerun").summary.peak_stress;
    println!(
        "calibrated case rerun: UCS {rerun:.6e} Pa, last trial {:.6e} Pa",
        last.ucs
    );
    assert!(
        (rerun / last.ucs - 1.0).abs() < 1e-12,
        "{rerun} vs {}",
        last.ucs
    );

    let csv = std::fs::read_to_string(&written[0]).expect("calibration.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("# units: iteration [1], scale [1], ucs [Pa]"));
    assert_eq!(lines.len(), 2 + its.len());
}

/// Run the binary with `args`, which must fail without a panic and with exactly
/// one line starting with `error` on stderr: (the whole stderr, that line).
fn failing_stderr(bin: &str, args: &[String]) -> (String, String) {
    let o = Command::new(bin)
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .output()
        .expect("run rocksph");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    println!("{}: {err}", args.join(" "));
    assert!(!o.status.success());
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    let line = lines[0].to_string();
    (err, line)
}

/// The command's bad input, each one line on stderr naming what is wrong and
/// what to do: a Brazilian case (not a platen UCS), a target ≤ 0, and a trial that
/// ends before its peak (run.end_time = 20 µs, far before the peak at ~2e-4 s
/// of the coarse N1-2 specimen at 10 /s: the error must say raise run.end_time).
/// Nothing is written for the first two (they fail before any trial).
#[test]
fn cli_bad_input_errors() {
    let bin = env!("CARGO_BIN_EXE_rocksph");
    let root = env!("CARGO_MANIFEST_DIR");
    let n12 = format!("{root}/cases/ucs-2d-n1-2.json");
    let brazilian = format!("{root}/cases/brazilian-2d.json");
    let dir = scratch("cli");
    let out = dir.to_string_lossy().into_owned();
    let mut sets: Vec<String> = COARSE
        .iter()
        .flat_map(|s| ["--set".into(), s.to_string()])
        .collect();
    sets.extend(["--backend", "cpu", "--out", &out].map(String::from));
    for (case_path, target, extra, needles) in [
        (&brazilian, "157e6", None, ["platen UCS case", "diametral"]),
        (&n12, "-5", None, ["--target-ucs -5", "positive"]),
        (
            &n12,
            "157e6",
            Some("run.end_time=2e-5"),
            ["had not passed its peak", "raise run.end_time"],
        ),
    ] {
        let mut args: Vec<String> = vec!["calibrate".into(), case_path.clone()];
        args.extend(["--target-ucs".into(), target.into()]);
        args.extend(sets.iter().cloned());
        if let Some(e) = extra {
            args.extend(["--set".into(), e.into()]);
        }
        let (err, line) = failing_stderr(bin, &args);
        for n in needles {
            assert!(line.contains(n), "'{n}' not in: {err}");
        }
        if extra.is_none() {
            assert!(
                !dir.join("calibration.csv").exists(),
                "written before a trial"
            );
        }
    }
}

/// The scale updates on synthetic trials, against their closed forms: on a UCS
/// proportional to the scale (σ = 40 MPa · s) the ratio update lands on the
/// target in one step, s = 157/40; on an affine UCS (σ = 50 MPa · s − 10 MPa,
/// not proportional) the ratio step misses and the secant through two trials
/// lands on the root s = 167/50 (to round-off); a flat line (two equal UCS)
/// falls back to the ratio step.
#[test]
fn scale_updates_on_synthetic_trials() {
    let it = |k: u32, scale: f64, ucs: f64| calibrate::Iteration {
        iteration: k,
        scale,
        ucs,
        error: ucs / 157e6 - 1.0,
        strain_at_peak: 0.0,
        strengths: Vec::new(),
    };
    let t = 157e6;
    assert_eq!(calibrate::next_scale(Method::Ratio, t, &[]), 1.0);
    let s = calibrate::next_scale(Method::Ratio, t, &[it(1, 1.0, 40e6)]);
    assert!((s / (157.0 / 40.0) - 1.0).abs() < 1e-14, "{s}");
    let affine = |s: f64| 50e6 * s - 10e6;
    let one = it(1, 1.0, affine(1.0));
    let s2 = calibrate::next_scale(Method::Secant, t, std::slice::from_ref(&one));
    assert!(
        (s2 / (157.0 / 40.0) - 1.0).abs() < 1e-14,
        "first step is the ratio"
    );
    let two = [one, it(2, s2, affine(s2))];
    let ratio = calibrate::next_scale(Method::Ratio, t, &two);
    let secant = calibrate::next_scale(Method::Secant, t, &two);
    println!(
        "affine: ratio {ratio:.9}, secant {secant:.9}, root {:.9}",
        167.0 / 50.0
    );
    assert!(
        (affine(ratio) / t - 1.0).abs() > 1e-3,
        "ratio misses an affine UCS"
    );
    assert!((secant / (167.0 / 50.0) - 1.0).abs() < 1e-12, "{secant}");
    let flat = [it(1, 1.0, 40e6), it(2, 2.0, 40e6)];
    let f = calibrate::next_scale(Method::Secant, t, &flat);
    assert!((f / (2.0 * 157.0 / 40.0) - 1.0).abs() < 1e-14, "{f}");
}

mod two_targets {
    //! Calibration to a UCS and a Brazilian tensile strength together
    //! (`rocksph::tools::calibrate::two_targets`).

    use super::common::{case, case_file};
    use rocksph::case::{Case, Heterogeneity};
    use rocksph::cpu::CpuStepper;
    use rocksph::driver::RunOptions;
    use rocksph::output::summary::Summary;
    use rocksph::state::Scene;
    use rocksph::tools::calibrate::two_targets::{
        self as tt, broyden, knobbed, same_rock, Knob, PairOptions, Solver, Test,
    };
    use rocksph::tools::calibrate::CalibrateError;
    use rocksph::tools::run::run_case as run;
    use rocksph::tools::sweep::{rate_case, DEFAULT_MAX_STRAIN};

    /// The shipped calibrated N1-2 block and disc coarsened for CI: dx = 2.5 mm
    /// (the 4 mm grains under two particles across; 240 block and 314 disc
    /// specimen particles), history every 10 steps, no snapshots.
    const COARSE: [&str; 3] = [
        "particles.spacing=2.5e-3",
        "output.history_every=10",
        "output.vtk_every=0",
    ];
    /// The trials' rate: 10 /s keeps a trial at about a thousand steps at this
    /// spacing (1 /s would take ten times as many); the iteration is the same.
    const RATE: f64 = 10.0;

    fn cases() -> (Case, Case) {
        (
            case(&case_file("ucs-2d-n1-2-calibrated.json"), &COARSE),
            case(&case_file("brazilian-2d-n1-2-calibrated.json"), &COARSE),
        )
    }

    /// The factor on σc and σt of the shipped 0.4 mm pair over the dx = 1 mm
    /// pair (165.75 / 93.68, the 1 mm pair's UCS at 0.4 mm; VALIDATION.md "The
    /// two-target calibration at dx = 0.4 mm"), as its descriptions print it.
    const PAIR_04_OVER_1MM: f64 = 1.769321;
    /// The 1 mm pair's factors over the one-target 0.4 mm strengths it was
    /// calibrated from (0.294278 on σc and σt, 0.701671 more on σt).
    const PAIR_1MM: [f64; 2] = [0.294278, 0.701671];

    /// [`cases`] with the one-target calibration's mineral strengths (the
    /// 0.4 mm pair shipped until 2026-12-25, σc/σt = 9.75 for every mineral),
    /// recovered from the shipped pair through the factors above.
    fn one_target_cases() -> (Case, Case) {
        let (b, d) = cases();
        let k = [1.0 / (PAIR_1MM[0] * PAIR_04_OVER_1MM), 1.0 / PAIR_1MM[1]];
        let b = knobbed(&b, Knob::Tension, k).expect("in range");
        let d = same_rock(&b, &d).expect("same rock");
        (b, d)
    }

    fn trial(c: &Case) -> anyhow::Result<Summary> {
        let scene = Scene::new(c);
        let mut st = CpuStepper::new(&scene);
        Ok(run(c, &mut st, &RunOptions::default())?.summary)
    }

    /// The Newton-Broyden iteration on a synthetic pair of strengths whose logs
    /// are linear in the logs of the knobs, ln σ = ln σ0 + J x with a
    /// non-diagonal J (as the measured sensitivity of the N1-2 specimens): the
    /// finite-difference probes give J exactly (to round-off), so the first
    /// Newton step lands on the root, at iteration 4, to 1e-12. On a nonlinear
    /// map (a quadratic term in each log) the Broyden steps converge below
    /// 1e-10 within 10 iterations. Broyden's update satisfies the secant
    /// condition J' Δx = ΔF exactly.
    #[test]
    fn solver_on_synthetic_maps() {
        let j = [[1.0, -1.8], [1.0, -0.75]];
        let f0 = [0.1, 0.25];
        let lin = |x: [f64; 2]| {
            [
                f0[0] + j[0][0] * x[0] + j[0][1] * x[1],
                f0[1] + j[1][0] * x[0] + j[1][1] * x[1],
            ]
        };
        let mut s = Solver::new(Knob::Tension.probe());
        for k in 0..4 {
            let x = s.next_point().expect("step");
            let f = lin(x);
            s.push(x, f);
            if k == 3 {
                assert!(f[0].abs() < 1e-12 && f[1].abs() < 1e-12, "{f:?}");
            }
        }
        let p = s.probed.expect("probed");
        for r in 0..2 {
            for c in 0..2 {
                assert!((p[r][c] - j[r][c]).abs() < 1e-12, "{p:?}");
            }
        }
        let nonlin = |x: [f64; 2]| {
            let l = lin(x);
            [l[0] + 0.3 * x[0] * x[0], l[1] - 0.2 * x[1] * x[1]]
        };
        let mut s = Solver::new(Knob::Tension.probe());
        let mut best = f64::MAX;
        for _ in 0..10 {
            let x = s.next_point().expect("step");
            let f = nonlin(x);
            best = best.min(f[0].abs().max(f[1].abs()));
            s.push(x, f);
        }
        assert!(best < 1e-10, "{best}");
        let (dx, df) = ([0.1, -0.2], [0.05, 0.3]);
        let b = broyden(j, dx, df);
        for r in 0..2 {
            assert!((b[r][0] * dx[0] + b[r][1] * dx[1] - df[r]).abs() < 1e-15);
        }
    }

    /// Two knobs that act alike (a synthetic map in which both move the two
    /// strengths in the same proportion) are refused with the typed error,
    /// not stepped with a singular Jacobian.
    #[test]
    fn dependent_knobs_are_an_error() {
        let mut s = Solver::new(-0.3);
        let f = |x: [f64; 2]| [0.3 + x[0] + 2.0 * x[1], 0.8 + x[0] + 2.0 * x[1]];
        for _ in 0..3 {
            let x = s.next_point().expect("probe");
            s.push(x, f(x));
        }
        assert!(matches!(
            s.next_point(),
            Err(CalibrateError::Dependent { .. })
        ));
    }

    /// The knobs act on every mineral's resolved constants and keep the
    /// rest: the tension knob multiplies σt alone, the scale both; the disc
    /// takes the block's constants; a knob that takes rtc below 0.5 (its valid
    /// range, MODEL.md 5.2) or σt above σc is the typed range error naming the
    /// field.
    #[test]
    fn knobs_act_on_every_mineral_and_check_their_range() {
        let (b, d) = cases();
        let k = knobbed(&b, Knob::Tension, [0.8, 0.5]).expect("in range");
        let (m0, m1) = (b.materials(), k.materials());
        for (x, y) in m0.iter().zip(&m1) {
            assert!((y.compressive_strength / x.compressive_strength - 0.8).abs() < 1e-12);
            assert!((y.tensile_strength / x.tensile_strength - 0.4).abs() < 1e-12);
            assert_eq!(y.rtc, x.rtc);
        }
        let dd = same_rock(&k, &d).expect("same minerals");
        assert_eq!(dd.materials(), k.materials());
        let Heterogeneity::Voronoi { grain_size, .. } = dd.heterogeneity else {
            panic!("voronoi disc");
        };
        assert_eq!(grain_size, 4e-3);
        let e = knobbed(&b, Knob::Rtc, [1.0, 0.8]).expect_err("rtc 0.466");
        let msg = e.to_string();
        assert!(msg.contains("rtc") && msg.contains("[0.5, 1]"), "{msg}");
        // Every mineral's σc/σt is 13.9 in the shipped pair.
        let e = knobbed(&b, Knob::Tension, [1.0, 20.0]).expect_err("σt > σc");
        assert!(
            e.to_string().contains("reaches its compressive strength"),
            "{e}"
        );
    }

    /// The shipped two-target calibrated pairs (`cases/*-calibrated-dx1mm.json`
    /// and `cases/*-n1-2-calibrated.json`, VALIDATION.md "Calibration to two
    /// targets" and "The two-target calibration at dx = 0.4 mm") hold the same
    /// material constants in the block and the disc (exactly: the disc takes the
    /// block's), and the 0.4 mm pair is the 1 mm pair times 1.769321 on every
    /// mineral's σc and σt, as its descriptions say (to 1e-6: the factor is
    /// printed to six decimals).
    #[test]
    fn shipped_pair_holds_the_same_strengths() {
        let b = case(&case_file("ucs-2d-n1-2-calibrated-dx1mm.json"), &[]);
        let d = case(&case_file("brazilian-2d-n1-2-calibrated-dx1mm.json"), &[]);
        assert_eq!(b.materials(), d.materials());
        let (b4, d4) = cases();
        assert_eq!(b4.materials(), d4.materials());
        for (x, y) in b.materials().iter().zip(b4.materials()) {
            let sc = y.compressive_strength / x.compressive_strength;
            let st = y.tensile_strength / x.tensile_strength;
            assert!((sc / PAIR_04_OVER_1MM - 1.0).abs() < 1e-6, "{sc}");
            assert!((st / PAIR_04_OVER_1MM - 1.0).abs() < 1e-6, "{st}");
        }
    }

    /// The two-target command's bad input, each one `error` line on stderr
    /// naming what is wrong, before any trial runs (nothing is written): a
    /// tensile target without a disc, a disc case that is a UCS block, a disc
    /// of another rock (homogeneous against the Voronoi block), a tensile target
    /// ≤ 0, an unknown knob.
    #[test]
    fn cli_pair_bad_input_errors() {
        let bin = env!("CARGO_BIN_EXE_rocksph");
        let root = env!("CARGO_MANIFEST_DIR");
        let block = format!("{root}/cases/ucs-2d-n1-2-calibrated.json");
        let disc = format!("{root}/cases/brazilian-2d-n1-2-calibrated.json");
        let dir = super::scratch("cli-pair");
        let out = dir.to_string_lossy().into_owned();
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        for (extra, needles) in [
            (s(&["--target-bts", "8.26e6"]), s(&["--disc"])),
            (
                s(&["--target-bts", "8.26e6", "--disc", &block]),
                s(&["--disc needs a Brazilian case"]),
            ),
            (
                s(&[
                    "--target-bts",
                    "8.26e6",
                    "--disc",
                    &format!("{root}/cases/brazilian-2d.json"),
                ]),
                s(&["Voronoi", "same rock"]),
            ),
            (
                s(&["--target-bts", "-1", "--disc", &disc]),
                s(&["--target-bts -1", "positive"]),
            ),
            (
                s(&["--target-bts", "8.26e6", "--disc", &disc, "--knob", "scale"]),
                s(&["unknown knob"]),
            ),
        ] {
            let mut args = s(&[
                "calibrate",
                &block,
                "--target-ucs",
                "165.75e6",
                "--backend",
                "cpu",
            ]);
            args.extend(s(&["--out", &out]));
            args.extend(extra);
            let (err, _) = super::failing_stderr(bin, &args);
            for n in needles {
                assert!(err.contains(&n), "'{n}' not in: {err}");
            }
            assert!(
                !dir.join("calibration.csv").exists(),
                "written before a trial"
            );
        }
    }

    /// A second-knob probe that takes a trial past its 2 % strain without a
    /// peak is repeated once in the other direction, in the next iteration,
    /// instead of ending the calibration with `PairNoPeak` (as the shipped
    /// pair's σt × 0.7 probe did on the coarse block, see
    /// `coarse_pair_recovers_known_knobs`). Synthetic trials on the coarse
    /// cases: strengths whose logs are linear in the logs of the knobs (read
    /// back from each trial case's first mineral: the scale from σc, the
    /// tension knob from σt/σc), and a block that does not peak whenever the
    /// tension factor is below 1. Asserted: iteration 3 (the probe × 0.7) is
    /// dropped, iteration 4 probes × 1/0.7, the Newton step after it lands on
    /// the root (the map is linear), and a second run without a peak is still an
    /// error. (The synthetic root has a tension factor above 1, e^0.143, so
    /// the Newton step's trials peak.)
    #[test]
    fn a_probe_without_a_peak_is_reversed_once() {
        let (b, d) = cases();
        let base = b.materials()[0].clone();
        let knobs_of = |c: &Case| {
            let m = &c.materials()[0];
            let scale = m.compressive_strength / base.compressive_strength;
            let tension = (m.tensile_strength / m.compressive_strength)
                / (base.tensile_strength / base.compressive_strength);
            [scale.ln(), tension.ln()]
        };
        let (j, f0) = ([[1.0, -1.8], [1.0, -0.75]], [0.25, 0.1]);
        let targets = [160e6, 9e6];
        let opts = PairOptions {
            target_ucs: targets[0],
            target_bts: targets[1],
            tolerance: 1e-6,
            max_iterations: 8,
            rate: RATE,
            second: Knob::Tension,
        };
        let mut seen = Vec::new();
        let cal = tt::calibrate_pair(
            &b,
            &d,
            &opts,
            &mut |test: Test, k, c: &Case| {
                let x = knobs_of(c);
                seen.push((k, test, x[1].exp()));
                let f = |r: usize| f0[r] + j[r][0] * x[0] + j[r][1] * x[1];
                let mut s = Summary::default();
                if test == Test::Ucs && x[1] < -1e-9 {
                    s.stop_reason = "end time reached".into();
                    return Ok(s);
                }
                s.stop_reason = "stress fell below 0.7 of the peak".into();
                s.peak_stress = targets[0] * f(0).exp();
                s.tensile_strength = Some(targets[1] * f(1).exp());
                Ok(s)
            },
            &mut |_| {},
        )
        .expect("the calibration goes on past the failed probe");
        let probes: Vec<(u32, f64)> = seen
            .iter()
            .filter(|(_, t, _)| *t == Test::Ucs)
            .map(|(k, _, f)| (*k, *f))
            .collect();
        println!("UCS trials (iteration, tension factor): {probes:?}");
        assert!(
            (probes[2].1 - 0.7).abs() < 1e-9 && probes[2].0 == 3,
            "{probes:?}"
        );
        assert!(
            (probes[3].1 - 1.0 / 0.7).abs() < 1e-9 && probes[3].0 == 4,
            "{probes:?}"
        );
        assert!(cal.converged, "{:?}", cal.iterations);
        assert_eq!(cal.iterations.len(), 4, "three points and one Newton step");
        assert_eq!(cal.iterations.last().map(|i| i.iteration), Some(5));
        // A block that never peaks is still refused, after the one reversal.
        let e = tt::calibrate_pair(
            &b,
            &d,
            &opts,
            &mut |_t, _k, _c: &Case| {
                Ok(Summary {
                    stop_reason: "end time reached".into(),
                    ..Summary::default()
                })
            },
            &mut |_| {},
        );
        assert!(
            matches!(e, Err(CalibrateError::PairNoPeak { iteration: 1, .. })),
            "{e:?}"
        );
    }

    /// The two-target calibration on real runs (CPU, dx = 2.5 mm, 10 /s), on a
    /// target pair made by known knob values, so the answer is known: the
    /// coarse block and disc with the one-target strengths ([`one_target_cases`]:
    /// from the shipped pair's σc/σt = 13.9 the calibration's fixed σt probe,
    /// × 0.7, makes a coarse block that does not peak within a trial's 2 %
    /// strain; the calibration now probes the other way then,
    /// `a_probe_without_a_peak_is_reversed_once`) run with the strength scale 0.5 and the minerals'
    /// σt × 0.8 give (σc*, σt*); calibrating the cases as given (scale 1,
    /// tension 1: both strengths then more than the tolerance off) to that pair
    /// must converge within 1 % of each target in at most 8 iterations, and
    /// land on the known knobs. The knob bound, 5 % on each factor, is about
    /// four times what a 1 % strength tolerance allows through the inverse of
    /// the sensitivity at this spacing (printed; measured with the rand_distr
    /// Weibull draw [[0.90, −2.88], [0.84, 0.03]], whose inverse's rows sum to
    /// 1.19 and 0.71 in magnitude, so 1 % on each strength moves a knob by at
    /// most 1.2 %; with the earlier hand-written draw [[1.00, −2.37], [0.76,
    /// 0.15]], 1.3 and 0.9), so a pass means the iteration found the known
    /// knobs, not another pair that happens to fit (measured: 5 iterations,
    /// knobs 0.5044 and 0.8000, about 38 s beside two other runs; the same
    /// strengths taken from the one-target case file itself before 2026-12-25:
    /// 6 iterations, 0.4993 and 0.7989; hand-written draw: 5 iterations, 0.4928
    /// and 0.7942). The cases written back carry the same strengths.
    #[test]
    fn coarse_pair_recovers_known_knobs() {
        let (b, d) = one_target_cases();
        let known = [0.5, 0.8];
        let kb = knobbed(&b, Knob::Tension, known).expect("known knobs");
        let kd = same_rock(&kb, &d).expect("same rock");
        let rc = |c: &Case| rate_case(c, RATE, DEFAULT_MAX_STRAIN).expect("rate case");
        let ucs = trial(&rc(&kb)).expect("ucs").peak_stress;
        let bts = trial(&rc(&kd))
            .expect("disc")
            .tensile_strength
            .expect("tensile strength");
        println!("targets from knobs {known:?}: UCS {ucs:.6e} Pa, BTS {bts:.6e} Pa");
        let opts = PairOptions {
            target_ucs: ucs,
            target_bts: bts,
            tolerance: 0.01,
            max_iterations: 8,
            rate: RATE,
            second: Knob::Tension,
        };
        let mut runs = 0;
        let cal = tt::calibrate_pair(
            &b,
            &d,
            &opts,
            &mut |test: Test, _k, c: &Case| {
                runs += 1;
                trial(c).inspect(|s| {
                    if test == Test::Disc {
                        assert!(s.tensile_strength.is_some());
                    }
                })
            },
            &mut |it| println!("{}", tt::pair_row(it)),
        )
        .expect("calibration runs");
        println!("sensitivity {:?}", cal.sensitivity);
        let first = &cal.iterations[0];
        assert!(
            first.errors.iter().all(|e| e.abs() > opts.tolerance),
            "the cases as given already meet a target: {first:?}"
        );
        assert!(cal.converged, "not converged: {:?}", cal.iterations);
        let last = cal.iterations.last().expect("an iteration");
        assert_eq!(runs, 2 * cal.iterations.len());
        for (k, want) in last.knobs.iter().zip(known) {
            assert!(
                (k / want - 1.0).abs() < 0.05,
                "knobs {:?} vs {known:?}",
                last.knobs
            );
        }
        let (cb, cd) = tt::calibrated_cases(&cal, &opts);
        assert_eq!(cb.name, "ucs-2d-n1-2-calibrated");
        assert_eq!(cd.name, "brazilian-2d-n1-2-calibrated");
        assert_eq!(cb.materials(), cd.materials());
        assert_eq!(cb.materials(), cal.block.materials());
    }
}
