//! Run limits and the progress estimate, on coarse chapter-8 scenes (dx = 2 mm:
//! the 50 x 30 mm UCS block 375 specimen particles, the D = 50 mm disc 481), CPU
//! reference, each run a second or a few:
//!
//! - any one of `run.end_time`, `run.end_strain`, `run.stop_after_peak_fraction`
//!   is enough; the time cap derived from the loading where no end time is
//!   given is the analytic time of the ramped platens to the strain;
//! - a case with only `run.end_strain` runs, and stops at that strain;
//! - a damage run cut off before its peak reports `strength_reached: false`
//!   and no strength key in summary.json, and says so in its run line;
//! - `rocksph check` warns when the end time comes before 1 % strain;
//! - the progress estimate's predicted total steps (`driver::eta::predict`,
//!   replayed over the run's history rows) is within 2x of the steps the run
//!   took.

mod common;

use common::{case, run_cpu, scratch_dir};
use rocksph::case::{CapSource, Case};
use rocksph::driver::eta::{predict, PeakState, Phase, StopCriteria};
use std::path::PathBuf;
use std::process::{Command, Output};

const UCS: &str = include_str!("../cases/ucs-2d.json");
const BIN: &str = env!("CARGO_BIN_EXE_rocksph");

fn case_error(json: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match Case::from_json(json, &sets) {
        Ok(_) => panic!("expected {sets:?} to be refused"),
        Err(e) => e.to_string(),
    }
}

/// The coarse UCS block at 10 /s (v0 = 0.15 m/s over L = 30 mm), no snapshots.
const COARSE: [&str; 3] = [
    "particles.spacing=2e-3",
    "output.vtk_every=0",
    "output.history_every=10",
];

fn coarse_ucs(extra: &[&str]) -> Case {
    let mut sets = COARSE.to_vec();
    sets.extend_from_slice(extra);
    case(UCS, &sets)
}

/// Which run limits are enough, and the derived time cap against the ramp
/// written out: each platen travels `ε L / 2`; with v0 = 0.15 m/s, t0 = 5e-5 s
/// and L = 0.03 m, ε = 0.4 % is past the ramp (`s/v0 + t0/2` = 4.25e-4 s) and
/// ε = 1e-4 within it (`sqrt(2 s t0 / v0)` = 3.16e-5 s). Exact up to rounding.
#[test]
fn any_one_run_limit_is_enough_and_the_cap_is_derived_from_the_loading() {
    let strain = coarse_ucs(&["run.end_time=null", "run.end_strain=0.004"]);
    let cap = strain.time_cap().expect("a derived cap");
    assert_eq!(cap.source, CapSource::EndStrain);
    let want = 0.004 * 0.03 / 2.0 / 0.15 + 0.5 * 5e-5;
    assert!((cap.seconds / want - 1.0).abs() < 1e-12, "{}", cap.seconds);
    let s: f64 = 1e-4 * 0.03 / 2.0;
    let within = (2.0 * s * 5e-5 / 0.15).sqrt();
    assert!((strain.time_to_strain(1e-4).unwrap() / within - 1.0).abs() < 1e-12);

    let post_peak = coarse_ucs(&["run.end_time=null"]);
    let cap = post_peak.time_cap().expect("a derived cap");
    assert_eq!(cap.source, CapSource::PeakStrainBound(0.01));
    assert!((cap.seconds / (0.01 * 0.03 / 2.0 / 0.15 + 2.5e-5) - 1.0).abs() < 1e-12);

    let given = coarse_ucs(&["run.end_strain=0.004"]);
    assert_eq!(given.time_cap().unwrap().source, CapSource::EndTime);
    assert_eq!(given.end_time(), 2e-3);

    let e = case_error(
        UCS,
        &["run.end_time=null", "run.stop_after_peak_fraction=null"],
    );
    assert!(
        e.starts_with("run:")
            && e.contains("run.end_time")
            && e.contains("run.end_strain")
            && e.contains("run.stop_after_peak_fraction"),
        "{e}"
    );
    let plate = include_str!("../cases/elastic-plate-2d.json");
    let e = case_error(plate, &["run.end_time=null", "run.end_strain=0.01"]);
    assert!(
        e.starts_with("run.end_time:") && e.contains("clamped"),
        "{e}"
    );
    let e = case_error(UCS, &["run.end_time=null", "loading.v0=0"]);
    assert!(
        e.starts_with("run.end_time:") && e.contains("loading.v0 = 0"),
        "{e}"
    );
}

