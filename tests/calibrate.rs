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
        let o = Command::new(bin)
            .args(&args)
            .env("NODEVICE_SELECT", "1")
            .output()
            .expect("run rocksph");
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{}: {err}", args.join(" "));
        assert!(!o.status.success());
        assert!(!err.contains("panicked"), "{err}");
        let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
        assert_eq!(lines.len(), 1, "{err}");
        for n in needles {
            assert!(lines[0].contains(n), "'{n}' not in: {err}");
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
