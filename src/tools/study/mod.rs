//! Parameter studies (DESIGN.md "Who uses it"): the elastic benchmarks measured
//! against their analytic values, and the convergence study over resolution and
//! numerical options.

pub mod benchmarks;
pub mod convergence;
pub mod envelope;
pub mod hondros_profile;

use crate::case::{Case, KernelCorrection};
use crate::state::{Scene, SolverError, Stepper};
use anyhow::{Context, Result};
use benchmarks::Benchmark;
use convergence as cv;
use std::path::PathBuf;

/// The studies of `rocksph study`.
#[derive(clap::Subcommand)]
pub enum Command {
    /// An elastic benchmark (wave speed, modulus, Hondros centre stress or the
    /// oscillating plate's period) at several spacings, h/dx and kernel
    /// corrections: error against the analytic value, wall time, the observed
    /// order and the Pareto front; writes convergence.csv, .md and .png.
    Convergence(ConvergenceArgs),
    /// σxx and σyy along the loaded diameter of an elastic Brazilian disc at
    /// the end of its run, against Hondros' solution for the measured arc force
    /// (thesis §4.3.1); writes hondros-profile-<backend>.csv, .md and .png.
    HondrosProfile {
        case: PathBuf,
        /// cpu, gpu or both.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: StudyBackendArg,
        /// Output folder (default out/hondros-profile-<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// png, svg or both.
        #[arg(long, default_value = "png")]
        format: crate::tools::plot::Format,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
    /// The strength envelope of a platen-loaded case under lateral confinement
    /// (thesis §6.4): one run per confinement, the peak σ1 against σ3, its line
    /// against Zhao's triaxial tests (thesis Table 3-1) and the strength
    /// surface's own envelope; writes envelope.csv, .md and .png. Resumable.
    Envelope {
        case: PathBuf,
        /// Confining stresses σ3, Pa, compression positive, comma-separated
        /// (e.g. 0,5e6,1e7,2e7).
        #[arg(long, value_delimiter = ',', required = true)]
        confinements: Vec<f64>,
        #[arg(long, value_enum, default_value = "auto")]
        backend: crate::tools::backend::Backend,
        /// Output folder (default out/<case name>-envelope).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run every confinement again, ignoring earlier results in the folder.
        #[arg(long)]
        force: bool,
        /// png, svg or both.
        #[arg(long, default_value = "png")]
        format: crate::tools::plot::Format,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
}

/// `rocksph study convergence`.
#[derive(clap::Args)]
pub struct ConvergenceArgs {
    case: PathBuf,
    /// wave, modulus, hondros or plate (default: inferred from the case).
    #[arg(long)]
    benchmark: Option<Benchmark>,
    /// cpu, gpu or both.
    #[arg(long, value_enum, default_value = "cpu")]
    backend: StudyBackendArg,
    /// Number of spacings, from the case's spacing times 2^((N-1)/2) down to
    /// the case's spacing in steps of sqrt(2).
    #[arg(long, default_value = "3", conflicts_with = "spacings")]
    resolutions: usize,
    /// Explicit spacings, m.
    #[arg(long, value_delimiter = ',')]
    spacings: Option<Vec<f64>>,
    /// Smoothing ratios h/dx.
    #[arg(
        long = "h-over-dx",
        value_delimiter = ',',
        default_value = "1.0,1.2,1.5"
    )]
    h_over_dx: Vec<f64>,
    /// Kernel correction: on, off or both.
    #[arg(long, value_enum, default_value = "both")]
    correction: CorrectionArg,
    /// Output folder (default out/study-<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
}

/// `--backend` of a study: each path, or both in one study.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum StudyBackendArg {
    Cpu,
    Gpu,
    Both,
}

/// `--correction` of a study: with the kernel correction, without, or both.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum CorrectionArg {
    On,
    Off,
    Both,
}

