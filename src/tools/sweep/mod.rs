//! `rocksph sweep CASE --rates 0.1,1,10,50,120`: a strain-rate sweep of one
//! platen- or arc-loaded case, as the thesis' figures 8-11, 8-12
//! and 9-14 report it.
//!
//! Each rate ε̇ runs the case with the boundary speed `v0 = ε̇ L / 2` (L: the
//! specimen length along the load axis, the disc's diameter; both boundaries move,
//! MODEL.md 8, 11) and the end time `t0 + ε_max / ε̇` (the ramp plus a nominal
//! strain ε_max, 2 % by default; the case's own post-peak stop usually ends the
//! run first), in its own folder `OUT/rate-<ε̇>/` with the outputs of
//! `rocksph run`. The sweep is sequential and resumable: a rate whose folder holds
//! a `summary.json` is done, one with a `checkpoint.bin` continues from it, and
//! each folder keeps the case it ran (`case.json`) so a changed case is refused
//! rather than mixed in.
//!
//! The strength of a run is its `tensile_strength` (Brazilian scenes:
//! `2 P_max / (π D t)`), its `peak_tensile_stress` (direct tension, positive;
//! its `peak_stress` is negative there) or its `peak_stress` (the UCS), and its
//! pressure the
//! specimen's mean pressure at the peak of stress_avg. The dynamic increase
//! factors DIF (strength) and DIFp (pressure) are ratios to the values at the
//! reference rate (default the lowest rate of the sweep: the thesis normalises by
//! 0.1 /s in 2-D and 1 /s in 3-D, MODEL.md 12).

pub mod plot;
pub mod seeds;

use super::backend::{resolve_output_defaults, resume_output_defaults, sized_stepper, Backend};
use super::run::{prepare, summary_extras};
use crate::case::{Case, Loading};
use crate::driver::{self, RunOptions};
use crate::output::summary::Summary;
use crate::state::Scene;
use crate::tools::plot::Format;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// Default nominal strain a run may reach before its end time.
pub const DEFAULT_MAX_STRAIN: f64 = 0.02;

/// What a sweep runs.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// Nominal strain rates, 1/s, in the order run.
    pub rates: Vec<f64>,
    /// The rate the DIFs are normalised by (one of `rates`).
    pub reference_rate: f64,
    /// Nominal strain at the end time of each run.
    pub max_strain: f64,
}

impl SweepPlan {
    /// Check the rates (positive, finite, distinct) and pick the reference rate
    /// (given, or the lowest).
    pub fn new(rates: Vec<f64>, reference_rate: Option<f64>, max_strain: f64) -> Result<SweepPlan> {
        super::check_list("--rates", "strain rate (1/s)", &rates)?;
        for r in &rates {
            if !r.is_finite() || *r <= 0.0 {
                bail!("--rates: value {r} is not a positive strain rate (1/s)");
            }
        }
        if !max_strain.is_finite() || max_strain <= 0.0 || max_strain > 0.5 {
            bail!("--max-strain: value {max_strain}; allowed: (0, 0.5]");
        }
        let lowest = rates.iter().copied().fold(f64::MAX, f64::min);
        let reference_rate = reference_rate.unwrap_or(lowest);
        if !rates.contains(&reference_rate) {
            bail!("--reference-rate: {reference_rate} is not one of the rates {rates:?}");
        }
        Ok(SweepPlan {
            rates,
            reference_rate,
            max_strain,
        })
    }
}

/// The case of one rate: `v0 = ε̇ L / 2`, end time `t0 + ε_max / ε̇`, the name
/// suffixed with the rate.
pub fn rate_case(base: &Case, rate: f64, max_strain: f64) -> Result<Case> {
    let mut c = base.clone();
    let length = base.specimen_length();
    let v0 = 0.5 * rate * length;
    let ramp = match &mut c.loading {
        Loading::Platens { v0: v, ramp_time, .. } | Loading::Diametral { v0: v, ramp_time, .. } => {
            *v = v0;
            *ramp_time
        }
        Loading::None | Loading::Clamped { .. } => bail!(
            "case '{}': loading.kind is \"{}\"; a strain-rate sweep needs platens or diametral loading",
            base.name,
            if matches!(base.loading, Loading::None) { "none" } else { "clamped" }
        ),
    };
    c.run.end_time = Some(ramp + max_strain / rate);
    c.name = format!("{}-rate-{}", base.name, rate_label(rate));
    c.validate()
        .with_context(|| format!("the case at strain rate {rate} /s"))?;
    Ok(c)
}

