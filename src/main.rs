//! The `rocksph` command line (DESIGN.md "Interfaces").

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use rocksph::case::Case;
use rocksph::driver::{run, RunOptions};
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
    /// Particle-steps per second, work counts and time per pass for a ladder of
    /// scene sizes in 2-D and 3-D, and how the cost scales with the particle count.
    Bench {
        #[arg(long, value_enum, default_value = "cpu")]
        backend: Backend,
        /// Write the table as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Timed steps per scene (default: about 6e6 particle-steps, 4 to 200 steps).
        #[arg(long)]
        steps: Option<u32>,
        /// Only the 2-D or only the 3-D scenes.
        #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
        dims: Option<u8>,
    },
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
            sets,
        } => {
            let case = load_case(&case, &sets)?;
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&case.name));
            if backend == Backend::Gpu {
                anyhow::bail!("--backend gpu: the GPU path is not built into this version yet; use --backend cpu");
            }
            if backend == Backend::Auto {
                eprintln!("warning: no GPU path in this build; running the CPU reference path");
            }
            let scene = rocksph::state::Scene::new(&case);
            let mut stepper = rocksph::cpu::CpuStepper::new(&scene);
            let r = run(
                &case,
                &mut stepper,
                &RunOptions {
                    out_dir: Some(out.clone()),
                    progress: true,
                },
            )
            .with_context(|| format!("running case '{}'", case.name))?;
            let s = &r.summary;
            println!(
                "{}: {} particles, {} steps to t = {:.4e} s ({}) in {:.1} s on {} ({:.3e} particle-steps/s); peak stress {:.4e} Pa at strain {:.4e}{}",
                s.case,
                s.particles,
                s.steps,
                s.end_time,
                s.stop_reason,
                s.wall_seconds,
                s.adapter,
                s.particle_steps_per_second,
                s.peak_stress,
                s.strain_at_peak,
                s.tensile_strength.map(|t| format!("; tensile strength {t:.4e} Pa")).unwrap_or_default()
            );
            println!("outputs in {}", out.display());
            Ok(())
        }
        Command::Check { case, sets } => {
            let case = load_case(&case, &sets)?;
            rocksph::report::print_check(&case);
            Ok(())
        }
        Command::Bench {
            backend,
            json,
            steps,
            dims,
        } => bench(backend, json, steps, dims),
    }
}

/// `rocksph bench`: run the scene ladder on the chosen backend, print the table,
/// optionally write it as JSON.
fn bench(
    backend: Backend,
    json: Option<PathBuf>,
    steps: Option<u32>,
    dims: Option<u8>,
) -> Result<()> {
    use rocksph::bench;
    if backend != Backend::Cpu {
        anyhow::bail!("bench --backend {backend:?}: only the CPU path is built into this version; use --backend cpu");
    }
    let scenes = bench::scenes(dims.map(usize::from))?;
    println!(
        "rocksph bench on {} ({} threads), {}",
        bench::machine_name(),
        rayon::current_num_threads(),
        bench::utc_date()
    );
    let rows = bench::bench_cpu(&scenes, steps, |r| {
        eprintln!(
            "measured {} {} ({} particles, {} steps, {:.1} s)",
            r.backend, r.scene, r.particles, r.steps, r.wall_seconds
        )
    })?;
    let report = bench::report(rows);
    bench::print_table(&report.rows, &report.scaling);
    if let Some(path) = json {
        let text = serde_json::to_vec_pretty(&report)?;
        rocksph::output::write_atomic(&path, &text)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
