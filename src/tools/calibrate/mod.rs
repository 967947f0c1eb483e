//! Calibration of a specimen's strengths to a target uniaxial compressive strength
//! (MODEL.md 10.2; the thesis' procedure of its tables 7-6 and 7-7), and, in
//! [`two_targets`], to a UCS and a Brazilian tensile strength together:
//! run a trial UCS of the case as given, scale the strengths of every material by
//! one factor, repeat until the simulated UCS is within a tolerance of the target.
//!
//! What is scaled: σc and σt of every mineral of a Voronoi case (each mineral's
//! resolved values, so the relative strengths of [`crate::case::Mineral::strength_factor`]
//! are kept), else those of the `material` block. The UTSS meridians are
//! normalised by σc (MODEL.md 5), so they scale with it; the elastic constants and
//! the damage constants D1, D2 do not, which is why the simulated UCS is close to,
//! but not exactly, proportional to the scale.
//!
//! Updates of the cumulative scale `s` (strengths = `s` × those of the case as
//! given), from the trial UCS `σ_k` at `s_k`:
//! - [`Method::Ratio`], the thesis': `s_{k+1} = s_k · target / σ_k`;
//! - [`Method::Secant`]: after the first trial, the root of the line through the
//!   last two trials `(s, σ)`; the ratio update where that line is flat or the
//!   root is not positive.

pub mod two_targets;

use super::backend::{sized_stepper, Backend};
use crate::case::{Case, Geometry, Heterogeneity, Loading, MaterialModel};
use crate::driver::RunResult;
use crate::output::write_atomic;
use anyhow::Context as _;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The scale update between trials (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// `s ← s · target / simulated` (the thesis).
    #[default]
    Ratio,
    /// Secant on the last two trials after the first ratio step.
    Secant,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "ratio" => Ok(Method::Ratio),
            "secant" => Ok(Method::Secant),
            _ => Err(format!("unknown method '{s}'; allowed: ratio, secant")),
        }
    }
}

/// What to calibrate to and when to stop.
#[derive(Debug, Clone)]
pub struct Options {
    /// Target UCS, Pa (compression positive).
    pub target: f64,
    /// Largest accepted |simulated / target − 1|.
    pub tolerance: f64,
    /// Most trial runs.
    pub max_iterations: u32,
    pub method: Method,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            target: 157.0e6,
            tolerance: 0.02,
            max_iterations: 8,
            method: Method::Ratio,
        }
    }
}

/// A calibration input or trial that cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    #[error("{0}")]
    Input(String),
    #[error(
        "trial {iteration} (scale {scale:.6}): the axial stress had not passed its peak when the run stopped ({reason}, t = {time:.4e} s; the largest stress {peak:.4e} Pa, the last {last:.4e} Pa); raise {field} (now {now})"
    )]
    NoPeak {
        iteration: u32,
        scale: f64,
        reason: String,
        time: f64,
        peak: f64,
        last: f64,
        field: &'static str,
        now: String,
    },
    #[error(
        "no convergence in {iterations} iterations: the last simulated UCS {ucs:.6e} Pa is {error:+.3}% from the target {target:.6e} Pa (tolerance ±{tolerance:.3}%); raise --max-iterations or the tolerance, or start from strengths nearer the target"
    )]
    NotConverged {
        iterations: u32,
        ucs: f64,
        error: f64,
        target: f64,
        tolerance: f64,
    },
    #[error("trial {iteration} (scale {scale:.6}): {source:#}")]
    Trial {
        iteration: u32,
        scale: f64,
        source: anyhow::Error,
    },
    #[error("writing {path}: {message}")]
    Write { path: String, message: String },
    #[error(
        "the knobs left their valid range at scale {scale:.6}, {knob} × {factor:.6}: {message}; the targets may be out of reach of this knob pair (try another --knob)"
    )]
    KnobRange {
        scale: f64,
        knob: &'static str,
        factor: f64,
        message: String,
    },
    #[error(
        "the two knobs do not act independently on the two strengths (d ln(UCS, BTS)/d ln(knobs) = {jacobian}, nearly singular): no step reaches both targets; try another --knob"
    )]
    Dependent { jacobian: String },
    #[error(
        "iteration {iteration}, {test}: the run stopped before its stress fell after the peak ({reason}); the trial runs to a nominal strain of 2 % at the calibration rate"
    )]
    PairNoPeak {
        iteration: u32,
        test: &'static str,
        reason: String,
    },
    #[error("iteration {iteration}, {test}: {source:#}")]
    PairTrial {
        iteration: u32,
        test: &'static str,
        source: anyhow::Error,
    },
    #[error(
        "no convergence in {iterations} iterations: the last UCS {ucs:.6e} Pa ({ucs_error:+.3}%) and tensile strength {bts:.6e} Pa ({bts_error:+.3}%) are not both within ±{tolerance:.3}% of their targets; raise --max-iterations, or see calibration.csv for whether the iteration was still closing in"
    )]
    PairNotConverged {
        iterations: u32,
        ucs: f64,
        bts: f64,
        ucs_error: f64,
        bts_error: f64,
        tolerance: f64,
    },
}

