//! The `rocksph` binary as a user meets it (DESIGN.md "Interfaces"): bad input
//! gives a non-zero exit and one line on stderr naming the field and what is
//! allowed, never a panic or a backtrace; `rocksph check` accepts every case in
//! `cases/` and prints the particle count; `rocksph run` with no case on the CPU
//! backend writes `history.csv`, `summary.json` and `vtk/` with a `.pvd`, and
//! splits the default disc; an elastic scene reports no strength.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rocksph");

/// A valid small case; the bad-input tests each break one thing in it.
const GOOD: &str = r#"{
  "name": "cli-test",
  "dimension": "2d-plane-stress",
  "geometry": { "shape": "box", "size": [0.01, 0.006] },
  "particles": { "spacing": 5.0e-4, "h_over_dx": 1.0 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.1 },
  "run": { "end_time": 1.0e-6 }
}"#;

/// A fresh, empty folder under Cargo's per-test scratch space.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

/// Write `json` as a case file in a scratch folder of its own.
fn case_file(name: &str, json: &str) -> PathBuf {
    let path = scratch(name).join("case.json");
    std::fs::write(&path, json).expect("write case file");
    path
}

/// Run the binary with a backtrace requested, so a panic would show one.
fn rocksph(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .env("NODEVICE_SELECT", "1")
        .output()
        .expect("start the rocksph binary")
}

/// Assert a failed run with exactly one line on stderr, no panic or backtrace,
/// containing each of `needles` (the field's name and the allowed values).
fn expect_one_line_error(out: &Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !out.status.success(),
        "expected failure, got success; stderr: {stderr}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "panic or backtrace: {stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected, got: {stderr}");
    assert!(lines[0].starts_with("error: "), "error line: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks '{n}': {stderr}");
    }
    stderr
}

/// Check a case text; expect a one-line error containing `needles`.
fn check_fails(name: &str, json: &str, needles: &[&str]) -> String {
    let path = case_file(name, json);
    let p = path.to_string_lossy().into_owned();
    expect_one_line_error(&rocksph(&["check", &p]), needles)
}