/// A rate as written in folder names and tables: `0.1`, `10`, `1.5e-5`.
pub fn rate_label(rate: f64) -> String {
    format!("{rate}")
}

/// The folder of one rate.
pub fn rate_dir(out: &Path, rate: f64) -> PathBuf {
    out.join(format!("rate-{}", rate_label(rate)))
}

/// Where one rate of a sweep stands.
#[derive(Debug)]
pub enum RateState {
    /// Finished: its summary.
    Done(Box<Summary>),
    /// A checkpoint to continue from.
    Resume,
    /// Nothing yet (or `--force`).
    Fresh,
}

impl RateState {
    /// What the run of a folder in this state does, as the progress lines say.
    pub fn describe(&self) -> &'static str {
        match self {
            RateState::Done(_) => "done earlier, read back",
            RateState::Resume => "continuing from its checkpoint",
            RateState::Fresh => "running",
        }
    }
}

/// The state of the rate folder `dir` for `case`: an error when the folder
/// holds another case's run.
pub fn rate_state(dir: &Path, case: &Case, force: bool) -> Result<RateState> {
    if force || !dir.join("case.json").exists() {
        return Ok(RateState::Fresh);
    }
    let saved = std::fs::read_to_string(dir.join("case.json"))
        .with_context(|| format!("reading {}", dir.join("case.json").display()))?;
    let saved = Case::from_json(&saved, &[])
        .with_context(|| format!("{} is not a valid case", dir.join("case.json").display()))?;
    if saved != *case {
        bail!(
            "{} holds a run of a different case (the case or its --set values changed); \
             use another --out, or --force to start the sweep over",
            dir.display()
        );
    }
    if dir.join("summary.json").exists() {
        let text = std::fs::read_to_string(dir.join("summary.json"))
            .with_context(|| format!("reading {}", dir.join("summary.json").display()))?;
        let s: Summary = serde_json::from_str(&text)
            .with_context(|| format!("parsing {}", dir.join("summary.json").display()))?;
        return Ok(RateState::Done(Box::new(s)));
    }
    if crate::driver::checkpoint::path(dir).exists() {
        return Ok(RateState::Resume);
    }
    Ok(RateState::Fresh)
}

/// Record the case a rate folder runs (before it runs).
pub fn write_rate_case(dir: &Path, case: &Case) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let json = serde_json::to_vec_pretty(case)?;
    crate::output::write_atomic(&dir.join("case.json"), &json)?;
    Ok(())
}

/// Run `c` in `dir` as its [`RateState`] says: read its summary back, continue
/// from its checkpoint, or run it afresh (recording the case first). The run's
/// outputs go to `dir`.
pub fn run_in(c: &Case, dir: &Path, state: RateState, backend: Backend) -> Result<Summary> {
    let opts = |extras| RunOptions {
        out_dir: Some(dir.to_path_buf()),
        progress: true,
        extras,
        ..Default::default()
    };
    let mut scene = Scene::new(c);
    Ok(match state {
        RateState::Done(s) => *s,
        RateState::Resume => {
            let (header, s) = driver::checkpoint::read(dir)?;
            let mut st = sized_stepper(backend, &scene, header.particles as u64)?;
            let opts = opts(summary_extras(c, &s));
            let mut c = c.clone();
            resume_output_defaults(&mut c, &header.case);
            driver::resume_from(Some(&c), header, s, st.as_mut(), &opts)
                .context("resuming from the checkpoint")?
                .summary
        }
        RateState::Fresh => {
            write_rate_case(dir, c)?;
            let mut st = sized_stepper(backend, &scene, crate::setup::particle_count(c))?;
            resolve_output_defaults(&mut scene.case, &st.info());
            let (state, extras) = prepare(c)?;
            driver::run_from(&scene, state, st.as_mut(), &opts(extras))
                .context("running")?
                .summary
        }
    })
}