/// `rocksph study ...`.
pub fn execute(cmd: Command) -> Result<()> {
    match cmd {
        Command::Convergence(args) => convergence_study(args),
        Command::HondrosProfile {
            case,
            backend,
            out,
            format,
            sets,
        } => hondros_profile_study(&case, backend, out, format, &sets),
        Command::Envelope {
            case,
            confinements,
            backend,
            out,
            force,
            format,
            sets,
        } => {
            let case = Case::from_file(&case, &sets)?;
            let out =
                out.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-envelope", case.name)));
            let rows = envelope::run_series(&case, &confinements, backend, &out, force)?;
            let files = envelope::write_outputs(&out, &case, &rows, format)?;
            print!("{}", envelope::envelope_md(&case, &rows));
            for f in files {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
    }
}

/// The steppers a study's `--backend` asks for, each by name; the GPU's
/// context is made once and shared.
fn with_backends<T>(
    backend: StudyBackendArg,
    mut body: impl FnMut(&[cv::StudyBackend]) -> Result<T>,
) -> Result<T> {
    let cpu = |s: &Scene| -> std::result::Result<Box<dyn Stepper>, SolverError> {
        Ok(Box::new(crate::cpu::CpuStepper::new(s)))
    };
    let ctx = if backend == StudyBackendArg::Cpu {
        None
    } else {
        Some(crate::gpu::GpuContext::new()?.context(
            "--backend gpu: no GPU adapter found; install a Vulkan driver or use --backend cpu",
        )?)
    };
    let gpu = |s: &Scene| -> std::result::Result<Box<dyn Stepper>, SolverError> {
        let ctx = ctx
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no GPU context".into()))?;
        Ok(Box::new(crate::gpu::GpuStepper::new(ctx, s)?))
    };
    let mut backends = Vec::new();
    if backend != StudyBackendArg::Gpu {
        backends.push(cv::StudyBackend {
            name: "cpu".into(),
            make: &cpu,
        });
    }
    if backend != StudyBackendArg::Cpu {
        backends.push(cv::StudyBackend {
            name: "gpu".into(),
            make: &gpu,
        });
    }
    body(&backends)
}

/// `rocksph study hondros-profile`: run the disc on each backend, print the
/// summary, write the files.
fn hondros_profile_study(
    case: &std::path::Path,
    backend: StudyBackendArg,
    out: Option<PathBuf>,
    format: crate::tools::plot::Format,
    sets: &[String],
) -> Result<()> {
    let case = Case::from_file(case, sets)?;
    let profiles = with_backends(backend, |backends| {
        backends
            .iter()
            .map(|b| {
                eprintln!("{}: running on {}", case.name, b.name);
                let profile = benchmarks::diameter_profile(b.make, &case)
                    .with_context(|| format!("the {} run", b.name))?;
                Ok(hondros_profile::BackendProfile {
                    backend: b.name.clone(),
                    profile,
                })
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let out =
        out.unwrap_or_else(|| PathBuf::from("out").join(format!("hondros-profile-{}", case.name)));
    let files = hondros_profile::write_outputs(&out, &case.name, &profiles, format)?;
    print!("{}", hondros_profile::summary_md(&case.name, &profiles));
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// `rocksph study convergence`: run the study, print each run, the orders and
/// the Pareto front, write the files.
fn convergence_study(args: ConvergenceArgs) -> Result<()> {
    let ConvergenceArgs {
        case,
        benchmark,
        backend,
        resolutions,
        spacings,
        h_over_dx,
        correction,
        out,
        sets,
    } = args;
    let case = Case::from_file(&case, &sets)?;
    let benchmark = match benchmark {
        Some(b) => b,
        None => Benchmark::infer(&case).context(
            "cannot tell the benchmark from the case; pass --benchmark wave|modulus|hondros|plate",
        )?,
    };
    if resolutions < 2 && spacings.is_none() {
        anyhow::bail!("--resolutions {resolutions}: an order needs at least 2");
    }
    let opts = cv::StudyOptions {
        benchmark,
        spacings: spacings
            .unwrap_or_else(|| cv::spacings_down_to(case.particles.spacing, resolutions)),
        h_over_dx,
        corrections: match correction {
            CorrectionArg::On => vec![KernelCorrection::Full],
            CorrectionArg::Off => vec![KernelCorrection::None],
            CorrectionArg::Both => vec![KernelCorrection::Full, KernelCorrection::None],
        },
    };
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(format!("study-{}", case.name)));
    with_backends(backend, |backends| {
        convergence_report(&case, &opts, backends, &out)
    })
}

fn convergence_report(
    case: &Case,
    opts: &cv::StudyOptions,
    backends: &[cv::StudyBackend],
    out: &std::path::Path,
) -> Result<()> {
    let benchmark = opts.benchmark;
    let (q, unit) = benchmark.quantity();
    println!(
        "{}: benchmark {} ({q} [{unit}]), {} runs",
        case.name,
        benchmark.name(),
        backends.len() * opts.h_over_dx.len() * opts.corrections.len() * opts.spacings.len()
    );
    let rows = cv::run_study(case, opts, backends, |r| {
        match &r.result {
        Ok(m) => println!(
            "  {} h/dx {} correction {} dx {:.4e} m: {} particles, {} steps, {q} {:.5e} (analytic {:.5e}), error {:.3} %, {:.2} s",
            r.backend, r.h_over_dx, cv::correction_name(r.correction), r.spacing, m.particles, m.steps, m.value, m.analytic, 100.0 * m.error(), m.wall_seconds
        ),
        Err(e) => println!(
            "  {} h/dx {} correction {} dx {:.4e} m: failed: {e}",
            r.backend, r.h_over_dx, cv::correction_name(r.correction), r.spacing
        ),
    }
    })?;
    println!("observed order p = ln(e_coarse/e_fine)/ln(dx_coarse/dx_fine):");
    for o in cv::orders(&rows) {
        println!(
            "  {} h/dx {} correction {}: p = {:.2}, finest error {:.3} % in {:.2} s",
            o.backend,
            o.h_over_dx,
            cv::correction_name(o.correction),
            o.order,
            100.0 * o.finest_error,
            o.finest_wall
        );
    }
    println!("Pareto front (no run both faster and more accurate):");
    for (r, _) in rows.iter().zip(cv::pareto(&rows)).filter(|(_, p)| *p) {
        println!(
            "  {} h/dx {} correction {} dx {:.4e} m: error {:.3} % in {:.2} s",
            r.backend,
            r.h_over_dx,
            cv::correction_name(r.correction),
            r.spacing,
            100.0 * r.error(),
            r.wall()
        );
    }
    for f in cv::write_outputs(out, benchmark, &case.name, &rows)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