/// One trial run.
#[derive(Debug, Clone, PartialEq)]
pub struct Iteration {
    /// 1-based.
    pub iteration: u32,
    /// Cumulative strength scale relative to the case as given.
    pub scale: f64,
    /// Simulated UCS (the peak of `stress_avg`), Pa.
    pub ucs: f64,
    /// simulated / target − 1.
    pub error: f64,
    /// Axial strain at the peak.
    pub strain_at_peak: f64,
    /// The trial's (name, σc, σt) per material, Pa.
    pub strengths: Vec<(String, f64, f64)>,
}

/// The trials and the case of the last one.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub iterations: Vec<Iteration>,
    /// The case of the last trial, strengths explicit (see [`scaled`]).
    pub case: Case,
    pub converged: bool,
}

/// Why `case` cannot be calibrated by a UCS, or why the options are invalid.
pub fn check(case: &Case, opts: &Options) -> Result<(), CalibrateError> {
    if !(opts.target.is_finite() && opts.target > 0.0) {
        return Err(CalibrateError::Input(format!(
            "--target-ucs {}: must be a positive strength in Pa (e.g. 157e6)",
            opts.target
        )));
    }
    check_options(opts.tolerance, opts.max_iterations)?;
    check_ucs_case(case)
}

/// Why a tolerance or an iteration bound is invalid.
pub fn check_options(tolerance: f64, max_iterations: u32) -> Result<(), CalibrateError> {
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
        return Err(CalibrateError::Input(format!(
            "--tolerance {tolerance}: allowed range (0, 1) (a fraction: 0.02 is 2 %)"
        )));
    }
    if max_iterations == 0 {
        return Err(CalibrateError::Input(
            "--max-iterations 0: allowed range [1, ∞)".into(),
        ));
    }
    Ok(())
}

/// Why `case` is not a platen UCS case of the strength model.
pub fn check_ucs_case(case: &Case) -> Result<(), CalibrateError> {
    let bad = |m: String| Err(CalibrateError::Input(m));
    let need = "calibrate needs a platen UCS case (loading.kind = platens with loading.confinement = 0, geometry.shape = box or cylinder, material.model = utss-damage)";
    match &case.loading {
        Loading::Platens { confinement, .. } if *confinement == 0.0 => {}
        Loading::Platens { confinement, .. } => {
            return bad(format!(
                "{need}; this case has loading.confinement = {confinement} Pa"
            ))
        }
        Loading::Diametral { .. } => {
            return bad(format!("{need}; this case has loading.kind = diametral"))
        }
        Loading::None => return bad(format!("{need}; this case has loading.kind = none")),
        Loading::Clamped { .. } => {
            return bad(format!("{need}; this case has loading.kind = clamped"))
        }
    }
    if let Geometry::Disc { .. } = case.geometry {
        return bad(format!("{need}; this case has geometry.shape = disc"));
    }
    if case.material.model != MaterialModel::UtssDamage {
        return bad(format!(
            "{need}; this case has material.model = elastic, which has no strength"
        ));
    }
    Ok(())
}

/// `case` with the strengths of every material (module docs) set explicitly to
/// `scale` times their resolved values in `case`.
pub fn scaled(case: &Case, scale: f64) -> Case {
    let mut c = case.clone();
    match &mut c.heterogeneity {
        Heterogeneity::Voronoi { minerals, .. } => {
            for m in minerals.iter_mut() {
                let resolved = case.mineral_constants(m).with_strengths_scaled(scale);
                m.overrides.compressive_strength = resolved.compressive_strength;
                m.overrides.tensile_strength = resolved.tensile_strength;
            }
        }
        _ => {
            let resolved = case.material.merged().with_strengths_scaled(scale);
            c.material.overrides.compressive_strength = resolved.compressive_strength;
            c.material.overrides.tensile_strength = resolved.tensile_strength;
        }
    }
    c
}