/// One rate's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// 1/s.
    pub rate: f64,
    /// m/s.
    pub v0: f64,
    /// Pa: tensile strength (Brazilian), peak tensile stress (direct tension,
    /// positive) or peak stress (UCS).
    pub strength: f64,
    /// Pa: mean pressure at the peak.
    pub pressure: f64,
    pub dif_strength: f64,
    pub dif_pressure: f64,
    pub strain_at_peak: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub backend: String,
    pub stop_reason: String,
}

/// Which strength a sweep reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrengthKind {
    /// Brazilian `2 P_max / (π D t)`.
    Tensile,
    /// Direct tension (`loading.direction = "tension"`): the peak tensile
    /// stress, the largest −stress_avg, positive.
    DirectTension,
    /// Peak average platen stress.
    Compressive,
}

impl StrengthKind {
    /// A Brazilian run carries `peak_nominal_stress` whether or not it has a
    /// strength (elastic, or cut off before its peak), so it is never taken for
    /// a compression test.
    pub fn of(s: &Summary) -> StrengthKind {
        if s.tensile_strength.is_some() || s.peak_nominal_stress.is_some() {
            StrengthKind::Tensile
        } else if s.peak_tensile_stress.is_some() {
            StrengthKind::DirectTension
        } else {
            StrengthKind::Compressive
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            StrengthKind::Tensile => "tensile strength 2P/(πDt)",
            StrengthKind::DirectTension => "direct tensile strength (peak tensile stress)",
            StrengthKind::Compressive => "compressive strength (peak stress)",
        }
    }

    /// Pa: the strength of this kind in a run's summary (positive); NaN where
    /// the run has none (an elastic material, or `strength_reached: false`), so
    /// that a peak reached at the end time is never shown as a strength.
    pub fn strength(self, s: &Summary) -> f64 {
        match self {
            StrengthKind::Tensile => s.tensile_strength.unwrap_or(f64::NAN),
            StrengthKind::DirectTension => s.peak_tensile_stress.unwrap_or(f64::NAN),
            StrengthKind::Compressive if s.strength_reached == Some(false) => f64::NAN,
            StrengthKind::Compressive => s.peak_stress,
        }
    }
}

/// The rows of finished runs `(rate, v0, summary)` in ascending rate, with the
/// DIFs against the run at `reference_rate`.
pub fn rows(runs: &[(f64, f64, Summary)], reference_rate: f64) -> Result<Vec<SweepRow>> {
    let strength = |s: &Summary| StrengthKind::of(s).strength(s);
    let Some((_, _, reference)) = runs.iter().find(|(r, _, _)| *r == reference_rate) else {
        bail!("no finished run at the reference rate {reference_rate} /s");
    };
    let (s_ref, p_ref) = (strength(reference), reference.pressure_at_peak);
    let mut rows: Vec<SweepRow> = runs
        .iter()
        .map(|(rate, v0, s)| SweepRow {
            rate: *rate,
            v0: *v0,
            strength: strength(s),
            pressure: s.pressure_at_peak,
            dif_strength: strength(s) / s_ref,
            dif_pressure: if p_ref != 0.0 {
                s.pressure_at_peak / p_ref
            } else {
                f64::NAN
            },
            strain_at_peak: s.strain_at_peak,
            steps: s.steps,
            wall_seconds: s.wall_seconds,
            backend: s.backend_label(),
            stop_reason: s.stop_reason.clone(),
        })
        .collect();
    rows.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    Ok(rows)
}

