//! `rocksph run`: one case from start to end (or from its last checkpoint) on the
//! chosen backend, with the outputs in one folder and a one-line summary.

use super::backend::{resolve_output_defaults, resume_output_defaults, sized_stepper, Backend};
use super::load_case;
use crate::case::Case;
use crate::driver::{self, checkpoint, RunOptions, RunResult};
use crate::output::history::HistoryRow;
use crate::output::{Summary, SummaryExtras};
use crate::state::{BackendInfo, ParticleState, Scene, Stepper};
use anyhow::{Context, Result};
use std::path::PathBuf;

/// The summary's set-up entries of `case` whose particles are `state` (its
/// initial state or a checkpoint's: the materials and groups do not change in a
/// run): the realised mineral fractions of the specimen and of its parent
/// block, and the material table.
pub fn summary_extras(case: &Case, state: &ParticleState) -> SummaryExtras {
    SummaryExtras {
        mineral_fractions: crate::setup::microstructure::mineral_fractions(case, state),
        materials: crate::output::summary::materials(case),
        parent_mineral_fractions: crate::setup::cut::parent_report(case)
            .and_then(|r| r.ok())
            .map(|r| r.fractions),
    }
}

/// The initial state of `case` (`setup`) and its summary extras.
pub fn prepare(case: &Case) -> Result<(ParticleState, SummaryExtras)> {
    let state = crate::setup::try_build(case).map_err(anyhow::Error::msg)?;
    let extras = summary_extras(case, &state);
    Ok((state, extras))
}

/// Run `case` from its initial state to its stop on `stepper`, writing outputs
/// per `opts` (its `extras` are filled in here): `rocksph run` without the
/// command line, for the other commands and the tests.
pub fn run_case(case: &Case, stepper: &mut dyn Stepper, opts: &RunOptions) -> Result<RunResult> {
    let scene = Scene::new(case);
    let (state, extras) = prepare(case)?;
    let opts = RunOptions {
        extras,
        ..opts.clone()
    };
    Ok(driver::run_from(&scene, state, stepper, &opts)?)
}

#[derive(clap::Args)]
pub struct Args {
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
}

/// The backend line printed before a run: name, adapter, driver and API.
pub fn backend_line(info: &BackendInfo) -> String {
    format!(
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
    )
}

/// The summary line's end for a damage run that stopped before its post-peak
/// criterion: that it did, and the largest stress it reached, named as no
/// strength.
fn strength_not_reached(case: &Case, s: &Summary) -> String {
    let criterion = match case.run.stop_after_peak_fraction {
        Some(f) => format!("its stress fell below {f} of the peak"),
        None => format!(
            "its stress fell below {} of the peak",
            driver::strength_reached::PEAK_FALL
        ),
    };
    let raise = match s.stop_reason.as_str() {
        "end strain" => "raise run.end_strain",
        "max steps" => "raise run.max_steps",
        _ if case.run.end_time.is_some() => "raise run.end_time",
        _ => "give a longer run.end_time",
    };
    format!(
        "; strength not reached: the run stopped ({}) before {criterion}; the largest stress reached {:.4e} Pa at strain {:.4e} is no strength ({raise})",
        s.stop_reason, s.peak_stress, s.strain_at_peak
    )
}

/// Run (or resume) the case, print the summary line.
pub fn execute(args: Args) -> Result<()> {
    let Args {
        case,
        backend,
        out,
        force,
        resume,
        sets,
    } = args;
    let mut given = match (&resume, &case) {
        (Some(_), None) => None,
        _ => Some(load_case(&case, &sets)?),
    };
    let checkpoint = match &resume {
        Some(dir) => Some(checkpoint::read(dir)?),
        None => None,
    };
    if let (Some(g), Some((h, _))) = (given.as_mut(), &checkpoint) {
        resume_output_defaults(g, &h.case);
    }
    let case = match (&checkpoint, &given) {
        (Some((h, _)), _) => h.case.clone(),
        (None, Some(c)) => c.clone(),
        (None, None) => unreachable!("a case is loaded unless resuming"),
    };
    let out = match &resume {
        Some(dir) => dir.clone(),
        None => out.unwrap_or_else(|| PathBuf::from("out").join(&case.name)),
    };
    if resume.is_none() {
        driver::check_output_dir(&out, force)?;
    }
    let mut scene = Scene::new(&case);
    // Size the scene before anything scene-sized is allocated.
    let particles = match &checkpoint {
        Some((h, _)) => h.particles as u64,
        None => crate::setup::particle_count(&case),
    };
    let mut stepper = sized_stepper(backend, &scene, particles)?;
    resolve_output_defaults(&mut scene.case, &stepper.info());
    let (state, extras) = match &checkpoint {
        Some((_, s)) => (None, summary_extras(&case, s)),
        None => {
            let (s, e) = prepare(&case)?;
            (Some(s), e)
        }
    };
    eprintln!("{}", backend_line(&stepper.info()));
    for w in case.run_limit_warnings() {
        eprintln!("warning: {w}");
    }
    let opts = RunOptions {
        out_dir: Some(out.clone()),
        progress: true,
        extras,
        ..Default::default()
    };
    let r = match (state, checkpoint) {
        (Some(state), _) => driver::run_from(&scene, state, stepper.as_mut(), &opts),
        (None, Some((header, s))) => {
            driver::resume_from(given.as_ref(), header, s, stepper.as_mut(), &opts)
        }
        (None, None) => unreachable!("a fresh run has its state"),
    }
    .with_context(|| format!("running case '{}'", case.name))?;
    println!("{}", summary_line(&case, &r.summary, r.history.last()));
    println!("outputs in {}", out.display());
    Ok(())
}