/// The good case passes `check`, so each failure below is caused by its one edit.
#[test]
fn good_case_passes_check() {
    let path = case_file("good", GOOD);
    let out = rocksph(&["check", &path.to_string_lossy()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A missing required field (top level and nested) is named.
#[test]
fn missing_required_field() {
    let top = GOOD.replace(
        r#""particles": { "spacing": 5.0e-4, "h_over_dx": 1.0 },"#,
        "",
    );
    check_fails("missing-top", &top, &["missing field", "particles"]);
    let nested = GOOD.replace(r#""spacing": 5.0e-4, "#, "");
    check_fails(
        "missing-nested",
        &nested,
        &["particles", "missing field `spacing`"],
    );
}

/// An unknown field is named, with the list of fields allowed there.
#[test]
fn unknown_field() {
    let top = GOOD.replace(r#""name""#, r#""colour": "red", "name""#);
    check_fails(
        "unknown-top",
        &top,
        &["colour", "unknown field", "expected"],
    );
    let nested = GOOD.replace(r#""h_over_dx": 1.0"#, r#""h_over_dx": 1.0, "hdx": 1.2"#);
    check_fails(
        "unknown-nested",
        &nested,
        &["particles.hdx", "unknown field", "spacing", "h_over_dx"],
    );
}

/// Negative and zero spacings are rejected with the open range (0, +inf).
#[test]
fn negative_and_zero_spacing() {
    for (name, v) in [("neg-spacing", "-5.0e-4"), ("zero-spacing", "0")] {
        let json = GOOD.replace("5.0e-4", v);
        check_fails(
            name,
            &json,
            &["particles.spacing", "allowed range (0, +inf)"],
        );
    }
}

/// `h_over_dx` outside [0.8, 2] is rejected, on both sides.
#[test]
fn h_over_dx_out_of_range() {
    for (name, v) in [("hdx-high", "3.0"), ("hdx-low", "0.5")] {
        let json = GOOD.replace(r#""h_over_dx": 1.0"#, &format!(r#""h_over_dx": {v}"#));
        check_fails(name, &json, &["particles.h_over_dx", "[0.8, 2]"]);
    }
}

/// Non-finite numbers: `1e999` in the file (JSON has no infinity, serde_json
/// says "out of range": the message shows the field it sits in) and `nan`/`inf`
/// through `--set`.
#[test]
fn non_finite_numbers() {
    let json = GOOD.replace("5.0e-4", "1e999");
    check_fails("inf-json", &json, &["spacing", "1e999", "finite"]);
    let path = case_file("nan-set", GOOD);
    let p = path.to_string_lossy().into_owned();
    for v in ["nan", "inf", "-inf"] {
        let set = format!("particles.spacing={v}");
        let out = rocksph(&["check", &p, "--set", &set]);
        expect_one_line_error(
            &out,
            &["particles.spacing", "not a finite number", "allowed"],
        );
    }
}

/// An empty geometry (`"size": []`) names the field and how many sizes it takes.
#[test]
fn empty_geometry() {
    let json = GOOD.replace("[0.01, 0.006]", "[]");
    check_fails(
        "empty-size",
        &json,
        &["geometry.size", "takes 2 sizes", "got 0"],
    );
}

/// A file that does not exist, a folder, and text that is not JSON.
#[test]
fn unreadable_files() {
    let dir = scratch("unreadable");
    let missing = dir.join("no-such-case.json");
    let m = missing.to_string_lossy().into_owned();
    expect_one_line_error(
        &rocksph(&["check", &m]),
        &["cannot read case file", "no-such-case.json"],
    );
    expect_one_line_error(
        &rocksph(&[
            "run",
            &m,
            "--backend",
            "cpu",
            "--out",
            &dir.to_string_lossy(),
        ]),
        &["cannot read case file", "no-such-case.json"],
    );
    expect_one_line_error(
        &rocksph(&["check", &dir.to_string_lossy()]),
        &["cannot read case file"],
    );
    check_fails("not-json", "{\"name\": ", &["not valid JSON", "line"]);
}

/// Malformed `--set` arguments say what form is expected.
#[test]
fn malformed_set() {
    let path = case_file("bad-set", GOOD);
    let p = path.to_string_lossy().into_owned();
    for (arg, needle) in [
        ("particlesspacing", "expected PATH=VALUE"),
        ("=3", "empty PATH"),
        ("geometry.size.7=1", "out of range"),
    ] {
        expect_one_line_error(&rocksph(&["check", &p, "--set", arg]), &[arg, needle]);
    }
    // A well-formed --set with a bad value is caught by validation, in `run` too.
    let out_dir = scratch("bad-set-run");
    expect_one_line_error(
        &rocksph(&[
            "run",
            "--backend",
            "cpu",
            "--out",
            &out_dir.to_string_lossy(),
            "--set",
            "particles.h_over_dx=5",
        ]),
        &["particles.h_over_dx", "[0.8, 2]"],
    );
    assert!(
        !out_dir.join("history.csv").exists(),
        "no output for a bad case"
    );
}

/// Every shipped case in `cases/` validates and `check` prints its particle count.
#[test]
fn check_every_shipped_case() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("cases/ folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no cases in {}", dir.display());
    for f in files {
        let out = rocksph(&["check", &f.to_string_lossy()]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let count: usize = stdout
            .lines()
            .find_map(|l| {
                let l = l.trim_start();
                l.strip_prefix("particles")
                    .and_then(|r| r.split_whitespace().next())
                    .and_then(|n| n.parse().ok())
            })
            .unwrap_or_else(|| panic!("{}: no particle count in:\n{stdout}", f.display()));
        assert!(count > 0, "{}: zero particles", f.display());
    }
}

/// The range of the embedded default disc's tensile strength 2P/(πDt), Pa:
/// the smallest and largest over microstructure seeds 1-5 at its own spacing
/// (dx = 1 mm) and rate (10 /s), CPU reference, VALIDATION.md "The embedded
/// default disc" (6.904-9.550 MPa, 8.03 ± 1.12 MPa).
const DEFAULT_DISC_STRENGTH_RANGE: [f64; 2] = [6.904e6, 9.550e6];

/// `rocksph run` with no case (the embedded default, the heterogeneous UTSS
/// damage disc that splits) on the CPU backend: once, about 5 s on one core.
///
/// Checks, against the output folder (DESIGN.md "Output folder"):
/// - history.csv with its header, summary.json with the listed keys, vtk/*.vtu
///   with a .pvd naming them;
/// - the run stopped after its peak (the post-peak criterion), its
///   `tensile_strength` lies inside the range measured over seeds 1-5
///   (VALIDATION.md "The embedded default disc"; the default is seed 1, one of
///   them: the bound catches a change of the physics or of the scene that moves
///   the strength by more than the seed-to-seed scatter), and the run line
///   prints it and the failed count;
/// - particles failed, and a crack splits the disc along the loaded diameter: in
///   the last snapshot, every 2 mm band across the central 60 % of the vertical
///   diameter (|y0| < 15 mm, y0 the reference position) holds a failed
///   specimen particle (D = 1) within 0.3 R = 7.5 mm of it (seeds 1-5 all pass
///   this; an intact or a locally crushed disc does not).
#[test]
fn run_default_case_on_cpu_splits_the_disc() {
    let out_dir = scratch("default-run");
    let out = rocksph(&[
        "run",
        "--backend",
        "cpu",
        "--out",
        &out_dir.to_string_lossy(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);

    let history = std::fs::read_to_string(out_dir.join("history.csv")).expect("history.csv");
    let header = history
        .lines()
        .find(|l| !l.starts_with('#'))
        .expect("header row");
    assert!(
        header.starts_with("step,time,dt,disp_top,disp_bottom,force_top,force_bottom,stress_top,stress_bottom,stress_avg,strain,mean_pressure,damaged,failed,kinetic_energy,internal_energy,boundary_work"),
        "header: {header}"
    );
    assert!(history.lines().count() > 3, "rows written");
    let rows = rocksph::output::history::read(&out_dir.join("history.csv")).expect("rows");
    let failed_at_end = rows.last().expect("a row").failed;

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).expect("summary.json"))
            .expect("summary.json is JSON");
    for key in [
        "case",
        "backend",
        "adapter",
        "particles",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
        "peak_stress",
        "strain_at_peak",
        "tensile_strength",
        "failed_at_peak",
        "materials",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks '{key}'");
    }
    assert_eq!(summary["backend"], "cpu");
    assert_eq!(summary["case"], "default-brazilian-2d");
    assert!(
        summary["stop_reason"]
            .as_str()
            .is_some_and(|r| r.contains("of the peak")),
        "stopped after the peak: {summary}"
    );
    let sigma_t = summary["tensile_strength"].as_f64().expect("a number");
    let [lo, hi] = DEFAULT_DISC_STRENGTH_RANGE;
    assert!(
        (lo..=hi).contains(&sigma_t),
        "tensile strength {sigma_t:.4e} Pa outside the seeds' range [{lo:.4e}, {hi:.4e}]"
    );
    assert!(summary["failed_at_peak"].as_u64().unwrap_or(0) > 0);
    assert!(
        failed_at_end > 0 && failed_at_end >= summary["failed_at_peak"].as_u64().unwrap_or(0),
        "failed at the end: {failed_at_end}"
    );
    let specimen = summary["specimen_particles"].as_u64().expect("a count");
    assert!(
        stdout.contains(&format!("tensile strength 2P/(πDt) {sigma_t:.4e} Pa"))
            && stdout.contains(&format!(
                "{failed_at_end} of {specimen} specimen particles failed"
            )),
        "{stdout}"
    );

    let vtk = out_dir.join("vtk");
    let names: Vec<String> = std::fs::read_dir(&vtk)
        .expect("vtk folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let vtus: Vec<&String> = names.iter().filter(|n| n.ends_with(".vtu")).collect();
    assert!(vtus.len() >= 2, "snapshots: {names:?}");
    let pvd = std::fs::read_to_string(vtk.join("default-brazilian-2d.pvd")).expect("the .pvd");
    assert!(pvd.contains("type=\"Collection\""));
    for v in vtus {
        assert!(pvd.contains(&format!("file=\"{v}\"")), "{v} not in .pvd");
    }

    // The crack, from the last snapshot's reference positions.
    let steps = summary["steps"].as_u64().expect("steps");
    let last = rocksph::tools::plot::read_snapshot(&vtk.join(format!("snapshot_{steps:08}.vtu")))
        .expect("the last snapshot");
    let x0 = last.x0.as_ref().expect("the snapshot has the displacement");
    let radius: f64 = 0.025;
    let band = 2.0e-3;
    let bands = (2.0 * 0.6 * radius / band).round() as usize;
    let mut cracked = vec![false; bands];
    for (i, p) in x0.iter().enumerate() {
        let y = p[1] + 0.6 * radius;
        if last.group[i] == 0 && last.damage[i] >= 1.0 && p[0].abs() < 0.3 * radius && y >= 0.0 {
            if let Some(c) = cracked.get_mut((y / band) as usize) {
                *c = true;
            }
        }
    }
    let intact: Vec<f64> = (0..bands)
        .filter(|k| !cracked[*k])
        .map(|k| (k as f64 * band - 0.6 * radius) * 1e3)
        .collect();
    assert!(
        intact.is_empty(),
        "no failed particle near the loaded diameter in the bands from y0 = {intact:?} mm"
    );
}

/// The embedded default disc is the calibrated dx = 1 mm N1-2 disc
/// (cases/brazilian-2d-n1-2-calibrated-dx1mm.json) in everything but its name,
/// its description and `output.vtk_every`, so that its mineral strengths keep
/// the calibration they were measured with (compared: the two case files as
/// parsed, field by field; no tolerance).
#[test]
fn default_case_is_the_calibrated_disc() {
    let strip = |json: &str| {
        let mut v: serde_json::Value = serde_json::from_str(json).expect("a case file");
        let o = v.as_object_mut().expect("an object");
        for k in ["name", "description"] {
            o.remove(k);
        }
        o["output"]
            .as_object_mut()
            .expect("output")
            .remove("vtk_every");
        v
    };
    let calibrated = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/brazilian-2d-n1-2-calibrated-dx1mm.json"),
    )
    .expect("the calibrated disc");
    assert_eq!(
        strip(rocksph::case::DEFAULT_CASE),
        strip(&calibrated),
        "the default disc and the calibrated dx = 1 mm disc differ"
    );
}

/// Every key of `v`, nested ones included, that names a strength.
fn strength_keys(v: &serde_json::Value) -> Vec<String> {
    match v {
        serde_json::Value::Object(m) => m
            .iter()
            .flat_map(|(k, x)| {
                let mut ks = strength_keys(x);
                if k.to_ascii_lowercase().contains("strength") {
                    ks.push(k.clone());
                }
                ks
            })
            .collect(),
        serde_json::Value::Array(a) => a.iter().flat_map(strength_keys).collect(),
        _ => Vec::new(),
    }
}

/// A scene whose material cannot fail (elastic) reports no strength: its
/// summary.json has no key naming one, and its run line never says "strength".
/// The elastic disc (cases/brazilian-2d-elastic.json at dx = 1 mm, 697
/// particles, about a second) reports its peak force and the nominal stress
/// 2P/(πDt) (summary.json `peak_nominal_stress`, checked against 2 P_max/(π D t)
/// from its own `peak_force`, D = 30 mm, t = 1 m, to round-off); the elastic
/// block (`GOOD`, a few steps) its peak platen stress.
#[test]
fn elastic_scenes_report_no_strength() {
    let disc = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/brazilian-2d-elastic.json");
    let block = case_file("elastic-block", GOOD);
    for (name, case, sets) in [
        (
            "elastic-disc",
            disc,
            &["--set", "particles.spacing=1e-3"][..],
        ),
        ("elastic-block-run", block, &[][..]),
    ] {
        let out_dir = scratch(name);
        let mut args = vec![
            "run".to_string(),
            case.to_string_lossy().into_owned(),
            "--backend".into(),
            "cpu".into(),
            "--out".into(),
            out_dir.to_string_lossy().into_owned(),
        ];
        args.extend(sets.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = rocksph(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
        )
        .expect("summary.json parses");
        assert!(
            strength_keys(&summary).is_empty(),
            "{name}: strength keys {:?}",
            strength_keys(&summary)
        );
        assert!(
            !stdout.to_ascii_lowercase().contains("strength"),
            "{name}: {stdout}"
        );
        let force = summary["peak_force"].as_f64().expect("peak_force");
        assert!(
            force > 0.0 && stdout.contains(&format!("peak force {force:.4e} N")),
            "{name}: {stdout}"
        );
        if name == "elastic-disc" {
            let nominal = summary["peak_nominal_stress"]
                .as_f64()
                .expect("an elastic disc has peak_nominal_stress");
            let want = 2.0 * force / (std::f64::consts::PI * 0.03 * 1.0);
            assert!((nominal / want - 1.0).abs() < 1e-12, "{nominal} vs {want}");
            assert!(
                stdout.contains(&format!("nominal stress 2P/(πDt) {nominal:.4e} Pa")),
                "{stdout}"
            );
        } else {
            let stress = summary["peak_stress"].as_f64().expect("peak_stress");
            assert!(summary.get("peak_nominal_stress").is_none());
            assert!(
                stdout.contains(&format!("peak platen stress {stress:.4e} Pa")),
                "{stdout}"
            );
        }
    }
}

/// Run `rocksph bench --backend cpu ARGS --json FILE` in a scratch folder named
/// `name`; the parsed JSON and the standard output.
fn bench_json_and_stdout(name: &str, args: &[&str]) -> (serde_json::Value, String) {
    let dir = scratch(name);
    let json = dir.join("bench.json");
    let json_arg = json.to_string_lossy();
    let mut all = vec!["bench", "--backend", "cpu"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--json", &json_arg]);
    let out = rocksph(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = serde_json::from_slice(&std::fs::read(&json).expect("bench.json")).expect("JSON");
    (report, String::from_utf8_lossy(&out.stdout).into_owned())
}

fn bench_json(name: &str, args: &[&str]) -> serde_json::Value {
    bench_json_and_stdout(name, args).0
}

/// `rocksph bench --features --repeat 2` runs the 2-D feature matrix twice and
/// writes every round's rows and one summary row per scene with its per-round
/// ratios to the elastic scene (exactly 1 for the elastic scene itself). No
/// timing is asserted.
#[test]
fn bench_features_repeat_summarises_rounds() {
    let report = bench_json(
        "bench-features",
        &["--features", "--dims", "2", "--steps", "1", "--repeat", "2"],
    );
    let rows = report["rows"].as_array().expect("rows");
    let features = report["features"].as_array().expect("features");
    assert_eq!(rows.len(), 2 * features.len(), "two rounds of every scene");
    assert!(features.len() >= 6, "{} scenes", features.len());
    for round in [0, 1] {
        assert!(rows
            .iter()
            .any(|r| r["round"] == round && r["scene"] == "2d-elastic"));
    }
    for f in features {
        assert_eq!(f["rounds"], 2, "{f}");
        assert!(f["wall_ratio"]["median"].as_f64().is_some_and(|v| v > 0.0));
    }
    let elastic = features
        .iter()
        .find(|f| f["scene"] == "2d-elastic")
        .expect("baseline");
    assert_eq!(elastic["wall_ratio"]["median"].as_f64(), Some(1.0));
    // Out-of-range repeat counts are refused by the argument parser.
    let bad = rocksph(&["bench", "--repeat", "0"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--repeat"));
}

/// `rocksph bench --backend cpu` runs the 2-D ladder (one timed step each, to
/// keep the suite fast) and writes JSON with one row per size, work counts, pass
/// times and the scaling between sizes. No timing is asserted.
#[test]
fn bench_writes_json_rows() {
    let (report, stdout) = bench_json_and_stdout("bench", &["--dims", "2", "--steps", "1"]);
    assert!(
        stdout.contains("particles") && stdout.contains("exponent"),
        "{stdout}"
    );
    let rows = report["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 3, "three 2-D sizes");
    let mut last = 0;
    for r in rows {
        let n = r["particles"].as_u64().expect("particles");
        assert!(n > last, "sizes grow");
        last = n;
        assert_eq!(r["backend"], "cpu");
        assert!(r["particle_steps_per_second"]
            .as_f64()
            .is_some_and(|v| v > 0.0));
        assert!(r["mean_neighbours"].as_f64().is_some_and(|v| v > 1.0));
        assert!(r["candidates_per_particle"].as_f64().is_some());
        assert!(r["passes"].as_array().is_some_and(|p| !p.is_empty()));
    }
    assert_eq!(report["scaling"].as_array().map(|s| s.len()), Some(2));
    assert!(report["machine"].is_string() && report["date"].is_string());
}

/// `rocksph run`'s summary line names a direct-tension run's strength for what
/// it is: the peak tensile stress (the largest −stress_avg of the bonded
/// platens), not the Brazilian "tensile strength" 2 P/(π D t). The shipped
/// tension case (cases/tension-2d.json) coarsened to dx = 1 mm (240 particles,
/// about 2300 steps to its post-peak stop, about a second on the CPU); the
/// printed value is summary.json's `peak_tensile_stress`.
#[test]
fn run_names_a_direct_tension_peak_the_peak_tensile_stress() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/tension-2d.json");
    let out_dir = scratch("tension-run");
    let out = rocksph(&[
        "run",
        &case.to_string_lossy(),
        "--backend",
        "cpu",
        "--force",
        "--out",
        &out_dir.to_string_lossy(),
        "--set",
        "particles.spacing=1e-3",
        "--set",
        "output.vtk_every=0",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
    )
    .expect("summary.json parses");
    let peak = summary["peak_tensile_stress"]
        .as_f64()
        .expect("a direct-tension summary has peak_tensile_stress");
    assert!(
        stdout.contains(&format!("peak tensile stress {peak:.4e} Pa")),
        "{stdout}"
    );
    assert!(!stdout.contains("tensile strength"), "{stdout}");
}