/// `sweep.csv` (a units comment line, then the columns) and `sweep.md` (a
/// markdown table) in `out`.
pub fn write_tables(
    out: &Path,
    kind: StrengthKind,
    reference_rate: f64,
    rows: &[SweepRow],
) -> Result<()> {
    let mut csv = String::from(
        "# rate 1/s, v0 m/s, strength Pa, pressure_at_peak Pa, dif_strength 1, dif_pressure 1, \
         strain_at_peak 1, steps 1, wall_seconds s\n\
         rate,v0,strength,pressure_at_peak,dif_strength,dif_pressure,strain_at_peak,steps,wall_seconds,backend\n",
    );
    for r in rows {
        csv.push_str(&format!(
            "{},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6e},{},{:.1},{}\n",
            r.rate,
            r.v0,
            r.strength,
            r.pressure,
            r.dif_strength,
            r.dif_pressure,
            r.strain_at_peak,
            r.steps,
            r.wall_seconds,
            r.backend.replace(',', ";")
        ));
    }
    crate::output::write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    let mut md = format!(
        "| ε̇ (1/s) | v0 (m/s) | {} (MPa) | DIF | mean pressure at peak (MPa) | DIFp | strain at peak | steps | wall (s) | backend |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        kind.name()
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {:.4e} | {:.2} | {:.3} | {:.2} | {:.3} | {:.3e} | {} | {:.0} | {} |\n",
            r.rate,
            r.v0,
            r.strength / 1e6,
            r.dif_strength,
            r.pressure / 1e6,
            r.dif_pressure,
            r.strain_at_peak,
            r.steps,
            r.wall_seconds,
            r.backend
        ));
    }
    md.push_str(&format!(
        "\nDIF and DIFp: ratios to the run at {reference_rate} /s.\n"
    ));
    crate::output::write_atomic(&out.join("sweep.md"), md.as_bytes())?;
    Ok(())
}

/// A measured or published point (strain rate 1/s, value).
pub type RatePoint = (f64, f64);

/// Reference data the sweep plot draws (`data/`, from the thesis, MODEL.md 12).
#[derive(Debug, Clone)]
pub struct ReferenceData {
    /// Thesis Table 8-4 strengths, Pa.
    pub thesis: Vec<RatePoint>,
    /// Experimental dynamic strengths of granite, Pa (Appendix A or B).
    pub experiments: Vec<RatePoint>,
    /// The experiments' quasi-static strength (the mean of the points below
    /// 1e-3 /s), Pa, the experiments' DIF denominator.
    pub quasi_static: f64,
}

const TABLE_8_4: &str = include_str!("../../../data/table8_4_dynamic_strength.csv");
const APPENDIX_A: &str = include_str!("../../../data/appendixA_tensile_granite.csv");
const APPENDIX_B: &str = include_str!("../../../data/appendixB_compressive_granite.csv");

/// Rows of a data CSV (comment lines `#` and the header skipped).
fn data_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .filter_map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().ok())
                .collect::<Option<Vec<f64>>>()
        })
        .collect()
}

impl ReferenceData {
    /// The thesis' and the experiments' strengths of `kind`.
    pub fn of(kind: StrengthKind) -> ReferenceData {
        // Direct tension: beside the tensile (Brazilian) data, the only tensile
        // strengths the thesis and the experiments have.
        let col = match kind {
            StrengthKind::Tensile | StrengthKind::DirectTension => 1,
            StrengthKind::Compressive => 2,
        };
        let thesis = data_rows(TABLE_8_4)
            .iter()
            .map(|r| (r[0], r[col] * 1e6))
            .collect();
        let exp_text = match kind {
            StrengthKind::Tensile | StrengthKind::DirectTension => APPENDIX_A,
            StrengthKind::Compressive => APPENDIX_B,
        };
        let all: Vec<RatePoint> = data_rows(exp_text)
            .iter()
            .map(|r| (r[0], r[1] * 1e6))
            .collect();
        let qs: Vec<f64> = all.iter().filter(|p| p.0 < 1e-3).map(|p| p.1).collect();
        let quasi_static = qs.iter().sum::<f64>() / qs.len().max(1) as f64;
        ReferenceData {
            thesis,
            experiments: all.into_iter().filter(|p| p.0 >= 1e-3).collect(),
            quasi_static,
        }
    }

    /// The thesis' DIFs, normalised at `reference_rate` when the table has it,
    /// else at its lowest rate (0.1 /s).
    pub fn thesis_dif(&self, reference_rate: f64) -> Vec<RatePoint> {
        let base = self
            .thesis
            .iter()
            .find(|p| p.0 == reference_rate)
            .or_else(|| self.thesis.first())
            .map(|p| p.1)
            .unwrap_or(1.0);
        self.thesis.iter().map(|p| (p.0, p.1 / base)).collect()
    }

    /// The experiments' DIFs over their quasi-static strength.
    pub fn experiment_dif(&self) -> Vec<RatePoint> {
        self.experiments
            .iter()
            .map(|p| (p.0, p.1 / self.quasi_static))
            .collect()
    }
}