/// The line `rocksph run` prints at the end: the run (particles, steps, stop,
/// wall time, speed), then for a loaded specimen its peak, named after what it
/// is. A material that can fail (`MaterialModel::can_fail`) has a strength: the
/// Brazilian tensile strength 2P/(πDt), the peak tensile stress of direct
/// tension, or the peak (platen) stress of a UCS, with the failed particles at
/// the end (`end`: the last history row) and at the peak. An elastic material
/// has only a peak force and a nominal stress (2P/(πDt) of a disc, the platen
/// stress of a block), never called a strength.
pub fn summary_line(case: &Case, s: &Summary, end: Option<&HistoryRow>) -> String {
    let head = format!(
        "{}: {} particles, {} steps to t = {:.4e} s ({}) in {:.1} s on {} ({:.3e} particle-steps/s)",
        s.case,
        s.particles,
        s.steps,
        s.end_time,
        s.stop_reason,
        s.wall_seconds,
        s.adapter,
        s.particle_steps_per_second,
    );
    // A free or clamped scene has no boundary stress to report.
    if !case.loading.loads_specimen() {
        return head;
    }
    let peak = format!(
        "; peak force {:.4e} N at strain {:.4e}",
        s.peak_force, s.strain_at_peak
    );
    let stress = match (
        s.tensile_strength,
        s.peak_nominal_stress,
        s.peak_tensile_stress,
    ) {
        (Some(t), _, _) => format!("; tensile strength 2P/(πDt) {t:.4e} Pa"),
        (None, Some(n), _) => format!("; nominal stress 2P/(πDt) {n:.4e} Pa"),
        (None, None, Some(t)) => format!("; peak tensile stress {t:.4e} Pa"),
        (None, None, None) => format!("; peak platen stress {:.4e} Pa", s.peak_stress),
    };
    let outcome = if case.material.model.can_fail() {
        let failed = end.map_or(0, |r| r.failed);
        format!(
            "; {failed} of {} specimen particles failed ({} at the peak)",
            s.specimen_particles, s.failed_at_peak
        )
    } else {
        "; elastic: the material cannot fail".to_string()
    };
    if s.strength_reached == Some(false) {
        return format!("{head}{}{outcome}", strength_not_reached(case, s));
    }
    format!("{head}{peak}{stress}{outcome}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The summary of a loaded run with these strength entries.
    fn summary(tensile: Option<f64>, nominal: Option<f64>, direct: Option<f64>) -> Summary {
        Summary {
            case: "c".into(),
            peak_force: 2.0e5,
            peak_stress: 4.0e6,
            specimen_particles: 100,
            failed_at_peak: 3,
            tensile_strength: tensile,
            peak_nominal_stress: nominal,
            peak_tensile_stress: direct,
            ..Default::default()
        }
    }

    /// Every kind of loaded scene names its peak after what it is: "tensile
    /// strength" only for a disc whose material can fail (with the failed count
    /// at the end, from the last history row), "nominal stress" for an elastic
    /// disc, "peak platen stress" for an elastic block, and no elastic line
    /// says "strength".
    #[test]
    fn peaks_are_named_after_what_they_are() {
        let disc = |json: &str| Case::from_json(json, &[]).expect("a shipped disc case");
        let end = HistoryRow {
            failed: 42,
            ..Default::default()
        };
        let damage = summary_line(
            &disc(crate::case::DEFAULT_CASE),
            &summary(Some(8.0e6), Some(8.0e6), None),
            Some(&end),
        );
        assert!(
            damage.contains("tensile strength 2P/(πDt) 8.0000e6 Pa")
                && damage.contains("42 of 100 specimen particles failed (3 at the peak)"),
            "{damage}"
        );
        let elastic = summary_line(
            &disc(include_str!("../../cases/brazilian-2d-elastic.json")),
            &summary(None, Some(8.0e6), None),
            None,
        );
        assert!(
            elastic.contains("peak force 2.0000e5 N")
                && elastic.contains("nominal stress 2P/(πDt) 8.0000e6 Pa")
                && !elastic.contains("strength"),
            "{elastic}"
        );
        let block =
            Case::from_json(include_str!("../../cases/ucs-2d.json"), &[]).expect("the UCS case");
        let mut block_elastic = block.clone();
        block_elastic.material.model = crate::case::MaterialModel::Elastic;
        let line = summary_line(&block_elastic, &summary(None, None, None), None);
        assert!(
            line.contains("peak platen stress 4.0000e6 Pa") && !line.contains("strength"),
            "{line}"
        );
    }
}