/// (name, σc, σt) per material of `case`, Pa.
fn strengths(case: &Case) -> Vec<(String, f64, f64)> {
    let names: Vec<String> = match &case.heterogeneity {
        Heterogeneity::Voronoi { minerals, .. } => {
            minerals.iter().map(|m| m.mineral.name().into()).collect()
        }
        _ => vec!["material".into()],
    };
    names
        .into_iter()
        .zip(case.materials())
        .map(|(n, m)| (n, m.compressive_strength, m.tensile_strength))
        .collect()
}

/// Fraction of the peak below which the stress must have fallen after it for the
/// peak to count, when the run did not stop by `run.stop_after_peak_fraction`.
pub const PEAK_DROP: f64 = crate::driver::strength_reached::PEAK_FALL;

/// The UCS of a trial: the peak of `stress_avg`, once the stress has passed it.
fn peak_of(case: &Case, r: &RunResult, iteration: u32, scale: f64) -> Result<f64, CalibrateError> {
    let s = &r.summary;
    let last = r.history.last().map(|h| h.stress_avg).unwrap_or(0.0);
    let past = s.stop_reason.starts_with("stress fell below")
        || (s.peak_stress > 0.0 && last <= PEAK_DROP * s.peak_stress);
    if past {
        return Ok(s.peak_stress);
    }
    let (field, now) = match s.stop_reason.as_str() {
        "max steps" => ("run.max_steps", format!("{:?}", case.run.max_steps)),
        "end strain" => ("run.end_strain", format!("{:?}", case.run.end_strain)),
        _ => ("run.end_time", format!("{} s", case.end_time())),
    };
    Err(CalibrateError::NoPeak {
        iteration,
        scale,
        reason: s.stop_reason.clone(),
        time: s.end_time,
        peak: s.peak_stress,
        last,
        field,
        now,
    })
}

/// The next cumulative scale after the trials `done` (module docs): 1 (the case
/// as given) before any.
pub fn next_scale(method: Method, target: f64, done: &[Iteration]) -> f64 {
    let Some(k) = done.last() else {
        return 1.0;
    };
    let ratio = k.scale * target / k.ucs;
    match (method, done.len()) {
        (Method::Secant, n) if n >= 2 => {
            let j = &done[n - 2];
            let slope = (k.ucs - j.ucs) / (k.scale - j.scale);
            let s = k.scale + (target - k.ucs) / slope;
            if slope.is_finite() && slope > 0.0 && s.is_finite() && s > 0.0 {
                s
            } else {
                ratio
            }
        }
        _ => ratio,
    }
}

/// Calibrate `case` per `opts`. `trial` runs one case to its stop criterion;
/// `report` is called after each trial. The result holds every trial and the case
/// of the last; `converged` tells whether it is within the tolerance.
pub fn calibrate(
    case: &Case,
    opts: &Options,
    trial: &mut dyn FnMut(&Case) -> anyhow::Result<RunResult>,
    report: &mut dyn FnMut(&Iteration),
) -> Result<Calibration, CalibrateError> {
    check(case, opts)?;
    let mut done: Vec<Iteration> = Vec::new();
    let mut last_case = case.clone();
    for iteration in 1..=opts.max_iterations {
        let scale = next_scale(opts.method, opts.target, &done);
        let c = scaled(case, scale);
        let r = trial(&c).map_err(|source| CalibrateError::Trial {
            iteration,
            scale,
            source,
        })?;
        let ucs = peak_of(&c, &r, iteration, scale)?;
        let it = Iteration {
            iteration,
            scale,
            ucs,
            error: ucs / opts.target - 1.0,
            strain_at_peak: r.summary.strain_at_peak,
            strengths: strengths(&c),
        };
        report(&it);
        let ok = it.error.abs() <= opts.tolerance;
        done.push(it);
        last_case = c;
        if ok {
            return Ok(Calibration {
                iterations: done,
                case: last_case,
                converged: true,
            });
        }
    }
    Ok(Calibration {
        iterations: done,
        case: last_case,
        converged: false,
    })
}

