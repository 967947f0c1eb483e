//! The `rocksph` command line (DESIGN.md "Interfaces"): parse the arguments and
//! hand them to the command in `rocksph::tools`.

use clap::{Parser, Subcommand};
use rocksph::tools;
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

#[derive(Subcommand)]
enum Command {
    /// Run a case (with no case: the embedded default, a 2-D granite Brazilian disc that splits).
    Run(tools::run::Args),
    /// Validate a case and print the values in force and the derived numbers.
    Check(tools::check::Args),
    /// Run the CPU reference and the GPU path on the same case with identical
    /// time steps and print the max and RMS relative differences per field and per
    /// history column; exit non-zero when any RMS difference exceeds the tolerance.
    Compare(tools::compare::Args),
    /// Draw the pictures of a run's output folder into OUT_DIR/plots/: the
    /// stress-strain (Brazilian: force-displacement) curves with the damaged and
    /// failed counts, and damage maps of the snapshots (3-D: slices through the
    /// centre normal to x, y and z); for heterogeneous runs also the mineral map
    /// and the strength-factor histograms per mineral, from the first snapshot.
    Plot(tools::plot::Args),
    /// A strain-rate sweep of one platen- or arc-loaded case: one run per rate
    /// (v0 = rate L / 2) in OUT/rate-<rate>/, sequential and resumable (finished
    /// rates are read back, interrupted ones continue from their checkpoint), then
    /// the dynamic strength table (sweep.csv, sweep.md) with the DIF of strength
    /// and of mean pressure, and sweep.png against the thesis' Table 8-4 and the
    /// experimental granite data.
    Sweep(tools::sweep::Args),
    /// Calibrate the strengths of a platen UCS case to a target UCS (MODEL.md
    /// 10.2): trial runs of the case at its own rate (or --rate), all strengths
    /// scaled by one factor until the simulated UCS is within the tolerance; with
    /// --target-bts and --disc, to a UCS and a Brazilian tensile strength
    /// together by two knobs (the strength scale and --knob), both cases run at
    /// --rate (default 1 /s) each iteration; writes the calibrated case(s) and
    /// calibration.csv to the output folder.
    Calibrate(tools::calibrate::Args),
    /// Parameter studies: convergence over resolution and numerical options.
    Study {
        #[command(subcommand)]
        study: tools::study::Command,
    },
    /// Particle-steps per second, work counts and time per pass for a ladder of
    /// scene sizes in 2-D and 3-D, and how the cost scales with the particle count.
    Bench(tools::bench::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let done = match cli.command {
        Command::Run(a) => tools::run::execute(a),
        Command::Check(a) => tools::check::execute(a),
        Command::Compare(a) => tools::compare::execute(a),
        Command::Plot(a) => tools::plot::execute(a),
        Command::Sweep(a) => tools::sweep::execute(a),
        Command::Calibrate(a) => tools::calibrate::execute(a),
        Command::Study { study } => tools::study::execute(study),
        Command::Bench(a) => tools::bench::execute(a),
    };
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", chain.join(": "));
            ExitCode::FAILURE
        }
    }
}
