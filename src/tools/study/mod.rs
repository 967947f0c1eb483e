//! Parameter studies (DESIGN.md "Who uses it"): the elastic benchmarks measured
//! against their analytic values, and the convergence study over resolution and
//! numerical options.

pub mod benchmarks;
pub mod convergence;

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
    Convergence {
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
    },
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

/// `rocksph study convergence`: run the study, print each run, the orders and
/// the Pareto front, write the files.
pub fn execute(cmd: Command) -> Result<()> {
    let Command::Convergence {
        case,
        benchmark,
        backend,
        resolutions,
        spacings,
        h_over_dx,
        correction,
        out,
        sets,
    } = cmd;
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
    let (q, unit) = benchmark.quantity();
    println!(
        "{}: benchmark {} ({q} [{unit}]), {} runs",
        case.name,
        benchmark.name(),
        backends.len() * opts.h_over_dx.len() * opts.corrections.len() * opts.spacings.len()
    );
    let rows = cv::run_study(&case, &opts, &backends, |r| {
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
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(format!("study-{}", case.name)));
    for f in cv::write_outputs(&out, benchmark, &case.name, &rows)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