/// Header of the per-iteration table [`table_row`] prints.
pub fn table_header(case: &Case) -> String {
    let mut s = format!(
        "{:>4} {:>10} {:>14} {:>9}",
        "iter", "scale", "UCS (MPa)", "error (%)"
    );
    for (name, _, _) in strengths(case) {
        let _ = write!(s, " {:>16}", format!("{name} σc (MPa)"));
    }
    s
}

/// One line of the per-iteration table.
pub fn table_row(it: &Iteration) -> String {
    let mut s = format!(
        "{:>4} {:>10.6} {:>14.4} {:>+9.3}",
        it.iteration,
        it.scale,
        it.ucs / 1e6,
        100.0 * it.error
    );
    for (_, sc, _) in &it.strengths {
        let _ = write!(s, " {:>16.3}", sc / 1e6);
    }
    s
}

/// `calibration.csv`: a units line, the column names, one row per trial (SI).
pub fn csv(cal: &Calibration) -> String {
    let mut cols: Vec<(String, &str)> = vec![
        ("iteration".into(), "1"),
        ("scale".into(), "1"),
        ("ucs".into(), "Pa"),
        ("error".into(), "1"),
        ("strain_at_peak".into(), "1"),
    ];
    if let Some(first) = cal.iterations.first() {
        for (name, _, _) in &first.strengths {
            cols.push((format!("{name}_compressive_strength"), "Pa"));
            cols.push((format!("{name}_tensile_strength"), "Pa"));
        }
    }
    let units: Vec<String> = cols.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    let names: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
    let mut s = format!("# units: {}\n{}\n", units.join(", "), names.join(","));
    for it in &cal.iterations {
        let _ = write!(
            s,
            "{},{:e},{:e},{:e},{:e}",
            it.iteration, it.scale, it.ucs, it.error, it.strain_at_peak
        );
        for (_, sc, st) in &it.strengths {
            let _ = write!(s, ",{sc:e},{st:e}");
        }
        s.push('\n');
    }
    s
}

/// The calibrated case as written: the last trial's case under the name
/// `<name>-calibrated`, its description saying how it was calibrated.
pub fn calibrated_case(cal: &Calibration, opts: &Options) -> Case {
    let mut c = cal.case.clone();
    let last = cal.iterations.last();
    c.name = format!("{}-calibrated", c.name);
    let _ = write!(
        c.description,
        "{}Strengths calibrated by `rocksph calibrate` (MODEL.md 10.2) to a UCS of {:.6e} Pa within {}: {} trial(s) at this case's own rate and resolution, scale {:.6} on the strengths of the original case, simulated UCS {:.6e} Pa ({:+.3} %).",
        if c.description.is_empty() { "" } else { " " },
        opts.target,
        opts.tolerance,
        cal.iterations.len(),
        last.map(|l| l.scale).unwrap_or(1.0),
        last.map(|l| l.ucs).unwrap_or(f64::NAN),
        100.0 * last.map(|l| l.error).unwrap_or(f64::NAN),
    );
    c
}

/// The files [`write`] writes in `dir`: `calibration.csv` and
/// `<name>-calibrated.json`.
pub fn output_paths(dir: &Path, case: &Case) -> (PathBuf, PathBuf) {
    (
        dir.join("calibration.csv"),
        dir.join(format!("{}-calibrated.json", case.name)),
    )
}

/// Write `calibration.csv` (always) and, when converged, the calibrated case JSON
/// into `dir`; returns the paths written.
pub fn write(
    dir: &Path,
    original: &Case,
    cal: &Calibration,
    opts: &Options,
) -> Result<Vec<PathBuf>, CalibrateError> {
    let werr = |p: &Path, e: String| CalibrateError::Write {
        path: p.display().to_string(),
        message: e,
    };
    std::fs::create_dir_all(dir).map_err(|e| werr(dir, e.to_string()))?;
    let (csv_path, case_path) = output_paths(dir, original);
    write_atomic(&csv_path, csv(cal).as_bytes()).map_err(|e| werr(&csv_path, e.to_string()))?;
    let mut written = vec![csv_path];
    if cal.converged {
        let json = serde_json::to_vec_pretty(&calibrated_case(cal, opts))
            .map_err(|e| werr(&case_path, e.to_string()))?;
        write_atomic(&case_path, &json).map_err(|e| werr(&case_path, e.to_string()))?;
        written.push(case_path);
    }
    Ok(written)
}

