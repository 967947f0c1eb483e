//! `rocksph sweep` (issue 6 item 3): the strain-rate sweep as a user runs it,
//! on a coarse Weibull Brazilian disc (cases/brazilian-2d-weibull-m5.json at
//! dx = 2 mm: 489 particles, a few hundred steps per rate) on the CPU reference.
//! What is checked is the sweep's bookkeeping (each rate's v0 and end time, the
//! DIFs as ratios to the reference run, reading back, resuming, refusing a
//! changed case); the physics of the runs is the damage model's (tests/
//! damage_runs.rs), and the rate effect itself is asserted there.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_rocksph");

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn case_path() -> String {
    case_file("brazilian-2d-weibull-m5.json")
}

fn case_file(name: &str) -> String {
    format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn sweep(out: &Path, extra: &[&str]) -> Output {
    sweep_of(&case_path(), "50,120", out, extra)
}

/// `rocksph sweep CASE --rates RATES --backend cpu` at dx = 2 mm (unless `extra`
/// sets it again), with checkpoints every 100 steps.
fn sweep_of(case: &str, rates: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep".to_string(),
        case.to_string(),
        "--rates".into(),
        rates.into(),
        "--backend".into(),
        "cpu".into(),
        "--out".into(),
        out.display().to_string(),
        "--set".into(),
        "particles.spacing=2e-3".into(),
        "--set".into(),
        "output.checkpoint_every=100".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    Command::new(BIN)
        .args(&args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("run rocksph")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The csv's rows (after the units comment and the header), by column name.
fn csv_rows(out: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let t = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
    let mut lines = t.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{k} = {}", row[k]))
}

fn summary_field(dir: &Path, key: &str) -> f64 {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
            .expect("json");
    s[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} in {}", dir.display()))
}

/// One sweep, then: the table against the runs' own summaries, reading back
/// without running, resuming a rate from its checkpoint to the same result, and
/// refusing a changed case.
#[test]
fn sweep_runs_reads_back_resumes_and_refuses_a_changed_case() {
    let out = scratch("brazilian");
    let o = sweep(&out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["sweep.csv", "sweep.md", "sweep.png"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let rows = csv_rows(&out);
    assert_eq!(rows.len(), 2);
    // v0 = rate D / 2 with D = 50 mm; DIF = strength / strength at 50 /s.
    for (row, rate) in rows.iter().zip([50.0, 120.0]) {
        assert_eq!(num(row, "rate"), rate);
        assert!((num(row, "v0") / (0.5 * rate * 0.05) - 1.0).abs() < 1e-5);
        let dir = out.join(format!("rate-{rate}"));
        let st = summary_field(&dir, "tensile_strength");
        assert!(
            (num(row, "strength") / st - 1.0).abs() < 1e-5,
            "strength vs summary"
        );
        let p = summary_field(&dir, "pressure_at_peak");
        assert!((num(row, "pressure_at_peak") / p - 1.0).abs() < 1e-5);
    }
    assert_eq!(num(&rows[0], "dif_strength"), 1.0);
    let want = num(&rows[1], "strength") / num(&rows[0], "strength");
    assert!((num(&rows[1], "dif_strength") / want - 1.0).abs() < 1e-5);
    let first_strength = num(&rows[1], "strength");

    // Read back: both rates are done, nothing runs.
    let o = sweep(&out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        text(&o).matches("done earlier, read back").count(),
        2,
        "{}",
        text(&o)
    );

    // Resume: the 120 /s run loses its summary (as if killed after its last
    // checkpoint); the sweep continues it from the checkpoint, and the CPU
    // reference is deterministic, so the strength is the same to print precision.
    let dir = out.join("rate-120");
    assert!(dir.join("checkpoint.bin").exists(), "no checkpoint written");
    std::fs::remove_file(dir.join("summary.json")).expect("remove summary");
    let o = sweep(&out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("continuing from its checkpoint"),
        "{}",
        text(&o)
    );
    let again = num(&csv_rows(&out)[1], "strength");
    assert!(
        (again / first_strength - 1.0).abs() < 1e-6,
        "resumed {again} vs {first_strength}"
    );

    // A changed case is refused, naming the folder.
    let o = sweep(&out, &["--set", "heterogeneity.seed=2"]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("holds a run of a different case"),
        "{}",
        text(&o)
    );
}

/// Bad sweep arguments: one line naming the flag.
#[test]
fn bad_rates_are_named() {
    let out = scratch("bad");
    for (rates, want) in [("0,10", "--rates"), ("10,10", "given twice")] {
        let o = Command::new(BIN)
            .args(["sweep", &case_path(), "--rates", rates, "--out"])
            .arg(&out)
            .output()
            .expect("run");
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(want), "{rates}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
}

/// A direct-tension sweep (cases/tension-2d.json at dx = 1 mm, 240 particles,
/// 1 and 10 /s, a few seconds): the strength column is each run's
/// `peak_tensile_stress` (positive), not its `peak_stress` (negative in
/// tension), the table names it, and `rocksph plot` of a rate's folder titles the
/// curves with the peak tensile stress and draws tension positive.
#[test]
fn direct_tension_sweep_reports_the_peak_tensile_stress() {
    let out = scratch("tension");
    let o = sweep_of(
        &case_file("tension-2d.json"),
        "1,10",
        &out,
        &["--set", "particles.spacing=1e-3"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let rows = csv_rows(&out);
    assert_eq!(rows.len(), 2);
    for (row, rate) in rows.iter().zip([1.0, 10.0]) {
        let dir = out.join(format!("rate-{rate}"));
        let tensile = summary_field(&dir, "peak_tensile_stress");
        assert!(summary_field(&dir, "peak_stress") < 0.0 && tensile > 0.0);
        assert!(
            (num(row, "strength") / tensile - 1.0).abs() < 1e-5,
            "{rate} /s: strength {} against peak_tensile_stress {tensile}",
            row["strength"]
        );
    }
    let want = num(&rows[1], "strength") / num(&rows[0], "strength");
    assert!((num(&rows[1], "dif_strength") / want - 1.0).abs() < 1e-5);
    let md = std::fs::read_to_string(out.join("sweep.md")).expect("sweep.md");
    assert!(
        md.contains("direct tensile strength (peak tensile stress)"),
        "{md}"
    );

    let dir = out.join("rate-1");
    let o = Command::new(BIN)
        .args(["plot", &dir.display().to_string(), "--format", "svg"])
        .output()
        .expect("run rocksph plot");
    assert!(o.status.success(), "{}", text(&o));
    let svg = std::fs::read_to_string(dir.join("plots/curves.svg")).expect("curves.svg");
    let peak = format!(
        "peak tensile stress {:.2} MPa",
        summary_field(&dir, "peak_tensile_stress") / 1e6
    );
    assert!(svg.contains(&peak), "title: {peak}");
    assert!(svg.contains("tension positive"), "stress axis");
    assert!(svg.contains("nominal axial extension"), "strain axis");
}

/// `--seeds 1,2`: each seed's sweep in its own folder, and seeds.csv (units in
/// its header) holding, per rate, the mean and sample standard deviation of
/// the seeds' strengths and DIFs as their own sweep.csv files give them (the
/// fold checked against the runs it folds, not against a stored number); the
/// two seeds draw different specimens (different strengths). A homogeneous case
/// is refused: every seed would run the same specimen.
#[test]
fn sweep_over_seeds_reports_the_mean_and_spread() {
    let out = scratch("seeds");
    let o = sweep(&out, &["--seeds", "1,2"]);
    assert!(o.status.success(), "{}", text(&o));
    let s1 = csv_rows(&out.join("seed-1"));
    let s2 = csv_rows(&out.join("seed-2"));
    let t = std::fs::read_to_string(out.join("seeds.csv")).expect("seeds.csv");
    assert!(t.starts_with("# rate 1/s, n 1"), "{t}");
    let mut lines = t.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 2, "{t}");
    let col = |name: &str| head.iter().position(|h| *h == name).expect(name);
    for (k, r) in rows.iter().enumerate() {
        let (a, b) = (num(&s1[k], "strength"), num(&s2[k], "strength"));
        assert!(a != b, "seeds 1 and 2 gave the same strength {a}");
        let mean = 0.5 * (a + b);
        let sd = (a - b).abs() / 2f64.sqrt();
        assert!(
            (r[col("strength_mean")] / mean - 1.0).abs() < 1e-5,
            "{r:?} against {a}, {b}"
        );
        assert!(
            (r[col("strength_sd")] / sd - 1.0).abs() < 1e-5,
            "{r:?} against {a}, {b}"
        );
        let (da, db) = (num(&s1[k], "dif_strength"), num(&s2[k], "dif_strength"));
        assert!((r[col("dif_mean")] - 0.5 * (da + db)).abs() < 1e-5, "{r:?}");
        assert_eq!(r[col("n")], 2.0);
    }
    assert!(out.join("seeds.md").exists());
    let o = sweep_of(
        &case_file("brazilian-2d.json"),
        "120",
        &scratch("seeds-homogeneous"),
        &["--seeds", "1,2"],
    );
    assert!(!o.status.success());
    assert!(
        text(&o).contains("heterogeneity.kind \"none\""),
        "{}",
        text(&o)
    );
}
