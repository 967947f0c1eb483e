//! The `rocksph` command line (DESIGN.md "Interfaces").

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use rocksph::case::Case;
use rocksph::driver::RunOptions;
use rocksph::resources::{self, MemoryEstimate};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rocksph",
    version,
    about = "SPH for the failure of brittle, heterogeneous solids (GPU with a CPU reference)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum Backend {
    /// A GPU adapter if there is one, else the CPU path (with a warning).
    Auto,
    /// The GPU path; an error when no adapter exists.
    Gpu,
    /// The CPU reference path (f64).
    Cpu,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (with no case: the embedded default, a small 2-D Brazilian disc).
    Run {
        case: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "auto")]
        backend: Backend,
        /// Output folder (default out/<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite the results of an earlier run in the output folder.
        #[arg(long)]
        force: bool,
        /// Continue the run in this output folder from its last checkpoint.
        #[arg(long, value_name = "OUT_DIR", conflicts_with_all = ["out", "force"])]
        resume: Option<PathBuf>,
        /// Override a case field by its JSON path, e.g. --set loading.v0=0.15.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
    /// Validate a case and print the values in force and the derived numbers.
    Check {
        case: Option<PathBuf>,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
    /// Run the CPU reference and the GPU path on the same case with identical
    /// time steps and print the max and RMS relative differences per field and per
    /// history column; exit non-zero when any RMS difference exceeds the tolerance.
    Compare {
        case: Option<PathBuf>,
        /// Steps to run.
        #[arg(long, default_value = "200")]
        steps: u64,
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Largest RMS relative difference accepted (fields and history columns).
        #[arg(long, default_value = "5e-3")]
        tolerance: f64,
        /// Steps between history samples (default: the case's history_every).
        #[arg(long, default_value = "0")]
        every: u64,
    },
    /// Draw the pictures of a run's output folder into OUT_DIR/plots/: the
    /// stress-strain (Brazilian: force-displacement) curves with the damaged and
    /// failed counts, and damage maps of the snapshots (3-D: slices through the
    /// centre normal to x, y and z); for heterogeneous runs also the mineral map
    /// and the strength-factor histograms per mineral, from the first snapshot.
    Plot {
        out_dir: PathBuf,
        /// Snapshots to map: all, last, or STEP,STEP,...
        #[arg(long, default_value = "all")]
        snapshots: rocksph::output::plot::Snapshots,
        /// png, svg or both.
        #[arg(long, default_value = "png")]
        format: rocksph::output::plot::Format,
    },
    /// A strain-rate sweep of one platen- or arc-loaded case: one run per rate
    /// (v0 = rate L / 2) in OUT/rate-<rate>/, sequential and resumable (finished
    /// rates are read back, interrupted ones continue from their checkpoint), then
    /// the dynamic strength table (sweep.csv, sweep.md) with the DIF of strength
    /// and of mean pressure, and sweep.png against the thesis' Table 8-4 and the
    /// experimental granite data.
    Sweep {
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
        #[arg(long, default_value_t = rocksph::sweep::DEFAULT_MAX_STRAIN)]
        max_strain: f64,
        /// png, svg or both.
        #[arg(long, default_value = "png")]
        format: rocksph::output::plot::Format,
    },
    /// Calibrate the strengths of a platen UCS case to a target UCS (MODEL.md
    /// 10.2): trial runs of the case at its own rate, all strengths scaled by one
    /// factor until the simulated UCS is within the tolerance; writes the
    /// calibrated case and calibration.csv to the output folder.
    Calibrate {
        case: PathBuf,
        /// Override a case field first, e.g. --set particles.spacing=1e-3.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Target UCS, Pa (e.g. 157e6).
        #[arg(long, value_name = "PA", allow_negative_numbers = true)]
        target_ucs: f64,
        /// Largest accepted |simulated/target - 1|.
        #[arg(long, default_value = "0.02")]
        tolerance: f64,
        /// Most trial runs; an error with the last error when none converged.
        #[arg(long, default_value = "8")]
        max_iterations: u32,
        /// Trial runs on the CPU, the GPU, or (auto) the GPU if there is one.
        #[arg(long, value_enum, default_value = "auto")]
        backend: Backend,
        /// Scale update: ratio (the thesis: s <- s target/simulated) or secant.
        #[arg(long, default_value = "ratio")]
        method: rocksph::calibrate::Method,
        /// Overwrite an earlier calibration's files in the output folder.
        #[arg(long)]
        force: bool,
        /// Output folder (default out/<case name>-calibration).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Parameter studies (issue 6).
    Study {
        #[command(subcommand)]
        study: StudyCommand,
    },
    /// Particle-steps per second, work counts and time per pass for a ladder of
    /// scene sizes in 2-D and 3-D, and how the cost scales with the particle count.
    Bench {
        /// cpu, gpu, or (default) both paths on the same scenes in one run, with
        /// the GPU/CPU ratio; auto: the GPU if there is one, else the CPU.
        #[arg(long, value_enum)]
        backend: Option<Backend>,
        /// Write the table as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Timed steps per scene (default: about 6e6 particle-steps, 4 to 200 steps).
        #[arg(long)]
        steps: Option<u32>,
        /// Only the 2-D or only the 3-D scenes.
        #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
        dims: Option<u8>,
        /// Instead of the size ladder, the feature matrix: the smallest scene of
        /// each dimension with elastic/damage, energy, heterogeneity and kernel
        /// correction switched on and off, each relative to the plain elastic one.
        #[arg(long)]
        features: bool,
        /// Run every scene this many times, round after round, and report medians
        /// (the feature matrix: medians of per-round ratios to the elastic scene).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
        repeat: u32,
    },
}

#[derive(Subcommand)]
enum StudyCommand {
    /// An elastic benchmark (wave speed, modulus, Hondros centre stress or the
    /// oscillating plate's period) at several spacings, h/dx and kernel
    /// corrections: error against the analytic value, wall time, the observed
    /// order and the Pareto front; writes convergence.csv, .md and .png.
    Convergence {
        case: PathBuf,
        /// wave, modulus, hondros or plate (default: inferred from the case).
        #[arg(long)]
        benchmark: Option<rocksph::study::benchmarks::Benchmark>,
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

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum StudyBackendArg {
    Cpu,
    Gpu,
    Both,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum CorrectionArg {
    On,
    Off,
    Both,
}

/// `rocksph study convergence`: run the study, print each run, the orders and
/// the Pareto front, write the files.
fn study_convergence(cmd: StudyCommand) -> Result<()> {
    use rocksph::case::KernelCorrection;
    use rocksph::state::{Scene, SolverError, Stepper};
    use rocksph::study::{benchmarks::Benchmark, convergence as cv};
    let StudyCommand::Convergence {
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
        Ok(Box::new(rocksph::cpu::CpuStepper::new(s)))
    };
    let ctx = if backend == StudyBackendArg::Cpu {
        None
    } else {
        Some(rocksph::gpu::GpuContext::new()?.context(
            "--backend gpu: no GPU adapter found; install a Vulkan driver or use --backend cpu",
        )?)
    };
    let gpu = |s: &Scene| -> std::result::Result<Box<dyn Stepper>, SolverError> {
        let ctx = ctx
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no GPU context".into()))?;
        Ok(Box::new(rocksph::gpu::GpuStepper::new(ctx, s)?))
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

fn load_case(path: &Option<PathBuf>, sets: &[String]) -> Result<Case> {
    Ok(match path {
        Some(p) => Case::from_file(p, sets)?,
        None => Case::from_json(rocksph::case::DEFAULT_CASE, sets)?,
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", chain.join(": "));
            ExitCode::FAILURE
        }
    }
}

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            case,
            backend,
            out,
            force,
            resume,
            sets,
        } => {
            let given = match (&resume, &case) {
                (Some(_), None) => None,
                _ => Some(load_case(&case, &sets)?),
            };
            let header = match &resume {
                Some(dir) => Some(rocksph::driver::checkpoint::read_header(dir)?),
                None => None,
            };
            let case = match (&header, &given) {
                (Some(h), _) => h.case.clone(),
                (None, Some(c)) => c.clone(),
                (None, None) => unreachable!("a case is loaded unless resuming"),
            };
            let out = match &resume {
                Some(dir) => dir.clone(),
                None => out.unwrap_or_else(|| PathBuf::from("out").join(&case.name)),
            };
            if resume.is_none() {
                rocksph::driver::check_output_dir(&out, force)?;
            }
            let scene = rocksph::state::Scene::new(&case);
            // Size the scene before anything scene-sized is allocated (issue 7).
            let particles = match &header {
                Some(h) => h.particles as u64,
                None => rocksph::setup::particle_count(&case),
            };
            let mut stepper = sized_stepper(backend, &scene, particles)?;
            let state = match &resume {
                Some(_) => None,
                None => Some(rocksph::setup::try_build(&case).map_err(anyhow::Error::msg)?),
            };
            let info = stepper.info();
            eprintln!(
                "backend {}: {}{}{}",
                info.backend,
                info.adapter,
                if info.driver.is_empty() {
                    String::new()
                } else {
                    format!(", driver {}", info.driver)
                },
                if info.api.is_empty() {
                    String::new()
                } else {
                    format!(", {}", info.api)
                }
            );
            let opts = RunOptions {
                out_dir: Some(out.clone()),
                progress: true,
            };
            let r = match state {
                None => rocksph::driver::resume(given.as_ref(), stepper.as_mut(), &opts),
                Some(state) => rocksph::driver::run_from(&scene, state, stepper.as_mut(), &opts),
            }
            .with_context(|| format!("running case '{}'", case.name))?;
            let s = &r.summary;
            println!(
                "{}: {} particles, {} steps to t = {:.4e} s ({}) in {:.1} s on {} ({:.3e} particle-steps/s){}",
                s.case,
                s.particles,
                s.steps,
                s.end_time,
                s.stop_reason,
                s.wall_seconds,
                s.adapter,
                s.particle_steps_per_second,
                // A free or clamped scene has no boundary stress to report.
                if !case.loading.loads_specimen() {
                    String::new()
                } else {
                    format!(
                        "; peak stress {:.4e} Pa at strain {:.4e}{}",
                        s.peak_stress,
                        s.strain_at_peak,
                        s.tensile_strength
                            .or(s.peak_tensile_stress)
                            .map(|t| format!("; tensile strength {t:.4e} Pa"))
                            .unwrap_or_default()
                    )
                }
            );
            println!("outputs in {}", out.display());
            Ok(())
        }
        Command::Compare {
            case,
            steps,
            sets,
            tolerance,
            every,
        } => {
            let case = load_case(&case, &sets)?;
            let ctx = rocksph::gpu::GpuContext::new()?
                .ok_or_else(|| anyhow::anyhow!("compare: no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers)"))?;
            let info = ctx.backend_info();
            println!(
                "{}: CPU reference (f64) against {} ({})",
                case.name, info.adapter, info.driver
            );
            let c = rocksph::compare::compare(&case, &ctx, steps, every)?;
            print!("{}", rocksph::compare::format(&c));
            let worst = c.worst_rms();
            if worst > tolerance {
                anyhow::bail!("largest RMS relative difference {worst:.3e} exceeds the tolerance {tolerance:.3e}");
            }
            println!(
                "largest RMS relative difference {worst:.3e} within the tolerance {tolerance:.3e}"
            );
            Ok(())
        }
        Command::Check { case, sets } => {
            let case = load_case(&case, &sets)?;
            rocksph::report::print_check(&case).map_err(anyhow::Error::msg)
        }
        Command::Plot {
            out_dir,
            snapshots,
            format,
        } => {
            let files = rocksph::output::plot::plot(
                &out_dir,
                &rocksph::output::plot::PlotOptions { snapshots, format },
            )?;
            for f in &files {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Bench {
            backend,
            json,
            steps,
            dims,
            features,
            repeat,
        } => bench(backend, json, steps, dims, features, repeat),
        Command::Sweep {
            case,
            rates,
            backend,
            out,
            force,
            sets,
            reference_rate,
            max_strain,
            format,
        } => {
            let base = load_case(&Some(case), &sets)?;
            let plan = rocksph::sweep::SweepPlan::new(rates, reference_rate, max_strain)?;
            let out =
                out.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", base.name)));
            sweep(&base, &plan, backend, &out, force, format)
        }
        Command::Calibrate {
            case,
            sets,
            target_ucs,
            tolerance,
            max_iterations,
            method,
            backend,
            out,
            force,
        } => {
            let case = Case::from_file(&case, &sets)?;
            let opts = rocksph::calibrate::Options {
                target: target_ucs,
                tolerance,
                max_iterations,
                method,
            };
            let out = out
                .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-calibration", case.name)));
            calibrate(&case, &opts, backend, &out, force)
        }
        Command::Study { study } => study_convergence(study),
    }
}

/// The stepper for `--backend` on a scene of `particles` particles, after the
/// memory estimate has been checked against the host (and, in `make_stepper`,
/// the adapter), before anything scene-sized is allocated (issue 7).
fn sized_stepper(
    backend: Backend,
    scene: &rocksph::state::Scene,
    particles: u64,
) -> Result<Box<dyn rocksph::state::Stepper>> {
    let estimate = MemoryEstimate::of(scene, particles);
    let host = resources::host_available()?;
    // Whichever path runs needs at least the smaller host estimate.
    let first = match backend {
        Backend::Cpu => resources::Path::Cpu,
        _ => resources::Path::Gpu,
    };
    estimate.check_host(first, host.as_ref())?;
    // A malformed ROCKSPH_GPU_MEMORY_GIB is an error, not a reason to fall back.
    resources::gpu_memory(false)?;
    let stepper = make_stepper(backend, scene, &estimate)?;
    if stepper.info().backend == "cpu" {
        estimate.check_host(resources::Path::Cpu, host.as_ref())?;
    }
    Ok(stepper)
}

/// `rocksph calibrate`: the trials on `backend`, the table, the files in `out`.
fn calibrate(
    case: &Case,
    opts: &rocksph::calibrate::Options,
    backend: Backend,
    out: &std::path::Path,
    force: bool,
) -> Result<()> {
    use rocksph::calibrate as cal;
    cal::check(case, opts)?;
    let (csv_path, case_path) = cal::output_paths(out, case);
    if !force && (csv_path.exists() || case_path.exists()) {
        anyhow::bail!(
            "output folder {} already holds a calibration ({}); choose another --out or pass --force to overwrite",
            out.display(),
            csv_path.display()
        );
    }
    println!(
        "calibrating '{}' to a UCS of {:.4} MPa within ±{} % ({:?} update, at most {} trials)",
        case.name,
        opts.target / 1e6,
        100.0 * opts.tolerance,
        opts.method,
        opts.max_iterations
    );
    println!("{}", cal::table_header(case));
    let mut shown = false;
    let mut trial = |c: &Case| -> Result<rocksph::driver::RunResult> {
        let scene = rocksph::state::Scene::new(c);
        let mut stepper = sized_stepper(backend, &scene, rocksph::setup::particle_count(c))?;
        if !shown {
            let info = stepper.info();
            eprintln!("trials on {}: {}", info.backend, info.adapter);
            shown = true;
        }
        let opts = RunOptions {
            out_dir: None,
            progress: true,
        };
        rocksph::driver::run(c, stepper.as_mut(), &opts)
    };
    let result = cal::calibrate(case, opts, &mut trial, &mut |it| {
        println!("{}", cal::table_row(it))
    })?;
    for p in cal::write(out, case, &result, opts)? {
        println!("wrote {}", p.display());
    }
    if !result.converged {
        return Err(cal::not_converged(&result, opts).into());
    }
    Ok(())
}

/// The stepper for `--backend`: `cpu` the reference; `gpu` the best adapter
/// (hardware first, then software) or an error; `auto` the GPU when there is an
/// adapter, else the CPU with a warning. Scenes over the adapter's limits are
/// refused up front, from the memory estimate and before any buffer exists (for
/// `auto`: with a warning, on the CPU).
fn make_stepper(
    backend: Backend,
    scene: &rocksph::state::Scene,
    estimate: &MemoryEstimate,
) -> Result<Box<dyn rocksph::state::Stepper>> {
    use rocksph::gpu::{GpuContext, GpuStepper};
    if backend == Backend::Cpu {
        return Ok(Box::new(rocksph::cpu::CpuStepper::new(scene)));
    }
    let gpu = GpuContext::new().and_then(|ctx| match ctx {
        None => Ok(None),
        Some(ctx) => {
            let memory = resources::gpu_memory(ctx.is_software())
                .map_err(|e| rocksph::state::SolverError::Limits(e.to_string()))?;
            estimate.check_gpu(&ctx.limits, &memory)?;
            let s = GpuStepper::new(&ctx, scene)?;
            s.check_limits(estimate.particles as usize)?;
            Ok(Some(s))
        }
    });
    match (backend, gpu) {
        (_, Ok(Some(s))) => Ok(Box::new(s)),
        (Backend::Gpu, Ok(None)) => anyhow::bail!(
            "--backend gpu: no GPU adapter found (neither hardware nor software such as lavapipe); install a Vulkan driver or use --backend cpu"
        ),
        (Backend::Gpu, Err(e)) => Err(anyhow::Error::new(e).context("--backend gpu")),
        (_, Ok(None)) => {
            eprintln!("warning: no GPU adapter found; running the CPU reference path");
            Ok(Box::new(rocksph::cpu::CpuStepper::new(scene)))
        }
        (_, Err(e)) => {
            eprintln!("warning: GPU path unavailable ({e}); running the CPU reference path");
            Ok(Box::new(rocksph::cpu::CpuStepper::new(scene)))
        }
    }
}

/// `rocksph sweep`: run (or read back, or resume) each rate, then write the
/// table and the picture.
fn sweep(
    base: &Case,
    plan: &rocksph::sweep::SweepPlan,
    backend: Backend,
    out: &std::path::Path,
    force: bool,
    format: rocksph::output::plot::Format,
) -> Result<()> {
    use rocksph::sweep::{rate_case, rate_dir, rate_state, write_rate_case, RateState};
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut runs = Vec::new();
    let total = plan.rates.len();
    for (k, &rate) in plan.rates.iter().enumerate() {
        let c = rate_case(base, rate, plan.max_strain)?;
        let dir = rate_dir(out, rate);
        let v0 = c.loading.v0();
        let state = rate_state(&dir, &c, force)?;
        let what = match state {
            RateState::Done(_) => "done earlier, read back",
            RateState::Resume => "continuing from its checkpoint",
            RateState::Fresh => "running",
        };
        eprintln!(
            "[{}/{total}] {rate} /s (v0 = {v0:.4e} m/s, end time {:.4e} s) in {}: {what}",
            k + 1,
            c.run.end_time,
            dir.display()
        );
        let opts = RunOptions {
            out_dir: Some(dir.clone()),
            progress: true,
        };
        let scene = rocksph::state::Scene::new(&c);
        let summary = match state {
            RateState::Done(s) => *s,
            RateState::Resume => {
                let header = rocksph::driver::checkpoint::read_header(&dir)?;
                let mut st = sized_stepper(backend, &scene, header.particles as u64)?;
                rocksph::driver::resume(Some(&c), st.as_mut(), &opts)
                    .with_context(|| format!("resuming {rate} /s in {}", dir.display()))?
                    .summary
            }
            RateState::Fresh => {
                write_rate_case(&dir, &c)?;
                let mut st = sized_stepper(backend, &scene, rocksph::setup::particle_count(&c))?;
                let state = rocksph::setup::try_build(&c).map_err(anyhow::Error::msg)?;
                rocksph::driver::run_from(&scene, state, st.as_mut(), &opts)
                    .with_context(|| format!("running {rate} /s in {}", dir.display()))?
                    .summary
            }
        };
        eprintln!(
            "      peak stress {:.4e} Pa{}, {} steps, {:.1} s on {}",
            summary.peak_stress,
            summary
                .tensile_strength
                .map(|t| format!(", tensile strength {t:.4e} Pa"))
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
    let files = write_sweep(out, base, plan, &runs, format)?;
    print!("{}", std::fs::read_to_string(out.join("sweep.md"))?);
    println!(
        "wrote {}, {}",
        out.join("sweep.csv").display(),
        out.join("sweep.md").display()
    );
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Write sweep.csv, sweep.md and the picture of the finished `runs`.
fn write_sweep(
    out: &std::path::Path,
    base: &Case,
    plan: &rocksph::sweep::SweepPlan,
    runs: &[(f64, f64, rocksph::output::summary::Summary)],
    format: rocksph::output::plot::Format,
) -> Result<Vec<PathBuf>> {
    let kind = rocksph::sweep::StrengthKind::of(&runs[0].2);
    let rows = rocksph::sweep::rows(runs, plan.reference_rate)?;
    rocksph::sweep::write_tables(out, kind, plan.reference_rate, &rows)?;
    rocksph::output::sweep_plot::plot_sweep(
        out,
        &base.name,
        kind,
        plan.reference_rate,
        &rows,
        format,
    )
}

/// `rocksph bench`: run the scene ladder on the chosen backend, print the table,
/// optionally write it as JSON.
fn bench(
    backend: Option<Backend>,
    json: Option<PathBuf>,
    steps: Option<u32>,
    dims: Option<u8>,
    features: bool,
    repeat: u32,
) -> Result<()> {
    use rocksph::bench;
    use rocksph::gpu::{GpuContext, GpuStepper};
    let scenes = if features {
        bench::feature_scenes(dims.map(usize::from))?
    } else {
        bench::scenes(dims.map(usize::from))?
    };
    let want_cpu = matches!(backend, None | Some(Backend::Cpu));
    let want_gpu = matches!(backend, None | Some(Backend::Gpu) | Some(Backend::Auto));
    let ctx = if want_gpu {
        match GpuContext::new()? {
            Some(c) => Some(c),
            None if backend == Some(Backend::Gpu) => anyhow::bail!(
                "bench --backend gpu: no GPU adapter found (neither hardware nor software such as lavapipe)"
            ),
            None => {
                eprintln!("warning: no GPU adapter found; benchmarking the CPU path only");
                None
            }
        }
    } else {
        None
    };
    let run_cpu = want_cpu || (backend == Some(Backend::Auto) && ctx.is_none());
    println!(
        "rocksph bench on {} ({} threads), {}{}",
        bench::machine_name(),
        rayon::current_num_threads(),
        bench::utc_date(),
        ctx.as_ref()
            .map(|c| {
                let i = c.backend_info();
                format!("; GPU adapter {} ({}, {})", i.adapter, i.driver, i.api)
            })
            .unwrap_or_default()
    );
    let progress = |r: &bench::BenchRow| {
        eprintln!(
            "measured {} {} ({} particles, {} steps, {:.1} s)",
            r.backend, r.scene, r.particles, r.steps, r.wall_seconds
        )
    };
    let mut rows = Vec::new();
    // Round after round, and within a round scene by scene with both backends
    // in turn, so a long ladder reports early and a slow spell of the machine
    // hits every scene of a round alike. Each round starts one scene later
    // than the one before, so no scene always runs first (cold caches) or
    // always right after the same neighbour.
    for round in 0..repeat {
        if repeat > 1 {
            eprintln!("round {} of {repeat}", round + 1);
        }
        let start = round as usize % scenes.len().max(1);
        for s in scenes[start..].iter().chain(&scenes[..start]) {
            let one = std::slice::from_ref(s);
            let mut measured = Vec::new();
            if run_cpu {
                measured.extend(bench::bench_cpu(one, steps, progress)?);
            }
            if let Some(ctx) = &ctx {
                measured.extend(bench::bench_with(
                    one,
                    steps,
                    |sc| Ok(Box::new(GpuStepper::new(ctx, sc)?) as Box<dyn bench::Benchable>),
                    progress,
                )?);
            }
            rows.extend(measured.into_iter().map(|mut r| {
                r.round = round;
                r
            }));
        }
    }
    let mut report = bench::report(rows);
    let typical = bench::median_rows(&report.rows);
    if features {
        report.features = bench::feature_summary(&report.rows);
        println!();
        if repeat > 1 {
            println!(
                "feature matrix, {repeat} rounds: ratios to the elastic scene of the same round"
            );
        }
        print!("{}", bench::feature_table(&report.features));
        println!();
    }
    if repeat > 1 {
        println!("the median round of each scene:");
    }
    bench::print_table(&typical, &report.scaling);
    rocksph::gpu::bench::print_work(&typical);
    report.microstructure = bench::microstructure::bench(6.25e-4).map_err(anyhow::Error::msg)?;
    bench::microstructure::print(&report.microstructure);
    if let Some(path) = json {
        let text = serde_json::to_vec_pretty(&report)?;
        rocksph::output::write_atomic(&path, &text)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