/// A case with only `run.end_strain` (no end time, no post-peak stop) runs and
/// stops by the end strain at the first history row at or past it; it stops
/// before the block's peak (at 0.22 % strain at 10 /s), so its summary says the
/// strength was not reached and names none.
#[test]
fn a_case_with_only_end_strain_runs() {
    let c = coarse_ucs(&[
        "run.end_time=null",
        "run.stop_after_peak_fraction=null",
        "run.end_strain=1e-3",
    ]);
    let r = run_cpu(&c);
    let s = &r.summary;
    assert_eq!(s.stop_reason, "end strain");
    let last = r.history.last().expect("rows");
    assert!(last.strain >= 1e-3 * (1.0 - 1e-9), "{}", last.strain);
    // The history row before the last was short of it (stopped at the first).
    let before = &r.history[r.history.len() - 2];
    assert!(before.strain < 1e-3, "{}", before.strain);
    assert_eq!(s.strength_reached, Some(false));
    assert_eq!(s.tensile_strength, None);
}

/// summary.json of a `rocksph run` as a map.
fn summary_json(dir: &std::path::Path) -> serde_json::Map<String, serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    match serde_json::from_str(&text).expect("summary.json is JSON") {
        serde_json::Value::Object(m) => m,
        other => panic!("summary.json is not an object: {other}"),
    }
}

