//! The convergence study (issue 6): a small study that must show convergence,
//! the oscillating plate of Gray, Monaghan & Swift (2001) against thin-plate
//! theory at a coarse size, its clamp on the GPU path against the CPU
//! reference, and the validation of the new case fields.

mod common;
mod gpu_common;

use common::{case, case_file};
use rocksph::case::KernelCorrection;
use rocksph::state::{Scene, SolverError, Stepper};
use rocksph::tools::study::benchmarks::{self, Benchmark};
use rocksph::tools::study::convergence::{self as cv, StudyBackend, StudyOptions};

fn cpu(s: &Scene) -> Result<Box<dyn Stepper>, SolverError> {
    Ok(Box::new(rocksph::cpu::CpuStepper::new(s)))
}

/// A small study: the 2-D plane-stress modulus block (cases/elastic-modulus-2d.json)
/// at dx = 2, 1.41, 1 mm (8 to 16 particles across), h/dx = 1, plain SPH,
/// against the analytic E = 75.2 GPa. Plain SPH, because with the kernel
/// correction the modulus is already within 0.03 % at all three spacings (the
/// fit's noise floor; no order can be observed there). Measured: errors 5.04,
/// 2.93, 1.19 %, order p = 2.08. Asserted: p > 0 (the issue's criterion) with
/// errors falling at each refinement, and the finest error below 1.5 % (the
/// measured 1.19 % with a margin of a quarter; the CPU path is deterministic, so
/// only a change of the physics moves it). The outputs are written and read back.
#[test]
fn modulus_study_converges() {
    let c = case(&case_file("elastic-modulus-2d.json"), &[]);
    assert_eq!(Benchmark::infer(&c), Some(Benchmark::Modulus));
    let opts = StudyOptions {
        benchmark: Benchmark::Modulus,
        spacings: cv::spacings_down_to(c.particles.spacing, 3),
        h_over_dx: vec![1.0],
        corrections: vec![KernelCorrection::None],
    };
    let backends = [StudyBackend {
        name: "cpu".into(),
        make: &cpu,
    }];
    let rows = cv::run_study(&c, &opts, &backends, |_| {}).expect("study");
    let errors: Vec<f64> = rows.iter().map(|r| r.error()).collect();
    let o = cv::orders(&rows);
    println!("errors {errors:?}, order {:.3}", o[0].order);
    assert_eq!(rows.len(), 3);
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(o[0].order > 0.0, "order {}", o[0].order);
    assert!(o[0].finest_error < 0.015, "finest {}", o[0].finest_error);
    let dir = std::env::temp_dir().join(format!("rocksph-study-{}", std::process::id()));
    let files = cv::write_outputs(&dir, Benchmark::Modulus, &c.name, &rows).expect("outputs");
    let text = std::fs::read_to_string(&files[0]).expect("csv");
    assert!(text.starts_with("# units: spacing [m], measured and analytic modulus [Pa]"));
    assert_eq!(text.lines().count(), 2 + 3);
    assert!(std::fs::metadata(&files[2]).expect("png").len() > 1000);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The oscillating plate (cases/elastic-plate-2d.json: L = 0.2 m, H = 0.02 m,
/// ρ = 1000, E = 2 MPa, ν = 0.3975, first mode kL = 1.875, tip speed 0.05 m/s,
/// tip amplitude about 2 mm = 0.1 H) at the coarse dx = H/5 = 4 mm, h/dx = 1,
/// kernel correction on, to 0.34 s (two zero crossings of the tip), against
/// the thin-plate period 2π/ω, ω² = E H² k⁴ / (12 ρ (1 − ν²)) = 0.2540 s.
/// Measured: 14.3 % long at H/5, 8.1 % at H/7 (order 1.7 between them:
/// resolution error of the bending stiffness through 5 to 7 particles, the
/// clamp included). Asserted: the period is long by 0 to 16 % (the measured
/// 14.3 % plus a margin of 1.7 points); a plane-stress plate modulus (+9 %), a
/// wrong mode or a loose clamp would fall outside. The tip amplitude must be
/// the small one intended (below 0.2 H).
#[test]
fn oscillating_plate_period() {
    let c = case(
        &case_file("elastic-plate-2d.json"),
        &["particles.spacing=0.004", "run.end_time=0.34"],
    );
    assert_eq!(Benchmark::infer(&c), Some(Benchmark::Plate));
    let p = benchmarks::plate(&cpu, &c).expect("plate");
    let rel = p.period / p.analytic_period - 1.0;
    println!(
        "plate H/5: period {:.5} s, analytic {:.5} s ({:+.2} %), tip amplitude {:.3e} m, {} steps",
        p.period,
        p.analytic_period,
        100.0 * rel,
        p.tip_amplitude,
        p.cost.steps
    );
    assert!((p.analytic_period - 0.2540).abs() < 1e-4);
    assert!(rel > 0.0 && rel < 0.16, "period error {rel}");
    assert!(
        p.tip_amplitude < 0.2 * 0.02,
        "amplitude {}",
        p.tip_amplitude
    );
}

/// The clamp and the mode-shaped start on the GPU path: 300 steps of the coarse
/// plate against the CPU reference, RMS relative differences per field and
/// history column below 5e-3 (the `rocksph compare` default: f32 against f64;
/// measured on lavapipe 2e-6 to 3e-6).
#[test]
fn gpu_plate_matches_cpu() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let c = case(
        &case_file("elastic-plate-2d.json"),
        &["particles.spacing=0.004"],
    );
    let r = rocksph::tools::compare::compare(&c, &ctx, 300, 0).expect("compare");
    println!("{}", rocksph::tools::compare::format(&r));
    assert!(r.worst_rms() < 5e-3, "worst RMS {}", r.worst_rms());
}

/// The clamp holds its columns still and the mode starts at zero at the clamp
/// face and at the tip speed at the free end (F(L)/F(L) = 1).
#[test]
fn clamp_and_mode_setup() {
    let c = case(&case_file("elastic-plate-2d.json"), &[]);
    let s = rocksph::setup::try_build(&c).expect("build");
    let (face, free) = c.clamp().expect("clamped");
    assert!((face + 0.09).abs() < 1e-12 && (free - 0.2).abs() < 1e-12);
    let clamped: Vec<usize> = (0..s.len()).filter(|&i| s.x0[i][0] < face).collect();
    assert_eq!(clamped.len(), 10 * 10);
    assert!(clamped
        .iter()
        .all(|&i| s.group[i] == rocksph::state::Group::Bottom && s.v[i] == [0.0; 3]));
    let tip = (0..s.len())
        .max_by(|&a, &b| s.x0[a][0].total_cmp(&s.x0[b][0]))
        .expect("particles");
    // The last column sits dx/2 inside the free end.
    let m = c.initial.mode.as_ref().expect("mode");
    assert!((s.v[tip][1] - m.velocity(free - 0.001, free)).abs() < 1e-15);
    assert!((m.velocity(free, free) - 0.05).abs() < 1e-12);
    assert!(m.velocity(0.0, free).abs() < 1e-15);
}

/// Validation of the new fields names the field, the value and the range.
#[test]
fn clamped_case_validation() {
    let json = case_file("elastic-plate-2d.json");
    let err = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        rocksph::case::Case::from_json(&json, &sets)
            .expect_err("invalid")
            .to_string()
    };
    let e = err(&["loading.length=0.2"]);
    assert!(
        e.contains("loading.length") && e.contains("0.2") && e.contains("0.11"),
        "{e}"
    );
    let e = err(&["initial.mode.kl=-1"]);
    assert!(e.contains("initial.mode.kl") && e.contains("-1"), "{e}");
    let e = err(&["loading={\"kind\":\"none\"}"]);
    assert!(e.contains("initial.mode") && e.contains("clamped"), "{e}");
    let disc = r#"{"name":"d","dimension":"2d-plane-stress","geometry":{"shape":"disc","diameter":0.03},
        "particles":{"spacing":0.001},"material":{"preset":"granite","model":"elastic"},
        "loading":{"kind":"clamped","length":0.005},"run":{"end_time":1e-5}}"#;
    let e = rocksph::case::Case::from_json(disc, &[])
        .expect_err("disc")
        .to_string();
    assert!(e.contains("loading.kind") && e.contains("box"), "{e}");
}