#[derive(clap::Args)]
pub struct Args {
    case: PathBuf,
    /// Nominal strain rates, 1/s, comma-separated (e.g. 0.1,1,10,50,120).
    #[arg(long, value_delimiter = ',', required = true)]
    rates: Vec<f64>,
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Output folder (default out/<case name>-sweep).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run every rate again, ignoring earlier results in the output folder.
    #[arg(long)]
    force: bool,
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// The rate the DIFs are normalised by (default: the lowest).
    #[arg(long)]
    reference_rate: Option<f64>,
    /// Nominal strain at each run's end time (the post-peak stop usually ends
    /// it earlier).
    #[arg(long, default_value_t = DEFAULT_MAX_STRAIN)]
    max_strain: f64,
    /// png, svg or both.
    #[arg(long, default_value = "png")]
    format: Format,
    /// Run the sweep once per microstructure seed (`heterogeneity.seed`),
    /// comma-separated, each in OUT/seed-<S>/, and write the mean and spread per
    /// rate (seeds.csv, seeds.md).
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
}

/// `rocksph sweep`: run (or read back, or resume) each rate, then write the
/// table and the picture.
pub fn execute(args: Args) -> Result<()> {
    let base = super::load_case(&Some(args.case.clone()), &args.sets)?;
    let plan = SweepPlan::new(args.rates, args.reference_rate, args.max_strain)?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", base.name)));
    if args.seeds.is_empty() {
        sweep(&base, &plan, args.backend, &out, args.force, args.format)?;
        return Ok(());
    }
    super::check_list("--seeds", "seed", &args.seeds)?;
    if matches!(base.heterogeneity, crate::case::Heterogeneity::None) {
        bail!(
            "--seeds: case '{}' has heterogeneity.kind \"none\": every seed would run the same specimen",
            base.name
        );
    }
    let mut per_seed = Vec::new();
    let mut kinds = Vec::new();
    for (k, seed) in args.seeds.iter().enumerate() {
        eprintln!("seed {seed} ({} of {})", k + 1, args.seeds.len());
        let mut sets = args.sets.clone();
        sets.push(format!("heterogeneity.seed={seed}"));
        let case = super::load_case(&Some(args.case.clone()), &sets)?;
        let (k_seed, rows) = sweep(
            &case,
            &plan,
            args.backend,
            &out.join(format!("seed-{seed}")),
            args.force,
            args.format,
        )?;
        kinds.push(k_seed);
        per_seed.push(rows);
    }
    let folded = seeds::fold(&per_seed);
    // Every seed runs the same test, so the first seed's kind is all of theirs.
    seeds::write_tables(&out, kinds[0], plan.reference_rate, &args.seeds, &folded)?;
    print!("{}", std::fs::read_to_string(out.join("seeds.md"))?);
    println!(
        "wrote {}, {}",
        out.join("seeds.csv").display(),
        out.join("seeds.md").display()
    );
    Ok(())
}

fn sweep(
    base: &Case,
    plan: &SweepPlan,
    backend: Backend,
    out: &Path,
    force: bool,
    format: Format,
) -> Result<(StrengthKind, Vec<SweepRow>)> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut runs = Vec::new();
    let total = plan.rates.len();
    for (k, &rate) in plan.rates.iter().enumerate() {
        let c = rate_case(base, rate, plan.max_strain)?;
        let dir = rate_dir(out, rate);
        let v0 = c.loading.v0();
        let state = rate_state(&dir, &c, force)?;
        let what = state.describe();
        eprintln!(
            "[{}/{total}] {rate} /s (v0 = {v0:.4e} m/s, end time {:.4e} s) in {}: {what}",
            k + 1,
            c.end_time(),
            dir.display()
        );
        let summary = run_in(&c, &dir, state, backend)
            .with_context(|| format!("{rate} /s in {}", dir.display()))?;
        eprintln!(
            "      peak stress {:.4e} Pa{}{}, {} steps, {:.1} s on {}",
            summary.peak_stress,
            summary
                .tensile_strength
                .map(|t| format!(", tensile strength {t:.4e} Pa"))
                .unwrap_or_default(),
            summary
                .peak_tensile_stress
                .map(|t| format!(", peak tensile stress {t:.4e} Pa"))
                .unwrap_or_default(),
            summary.steps,
            summary.wall_seconds,
            summary.backend
        );
        runs.push((rate, v0, summary));
        // The table and picture so far, once the reference rate is done (a long
        // sweep shows its finished rates while the slow ones run).
        if k + 1 < total && runs.iter().any(|r| r.0 == plan.reference_rate) {
            write_sweep(out, base, plan, &runs, format)?;
        }
    }
    let (kind, rows, files) = write_sweep(out, base, plan, &runs, format)?;
    print!("{}", std::fs::read_to_string(out.join("sweep.md"))?);
    println!(
        "wrote {}, {}",
        out.join("sweep.csv").display(),
        out.join("sweep.md").display()
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok((kind, rows))
}