/// The error for a calibration that ran out of iterations.
pub fn not_converged(cal: &Calibration, opts: &Options) -> CalibrateError {
    let last = cal.iterations.last();
    CalibrateError::NotConverged {
        iterations: cal.iterations.len() as u32,
        ucs: last.map(|l| l.ucs).unwrap_or(f64::NAN),
        error: 100.0 * last.map(|l| l.error).unwrap_or(f64::NAN),
        target: opts.target,
        tolerance: 100.0 * opts.tolerance,
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// The platen UCS case (with --target-bts, the UCS half of the pair).
    case: PathBuf,
    /// Override a case field first, e.g. --set particles.spacing=1e-3 (with
    /// --disc: applied to both cases).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Target UCS, Pa (e.g. 157e6).
    #[arg(long, value_name = "PA", allow_negative_numbers = true)]
    target_ucs: f64,
    /// Target Brazilian tensile strength 2P/(πDt), Pa (e.g. 8.26e6): calibrate to
    /// the UCS and this together with two knobs, the strength scale and --knob,
    /// running the UCS case and the --disc case at each iteration.
    #[arg(
        long,
        value_name = "PA",
        allow_negative_numbers = true,
        requires = "disc"
    )]
    target_bts: Option<f64>,
    /// The Brazilian disc case of the same rock (with --target-bts); it takes the
    /// UCS case's material constants, so both calibrated cases hold the same
    /// strengths.
    #[arg(long, value_name = "CASE", requires = "target_bts")]
    disc: Option<PathBuf>,
    /// The second knob of a two-target calibration, a factor on every material's:
    /// tension (σt alone, i.e. the tensile-to-compressive strength ratio), rtc
    /// (the meridian ratio rt/rc, range [0.5, 1]), b (the twin-shear weighting,
    /// [0, 1]) or N (the intact meridian's exponent).
    #[arg(long, default_value = "tension")]
    knob: two_targets::Knob,
    /// Nominal strain rate of every trial, 1/s (v0 = rate × specimen length / 2,
    /// end time at a nominal strain of 2 %). Default: 1 /s with --target-bts, else
    /// the case's own loading.
    #[arg(long, value_name = "1/S")]
    rate: Option<f64>,
    /// Largest accepted |simulated/target - 1| (of each target).
    #[arg(long, default_value = "0.02")]
    tolerance: f64,
    /// Most trial runs (with --target-bts: iterations, each running both cases);
    /// an error with the last error when none converged. Default 8, or 12 with
    /// --target-bts.
    #[arg(long)]
    max_iterations: Option<u32>,
    /// Trial runs on the CPU, the GPU, or (auto) the GPU if there is one.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Scale update of the one-target form: ratio (the thesis: s <- s
    /// target/simulated) or secant.
    #[arg(long, default_value = "ratio")]
    method: Method,
    /// Overwrite an earlier calibration's files in the output folder (with
    /// --target-bts: run every trial again instead of reading back the finished
    /// ones).
    #[arg(long)]
    force: bool,
    /// Output folder (default out/<case name>-calibration).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `rocksph calibrate`: the trials on the backend, the table, the files in the
/// output folder.
pub fn execute(args: Args) -> anyhow::Result<()> {
    let case = Case::from_file(&args.case, &args.sets)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-calibration", case.name)));
    if let (Some(bts), Some(disc)) = (args.target_bts, &args.disc) {
        let disc = Case::from_file(disc, &args.sets)?;
        let opts = two_targets::PairOptions {
            target_ucs: args.target_ucs,
            target_bts: bts,
            tolerance: args.tolerance,
            max_iterations: args.max_iterations.unwrap_or(12),
            rate: args.rate.unwrap_or(1.0),
            second: args.knob,
        };
        return execute_pair(&case, &disc, &opts, args.backend, args.force, &out);
    }
    let opts = Options {
        target: args.target_ucs,
        tolerance: args.tolerance,
        max_iterations: args.max_iterations.unwrap_or(8),
        method: args.method,
    };
    let out = out.as_path();
    check(&case, &opts)?;
    if let Some(r) = args.rate {
        if !(r.is_finite() && r > 0.0) {
            anyhow::bail!("--rate {r}: must be a positive strain rate in 1/s");
        }
    }
    let (csv_path, case_path) = output_paths(out, &case);
    if !args.force && (csv_path.exists() || case_path.exists()) {
        anyhow::bail!(
            "output folder {} already holds a calibration ({}); choose another --out or pass --force to overwrite",
            out.display(),
            csv_path.display()
        );
    }
    println!(
        "calibrating '{}' to a UCS of {:.4} MPa within ±{} % ({:?} update, at most {} trials{})",
        case.name,
        opts.target / 1e6,
        100.0 * opts.tolerance,
        opts.method,
        opts.max_iterations,
        args.rate
            .map(|r| format!(", at {r} /s"))
            .unwrap_or_default()
    );
    println!("{}", table_header(&case));
    let mut shown = false;
    let mut trial = |c: &Case| -> anyhow::Result<RunResult> {
        let c = match args.rate {
            Some(r) => {
                crate::tools::sweep::rate_case(c, r, crate::tools::sweep::DEFAULT_MAX_STRAIN)?
            }
            None => c.clone(),
        };
        let scene = crate::state::Scene::new(&c);
        let mut stepper = sized_stepper(args.backend, &scene, crate::setup::particle_count(&c))?;
        if !shown {
            let info = stepper.info();
            eprintln!("trials on {}: {}", info.backend, info.adapter);
            shown = true;
        }
        let opts = crate::driver::RunOptions {
            progress: true,
            ..Default::default()
        };
        super::run::run_case(&c, stepper.as_mut(), &opts)
    };
    let result = calibrate(&case, &opts, &mut trial, &mut |it| {
        println!("{}", table_row(it))
    })?;
    for p in write(out, &case, &result, &opts)? {
        println!("wrote {}", p.display());
    }
    if !result.converged {
        return Err(not_converged(&result, &opts).into());
    }
    Ok(())
}