/// `rocksph study convergence` from the command line: two spacings of the
/// modulus block, one option set; exit 0, the order printed, the three files
/// written; a case that is no benchmark is refused with a one-line reason.
#[test]
fn study_convergence_cli() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-cli");
    let _ = std::fs::remove_dir_all(&out);
    let case_path = format!(
        "{}/cases/elastic-modulus-2d.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_rocksph"))
            .args(args)
            .env("NODEVICE_SELECT", "1")
            .output()
            .expect("start rocksph")
    };
    let o = run(&[
        "study",
        "convergence",
        &case_path,
        "--spacings",
        "0.002,0.0014142135623730952",
        "--h-over-dx",
        "1.0",
        "--correction",
        "off",
        "--out",
        &out.to_string_lossy(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("cpu h/dx 1 correction none: p = "),
        "{stdout}"
    );
    for f in ["convergence.csv", "convergence.md", "convergence.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = run(&[
        "study",
        "convergence",
        &format!("{}/cases/ucs-2d.json", env!("CARGO_MANIFEST_DIR")),
        "--spacings",
        "0.002,0.001",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("--benchmark"), "{stderr}");
}

fn rocksph(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rocksph"))
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .output()
        .expect("start rocksph")
}

fn case_path(name: &str) -> String {
    format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `rocksph study hondros-profile` from the command line on the elastic disc at
/// dx = 1 mm (697 particles): exit 0, the CSV with its units header and one row
/// per particle of the diameter column, the summary and the chart; a case that
/// is not a diametrally loaded disc is refused naming what it needs. (The
/// profile's accuracy is asserted in tests/validation_elastic.rs.)
#[test]
fn study_hondros_profile_cli() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-hondros");
    let _ = std::fs::remove_dir_all(&out);
    let o = rocksph(&[
        "study",
        "hondros-profile",
        &case_path("brazilian-2d-elastic.json"),
        "--set",
        "particles.spacing=1e-3",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("hondros-profile-cpu.csv")).expect("csv");
    assert!(csv.contains("# y m, rho 1 (y/R), sxx Pa, syy Pa"), "{csv}");
    let rows = csv.lines().filter(|l| !l.starts_with('#')).count() - 1;
    assert!(
        (25..=31).contains(&rows),
        "{rows} rows on a 30 mm diameter at 1 mm"
    );
    for f in ["hondros-profile.md", "hondros-profile.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = rocksph(&["study", "hondros-profile", &case_path("ucs-2d.json")]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("diametrally loaded disc"), "{stderr}");
}

/// `rocksph study envelope` at CI size: the biaxial plane-strain block
/// (cases/biaxial-2d.json) at dx = 2 mm (800 particles), Weibull m = 5 (the
/// thesis' H05-02 series uses m = 5, §6.4), 10 /s, σ3 = 0, 10 and 20 MPa.
/// Asserted: σ1 at the peak rises with every step of confinement (thesis §6.4:
/// the strength grows with the confining pressure), and the least-squares slope
/// dσ1/dσ3 is at least half Zhao's (triaxial tests on granite, thesis Table 3-1,
/// all seven compression tests: 7.675). That floor is a trend check, not a claim
/// of agreement: a pressure-insensitive surface would give a slope near 1, a
/// confinement that does not reach the specimen 0. Measured here 92.73 / 164.93 /
/// 214.18 MPa, slope 6.07 (0.79 of Zhao's); at dx = 1.25 mm 0.75, and at the
/// case's 0.5 mm 0.68 (m = 5) and 0.75 (m = 3), so the issue's 25 % holds at
/// this size only and is not met at 0.5 mm (VALIDATION.md "Confinement: the
/// strength envelope against Zhao"). A second call reads the finished runs back;
/// a disc is refused.
#[test]
fn study_envelope_cli_and_trend() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study-envelope");
    let _ = std::fs::remove_dir_all(&out);
    let args = [
        "study",
        "envelope",
        &case_path("biaxial-2d.json"),
        "--confinements",
        "0,1e7,2e7",
        "--backend",
        "cpu",
        "--set",
        "particles.spacing=2e-3",
        "--set",
        "heterogeneity.shape=5",
        "--set",
        "output.vtk_every=0",
        "--out",
        &out.to_string_lossy(),
    ];
    let o = rocksph(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("envelope.csv")).expect("csv");
    assert!(
        csv.starts_with("# confinement Pa (sigma3, compression positive), sigma1 Pa"),
        "{csv}"
    );
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[0].parse().expect("σ3"), v[1].parse().expect("σ1"))
        })
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    eprintln!("σ3, σ1 (Pa): {rows:?}");
    assert!(
        rows.windows(2).all(|w| w[1].1 > w[0].1),
        "σ1 does not rise with σ3: {rows:?}"
    );
    let line = rocksph::tools::study::envelope::fit_line(&rows).expect("line");
    let zhao =
        rocksph::tools::study::envelope::fit_line(&rocksph::tools::study::envelope::zhao_points())
            .expect("Zhao's line");
    let ratio = line.slope / zhao.slope;
    eprintln!(
        "slope {:.3} against Zhao's {:.3}: {:+.1} %",
        line.slope,
        zhao.slope,
        100.0 * (ratio - 1.0)
    );
    assert!(
        ratio > 0.5,
        "slope {} against Zhao's {}",
        line.slope,
        zhao.slope
    );
    for f in ["envelope.md", "envelope.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let again = rocksph(&args);
    assert!(again.status.success());
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(
        stderr.matches("done earlier, read back").count(),
        3,
        "{stderr}"
    );
    let o = rocksph(&[
        "study",
        "envelope",
        &case_path("brazilian-2d-elastic.json"),
        "--confinements",
        "0",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("loading.kind = \"platens\""), "{stderr}");
}