/// Write sweep.csv, sweep.md and the picture of the finished `runs`; returns
/// the strength they report, their rows and the picture's files.
fn write_sweep(
    out: &Path,
    base: &Case,
    plan: &SweepPlan,
    runs: &[(f64, f64, Summary)],
    format: Format,
) -> Result<(StrengthKind, Vec<SweepRow>, Vec<PathBuf>)> {
    let kind = StrengthKind::of(&runs[0].2);
    let rows = rows(runs, plan.reference_rate)?;
    write_tables(out, kind, plan.reference_rate, &rows)?;
    let files = plot::plot_sweep(out, &base.name, kind, plan.reference_rate, &rows, format)?;
    Ok((kind, rows, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Brazilian run without a strength (elastic, or cut off before its peak:
    /// `peak_nominal_stress` only) is still a Brazilian run, with no strength;
    /// a block cut off before its peak has none either, and one that failed
    /// keeps its peak stress.
    #[test]
    fn runs_without_a_strength_report_none() {
        let disc = Summary {
            peak_nominal_stress: Some(9.8e6),
            peak_stress: 3.0e7,
            ..Summary::default()
        };
        assert_eq!(StrengthKind::of(&disc), StrengthKind::Tensile);
        assert!(StrengthKind::of(&disc).strength(&disc).is_nan());
        let mut block = Summary {
            peak_stress: 1.4e8,
            strength_reached: Some(false),
            ..Summary::default()
        };
        assert_eq!(StrengthKind::of(&block), StrengthKind::Compressive);
        assert!(StrengthKind::Compressive.strength(&block).is_nan());
        block.strength_reached = Some(true);
        assert_eq!(StrengthKind::Compressive.strength(&block), 1.4e8);
    }

    /// The embedded data parse: Table 8-4 has the five rates 0.1-120 /s, and the
    /// experiments' quasi-static strengths are the thesis' (≈ 10 MPa tensile from
    /// four Brazilian tests averaging 9.96 MPa, 160 MPa compressive).
    #[test]
    fn reference_data() {
        let t = ReferenceData::of(StrengthKind::Tensile);
        assert_eq!(
            t.thesis.iter().map(|p| p.0).collect::<Vec<_>>(),
            [0.1, 1.0, 10.0, 50.0, 120.0]
        );
        assert!(
            (t.quasi_static / 1e6 - 9.9608).abs() < 1e-3,
            "{}",
            t.quasi_static
        );
        assert!((t.thesis_dif(0.1)[4].1 - 28.51 / 7.93).abs() < 1e-12);
        let c = ReferenceData::of(StrengthKind::Compressive);
        assert_eq!(c.quasi_static, 160e6);
        assert_eq!(c.experiments.len(), 12);
        assert!((c.thesis_dif(1.0)[1].1 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn plan_checks_the_rates() {
        assert!(SweepPlan::new(vec![], None, 0.02).is_err());
        assert!(SweepPlan::new(vec![1.0, -1.0], None, 0.02).is_err());
        assert!(SweepPlan::new(vec![1.0, 1.0], None, 0.02).is_err());
        assert!(SweepPlan::new(vec![1.0, 10.0], Some(5.0), 0.02).is_err());
        assert!(SweepPlan::new(vec![1.0], None, 0.0).is_err());
        let p = SweepPlan::new(vec![10.0, 0.1, 1.0], None, 0.02).expect("plan");
        assert_eq!(p.reference_rate, 0.1);
    }
}