fn rocksph(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("start the rocksph binary")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The coarse Brazilian disc (peak at t = 8.4e-5 s, 780 steps to 70 % after
/// it) cut off by its end time at 4e-5 s, before the peak: summary.json has
/// `strength_reached: false`, no `tensile_strength`, `peak_stress`,
/// `peak_force` or `peak_nominal_stress`, and the largest stress, force and
/// nominal stress under `max_stress_reached`, `max_force_reached` and
/// `max_nominal_stress_reached`; the run line says the strength was not reached.
/// The same disc run past its peak (end time 2e-3 s, stopped at 70 % after the
/// peak) has `strength_reached: true` and its tensile strength, so the keys
/// depend on the run and not on the scene.
#[test]
fn a_damage_run_cut_off_before_its_peak_reports_no_strength() {
    let case_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/brazilian-2d.json");
    let case_arg = case_path.to_string_lossy().into_owned();
    let run = |name: &str, end_time: &str| {
        let dir = scratch_dir("run_limits", name);
        let d = dir.to_string_lossy().into_owned();
        let end = format!("run.end_time={end_time}");
        let o = rocksph(&[
            "run",
            &case_arg,
            "--backend",
            "cpu",
            "--out",
            &d,
            "--set",
            "particles.spacing=2e-3",
            "--set",
            "output.vtk_every=0",
            "--set",
            &end,
        ]);
        assert!(o.status.success(), "run failed: {}", text(&o));
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            summary_json(&dir),
        )
    };
    let (line, s) = run("cut-off", "4e-5");
    assert_eq!(s["strength_reached"], serde_json::Value::Bool(false));
    assert_eq!(s["stop_reason"], "end time");
    for key in [
        "tensile_strength",
        "peak_stress",
        "peak_force",
        "peak_tensile_stress",
        "peak_nominal_stress",
    ] {
        assert!(!s.contains_key(key), "{key} in a cut-off summary: {s:?}");
    }
    assert!(s["max_stress_reached"].as_f64().is_some_and(|v| v > 0.0));
    assert!(s["max_force_reached"].as_f64().is_some_and(|v| v > 0.0));
    assert!(s["max_nominal_stress_reached"]
        .as_f64()
        .is_some_and(|v| v > 0.0));
    assert!(
        line.contains("strength not reached") && !line.contains("tensile strength"),
        "{line}"
    );
    let (line, s) = run("past-peak", "2e-3");
    assert_eq!(s["strength_reached"], serde_json::Value::Bool(true));
    assert!(s["tensile_strength"].as_f64().is_some_and(|v| v > 0.0));
    assert!(line.contains("tensile strength"), "{line}");
}

/// `rocksph check` warns when the end time comes before the loading reaches
/// 1 % strain (the Brazilian disc at 10 /s needs 1.025e-3 s: 5e-4 is short,
/// the shipped 2e-3 is not), and says where a derived end time comes from and
/// prints it (only the post-peak stop: the time to 1 %).
#[test]
fn check_warns_of_a_short_end_time_and_prints_a_derived_one() {
    let check = |sets: &[&str]| {
        let mut args = vec!["check", "cases/brazilian-2d.json"];
        for s in sets {
            args.push("--set");
            args.push(s);
        }
        let o = Command::new(BIN)
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("NODEVICE_SELECT", "1")
            .output()
            .expect("start rocksph");
        assert!(o.status.success(), "check failed: {}", text(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let short = check(&["run.end_time=5e-4"]);
    assert!(
        short.contains("warning: run.end_time = 5e-4 s is shorter than the 1.0250e-3 s"),
        "{short}"
    );
    let shipped = check(&[]);
    assert!(!shipped.contains("warning: run.end_time"), "{shipped}");
    let derived = check(&["run.end_time=null"]);
    assert!(
        derived.contains("end time           1.025000e-3 s (derived:"),
        "{derived}"
    );
    assert!(!derived.contains("warning: run.end_time"), "{derived}");
}

/// The progress estimate against the run it estimates: the Weibull m = 3 UCS
/// block at 10 /s (seed 1: peak at strain 5.6e-4 near step 755, stopped at 70 %
/// after it near step 870; a history row every 5 steps) with a strain cap of
/// 0.12 % (about twice the peak strain, as a user who expects the peak near
/// 0.06 % sets it) and the shipped case's end time of 2e-3 s (strain 1.3 %).
/// The predicted total steps,
/// `driver::eta::predict` replayed on the history rows with the Δt of each row,
/// is compared with the steps the run took:
/// - at 25 % and 50 % of the run (before the peak: the steps to the strain
///   cap) it is at least the actual count (an upper bound at a near-constant
///   Δt) and at most twice it;
/// - after the peak (the stress fallen halfway to 70 %), at every row before
///   the last (where the run stops and the estimate is trivially exact), it
///   extrapolates the fall and is within 2x too;
/// - the estimate to run.end_time that the progress line gave before (the same
///   Δt) is more than twice the actual count at 25 %, so the test tells them
///   apart.
///
/// The run is deterministic (f64, fixed seed), the estimate a pure function of
/// the rows: no timing enters.
#[test]
fn eta_predicts_the_steps_of_a_run_that_stops_after_its_peak() {
    let c = coarse_ucs(&[
        r#"heterogeneity={"kind":"weibull","shape":3,"seed":1}"#,
        "run.end_strain=0.0012",
        "output.history_every=5",
    ]);
    let r = run_cpu(&c);
    let actual = r.summary.steps;
    assert!(
        r.summary.stop_reason.contains("of the peak"),
        "{}",
        r.summary.stop_reason
    );
    let criteria = StopCriteria::of(&c);
    let at = |i: usize| {
        let row = &r.history[i];
        let peak = PeakState::of_rows(&r.history[..=i], 1.0);
        (row, predict(row.step, row.time, row.dt, &criteria, &peak))
    };
    let ratio = |p: u64| p as f64 / actual as f64;
    for frac in [0.25, 0.5] {
        let i = r
            .history
            .iter()
            .rposition(|h| h.step as f64 <= frac * actual as f64)
            .expect("a row");
        let (row, p) = at(i);
        eprintln!(
            "at step {} ({frac}): predicted {} of {actual} ({:.3}x), {:?}",
            row.step,
            p.total_steps,
            ratio(p.total_steps),
            p.phase
        );
        assert!(matches!(p.phase, Phase::ToCap { .. }), "{:?}", p.phase);
        assert!(
            p.total_steps >= actual && ratio(p.total_steps) <= 2.0,
            "at {frac} of the run: predicted {} of {actual}",
            p.total_steps
        );
        if frac == 0.25 {
            let to_end_time = row.step as f64 + (c.end_time() - row.time) / row.dt;
            assert!(
                to_end_time / actual as f64 > 2.0,
                "the end-time estimate {to_end_time} is within 2x: the test does not tell them apart"
            );
        }
    }
    let after: Vec<(u64, u64)> = (0..r.history.len() - 1)
        .map(at)
        .filter(|(_, p)| matches!(p.phase, Phase::AfterPeak { .. }))
        .map(|(row, p)| (row.step, p.total_steps))
        .collect();
    eprintln!("after the peak (step, predicted total) of {actual}: {after:?}");
    assert!(!after.is_empty(), "no row past the peak");
    for (step, total) in after {
        assert!(
            (0.5..=2.0).contains(&ratio(total)),
            "at step {step} after the peak: predicted {total} of {actual}"
        );
    }
}