/// The two-target form: each trial in `out/iteration-K/{ucs,disc}` (a finished
/// one is read back when the same command runs again), `calibration.csv` after
/// every iteration, both calibrated cases once converged.
fn execute_pair(
    block: &Case,
    disc: &Case,
    opts: &two_targets::PairOptions,
    backend: Backend,
    force: bool,
    out: &Path,
) -> anyhow::Result<()> {
    use two_targets::*;
    check_pair(block, disc, opts)?;
    std::fs::create_dir_all(out)?;
    println!(
        "calibrating '{}' and '{}' to a UCS of {:.4} MPa and a tensile strength of {:.4} MPa within ±{} % at {} /s (knobs: the strength scale and {}; at most {} iterations); trials in {}",
        block.name,
        disc.name,
        opts.target_ucs / 1e6,
        opts.target_bts / 1e6,
        100.0 * opts.tolerance,
        opts.rate,
        opts.second.name(),
        opts.max_iterations,
        out.display()
    );
    println!("{}", pair_header(opts.second));
    let csv_path = out.join("calibration.csv");
    let mut rows: Vec<PairIteration> = Vec::new();
    let mut trial =
        |test: Test, iteration: u32, c: &Case| -> anyhow::Result<crate::output::summary::Summary> {
            let dir = out.join(format!("iteration-{iteration}")).join(test.name());
            let state = crate::tools::sweep::rate_state(&dir, c, force)?;
            crate::tools::sweep::run_in(c, &dir, state, backend)
                .with_context(|| format!("in {}", dir.display()))
        };
    let mut report = |it: &PairIteration| {
        println!("{}", pair_row(it));
        rows.push(it.clone());
        let partial = PairCalibration {
            iterations: rows.clone(),
            sensitivity: None,
            block: block.clone(),
            disc: disc.clone(),
            converged: false,
        };
        if let Err(e) = write_atomic(&csv_path, pair_csv(&partial, opts.second).as_bytes()) {
            eprintln!("warning: writing {}: {e}", csv_path.display());
        }
    };
    let result = calibrate_pair(block, disc, opts, &mut trial, &mut report)?;
    if let Some(j) = result.sensitivity {
        println!(
            "sensitivity d ln(UCS, BTS) / d ln(scale, {}) from the probes: [[{:.4}, {:.4}], [{:.4}, {:.4}]]",
            opts.second.column(),
            j[0][0],
            j[0][1],
            j[1][0],
            j[1][1]
        );
    }
    write_atomic(&csv_path, pair_csv(&result, opts.second).as_bytes())
        .with_context(|| format!("writing {}", csv_path.display()))?;
    println!("wrote {}", csv_path.display());
    if !result.converged {
        return Err(pair_not_converged(&result, opts).into());
    }
    let (b, d) = calibrated_cases(&result, opts);
    for c in [&b, &d] {
        let p = out.join(format!("{}.json", c.name));
        write_atomic(&p, &serde_json::to_vec_pretty(c)?)
            .with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    Ok(())
}
